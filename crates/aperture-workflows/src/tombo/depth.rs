//! A depth map seen with each lenslet's parallax.
//!
//! ## Parallax (conventions of [`aperture::superres::simulate`])
//! Lenslet `k = a·n + b` (row `a`, column `b` of the `n × n` array) sits at
//! the baseline `(bx, by) = (b·p, a·p)` from the reference lenslet 0, `p` the
//! lens pitch (`[camera] lens_pitch_mm`). An object at range `z` is seen by
//! it displaced by the parallax
//!
//! `d = −(bx, by)·f/(z·Δ)` low-resolution pixels,
//!
//! with `f = M·F` the lenslet focal length (`[camera] focal_length_mm` times
//! `[multiaperture] magnification`) and `Δ = pixel_pitch_lambda_fnum·λ·N`
//! the pixel pitch (Brady §10.4: the TOMBO sub-imagers see one scene from
//! baselines `b`). The content moves opposite to the baseline. The shift of
//! frame `k` is its designed sub-pixel shift plus `d`; at infinite range
//! (the sky, `z = +∞` under the [`DepthMap`] rule) `d = 0` and only the
//! designed shift remains.
//!
//! One global shift per frame then holds for one range only: the *reference
//! distance* `z_ref = 1/mean(1/z)` over the map's pixels (pixels at infinity
//! count `1/z = 0`; all at infinity gives `z_ref = ∞`). The parallax is
//! linear in `1/z`, so the parallax at `z_ref` is the pixel mean of the
//! parallax: the single shift per frame of least mean squared error.

use crate::error::{WorkflowError, WorkflowResult};
use crate::superres::ser::{round10, sig};
use aperture::imaging::depth::DepthMap;
use aperture::superres::simulate::MAX_DEPTH_LAYERS;
use aperture::superres::{Parallax, Shift};
use aperture_io::multiaperture::MultiapertureDesign;
use ndarray::Array2;
use serde::{Serialize, Serializer};

/// Largest spread of the parallax over the depth map (low-resolution
/// pixels) for which one global shift per frame is accepted without a
/// warning.
pub const PARALLAX_SPREAD_LIMIT_PX: f64 = 0.5;

/// The lenslet geometry of a design in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LensletGeometry {
    /// Centre-to-centre spacing of neighbouring lenslets `p` (m).
    pub lens_pitch_m: f64,
    /// Lenslet focal length `f = M·F` (m).
    pub focal_m: f64,
    /// Pixel pitch `Δ = pixel_pitch_lambda_fnum·λ·N` (m).
    pub pixel_pitch_m: f64,
}

impl LensletGeometry {
    /// The geometry of `d` from its `[camera]` section; `file` names the
    /// design file in the messages.
    ///
    /// # Errors
    /// [`WorkflowError::InvalidSpec`] when `[camera]` or its `lens_pitch_mm`
    /// is missing (for lenslets that touch, the message gives the value).
    pub fn of(d: &MultiapertureDesign, file: &str) -> WorkflowResult<Self> {
        let Some(c) = &d.camera else {
            return Err(WorkflowError::invalid(
                "[camera]",
                format!("missing in {file}"),
                "--depth needs the physical lenslets: add a [camera] section with focal_length_mm (the reference lens F; lenslets M·F), f_number, wavelength_nm (the pixel pitch is pixel_pitch_lambda_fnum·λ·N) and lens_pitch_mm (the lenslet spacing); see docs/design-file.md",
            ));
        };
        let focal_m = d.system.magnification() * c.focal_length_m;
        let Some(lens_pitch_m) = c.lens_pitch_m else {
            return Err(WorkflowError::invalid(
                "camera.lens_pitch_mm",
                format!("missing in {file}"),
                format!(
                    "--depth needs the centre-to-centre spacing of neighbouring lenslets (mm, the parallax baseline); add it to [camera] (lenslets of diameter M·F/N that touch have lens_pitch_mm = {})",
                    round10(focal_m / c.f_number * 1e3)
                ),
            ));
        };
        Ok(LensletGeometry {
            lens_pitch_m,
            focal_m,
            pixel_pitch_m: d.system.pixel_pitch_lambda_fnum() * c.wavelength_m * c.f_number,
        })
    }
}

/// Checks a depth map of object distances (m) against the one rule of
/// [`DepthMap`] (`> 0`, `+∞` = the sky); `field` (the flag and file) and the
/// first offending pixel are named.
///
/// # Errors
/// [`WorkflowError::InvalidDepth`] for a NaN, `≤ 0` or `−∞` distance.
pub fn depth_map(field: &str, z_m: Array2<f64>) -> WorkflowResult<DepthMap> {
    if let Some(((row, column), v)) = z_m.indexed_iter().find(|(_, v)| !DepthMap::is_valid(**v)) {
        return Err(WorkflowError::InvalidDepth {
            field: field.to_string(),
            row,
            column,
            value: *v,
        });
    }
    Ok(DepthMap::new(field, z_m)?)
}

/// Serialises a distance rounded to ten digits, `+∞` as the string `"inf"`.
pub fn metres<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_infinite() {
        s.serialize_str("inf")
    } else {
        sig(v, s)
    }
}

/// Parallax of every lenslet at range `z_m` (low-resolution pixels); zero at
/// infinity.
pub fn parallax_at(p: &Parallax, z_m: f64) -> WorkflowResult<Vec<Shift>> {
    if z_m.is_infinite() {
        return Ok(vec![Shift::new(0.0, 0.0); p.baselines_m.len()]);
    }
    Ok(aperture::superres::parallax_shifts_px(
        &p.baselines_m,
        p.focal_m,
        z_m,
        p.pitch_m,
    )?)
}

/// One lenslet of the `depth.lenslets` list of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct LensletParallax {
    /// Frame index `k`.
    pub frame: usize,
    /// Baseline from lenslet 0 `(bx, by)` (mm).
    pub baseline_mm: [f64; 2],
    /// Designed sub-pixel shift (px).
    pub design_shift_px: [f64; 2],
    /// Parallax at the nearest distance (px).
    pub parallax_near_px: [f64; 2],
    /// Parallax at the farthest distance (px).
    pub parallax_far_px: [f64; 2],
    /// Parallax at the reference distance (px).
    pub parallax_reference_px: [f64; 2],
    /// Designed shift plus the reference parallax (the `shifts.csv` row).
    pub shift_px: [f64; 2],
    /// `|d(near) − d(far)|` (px).
    #[serde(serialize_with = "sig")]
    pub spread_px: f64,
}

/// The `depth` block of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct DepthSummary {
    /// The depth file as given.
    pub file: String,
    /// Nearest distance (m).
    #[serde(serialize_with = "metres")]
    pub near_m: f64,
    /// Farthest distance (m), `"inf"` with the sky.
    #[serde(serialize_with = "metres")]
    pub far_m: f64,
    /// Reference distance `1/mean(1/z)` (m), `"inf"` when all is sky.
    #[serde(serialize_with = "metres")]
    pub reference_m: f64,
    /// How the reference distance is chosen.
    pub reference_rule: &'static str,
    /// Distinct distances simulated.
    pub layers: usize,
    /// True when the map was put on layers even in `1/z`.
    pub quantised: bool,
    /// How it is quantised.
    pub quantisation_rule: String,
    /// Half the largest parallax step between neighbouring layers (px).
    #[serde(serialize_with = "sig")]
    pub max_quantisation_error_px: f64,
    /// Lens pitch `p` (mm).
    #[serde(serialize_with = "sig")]
    pub lens_pitch_mm: f64,
    /// Lenslet focal length `M·F` (mm).
    #[serde(serialize_with = "sig")]
    pub lenslet_focal_length_mm: f64,
    /// Pixel pitch `Δ` (µm).
    #[serde(serialize_with = "sig")]
    pub pixel_pitch_um: f64,
    /// `p·f/Δ`: the parallax of one lens pitch at 1 m (px).
    #[serde(serialize_with = "sig")]
    pub parallax_px_per_lens_pitch_at_1_m: f64,
    /// Per lenslet.
    pub lenslets: Vec<LensletParallax>,
    /// Largest spread of the parallax over the map (px).
    #[serde(serialize_with = "sig")]
    pub parallax_spread_px: f64,
    /// The frame of that spread.
    pub parallax_spread_frame: usize,
    /// [`PARALLAX_SPREAD_LIMIT_PX`].
    pub parallax_spread_limit_px: f64,
    /// Largest error of the one shift per frame over the map (px).
    #[serde(serialize_with = "sig")]
    pub max_shift_error_px: f64,
    /// Spread within the limit.
    pub single_shift_per_frame_valid: bool,
    /// The sign conventions.
    pub convention: &'static str,
}

/// A checked depth map on the fine grid and what it implies for the shifts.
#[derive(Debug, Clone)]
pub(crate) struct DepthSetup {
    pub file: String,
    pub range_m: Array2<f64>,
    pub geometry: LensletGeometry,
    pub parallax: Parallax,
    pub near_m: f64,
    pub far_m: f64,
    pub reference_m: f64,
    pub layers: usize,
    pub quantised: bool,
}

fn distinct(z: &Array2<f64>) -> Vec<f64> {
    let mut d: Vec<f64> = z.iter().copied().collect();
    d.sort_by(f64::total_cmp);
    d.dedup();
    d
}

impl DepthSetup {
    /// The map cropped as the scene (`full` → `fine`, or already `fine`) and
    /// quantised to at most [`MAX_DEPTH_LAYERS`] layers even in `1/z`.
    pub fn new(
        file: &str,
        map: &DepthMap,
        full: (usize, usize),
        fine: (usize, usize),
        geometry: LensletGeometry,
        frames_per_axis: usize,
    ) -> WorkflowResult<Self> {
        let z = map.distances_m();
        let z = if z.dim() == fine {
            z.clone()
        } else if z.dim() == full {
            aperture::imaging::centre_crop(z, fine.0, fine.1).0
        } else {
            return Err(WorkflowError::invalid(
                format!("--depth {file}"),
                format!("shape {}×{}", z.nrows(), z.ncols()),
                format!(
                    "does not match the scene: give one distance per scene pixel, {}×{} (it is then centre-cropped as the scene is, to {}×{}), or the cropped {}×{}",
                    full.0, full.1, fine.0, fine.1, fine.0, fine.1
                ),
            ));
        };
        let n = distinct(&z).len();
        let quantised = n > MAX_DEPTH_LAYERS;
        let range_m = if quantised {
            // layers even in 1/z are even in parallax
            let spec = aperture::imaging::formation::LayerSpec::EvenDiopters {
                count: MAX_DEPTH_LAYERS,
            };
            let layers = aperture::imaging::formation::assign_layers(&z, &spec)?;
            layers.index.mapv(|k| layers.distances_m[k])
        } else {
            z
        };
        let layers = if quantised {
            distinct(&range_m).len()
        } else {
            n
        };
        let cropped = DepthMap::new("depth", range_m)?;
        Ok(DepthSetup {
            file: file.to_string(),
            near_m: cropped.near_m(),
            far_m: cropped.far_m(),
            reference_m: 1.0 / cropped.mean_inverse_distance_per_m(),
            range_m: cropped.into_distances_m(),
            geometry,
            parallax: Parallax::grid(
                frames_per_axis,
                geometry.lens_pitch_m,
                geometry.focal_m,
                geometry.pixel_pitch_m,
            ),
            layers,
            quantised,
        })
    }

    /// The shift of each frame for the reference distance: the designed
    /// shift plus the parallax there (what `shifts.csv` states).
    pub fn reference_shifts(&self, design: &[Shift]) -> WorkflowResult<Vec<Shift>> {
        Ok(design
            .iter()
            .zip(parallax_at(&self.parallax, self.reference_m)?)
            .map(|(s, p)| Shift::new(s.dx_px + p.dx_px, s.dy_px + p.dy_px))
            .collect())
    }

    /// Half the largest parallax step between neighbouring layers (px).
    fn quantisation_px(&self) -> f64 {
        if !(self.quantised && self.layers > 1) {
            return 0.0;
        }
        let max_b = self
            .parallax
            .baselines_m
            .iter()
            .map(|(x, y)| x.hypot(*y))
            .fold(0.0, f64::max);
        0.5 * (1.0 / self.near_m - 1.0 / self.far_m) / (MAX_DEPTH_LAYERS - 1) as f64
            * max_b
            * self.geometry.focal_m
            / self.geometry.pixel_pitch_m
    }

    /// The `depth` block and the warning when the parallax spread exceeds
    /// [`PARALLAX_SPREAD_LIMIT_PX`].
    pub fn summary(&self, design: &[Shift]) -> WorkflowResult<(DepthSummary, Option<Warning>)> {
        let near = parallax_at(&self.parallax, self.near_m)?;
        let far = parallax_at(&self.parallax, self.far_m)?;
        let refp = parallax_at(&self.parallax, self.reference_m)?;
        let norm = |a: &Shift, b: &Shift| (a.dx_px - b.dx_px).hypot(a.dy_px - b.dy_px);
        let pair = |x: f64, y: f64| [round10(x), round10(y)];
        let (mut spread, mut worst_error, mut lenslets) = ((0.0f64, 0usize), 0.0f64, Vec::new());
        for (k, ((s, (n, f)), r)) in design
            .iter()
            .zip(near.iter().zip(&far))
            .zip(&refp)
            .enumerate()
        {
            let sp = norm(n, f);
            if sp > spread.0 {
                spread = (sp, k);
            }
            worst_error = worst_error.max(norm(n, r)).max(norm(f, r));
            let (bx, by) = self.parallax.baselines_m[k];
            lenslets.push(LensletParallax {
                frame: k,
                baseline_mm: pair(bx * 1e3, by * 1e3),
                design_shift_px: pair(s.dx_px, s.dy_px),
                parallax_near_px: pair(n.dx_px, n.dy_px),
                parallax_far_px: pair(f.dx_px, f.dy_px),
                parallax_reference_px: pair(r.dx_px, r.dy_px),
                shift_px: pair(s.dx_px + r.dx_px, s.dy_px + r.dy_px),
                spread_px: sp,
            });
        }
        let valid = spread.0 <= PARALLAX_SPREAD_LIMIT_PX;
        let warning = (!valid).then(|| Warning::ParallaxSpread {
            file: self.file.clone(),
            spread_px: spread.0,
            frame: spread.1,
            near_m: self.near_m,
            far_m: self.far_m,
            reference_m: self.reference_m,
            max_shift_error_px: worst_error,
        });
        let g = &self.geometry;
        let s = DepthSummary {
            file: self.file.clone(),
            near_m: self.near_m,
            far_m: self.far_m,
            reference_m: self.reference_m,
            reference_rule: "z_ref = 1/mean(1/z) over the depth map's pixels: its parallax is the pixel mean of the parallax (the least-squares single shift per frame); shifts.csv holds the design shift plus the parallax at z_ref",
            layers: self.layers,
            quantised: self.quantised,
            quantisation_rule: format!("more than {MAX_DEPTH_LAYERS} distinct distances are put on {MAX_DEPTH_LAYERS} layers even in 1/z (even in parallax) between the nearest and farthest"),
            max_quantisation_error_px: self.quantisation_px(),
            lens_pitch_mm: g.lens_pitch_m * 1e3,
            lenslet_focal_length_mm: g.focal_m * 1e3,
            pixel_pitch_um: g.pixel_pitch_m * 1e6,
            parallax_px_per_lens_pitch_at_1_m: g.lens_pitch_m * g.focal_m / g.pixel_pitch_m,
            lenslets,
            parallax_spread_px: spread.0,
            parallax_spread_frame: spread.1,
            parallax_spread_limit_px: PARALLAX_SPREAD_LIMIT_PX,
            max_shift_error_px: worst_error,
            single_shift_per_frame_valid: valid,
            convention: "parallax d = −b·f/(z·Δ) low-resolution pixels (b = (b·p, a·p) the baseline of lenslet k = a·n + b from lenslet 0, f = M·F, Δ = pixel_pitch_lambda_fnum·λ·N; upright image: content moves opposite to the baseline), added to the design shift; each depth layer is captured with its own shifts and the layers summed (no occlusion); spread = max over lenslets of |d(near) − d(far)|",
        };
        Ok((s, warning))
    }
}

/// A warning of the capture (printed on stderr and listed in `summary.json`).
#[derive(Debug, Clone, PartialEq)]
pub enum Warning {
    /// The parallax spreads over more than [`PARALLAX_SPREAD_LIMIT_PX`]
    /// across the depth map: one shift per frame is wrong for part of it.
    ParallaxSpread {
        /// The depth file.
        file: String,
        /// The spread (px).
        spread_px: f64,
        /// Its frame.
        frame: usize,
        /// Nearest distance (m).
        near_m: f64,
        /// Farthest distance (m).
        far_m: f64,
        /// Reference distance (m).
        reference_m: f64,
        /// Largest error of the one shift (px).
        max_shift_error_px: f64,
    },
    /// Samples outside [0, 1] clamped in 16-bit PNG frames.
    Clamped {
        /// How many.
        samples: usize,
    },
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Warning::ParallaxSpread { file, spread_px, frame, near_m, far_m, reference_m, max_shift_error_px } => write!(
                f,
                "--depth {file}: the parallax spreads over {spread_px:.3} px across the depth map ({} … {} m; frame {frame}, > {PARALLAX_SPREAD_LIMIT_PX} px): one global shift per frame (shifts.csv, for the reference distance {} m) is wrong by up to {max_shift_error_px:.3} px for part of the scene, so a reconstruction with one shift per frame (superres --shifts, or registration) is invalid there; narrow the depth range, reduce lens_pitch_mm, or reconstruct depth layers separately",
                round10(*near_m),
                round10(*far_m),
                round10(*reference_m),
            ),
            Warning::Clamped { samples } => write!(
                f,
                "{samples} samples outside [0, 1] were clamped in the 16-bit PNG frames (the fixed-pattern offsets push dark pixels below 0); use --format tiff32 to keep them"
            ),
        }
    }
}

impl Serialize for Warning {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}
