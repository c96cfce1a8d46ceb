//! How the commands read colour images: `--color luminance|red|green|blue`
//! (one channel) or `per-channel` (where a command supports it). Luminance
//! is Rec. 709 on the stored values ([`aperture_io::images`]).

use anyhow::{bail, Result};
use aperture_io::images::{read_image, ColorMode};
use ndarray::Array2;
use std::path::Path;

/// The accepted values of `--color`.
pub const CHOICES: [&str; 5] = ["luminance", "red", "green", "blue", "per-channel"];

/// The mode named by `--color`.
pub fn mode(name: &str) -> Result<ColorMode> {
    Ok(match name {
        "luminance" => ColorMode::Luminance,
        "red" => ColorMode::Channel(0),
        "green" => ColorMode::Channel(1),
        "blue" => ColorMode::Channel(2),
        "per-channel" => ColorMode::PerChannel,
        other => bail!("--color {other}: use one of {CHOICES:?}"),
    })
}

/// One channel of an image; `per-channel` is refused for commands that work on one.
pub fn read_one(path: &Path, mode: ColorMode, command: &str) -> Result<Array2<f64>> {
    if mode == ColorMode::PerChannel {
        bail!("--color per-channel is not supported by `{command}`: choose luminance, red, green or blue");
    }
    Ok(read_image(path, mode)?.into_single()?)
}

/// Every channel the mode asks for (one, or R, G, B of a colour file).
pub fn read_all(path: &Path, mode: ColorMode) -> Result<Vec<Array2<f64>>> {
    Ok(read_image(path, mode)?.channels)
}

/// `--color` of the commands that reconstruct every channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ColorArg {
    /// Rec. 709 luminance.
    Luminance,
    /// The red channel.
    Red,
    /// The green channel.
    Green,
    /// The blue channel.
    Blue,
    /// Every channel separately.
    PerChannel,
}

/// `--color` of the commands that work on one channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ChannelArg {
    /// Rec. 709 luminance.
    Luminance,
    /// The red channel.
    Red,
    /// The green channel.
    Green,
    /// The blue channel.
    Blue,
}

impl ColorArg {
    /// The reading mode.
    pub fn mode(self) -> ColorMode {
        match self {
            ColorArg::Luminance => ColorMode::Luminance,
            ColorArg::Red => ColorMode::Channel(0),
            ColorArg::Green => ColorMode::Channel(1),
            ColorArg::Blue => ColorMode::Channel(2),
            ColorArg::PerChannel => ColorMode::PerChannel,
        }
    }
}

impl ChannelArg {
    /// The reading mode.
    pub fn mode(self) -> ColorMode {
        match self {
            ChannelArg::Luminance => ColorMode::Luminance,
            ChannelArg::Red => ColorMode::Channel(0),
            ChannelArg::Green => ColorMode::Channel(1),
            ChannelArg::Blue => ColorMode::Channel(2),
        }
    }
}
