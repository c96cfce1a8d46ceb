//! The options of `multiaperture simulate` beyond the plain capture: a depth
//! map seen with each lenslet's parallax (`--depth`) and fixed-pattern
//! non-uniformity with its flat field (`--fixed-pattern`,
//! `--write-flat-field`). Everything here is checked and computed before
//! the command writes anything.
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
//! the pixel pitch. The sign is that of the upright image (object
//! orientation): the content moves opposite to the baseline, i.e. towards
//! −x for a lenslet to the right of the reference. The shift of frame `k`
//! is its designed sub-pixel shift plus `d`; at infinite range only the
//! designed shift remains.
//!
//! One global shift per frame (what `superres` assumes) then holds for one
//! range only. The command writes the shifts of the *reference distance*
//! `z_ref = 1/mean(1/z)` over the depth map's pixels: the parallax is linear
//! in `1/z`, so its parallax is the pixel mean of the parallax, the single
//! shift per frame with the least mean squared error over the scene.

use anyhow::{bail, Context, Result};
use aperture::superres::simulate::MAX_DEPTH_LAYERS;
use aperture::superres::{parallax_shifts_px, FixedPattern, Parallax, Shift};
use aperture_io::multiaperture::MultiapertureDesign;
use ndarray::{Array2, Array3};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

use crate::output::sig;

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

/// The lenslet geometry of `d`, from its `[camera]` section.
///
/// # Errors
/// When `[camera]` or its `lens_pitch_mm` is missing (the message names the
/// key and, for lenslets that touch, the value to give).
pub fn lenslet_geometry(d: &MultiapertureDesign, design_path: &Path) -> Result<LensletGeometry> {
    let Some(c) = &d.camera else {
        bail!(
            "--depth needs the physical lenslets, but {} has no [camera] section; add one with focal_length_mm (the reference lens F; lenslets M·F), f_number, wavelength_nm (the pixel pitch is pixel_pitch_lambda_fnum·λ·N) and lens_pitch_mm (the lenslet spacing); see docs/design-file.md",
            design_path.display()
        );
    };
    let m = d.system.magnification();
    let focal_m = m * c.focal_length_m;
    let Some(lens_pitch_m) = c.lens_pitch_m else {
        bail!(
            "--depth needs camera.lens_pitch_mm (the centre-to-centre spacing of neighbouring lenslets, mm, the parallax baseline), which {} does not give; add it to [camera] (lenslets of diameter M·F/N that touch have lens_pitch_mm = {})",
            design_path.display(),
            sig(focal_m / c.f_number * 1e3)
        );
    };
    Ok(LensletGeometry {
        lens_pitch_m,
        focal_m,
        pixel_pitch_m: d.system.pixel_pitch_lambda_fnum() * c.wavelength_m * c.f_number,
    })
}

/// A checked depth map on the fine grid and what it implies for the shifts.
#[derive(Debug, Clone)]
pub struct DepthSetup {
    /// The file given.
    pub path: PathBuf,
    /// Object distance of each fine pixel (m), cropped as the scene and, for
    /// more than [`MAX_DEPTH_LAYERS`] distinct distances, quantised.
    pub range_m: Array2<f64>,
    /// The geometry.
    pub geometry: LensletGeometry,
    /// The parallax model handed to the simulation.
    pub parallax: Parallax,
    /// Nearest and farthest distance of the map (m).
    pub near_m: f64,
    /// Farthest distance (m).
    pub far_m: f64,
    /// The reference distance `1/mean(1/z)` (m).
    pub reference_m: f64,
    /// Distinct distances simulated.
    pub layers: usize,
    /// True when the map was quantised into layers even in `1/z`.
    pub quantised: bool,
}

/// Reads `--depth`: a 2D float `.npy` of object distances (m), either of the
/// scene's shape `full` (then centre-cropped as the scene was, to `fine`) or
/// already of the cropped shape `fine`.
///
/// # Errors
/// A missing or unreadable file, a non-2D or non-float array, another
/// shape, or a distance that is not finite and positive; each message names
/// `--depth`, the value and the fix.
pub fn load_depth(
    path: &Path,
    full: (usize, usize),
    fine: (usize, usize),
    geometry: LensletGeometry,
    frames_per_axis: usize,
) -> Result<DepthSetup> {
    if !path.is_file() {
        bail!(
            "--depth {}: no such file; give the path of a .npy depth map (2D float, object distances in metres, one per scene pixel)",
            path.display()
        );
    }
    let z = aperture_io::arrays::read_npy2(path).with_context(|| {
        format!(
            "--depth {}: give a 2D float64/float32 .npy array of object distances in metres, one per scene pixel (numpy: np.save(\"depth.npy\", z.astype(np.float64)))",
            path.display()
        )
    })?;
    if let Some(((i, j), v)) = z
        .indexed_iter()
        .find(|(_, v)| !(v.is_finite() && **v > 0.0))
    {
        bail!(
            "--depth {}: pixel (row {i}, column {j}) is {v}; every depth must be a finite object distance in metres, > 0 (give far background a large finite distance: its parallax is then ≈ 0)",
            path.display()
        );
    }
    let z = if z.dim() == fine {
        z
    } else if z.dim() == full {
        super::scenes::centre_crop(&z, fine.0, fine.1).0
    } else {
        bail!(
            "--depth {}: shape {}×{} does not match the scene: give one distance per scene pixel, {}×{} (it is then centre-cropped as the scene is, to {}×{}), or the cropped {}×{}",
            path.display(),
            z.nrows(),
            z.ncols(),
            full.0,
            full.1,
            fine.0,
            fine.1,
            fine.0,
            fine.1
        );
    };
    let mut distinct: Vec<f64> = z.iter().copied().collect();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    let quantised = distinct.len() > MAX_DEPTH_LAYERS;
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
        let mut d: Vec<f64> = range_m.iter().copied().collect();
        d.sort_by(f64::total_cmp);
        d.dedup();
        d.len()
    } else {
        distinct.len()
    };
    let near_m = range_m.iter().copied().fold(f64::INFINITY, f64::min);
    let far_m = range_m.iter().copied().fold(0.0, f64::max);
    let inv_mean = range_m.iter().map(|z| 1.0 / z).sum::<f64>() / range_m.len() as f64;
    let parallax = Parallax::grid(
        frames_per_axis,
        geometry.lens_pitch_m,
        geometry.focal_m,
        geometry.pixel_pitch_m,
    );
    Ok(DepthSetup {
        path: path.to_path_buf(),
        range_m,
        geometry,
        parallax,
        near_m,
        far_m,
        reference_m: 1.0 / inv_mean,
        layers,
        quantised,
    })
}

impl DepthSetup {
    /// Parallax of every lenslet at range `z_m` (low-resolution pixels).
    fn parallax_at(&self, z_m: f64) -> Result<Vec<Shift>> {
        Ok(parallax_shifts_px(
            &self.parallax.baselines_m,
            self.parallax.focal_m,
            z_m,
            self.parallax.pitch_m,
        )?)
    }

    /// The shift of each frame for the reference distance: the designed
    /// shift plus the parallax there (what `shifts.csv` states).
    ///
    /// # Errors
    /// As [`parallax_shifts_px`].
    pub fn reference_shifts(&self, design: &[Shift]) -> Result<Vec<Shift>> {
        Ok(design
            .iter()
            .zip(self.parallax_at(self.reference_m)?)
            .map(|(s, p)| Shift::new(s.dx_px + p.dx_px, s.dy_px + p.dy_px))
            .collect())
    }

    /// The `depth` block of `summary.json` and the warning, if any, when
    /// the parallax spread exceeds [`PARALLAX_SPREAD_LIMIT_PX`].
    ///
    /// # Errors
    /// As [`parallax_shifts_px`].
    pub fn summary(&self, design: &[Shift]) -> Result<(Value, Option<String>)> {
        let near = self.parallax_at(self.near_m)?;
        let far = self.parallax_at(self.far_m)?;
        let refp = self.parallax_at(self.reference_m)?;
        let norm = |a: &Shift, b: &Shift| (a.dx_px - b.dx_px).hypot(a.dy_px - b.dy_px);
        let mut spread = (0.0f64, 0usize);
        let mut worst_error = 0.0f64;
        let mut lenslets = Vec::new();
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
            lenslets.push(json!({
                "frame": k,
                "baseline_mm": [sig(bx * 1e3), sig(by * 1e3)],
                "design_shift_px": [sig(s.dx_px), sig(s.dy_px)],
                "parallax_near_px": [sig(n.dx_px), sig(n.dy_px)],
                "parallax_far_px": [sig(f.dx_px), sig(f.dy_px)],
                "parallax_reference_px": [sig(r.dx_px), sig(r.dy_px)],
                "shift_px": [sig(s.dx_px + r.dx_px), sig(s.dy_px + r.dy_px)],
                "spread_px": sig(sp),
            }));
        }
        let valid = spread.0 <= PARALLAX_SPREAD_LIMIT_PX;
        let warning = (!valid).then(|| {
            format!(
                "--depth {}: the parallax spreads over {:.3} px across the depth map ({} … {} m; frame {}, > {PARALLAX_SPREAD_LIMIT_PX} px): one global shift per frame (shifts.csv, for the reference distance {} m) is wrong by up to {:.3} px for part of the scene, so a reconstruction with one shift per frame (superres --shifts, or registration) is invalid there; narrow the depth range, reduce lens_pitch_mm, or reconstruct depth layers separately",
                self.path.display(),
                spread.0,
                sig(self.near_m),
                sig(self.far_m),
                spread.1,
                sig(self.reference_m),
                worst_error
            )
        });
        // largest distance between neighbouring layers' parallax / 2, when quantised
        let quantisation_px = if self.quantised && self.layers > 1 {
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
        } else {
            0.0
        };
        let g = &self.geometry;
        let v = json!({
            "file": self.path.display().to_string(),
            "near_m": sig(self.near_m),
            "far_m": sig(self.far_m),
            "reference_m": sig(self.reference_m),
            "reference_rule": "z_ref = 1/mean(1/z) over the depth map's pixels: its parallax is the pixel mean of the parallax (the least-squares single shift per frame); shifts.csv holds the design shift plus the parallax at z_ref",
            "layers": self.layers,
            "quantised": self.quantised,
            "quantisation_rule": format!("more than {MAX_DEPTH_LAYERS} distinct distances are put on {MAX_DEPTH_LAYERS} layers even in 1/z (even in parallax) between the nearest and farthest"),
            "max_quantisation_error_px": sig(quantisation_px),
            "lens_pitch_mm": sig(g.lens_pitch_m * 1e3),
            "lenslet_focal_length_mm": sig(g.focal_m * 1e3),
            "pixel_pitch_um": sig(g.pixel_pitch_m * 1e6),
            "parallax_px_per_lens_pitch_at_1_m": sig(g.lens_pitch_m * g.focal_m / g.pixel_pitch_m),
            "lenslets": lenslets,
            "parallax_spread_px": sig(spread.0),
            "parallax_spread_frame": spread.1,
            "parallax_spread_limit_px": PARALLAX_SPREAD_LIMIT_PX,
            "max_shift_error_px": sig(worst_error),
            "single_shift_per_frame_valid": valid,
            "convention": "parallax d = −b·f/(z·Δ) low-resolution pixels (b = (b·p, a·p) the baseline of lenslet k = a·n + b from lenslet 0, f = M·F, Δ = pixel_pitch_lambda_fnum·λ·N; upright image: content moves opposite to the baseline), added to the design shift; each depth layer is captured with its own shifts and the layers summed (no occlusion); spread = max over lenslets of |d(near) − d(far)|",
        });
        Ok((v, warning))
    }
}

/// `--fixed-pattern GAIN_STD,OFFSET_STD`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedPatternSpec {
    /// Standard deviation of the gain about 1 (a fraction).
    pub gain_std: f64,
    /// Standard deviation of the offset about 0 (full-scale units).
    pub offset_std: f64,
}

/// Parses `--fixed-pattern`.
///
/// # Errors
/// Anything but two finite numbers ≥ 0 separated by a comma.
pub fn parse_fixed_pattern(text: &str) -> Result<FixedPatternSpec> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [g, o] = parts[..] else {
        bail!(
            "--fixed-pattern {text}: give two numbers GAIN_STD,OFFSET_STD, e.g. --fixed-pattern 0.01,0.002 (gain std as a fraction, offset std in full-scale units)"
        );
    };
    let num = |name: &str, s: &str| -> Result<f64> {
        let v: f64 = s.parse().map_err(|_| {
            anyhow::anyhow!(
                "--fixed-pattern {text}: {name} = {s:?} is not a number; give GAIN_STD,OFFSET_STD, e.g. 0.01,0.002"
            )
        })?;
        if !(v.is_finite() && v >= 0.0) {
            bail!(
                "--fixed-pattern {text}: {name} = {v} must be a finite standard deviation ≥ 0, e.g. 0.01,0.002 (0 turns that part off)"
            );
        }
        Ok(v)
    };
    Ok(FixedPatternSpec {
        gain_std: num("GAIN_STD", g)?,
        offset_std: num("OFFSET_STD", o)?,
    })
}

/// The seed of the fixed pattern for the capture seed `seed`: a different
/// stream from the noise's (which is `StdRng::seed_from_u64(seed)`), since
/// the same stream would make the gain of frame 0 a copy of its noise.
pub fn fixed_pattern_seed(seed: u64) -> u64 {
    seed ^ 0x9E37_79B9_7F4A_7C15
}

/// The pattern of `spec` for `frames` frames of `dim`, seeded from `seed`.
///
/// # Errors
/// As [`FixedPattern::random`].
pub fn fixed_pattern(
    spec: FixedPatternSpec,
    frames: usize,
    dim: (usize, usize),
    seed: u64,
) -> Result<FixedPattern> {
    Ok(FixedPattern::random(
        frames,
        dim,
        spec.gain_std,
        0.0,
        spec.offset_std,
        fixed_pattern_seed(seed),
    )?)
}

/// The maps stacked as `(frames, rows, columns)` (numpy: `gain[k]` is frame k's map).
pub fn stack(maps: &[Array2<f64>]) -> Array3<f64> {
    let (k, (r, c)) = (maps.len(), maps.first().map_or((0, 0), |m| m.dim()));
    Array3::from_shape_fn((k, r, c), |(f, i, j)| maps[f][[i, j]])
}

/// The `fixed_pattern` block of `summary.json`.
pub fn fixed_pattern_summary(
    spec: FixedPatternSpec,
    pattern: &FixedPattern,
    seed: u64,
    flat_field: bool,
) -> Value {
    let std_of = |maps: &[Array2<f64>]| {
        let n = maps.iter().map(|m| m.len()).sum::<usize>() as f64;
        let mean = maps.iter().map(|m| m.sum()).sum::<f64>() / n;
        let var = maps
            .iter()
            .flat_map(|m| m.iter())
            .map(|v| (v - mean) * (v - mean))
            .sum::<f64>()
            / n;
        var.sqrt()
    };
    json!({
        "gain_std": spec.gain_std,
        "offset_std": spec.offset_std,
        "offset_mean": 0.0,
        "measured_gain_std": sig(std_of(&pattern.gain)),
        "measured_offset_std": sig(std_of(&pattern.offset)),
        "seed": fixed_pattern_seed(seed),
        "seed_rule": "--seed XOR 0x9E3779B97F4A7C15 (a stream apart from the noise's)",
        "model": "frame = g·x + o per pixel and frame, applied to the noisy sub-images x; g = max(1 + gain_std·N(0,1), 0.05), o = offset_std·N(0,1) in full-scale units, drawn frame after frame in row-major order",
        "flat_field": if flat_field {
            json!({
                "gain": "gain.npy",
                "offset": "offset.npy",
                "layout": "float64, shape (frames, rows, columns): gain[k] and offset[k] are frame k's maps",
                "correction": "x = (frame_k − offset[k]) / gain[k]",
            })
        } else {
            Value::Null
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_pattern_flag_parses_two_non_negative_numbers() {
        let s = parse_fixed_pattern("0.01, 0.002").unwrap();
        assert_eq!((s.gain_std, s.offset_std), (0.01, 0.002));
        for bad in [
            "0.01",
            "0.01,0.002,1",
            "-0.01,0",
            "0,-1e-3",
            "nan,0",
            "0,inf",
            "a,b",
            "",
        ] {
            let e = parse_fixed_pattern(bad).unwrap_err().to_string();
            assert!(e.starts_with("--fixed-pattern"), "{bad}: {e}");
        }
    }

    #[test]
    fn the_pattern_stream_differs_from_the_noise_stream() {
        assert_ne!(fixed_pattern_seed(1), 1);
        assert_ne!(fixed_pattern_seed(0), 0);
    }

    #[test]
    fn stacking_keeps_frame_order() {
        let maps = vec![
            Array2::from_elem((2, 3), 1.0),
            Array2::from_elem((2, 3), 2.0),
        ];
        let s = stack(&maps);
        assert_eq!(s.dim(), (2, 2, 3));
        assert_eq!(s[[1, 1, 2]], 2.0);
        assert_eq!(s[[0, 0, 0]], 1.0);
    }
}
