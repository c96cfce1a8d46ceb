//! Light fields from the frames of a camera array, as three library calls
//! on the pure core [`aperture_lightfield`]: [`refocus`] (a focal stack,
//! the all-in-focus image and depth from focus), [`depth`] (per-pixel range
//! by matching the views, with a confidence, `+inf` where unknown) and
//! [`reconstruct`] (a volume of depth planes). The camera comes from the
//! multiaperture design's `[camera]`: lenslet focal length `f = M·F`, pixel
//! pitch `Δ = pixel_pitch_lambda_fnum·λ·N`, lens pitch `p`; frame `k` is
//! lenslet `k = a·n + b` (row-major, as `multiaperture simulate` writes
//! them) with the designed offset `(b/n, a/n)` px of the TOMBO grid.

use crate::error::{WorkflowError, WorkflowResult};
use crate::superres::ser::sig;
use crate::tombo::depth::metres;
use aperture_io::multiaperture::MultiapertureDesign;
use aperture_lightfield::Method;
pub use aperture_lightfield::{DepthSearch, LensletArray};
use ndarray::Array2;
use serde::Serialize;
use std::time::Instant;

/// Ranges `A:B:COUNT` in metres, both ends included, spaced evenly in
/// `1/z` (even disparity steps).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DepthRange {
    /// First range (m).
    pub start_m: f64,
    /// Last range (m).
    pub stop_m: f64,
    /// Number of ranges.
    pub count: usize,
}

impl DepthRange {
    /// Parses `A:B:COUNT` given to `field`.
    ///
    /// # Errors
    /// [`WorkflowError::InvalidSpec`] naming `field` for another form, a
    /// range `≤ 0` (or not finite), or a count of zero or above 4096.
    pub fn parse(field: &str, text: &str) -> WorkflowResult<Self> {
        let bad = |fix: &str| WorkflowError::invalid(field, text, fix);
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(bad(
                "expected A:B:COUNT in metres, e.g. 2:5:16 (both ends included, even in 1/z)",
            ));
        }
        let num = |s: &str| s.trim().parse::<f64>().ok();
        let (Some(a), Some(b)) = (num(parts[0]), num(parts[1])) else {
            return Err(bad("A and B must be distances in metres"));
        };
        let Ok(count) = parts[2].trim().parse::<usize>() else {
            return Err(bad("COUNT must be a whole number ≥ 1"));
        };
        if !(a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite()) {
            return Err(bad("depths must be finite distances in metres > 0 (the range may not include 0 or negative values)"));
        }
        if count == 0 || count > 4096 {
            return Err(bad("COUNT must be from 1 to 4096"));
        }
        Ok(DepthRange {
            start_m: a,
            stop_m: b,
            count,
        })
    }

    /// The ranges (m), even in `1/z` from `A` to `B`.
    pub fn depths_m(&self) -> Vec<f64> {
        let (wa, wb) = (1.0 / self.start_m, 1.0 / self.stop_m);
        if self.count == 1 {
            return vec![self.start_m];
        }
        (0..self.count)
            .map(|i| 1.0 / (wa + (wb - wa) * i as f64 / (self.count - 1) as f64))
            .collect()
    }
}

/// The lenslet array of a multiaperture design (`file` names it in the
/// messages).
///
/// # Errors
/// [`WorkflowError::InvalidSpec`] naming `[camera]` when it is missing and
/// `camera.lens_pitch_mm` when the lens pitch is.
pub fn lenslet_array(d: &MultiapertureDesign, file: &str) -> WorkflowResult<LensletArray> {
    let Some(c) = &d.camera else {
        return Err(WorkflowError::invalid(
            "[camera]",
            format!("missing in {file}"),
            "a light field needs the physical lenslets: add a [camera] section with focal_length_mm (the reference lens F; lenslets M·F), f_number and wavelength_nm (the pixel pitch is pixel_pitch_lambda_fnum·λ·N) and lens_pitch_mm (the lenslet spacing); see docs/design-file.md",
        ));
    };
    let Some(pitch) = c.lens_pitch_m else {
        return Err(WorkflowError::invalid(
            "camera.lens_pitch_mm",
            format!("missing in {file}"),
            "a light field needs the centre-to-centre spacing of neighbouring lenslets (mm, the baseline of the disparity); add it to [camera]",
        ));
    };
    let s = &d.system;
    Ok(LensletArray::new(
        s.apertures_per_axis(),
        pitch,
        s.magnification() * c.focal_length_m,
        s.pixel_pitch_lambda_fnum() * c.wavelength_m * c.f_number,
        true,
    )?)
}

/// Refuses a range `z_m` (given to `field`) not beyond the lenslets' focal
/// length `f`: a nearer object has no real image (thin lens, 1/z + 1/z' = 1/f),
/// so its disparity is not the array's.
fn beyond_focal_length(field: &str, z_m: f64, array: &LensletArray) -> WorkflowResult<()> {
    if z_m <= array.focal_m {
        return Err(WorkflowError::invalid(
            field,
            z_m,
            format!(
                "ranges must lie beyond the lenslets' focal length ({} mm): a nearer object forms no real image",
                array.focal_m * 1e3
            ),
        ));
    }
    Ok(())
}

fn check_frames(array: &LensletArray, frames: &[Array2<f64>]) -> WorkflowResult<()> {
    if frames.len() != array.view_count() {
        return Err(WorkflowError::invalid(
            "FRAMES",
            format!("{} frames", frames.len()),
            format!(
                "the design's {0}×{0} array needs {1} frames, in row-major lens order (frame k = lenslet row·{0} + column)",
                array.views_per_axis,
                array.view_count()
            ),
        ));
    }
    if let Some(k) = frames.iter().position(|f| f.dim() != frames[0].dim()) {
        return Err(WorkflowError::invalid(
            format!("FRAMES[{k}]"),
            format!("{}×{}", frames[k].nrows(), frames[k].ncols()),
            format!(
                "all frames must have one size ({}×{}, that of frame 0)",
                frames[0].nrows(),
                frames[0].ncols()
            ),
        ));
    }
    Ok(())
}

/// The camera numbers every result states.
#[derive(Debug, Clone, Serialize)]
pub struct CameraSummary {
    /// Views per axis `n`.
    pub views_per_axis: usize,
    /// Lens pitch `p` (mm).
    #[serde(serialize_with = "sig")]
    pub lens_pitch_mm: f64,
    /// Lenslet focal length `f` (mm).
    #[serde(serialize_with = "sig")]
    pub lenslet_focal_length_mm: f64,
    /// Pixel pitch `Δ` (µm).
    #[serde(serialize_with = "sig")]
    pub pixel_pitch_um: f64,
    /// `p·f/Δ`: disparity of one lens pitch per dioptre (px·m).
    #[serde(serialize_with = "sig")]
    pub disparity_px_per_diopter: f64,
    /// The sign and order conventions.
    pub convention: &'static str,
}

impl CameraSummary {
    /// The summary of `a`.
    pub fn of(a: &LensletArray) -> Self {
        CameraSummary {
            views_per_axis: a.views_per_axis,
            lens_pitch_mm: a.lens_pitch_m * 1e3,
            lenslet_focal_length_mm: a.focal_m * 1e3,
            pixel_pitch_um: a.pixel_pitch_m * 1e6,
            disparity_px_per_diopter: a.px_per_diopter(),
            convention: "frame k = lenslet (row a, column b), k = a·n + b, baseline (b·p, a·p) from lenslet 0; view k sees range z shifted by (b/n, a/n) − baseline·f/(z·Δ) px (content opposite to the baseline); maps on frame 0's grid",
        }
    }
}

/// `lightfield refocus`: the spec.
#[derive(Debug, Clone)]
pub struct RefocusSpec {
    /// The array.
    pub array: LensletArray,
    /// The frames, in lens order.
    pub frames: Vec<Array2<f64>>,
    /// The ranges of the stack.
    pub depths: DepthRange,
    /// Window radius of the focus measure (px).
    pub focus_window_px: usize,
}

/// `lightfield refocus`: the result.
#[derive(Debug, Clone, Serialize)]
pub struct RefocusResult {
    /// The camera.
    pub camera: CameraSummary,
    /// The ranges of the stack (m).
    pub depths_m: Vec<f64>,
    /// Rows and columns of each plane.
    pub shape: [usize; 2],
    /// The focal stack, planes × rows × columns.
    #[serde(skip)]
    pub stack: Vec<Array2<f64>>,
    /// Each pixel from its sharpest plane.
    #[serde(skip)]
    pub all_in_focus: Array2<f64>,
    /// Depth from focus (m, `+inf` where flat).
    #[serde(skip)]
    pub depth_from_focus_m: Array2<f64>,
    /// Seconds.
    #[serde(serialize_with = "sig")]
    pub seconds: f64,
    /// The method.
    pub method: &'static str,
}

/// Refocuses the frames at every range of the spec.
///
/// # Errors
/// [`WorkflowError::InvalidSpec`] for a frame count other than `n²` or
/// frames of different sizes; core errors for non-finite samples.
pub fn refocus(spec: &RefocusSpec) -> WorkflowResult<RefocusResult> {
    check_frames(&spec.array, &spec.frames)?;
    let near = spec.depths.start_m.min(spec.depths.stop_m);
    beyond_focal_length("--depths-m", near, &spec.array)?;
    let t = Instant::now();
    let depths_m = spec.depths.depths_m();
    let stack = aperture_lightfield::focal_stack(&spec.array, &spec.frames, &depths_m)?;
    let aif = aperture_lightfield::all_in_focus(&stack, spec.focus_window_px, 0.3)?;
    Ok(RefocusResult {
        camera: CameraSummary::of(&spec.array),
        shape: [spec.frames[0].nrows(), spec.frames[0].ncols()],
        depths_m,
        stack: stack.planes,
        all_in_focus: aif.image,
        depth_from_focus_m: aif.depth_m,
        seconds: t.elapsed().as_secs_f64(),
        method: "shift-and-add (Ng et al. 2005): each frame shifted back by its shift at the range (Fourier shift theorem) and the frames averaged; all-in-focus from the plane of largest windowed squared Laplacian",
    })
}

/// The depth search of the command line: `near_m` (`--near-m`, default the
/// design's `camera.near_object_m`, else 1 m) to `far_m` (`--far-m`,
/// default `inf`), window radius and confidence threshold.
///
/// # Errors
/// [`WorkflowError::InvalidSpec`] naming the flag for a range `≤ 0`, a far
/// range not beyond the near one, a window over 32 px or a confidence
/// outside `[0, 1)`.
pub fn depth_search(
    design: &MultiapertureDesign,
    near_m: Option<f64>,
    far_m: Option<f64>,
    window_radius: usize,
    min_confidence: f64,
) -> WorkflowResult<DepthSearch> {
    let near = near_m
        .or(design.camera.as_ref().and_then(|c| c.near_object_m))
        .unwrap_or(1.0);
    let far = far_m.unwrap_or(f64::INFINITY);
    if !(near > 0.0 && near.is_finite()) {
        return Err(WorkflowError::invalid(
            "--near-m",
            near,
            "must be a finite distance in metres > 0",
        ));
    }
    if far.is_nan() || far <= near {
        return Err(WorkflowError::invalid(
            "--far-m",
            far,
            format!("must be a distance in metres beyond --near-m ({near}); inf for infinity"),
        ));
    }
    if window_radius > 32 {
        return Err(WorkflowError::invalid(
            "--window-px",
            window_radius,
            "the window radius must be from 0 to 32 px",
        ));
    }
    if !(0.0..1.0).contains(&min_confidence) {
        return Err(WorkflowError::invalid(
            "--min-confidence",
            min_confidence,
            "must be in [0, 1)",
        ));
    }
    let mut s = DepthSearch::between(near, far);
    s.window_radius = window_radius;
    s.min_confidence = min_confidence;
    Ok(s)
}

/// `lightfield depth`: the spec.
#[derive(Debug, Clone)]
pub struct DepthSpec {
    /// The array.
    pub array: LensletArray,
    /// The frames, in lens order.
    pub frames: Vec<Array2<f64>>,
    /// The search (range, window, confidence).
    pub search: DepthSearch,
}

/// `lightfield depth`: the result.
#[derive(Debug, Clone, Serialize)]
pub struct DepthResult {
    /// The camera.
    pub camera: CameraSummary,
    /// Rows and columns of the map.
    pub shape: [usize; 2],
    /// Nearest range searched (m).
    #[serde(serialize_with = "metres")]
    pub near_m: f64,
    /// Farthest range searched (m).
    #[serde(serialize_with = "metres")]
    pub far_m: f64,
    /// Candidate ranges swept.
    pub candidates: usize,
    /// Step of the candidates in `1/z` (m⁻¹); the depth step at `z` is `z²` times it.
    #[serde(serialize_with = "sig")]
    pub candidate_step_per_m: f64,
    /// Fraction of pixels flagged unknown (`inf`).
    #[serde(serialize_with = "sig")]
    pub unknown_fraction: f64,
    /// Median range of the known pixels (m; `inf` when none).
    #[serde(serialize_with = "metres")]
    pub median_depth_m: f64,
    /// Median confidence.
    #[serde(serialize_with = "sig")]
    pub median_confidence: f64,
    /// Range per pixel (m, `+inf` unknown).
    #[serde(skip)]
    pub depth_m: Array2<f64>,
    /// Confidence per pixel.
    #[serde(skip)]
    pub confidence: Array2<f64>,
    /// Seconds.
    #[serde(serialize_with = "sig")]
    pub seconds: f64,
    /// The method.
    pub method: &'static str,
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::INFINITY;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Estimates the range of every pixel of frame 0.
///
/// # Errors
/// As [`refocus`]; core errors for a bad search.
pub fn depth(spec: &DepthSpec) -> WorkflowResult<DepthResult> {
    check_frames(&spec.array, &spec.frames)?;
    beyond_focal_length("--near-m", spec.search.near_m, &spec.array)?;
    let t = Instant::now();
    let est = aperture_lightfield::estimate_depth(&spec.array, &spec.frames, &spec.search)?;
    let n = est.depth_m.len() as f64;
    Ok(DepthResult {
        camera: CameraSummary::of(&spec.array),
        shape: [est.depth_m.nrows(), est.depth_m.ncols()],
        near_m: spec.search.near_m,
        far_m: spec.search.far_m,
        candidates: est.candidates_per_m.len(),
        candidate_step_per_m: est.step_per_m(),
        unknown_fraction: est.unknown as f64 / n,
        median_depth_m: median(est.depth_m.iter().copied().filter(|z| z.is_finite()).collect()),
        median_confidence: median(est.confidence.iter().copied().collect()),
        depth_m: est.depth_m,
        confidence: est.confidence,
        seconds: t.elapsed().as_secs_f64(),
        method: "plane sweep in 1/z (variance across the frames shifted back to each candidate, after a 0.5 px Gaussian anti-alias prefilter), aggregated over a window, refined by the parabola through the neighbouring costs; confidence 1 − min/mean cost; low confidence or a best candidate at either end of the range → inf",
    })
}

/// A reconstruction method (the command line's `--method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum LightfieldMethod {
    /// `Aᵀy/K` (the focal stack).
    Backproject,
    /// SART, one frame at a time (relaxation 0.5).
    Sart,
    /// SIRT (relaxation 1.9).
    Sirt,
    /// CGLS.
    Cgls,
}

/// `lightfield reconstruct`: the spec.
#[derive(Debug, Clone)]
pub struct ReconstructSpec {
    /// The array.
    pub array: LensletArray,
    /// The frames, in lens order.
    pub frames: Vec<Array2<f64>>,
    /// The planes.
    pub depths: DepthRange,
    /// The method.
    pub method: LightfieldMethod,
    /// Iterations (default: SART 5, SIRT 50, CGLS 20).
    pub iterations: Option<usize>,
    /// Clip at zero (SART, SIRT).
    pub non_negative: bool,
}

/// `lightfield reconstruct`: the result.
#[derive(Debug, Clone, Serialize)]
pub struct ReconstructResult {
    /// The camera.
    pub camera: CameraSummary,
    /// The planes' ranges (m).
    pub depths_m: Vec<f64>,
    /// Planes, rows, columns.
    pub shape: [usize; 3],
    /// The method.
    pub method: LightfieldMethod,
    /// Iterations run.
    pub iterations: usize,
    /// `‖y − A x‖/‖y‖`.
    #[serde(serialize_with = "sig")]
    pub relative_residual: f64,
    /// The volume, planes × rows × columns.
    #[serde(skip)]
    pub volume: Vec<Array2<f64>>,
    /// Seconds.
    #[serde(serialize_with = "sig")]
    pub seconds: f64,
}

/// Reconstructs the planes of the spec from the frames.
///
/// # Errors
/// As [`refocus`].
pub fn reconstruct(spec: &ReconstructSpec) -> WorkflowResult<ReconstructResult> {
    check_frames(&spec.array, &spec.frames)?;
    let near = spec.depths.start_m.min(spec.depths.stop_m);
    beyond_focal_length("--depths-m", near, &spec.array)?;
    let t = Instant::now();
    let depths_m = spec.depths.depths_m();
    let op = aperture_lightfield::refocus::refocus_operator(
        &spec.array,
        spec.frames[0].dim(),
        &depths_m,
    )?;
    let (method, default_iter) = match spec.method {
        LightfieldMethod::Backproject => (Method::Backproject, 0),
        LightfieldMethod::Sart => (Method::Sart { relaxation: 0.5 }, 5),
        LightfieldMethod::Sirt => (Method::Sirt { relaxation: 1.9 }, 50),
        LightfieldMethod::Cgls => (Method::Cgls, 20),
    };
    let iterations = spec.iterations.unwrap_or(default_iter);
    let v =
        aperture_lightfield::reconstruct(&op, &spec.frames, method, iterations, spec.non_negative)?;
    Ok(ReconstructResult {
        camera: CameraSummary::of(&spec.array),
        shape: [
            depths_m.len(),
            spec.frames[0].nrows(),
            spec.frames[0].ncols(),
        ],
        depths_m,
        method: spec.method,
        iterations: v.iterations,
        relative_residual: v.relative_residual,
        volume: v.planes,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// One row of the depth-resolution table: at range `z`, the disparity on
/// the longest baseline `B = (n−1)·√2·p` and the depth step that a
/// disparity error of `δ` px on it means, `Δz = z²·δ·Δ/(B·f)`.
#[derive(Debug, Clone, Serialize)]
pub struct ResolutionRow {
    /// Range (m).
    #[serde(serialize_with = "sig")]
    pub range_m: f64,
    /// Disparity on the longest baseline (px).
    #[serde(serialize_with = "sig")]
    pub disparity_longest_px: f64,
    /// Depth step for a disparity error of [`RESOLUTION_STEP_PX`] (m).
    #[serde(serialize_with = "sig")]
    pub depth_step_m: f64,
}

/// The disparity error of the resolution table (px): a tenth of a pixel.
pub const RESOLUTION_STEP_PX: f64 = 0.1;

/// The ranges of the demonstration scene's three planes (m).
pub const DEMO_PLANES_M: [f64; 3] = [2.2, 3.1, 4.6];

/// The light field of a design on a simulated three-plane scene: what the
/// report shows.
#[derive(Debug, Clone, Serialize)]
pub struct LightfieldDemo {
    /// The design's name.
    pub design: String,
    /// The camera.
    pub camera: CameraSummary,
    /// Depth resolution against range.
    pub resolution: Vec<ResolutionRow>,
    /// The planes of the scene (thirds of the columns, left to right, m).
    pub planes_m: Vec<f64>,
    /// Median estimated range per plane (m).
    pub estimated_planes_m: Vec<f64>,
    /// The depth search.
    pub depth: DepthResult,
    /// The refocus strip: ranges (m) and images.
    #[serde(skip)]
    pub strip: Vec<(f64, Array2<f64>)>,
}

/// The depth-resolution table of `a` at `ranges_m`.
pub fn resolution(a: &LensletArray, ranges_m: &[f64]) -> Vec<ResolutionRow> {
    let b = (a.views_per_axis as f64 - 1.0).max(1.0) * std::f64::consts::SQRT_2;
    ranges_m
        .iter()
        .map(|&z| ResolutionRow {
            range_m: z,
            disparity_longest_px: b * a.px_per_diopter() / z,
            depth_step_m: z * z * RESOLUTION_STEP_PX / (b * a.px_per_diopter()),
        })
        .collect()
}

/// Simulates the design (with `[camera]`) looking at `scene` (on the fine
/// grid) split into three planes at [`DEMO_PLANES_M`], then refocuses at
/// each plane and estimates the depth.
///
/// # Errors
/// As [`lenslet_array`], the capture, [`refocus`] and [`depth`].
pub fn demo(
    d: &MultiapertureDesign,
    scene: &Array2<f64>,
    file: &str,
) -> WorkflowResult<LightfieldDemo> {
    let array = lenslet_array(d, file)?;
    let (rows, cols) = scene.dim();
    let r = crate::tombo::scale_of(d)?;
    let (design, _) = crate::tombo::design_for(d, (rows / r, cols / r), 1)?;
    let fine = design.fine_dim()?;
    let scene = aperture::imaging::centre_crop(scene, fine.0, fine.1).0;
    let z = Array2::from_shape_fn(fine, |(_, j)| DEMO_PLANES_M[(j * 3 / fine.1).min(2)]);
    let n = array.views_per_axis;
    let par = aperture::superres::Parallax::grid(
        n,
        array.lens_pitch_m,
        array.focal_m,
        array.pixel_pitch_m,
    );
    let frames = aperture::superres::simulate_with_depth(&design, &scene, &z, &par)?.frames;
    let stack = aperture_lightfield::focal_stack(&array, &frames, &DEMO_PLANES_M)?;
    let search = DepthSearch::between(1.8, 6.0);
    let dep = depth(&DepthSpec {
        array: array.clone(),
        frames,
        search,
    })?;
    let w = dep.depth_m.ncols();
    let estimated_planes_m = (0..3)
        .map(|p| {
            let (c0, c1) = (p * w / 3 + w / 16, ((p + 1) * w / 3).saturating_sub(w / 16));
            median(
                dep.depth_m
                    .columns()
                    .into_iter()
                    .skip(c0)
                    .take(c1.saturating_sub(c0))
                    .flat_map(|c| c.to_vec())
                    .filter(|z| z.is_finite())
                    .collect(),
            )
        })
        .collect();
    Ok(LightfieldDemo {
        design: d.name.clone(),
        camera: CameraSummary::of(&array),
        resolution: resolution(&array, &[1.0, 2.0, 3.0, 5.0, 10.0, 20.0]),
        planes_m: DEMO_PLANES_M.to_vec(),
        estimated_planes_m,
        depth: dep,
        strip: DEMO_PLANES_M.iter().copied().zip(stack.planes).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_ranges_are_checked_and_even_in_inverse_range() {
        let r = DepthRange::parse("--depths-m", "2:4:3").unwrap();
        let d = r.depths_m();
        assert!((d[0] - 2.0).abs() < 1e-12 && (d[2] - 4.0).abs() < 1e-12);
        assert!((1.0 / d[1] - 0.5 * (0.5 + 0.25)).abs() < 1e-12);
        for bad in [
            "0:4:3", "-1:4:3", "2:-4:3", "2:4:0", "2:4", "a:4:3", "2:inf:3",
        ] {
            let e = DepthRange::parse("--depths-m", bad)
                .unwrap_err()
                .to_string();
            assert!(e.contains("--depths-m"), "{bad}: {e}");
        }
    }

    #[test]
    fn a_design_without_camera_is_refused() {
        let text = "[multiaperture]\napertures_per_axis = 4\nmagnification = 0.25\npixel_pitch_lambda_fnum = 1.5\n";
        let d = aperture_io::multiaperture::parse(text, "x").unwrap();
        let e = lenslet_array(&d, "x.toml").unwrap_err().to_string();
        assert!(e.contains("[camera]") && e.contains("x.toml"), "{e}");
    }
}
