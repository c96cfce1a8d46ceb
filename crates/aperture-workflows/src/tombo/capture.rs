//! The TOMBO capture of a scene (Tanida et al. 2001; Brady §10.4): the
//! scene centre-cropped to a multiple of the scale `r = 1/M`, seen by the
//! `n × n` sub-imagers (with each lenslet's parallax over a depth map, see
//! [`super::depth`]), Gaussian noise, and an optional fixed pattern
//! `frame = g·x + o` per pixel and frame.

use super::depth::{DepthSetup, DepthSummary, LensletGeometry, Warning};
use crate::error::{WorkflowError, WorkflowResult};
use crate::superres::ser::sig;
use aperture::imaging::depth::DepthMap;
use aperture::superres::{simulate::truth, FixedPattern, Shift, TomboDesign};
use aperture_io::multiaperture::MultiapertureDesign;
use ndarray::Array2;
use serde::Serialize;

/// A depth map with the lenslet geometry that turns it into parallax.
#[derive(Debug, Clone)]
pub struct DepthSpec {
    /// The file the map came from (named in messages and the summary).
    pub file: String,
    /// Object distances (m) of the scene's shape, or of the cropped shape.
    pub map: DepthMap,
    /// The lenslets, from `[camera]` ([`LensletGeometry::of`]).
    pub geometry: LensletGeometry,
}

/// Fixed-pattern non-uniformity (`--fixed-pattern GAIN_STD,OFFSET_STD`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedPatternSpec {
    /// Standard deviation of the gain about 1 (a fraction).
    pub gain_std: f64,
    /// Standard deviation of the offset about 0 (full-scale units).
    pub offset_std: f64,
}

impl FixedPatternSpec {
    /// Parses `--fixed-pattern GAIN_STD,OFFSET_STD`: two finite numbers ≥ 0
    /// separated by a comma (spaces allowed), the gain std as a fraction of
    /// 1 and the offset std in full-scale units; 0 turns that part off.
    ///
    /// # Errors
    /// [`WorkflowError::InvalidInput`] naming `--fixed-pattern`, the text and
    /// the fix, for anything else.
    pub fn parse(text: &str) -> WorkflowResult<FixedPatternSpec> {
        let bad = |message: String| WorkflowError::InvalidInput {
            field: "--fixed-pattern".into(),
            value: text.into(),
            message,
        };
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let [g, o] = parts[..] else {
            return Err(bad(format!(
                "--fixed-pattern {text}: give two numbers GAIN_STD,OFFSET_STD, e.g. --fixed-pattern 0.01,0.002 (gain std as a fraction, offset std in full-scale units)"
            )));
        };
        let num = |name: &str, s: &str| -> WorkflowResult<f64> {
            let v: f64 = s.parse().map_err(|_| {
                bad(format!(
                    "--fixed-pattern {text}: {name} = {s:?} is not a number; give GAIN_STD,OFFSET_STD, e.g. 0.01,0.002"
                ))
            })?;
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(format!(
                    "--fixed-pattern {text}: {name} = {v} must be a finite standard deviation ≥ 0, e.g. 0.01,0.002 (0 turns that part off)"
                )));
            }
            Ok(v)
        };
        Ok(FixedPatternSpec {
            gain_std: num("GAIN_STD", g)?,
            offset_std: num("OFFSET_STD", o)?,
        })
    }
}

/// What to capture.
#[derive(Debug, Clone)]
pub struct SimulateSpec<'a> {
    /// The validated lenslet-array design.
    pub design: &'a MultiapertureDesign,
    /// The scene in [0, 1], `[row][col]`, before cropping.
    pub scene: Array2<f64>,
    /// Optional depth map (parallax per lenslet).
    pub depth: Option<DepthSpec>,
    /// Optional fixed pattern.
    pub fixed_pattern: Option<FixedPatternSpec>,
    /// Seed of the noise (the pattern uses [`fixed_pattern_seed`]).
    pub seed: u64,
}

/// The `fixed_pattern` block of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct FixedPatternSummary {
    /// Requested gain std.
    pub gain_std: f64,
    /// Requested offset std.
    pub offset_std: f64,
    /// Offset mean (0).
    pub offset_mean: f64,
    /// Std of the drawn gains.
    #[serde(serialize_with = "sig")]
    pub measured_gain_std: f64,
    /// Std of the drawn offsets.
    #[serde(serialize_with = "sig")]
    pub measured_offset_std: f64,
    /// The pattern's seed.
    pub seed: u64,
    /// How it derives from the noise seed.
    pub seed_rule: &'static str,
    /// The model.
    pub model: &'static str,
    /// The flat-field files, when the caller writes them (set by the caller).
    pub flat_field: Option<FlatFieldFiles>,
}

/// The flat-field files `gain.npy`, `offset.npy` and how to use them.
#[derive(Debug, Clone, Serialize)]
pub struct FlatFieldFiles {
    /// Gain file name.
    pub gain: &'static str,
    /// Offset file name.
    pub offset: &'static str,
    /// Array layout.
    pub layout: &'static str,
    /// The correction.
    pub correction: &'static str,
}

impl FlatFieldFiles {
    /// `gain.npy`, `offset.npy`, `(frames, rows, columns)` float64.
    pub const NPY: FlatFieldFiles = FlatFieldFiles {
        gain: "gain.npy",
        offset: "offset.npy",
        layout: "float64, shape (frames, rows, columns): gain[k] and offset[k] are frame k's maps",
        correction: "x = (frame_k − offset[k]) / gain[k]",
    };
}

/// The file format of the frames (`multiaperture simulate --format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum FrameFormat {
    /// 32-bit float TIFF (exact).
    Tiff32,
    /// 16-bit PNG (clamped to [0, 1]).
    Png16,
}

impl FrameFormat {
    /// The extension of the frame files: `tiff` or `png`.
    pub fn extension(self) -> &'static str {
        match self {
            FrameFormat::Tiff32 => "tiff",
            FrameFormat::Png16 => "png",
        }
    }
}

/// `summary.json` of `multiaperture simulate`: the capture's numbers
/// (flattened) with the command's own fields: the design's name, where the
/// scene was cropped, the frame format as given (any value that serialises
/// as the flag's name), the samples clamped by that format, the warnings.
#[derive(Debug, Clone, Serialize)]
pub struct CaptureRunSummary<'a, F> {
    /// The design's name.
    pub design: &'a str,
    /// The capture's numbers.
    #[serde(flatten)]
    pub capture: &'a CaptureSummary,
    /// Where the scene was cropped.
    pub scene_crop: SceneCrop,
    /// `--format` as given.
    pub frame_format: F,
    /// Frame samples outside [0, 1] (clamped by an integer format).
    pub samples_clamped_to_0_1: usize,
    /// The capture's warnings.
    pub warnings: &'a [Warning],
}

/// Where the scene was cropped: the scene file and the offset (row,
/// column) of the crop's first pixel in it.
#[derive(Debug, Clone, Serialize)]
pub struct SceneCrop {
    /// The scene file, as given.
    pub source: String,
    /// `[row, column]` of the crop's first pixel.
    pub offset: [usize; 2],
}

/// The numbers of the capture (the library's part of `summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct CaptureSummary {
    /// Number of frames `n²`.
    pub frames: usize,
    /// `n`.
    pub apertures_per_axis: usize,
    /// `M`.
    pub magnification: f64,
    /// `r = 1/M`.
    pub scale: usize,
    /// Sub-image size.
    pub lowres: [usize; 2],
    /// Fine (truth) size.
    pub fine: [usize; 2],
    /// Optical cutoff (cycles per low-resolution pixel).
    pub optical_cutoff_cyc_per_lowres_px: Option<f64>,
    /// Pixel fill factor.
    pub fill_factor: f64,
    /// SNR (dB).
    pub snr_db: Option<f64>,
    /// Noise σ.
    #[serde(serialize_with = "sig")]
    pub noise_sigma: f64,
    /// Std of the clean sub-images.
    #[serde(serialize_with = "sig")]
    pub clean_std: f64,
    /// Noise seed.
    pub seed: u64,
    /// Where the stated shifts come from.
    pub shifts_source: &'static str,
    /// The depth block.
    pub depth: Option<DepthSummary>,
    /// The fixed-pattern block.
    pub fixed_pattern: Option<FixedPatternSummary>,
    /// The conventions.
    pub conventions: &'static str,
}

/// A TOMBO capture.
#[derive(Debug, Clone)]
pub struct Capture {
    /// The frames, frame `k = a·n + b`.
    pub frames: Vec<Array2<f64>>,
    /// The shift stated for each frame (at the reference distance with depth).
    pub shifts: Vec<Shift>,
    /// The scene on the reconstruction grid.
    pub truth: Array2<f64>,
    /// Offset `(row, col)` of the crop in the scene.
    pub crop_offset: (usize, usize),
    /// The fixed pattern applied, if any.
    pub fixed_pattern: Option<FixedPattern>,
    /// The summary numbers.
    pub summary: CaptureSummary,
    /// Warnings.
    pub warnings: Vec<Warning>,
}

/// The seed of the fixed pattern for the capture seed `seed`: a different
/// stream from the noise's (`StdRng::seed_from_u64(seed)`), since the same
/// stream would make the gain of frame 0 a copy of its noise.
pub fn fixed_pattern_seed(seed: u64) -> u64 {
    seed ^ 0x9E37_79B9_7F4A_7C15
}

fn std_of(maps: &[Array2<f64>]) -> f64 {
    let n = maps.iter().map(|m| m.len()).sum::<usize>() as f64;
    let mean = maps.iter().map(|m| m.sum()).sum::<f64>() / n;
    let var = maps
        .iter()
        .flat_map(|m| m.iter())
        .map(|v| (v - mean) * (v - mean))
        .sum::<f64>()
        / n;
    var.sqrt()
}

fn pattern_summary(spec: FixedPatternSpec, p: &FixedPattern, seed: u64) -> FixedPatternSummary {
    FixedPatternSummary {
        gain_std: spec.gain_std,
        offset_std: spec.offset_std,
        offset_mean: 0.0,
        measured_gain_std: std_of(&p.gain),
        measured_offset_std: std_of(&p.offset),
        seed: fixed_pattern_seed(seed),
        seed_rule: "--seed XOR 0x9E3779B97F4A7C15 (a stream apart from the noise's)",
        model: "frame = g·x + o per pixel and frame, applied to the noisy sub-images x; g = max(1 + gain_std·N(0,1), 0.05), o = offset_std·N(0,1) in full-scale units, drawn frame after frame in row-major order",
        flat_field: None,
    }
}

/// The simulation design for a fine-grid scene of `dim` (sub-images of at least 8²).
fn design_of(
    d: &MultiapertureDesign,
    dim: (usize, usize),
    seed: u64,
) -> WorkflowResult<(TomboDesign, usize)> {
    let r = super::scale_of(d)?;
    let (lr, lc) = (dim.0 / r, dim.1 / r);
    if lr < 8 || lc < 8 {
        return Err(WorkflowError::invalid(
            "--scene",
            format!("{}×{}", dim.0, dim.1),
            format!(
                "the scene gives sub-images of {lr}×{lc} pixels at M = {}; give a scene of at least {}×{} pixels",
                d.system.magnification(),
                8 * r,
                8 * r
            ),
        ));
    }
    super::design_for(d, (lr, lc), seed)
}

/// Refuses frames with a non-finite sample (a bad scene or fixed pattern).
fn check_finite(frames: &[Array2<f64>]) -> WorkflowResult<()> {
    if let Some(((k, (i, j)), v)) = frames
        .iter()
        .enumerate()
        .flat_map(|(k, f)| f.indexed_iter().map(move |(ij, v)| ((k, ij), *v)))
        .find(|(_, v)| !v.is_finite())
    {
        return Err(WorkflowError::invalid(
            format!("frame {k} pixel ({i}, {j})"),
            v,
            "is not finite; check the scene and --fixed-pattern",
        ));
    }
    Ok(())
}

/// The TOMBO capture of `spec` (see the module docs).
///
/// # Errors
/// A design whose `1/M` is not an integer, a scene too small for 8² pixel
/// sub-images, a depth map of another shape, core errors of the simulation,
/// non-finite frames.
pub fn simulate(spec: &SimulateSpec<'_>) -> WorkflowResult<Capture> {
    let d = spec.design;
    let r0 = super::scale_of(d)?;
    let full = spec.scene.dim();
    let (scene, crop_offset) =
        aperture::imaging::centre_crop(&spec.scene, full.0 / r0 * r0, full.1 / r0 * r0);
    let (design, r) = design_of(d, scene.dim(), spec.seed)?;
    let depth = match &spec.depth {
        Some(z) => Some(DepthSetup::new(
            &z.file,
            &z.map,
            full,
            scene.dim(),
            z.geometry,
            design.apertures_per_axis,
        )?),
        None => None,
    };
    let mut cap = match &depth {
        // all at infinity: no parallax at all, the plain capture
        Some(z) if z.near_m.is_finite() => {
            aperture::superres::simulate_with_depth(&design, &scene, &z.range_m, &z.parallax)?
        }
        _ => aperture::superres::simulate(&design, &scene)?,
    };
    let (shifts, depth_summary, warnings) = match &depth {
        Some(z) => {
            let (s, w) = z.summary(&cap.shifts)?;
            (
                z.reference_shifts(&cap.shifts)?,
                Some(s),
                w.into_iter().collect(),
            )
        }
        None => (cap.shifts.clone(), None, Vec::new()),
    };
    let pattern = match spec.fixed_pattern {
        Some(fp) => {
            let p = FixedPattern::random(
                cap.frames.len(),
                design.lowres,
                fp.gain_std,
                0.0,
                fp.offset_std,
                fixed_pattern_seed(spec.seed),
            )?;
            cap.frames = p.apply(&cap.frames)?;
            Some((fp, p))
        }
        None => None,
    };
    check_finite(&cap.frames)?;
    let truth_img = truth(&design, &scene)?;
    let summary = CaptureSummary {
        frames: cap.frames.len(),
        apertures_per_axis: design.apertures_per_axis,
        magnification: design.magnification,
        scale: r,
        lowres: [design.lowres.0, design.lowres.1],
        fine: [truth_img.nrows(), truth_img.ncols()],
        optical_cutoff_cyc_per_lowres_px: design.cutoff_cyc_per_lowres_px,
        fill_factor: design.fill_factor,
        snr_db: design.snr_db,
        noise_sigma: cap.noise_sigma,
        clean_std: cap.clean_std,
        seed: spec.seed,
        shifts_source: if depth.is_some() { "design shifts plus the parallax at depth.reference_m" } else { "design shifts (an object at infinity)" },
        depth: depth_summary,
        fixed_pattern: pattern.as_ref().map(|(fp, p)| pattern_summary(*fp, p, spec.seed)),
        conventions: "shifts of frame k relative to frame 0 in low-resolution pixels, +x = columns, a positive shift moves content towards +x; circular boundaries; box pixels of the given fill factor; Gaussian noise σ = std(clean sub-images)·10^(−SNR/20); truth = the scene on the reconstruction grid (scale × sub-image size)",
    };
    Ok(Capture {
        frames: cap.frames,
        shifts,
        truth: truth_img,
        crop_offset,
        fixed_pattern: pattern.map(|p| p.1),
        summary,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_pattern_flag_parses_two_non_negative_numbers() {
        let s = FixedPatternSpec::parse("0.01, 0.002").unwrap();
        assert_eq!((s.gain_std, s.offset_std), (0.01, 0.002));
        let off = FixedPatternSpec::parse("0,0").unwrap();
        assert_eq!((off.gain_std, off.offset_std), (0.0, 0.0));
        for (bad, says) in [
            ("0.01", "give two numbers GAIN_STD,OFFSET_STD"),
            ("0.01,0.002,1", "give two numbers GAIN_STD,OFFSET_STD"),
            ("", "give two numbers GAIN_STD,OFFSET_STD"),
            (
                "-0.01,0",
                "GAIN_STD = -0.01 must be a finite standard deviation ≥ 0",
            ),
            (
                "0,-1e-3",
                "OFFSET_STD = -0.001 must be a finite standard deviation ≥ 0",
            ),
            ("nan,0", "GAIN_STD = NaN must be"),
            ("0,inf", "OFFSET_STD = inf must be"),
            ("a,b", "GAIN_STD = \"a\" is not a number"),
        ] {
            let e = FixedPatternSpec::parse(bad).unwrap_err();
            assert!(
                matches!(&e, WorkflowError::InvalidInput { field, value, .. } if field == "--fixed-pattern" && value == bad),
                "{bad}: {e:?}"
            );
            let m = e.to_string();
            assert!(
                m.starts_with(&format!("--fixed-pattern {bad}: ")),
                "{bad}: {m}"
            );
            assert!(m.contains(says), "{bad}: {m}");
        }
    }
}
