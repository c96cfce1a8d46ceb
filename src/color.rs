//! How the commands read colour images: `--color luminance|red|green|blue`
//! (one channel) or `per-channel` (where a command supports it). Luminance
//! is Rec. 709 on the stored values ([`aperture_io::images`]). The readers
//! are [`aperture_io::images::read_channel`] and
//! [`aperture_io::images::ColorMode::from_name`].

use aperture_io::images::ColorMode;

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
