//! Images in and out: PNG (8/16-bit), TIFF (8/16-bit integer, 32/64-bit
//! float) and `.npy` (2D, or 3D `(H, W, 3)` colour), with the colour handling
//! the user asks for.
//!
//! ## Conventions
//! - **Layout.** Every channel is an `Array2<f64>` indexed `[row][column] =
//!   [y][x]`, row 0 at the top of the file (the first stored row), as in the
//!   core crate.
//! - **Value scale.** Integer samples are divided by their largest code
//!   (255 for 8-bit, 65535 for 16-bit) so they land in `[0, 1]`; float
//!   samples (float TIFF, `.npy`) are returned exactly as stored (widened to
//!   f64). [`LoadedImage::sample`] records which it was, so a caller can undo
//!   the scaling (`code = value · max_code`).
//! - **Colour.** [`ColorMode`] chooses luminance, one channel or all
//!   channels. Luminance uses the ITU-R BT.709 weights
//!   `Y = 0.2126 R + 0.7152 G + 0.0722 B` ([`REC709_WEIGHTS`]) applied to the
//!   stored values **without** undoing the sRGB transfer curve: the toolkit
//!   treats an input image as an object intensity map whose stored values are
//!   the intensities (which is how the test scenes are used), and linearising
//!   would silently change the contrast of every scene a user passes in. The
//!   same weights on the same values are what `image`'s `to_luma` computes,
//!   so [`read_gray`] keeps its earlier results. A caller who knows the file
//!   is sRGB-encoded can apply [`srgb_to_linear`] per channel first
//!   ([`ColorMode::PerChannel`]). Alpha is read and dropped (no compositing).
//! - **Non-finite samples** in float files are an error naming the file,
//!   their count and the first position; nothing downstream sees a NaN.
//! - **Writes** are atomic ([`crate::atomic`]): a temporary file in the target
//!   folder, renamed over the target. Integer writes map `[lo, hi]` linearly
//!   onto the codes, clamp outside it and count the clamped samples in a
//!   [`ClampReport`]; float writes are exact for values representable in the
//!   stored type.

mod color;
mod decode;
mod write;

pub use color::{luminance, srgb_to_linear, REC709_WEIGHTS};
pub use write::{
    write_log_png, write_npy_f32, write_npy_f64, write_png, write_png16, write_png_rgb16,
    write_tiff16, write_tiff_f32, ClampReport, IntDepth,
};

use crate::error::IoError;
use ndarray::Array2;
use std::path::{Path, PathBuf};

/// How colour images become arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorMode {
    /// One channel: Rec. 709 luminance of R, G, B (grayscale files as they are).
    #[default]
    Luminance,
    /// One channel of a colour file: 0 = R, 1 = G, 2 = B (grayscale files: 0 only).
    Channel(usize),
    /// Every colour channel separately (R, G, B), or the one gray channel.
    PerChannel,
}

/// The names [`ColorMode::from_name`] accepts, in the order the help lists them.
pub const COLOR_MODE_NAMES: [&str; 5] = ["luminance", "red", "green", "blue", "per-channel"];

impl ColorMode {
    /// The mode of a `--color` name: `luminance`, `red`, `green`, `blue` or
    /// `per-channel` (see [`COLOR_MODE_NAMES`]).
    ///
    /// # Errors
    /// [`IoError::Input`] naming `--color`, the name given and the accepted names.
    pub fn from_name(name: &str) -> Result<ColorMode, IoError> {
        Ok(match name {
            "luminance" => ColorMode::Luminance,
            "red" => ColorMode::Channel(0),
            "green" => ColorMode::Channel(1),
            "blue" => ColorMode::Channel(2),
            "per-channel" => ColorMode::PerChannel,
            other => {
                return Err(IoError::input(
                    "--color",
                    other,
                    format!("--color {other}: use one of {COLOR_MODE_NAMES:?}"),
                ))
            }
        })
    }
}

/// The container a file was read from (detected from its first bytes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileFormat {
    /// Portable Network Graphics.
    Png,
    /// Tagged Image File Format.
    Tiff,
    /// numpy `.npy` array.
    Npy,
}

/// The type of the stored samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleType {
    /// 8-bit unsigned integer, scaled by 1/255.
    U8,
    /// 16-bit unsigned integer, scaled by 1/65535.
    U16,
    /// 32-bit float, as stored.
    F32,
    /// 64-bit float, as stored.
    F64,
}

impl SampleType {
    /// Bits per stored sample.
    pub fn bits(self) -> u32 {
        match self {
            SampleType::U8 => 8,
            SampleType::U16 => 16,
            SampleType::F32 => 32,
            SampleType::F64 => 64,
        }
    }

    /// The largest integer code (the value that reads as 1.0), `None` for floats.
    pub fn max_code(self) -> Option<f64> {
        match self {
            SampleType::U8 => Some(255.0),
            SampleType::U16 => Some(65535.0),
            SampleType::F32 | SampleType::F64 => None,
        }
    }
}

/// The colour layout of the stored pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceColor {
    /// One gray channel.
    Gray,
    /// Gray and alpha.
    GrayAlpha,
    /// Red, green, blue.
    Rgb,
    /// Red, green, blue, alpha.
    Rgba,
}

impl SourceColor {
    /// Samples per pixel in the file.
    pub fn samples_per_pixel(self) -> usize {
        match self {
            SourceColor::Gray => 1,
            SourceColor::GrayAlpha => 2,
            SourceColor::Rgb => 3,
            SourceColor::Rgba => 4,
        }
    }

    /// Whether the file holds colour (R, G, B).
    pub fn is_color(self) -> bool {
        matches!(self, SourceColor::Rgb | SourceColor::Rgba)
    }
}

/// An image as read: its channels and where they came from.
#[derive(Debug, Clone)]
pub struct LoadedImage {
    /// File name without folder or extension (e.g. `camera`).
    pub name: String,
    /// The path it was read from.
    pub path: PathBuf,
    /// Container format.
    pub format: FileFormat,
    /// Stored sample type (bit depth and integer/float).
    pub sample: SampleType,
    /// Stored colour layout.
    pub color: SourceColor,
    /// The colour mode used to make [`Self::channels`].
    pub mode: ColorMode,
    /// The channels, `[y][x]`, each `height × width`.
    pub channels: Vec<Array2<f64>>,
    /// One name per channel: `gray`, `Y` (luminance), `R`, `G` or `B`.
    pub channel_names: Vec<String>,
}

impl LoadedImage {
    /// `(height, width)` in pixels.
    pub fn dim(&self) -> (usize, usize) {
        self.channels[0].dim()
    }

    /// The first channel (the only one unless the mode was
    /// [`ColorMode::PerChannel`] on a colour file).
    pub fn first(&self) -> &Array2<f64> {
        &self.channels[0]
    }

    /// Consumes the image and returns its single channel.
    ///
    /// # Errors
    /// [`IoError::Read`] when it holds more than one channel.
    pub fn into_single(mut self) -> Result<Array2<f64>, IoError> {
        if self.channels.len() == 1 {
            Ok(self.channels.remove(0))
        } else {
            Err(IoError::Read {
                path: self.path.display().to_string(),
                reason: format!(
                    "holds {} channels ({}); read it with ColorMode::Luminance or ColorMode::Channel(k) for one",
                    self.channels.len(),
                    self.channel_names.join(", ")
                ),
            })
        }
    }
}

/// Reads a PNG, TIFF or `.npy` image and converts its colour as `mode` says.
///
/// The format is recognised from the file's first bytes, not its extension.
/// See the module docs for the value scale and the luminance weights.
///
/// # Errors
/// [`IoError::Read`] naming the path, what is wrong and the fix, for: a
/// missing or unreadable file; an unknown format; a corrupt or truncated file;
/// an unsupported bit depth or colour type (palette TIFF, CMYK, 32-bit
/// integer, …); a zero-size image; NaN or ±Inf samples (count and first
/// position); or a channel the file does not have.
///
/// ```
/// use aperture_io::images::{read_image, write_png, ColorMode, IntDepth, SampleType};
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("ramp.png");
/// let a = ndarray::Array2::from_shape_fn((2, 3), |(i, j)| (i * 3 + j) as f64 / 255.0);
/// let clamped = write_png(&path, &a, IntDepth::Eight, 0.0, 1.0).unwrap();
/// assert_eq!(clamped.below + clamped.above, 0);
/// let img = read_image(&path, ColorMode::Luminance).unwrap();
/// assert_eq!((img.name.as_str(), img.sample), ("ramp", SampleType::U8));
/// assert_eq!(img.first(), &a);
/// ```
pub fn read_image(path: &Path, mode: ColorMode) -> Result<LoadedImage, IoError> {
    let raw = decode::decode_file(path)?;
    let (channels, channel_names) =
        color::convert(&raw, mode).map_err(|reason| decode::read_err(path, reason))?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(LoadedImage {
        name,
        path: path.to_path_buf(),
        format: raw.format,
        sample: raw.sample,
        color: raw.color,
        mode,
        channels,
        channel_names,
    })
}

/// Reads an image as one grayscale channel (Rec. 709 luminance for colour
/// files); integers in `[0, 1]`, floats as stored.
///
/// # Errors
/// As [`read_image`].
pub fn read_gray(path: &Path) -> Result<Array2<f64>, IoError> {
    read_image(path, ColorMode::Luminance)?.into_single()
}

/// One channel of an image for a command that works on one (`command`
/// names it in the error): `mode` must not be [`ColorMode::PerChannel`].
///
/// # Errors
/// [`IoError::Input`] for [`ColorMode::PerChannel`] (naming `--color` and
/// the command); else as [`read_image`] and [`LoadedImage::into_single`].
pub fn read_channel(path: &Path, mode: ColorMode, command: &str) -> Result<Array2<f64>, IoError> {
    if mode == ColorMode::PerChannel {
        return Err(IoError::input(
            "--color",
            "per-channel",
            format!("--color per-channel is not supported by `{command}`: choose luminance, red, green or blue"),
        ));
    }
    read_image(path, mode)?.into_single()
}

/// Reads one 2D plane: a `.npy` file (by its extension, any case) as a 2D
/// float64/float32 array, as stored; any other file as a grayscale image
/// ([`read_gray`]).
///
/// # Errors
/// As [`crate::arrays::read_npy2`] or [`read_gray`].
pub fn read_gray_or_npy(path: &Path) -> Result<Array2<f64>, IoError> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"))
    {
        crate::arrays::read_npy2(path)
    } else {
        read_gray(path)
    }
}

/// [`read_gray_or_npy`] for the input `flag` (a flag or argument name such
/// as `--truth` or `SINOGRAM`), which heads any error with the path.
///
/// # Errors
/// [`IoError::While`] (`FLAG PATH: …`) around the error of
/// [`read_gray_or_npy`].
pub fn read_plane(flag: &str, path: &Path) -> Result<Array2<f64>, IoError> {
    read_gray_or_npy(path).map_err(|e| e.while_reading(format!("{flag} {}", path.display())))
}

/// The range `[lo, hi]` a preview PNG of `planes` maps onto its codes:
/// their smallest and largest value (NaN ignored), or `[lo, lo + 1]` when
/// the planes are constant, so that a flat image still writes.
pub fn preview_range<'a>(planes: impl IntoIterator<Item = &'a Array2<f64>>) -> (f64, f64) {
    let (lo, hi) = planes
        .into_iter()
        .flat_map(|p| p.iter())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if hi > lo {
        (lo, hi)
    } else {
        (lo, lo + 1.0)
    }
}

/// As [`read_gray`] for the bytes of a file already in memory (e.g. an
/// image embedded in the binary); `name` stands for the path in messages.
///
/// # Errors
/// As [`read_image`].
pub fn read_gray_bytes(bytes: &[u8], name: &str) -> Result<Array2<f64>, IoError> {
    let path = Path::new(name);
    let raw = decode::decode_bytes(bytes, path)?;
    let (mut channels, _) = color::convert(&raw, ColorMode::Luminance)
        .map_err(|reason| decode::read_err(path, reason))?;
    channels
        .pop()
        .ok_or_else(|| decode::read_err(path, "no channel decoded"))
}

/// The camera test image (CC0, `data/images/LICENSES.md`), embedded so that
/// the report and the default studies run anywhere.
const CAMERA_PNG: &[u8] = include_bytes!("../../../../data/images/camera.png");

/// The embedded camera image (512², luminance in [0, 1]).
///
/// # Errors
/// As [`read_gray_bytes`] (not expected: the bytes are checked by a test).
pub fn embedded_camera() -> Result<Array2<f64>, IoError> {
    read_gray_bytes(CAMERA_PNG, "embedded camera.png")
}
