//! A simulated TOMBO capture: `K = n²` sub-imagers at relative
//! magnification `M` (so the reconstruction scale is `r = 1/M`, an integer)
//! on a regular grid of sub-pixel shifts `(b/n, a/n)` low-resolution pixels
//! (`a` the sub-imager's row, `b` its column: the quarter-pixel grid for
//! `n = 4`), each blurred by its own diffraction-limited PSF, integrated by
//! box pixels and decimated by the forward model of [`super::forward`], with
//! optional white Gaussian noise.
//!
//! ## Conventions
//! - The scene is given on the fine grid (`r·m × r·n`) or on an integer
//!   multiple `q` of it, in which case it is first averaged over `q × q`
//!   blocks ([`box_downsample`]); that fine-grid scene is the truth a
//!   perfect reconstruction returns ([`truth`]).
//! - Noise: `σ = std·10^(−SNR/20)` with `std` the standard deviation of all
//!   the clean sub-images pooled (so 40 dB means `σ = 0.01·std`); the draws
//!   come from one `StdRng` seeded with `seed`, frame after frame in
//!   row-major order.
//! - Parallax ([`parallax_shifts_px`]): a sub-imager whose lens is displaced
//!   by the baseline `b` from the reference lens sees an object at range `z`
//!   displaced on its detector by `b·f/z` (similar triangles through the two
//!   lens centres; Brady §10.4, stereo geometry). In the upright image
//!   (object orientation) the content moves opposite to the baseline, so
//!   the shift is `s = −b·f/(z·Δ)` low-resolution pixels, `Δ` the pitch;
//!   at infinite range it vanishes and only the designed shifts remain.

use super::forward::{MultiFrameOperator, Optics};
use super::{check_scale, Shift};
use crate::error::{check_array, require_positive, Error, Result};
use ndarray::Array2;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;

/// A TOMBO design.
#[derive(Debug, Clone, PartialEq)]
pub struct TomboDesign {
    /// Sub-imagers per axis `n` (`K = n²`).
    pub apertures_per_axis: usize,
    /// Relative magnification `M` of a sub-imager; `1/M` must be an integer
    /// (the reconstruction scale `r`).
    pub magnification: f64,
    /// Size `(m, n)` of each sub-image in pixels.
    pub lowres: (usize, usize),
    /// Optical cutoff `1/(λN)` in cycles per low-resolution pixel
    /// (`None`: no optical blur).
    pub cutoff_cyc_per_lowres_px: Option<f64>,
    /// Area fill factor of the pixels, (0, 1].
    pub fill_factor: f64,
    /// Signal-to-noise ratio in dB referenced to the std of the clean
    /// sub-images (`None`: noise-free).
    pub snr_db: Option<f64>,
    /// Seed of the noise.
    pub seed: u64,
}

impl TomboDesign {
    /// The acceptance case (Brady §10.4, a 4×4 TOMBO array) for sub-images of `lowres`: 4×4
    /// sub-imagers at `M = 0.25`, cutoff 1.5 cycles per low-resolution pixel,
    /// box pixels (ff = 1), 40 dB.
    pub fn acceptance(lowres: (usize, usize), seed: u64) -> Self {
        TomboDesign {
            apertures_per_axis: 4,
            magnification: 0.25,
            lowres,
            cutoff_cyc_per_lowres_px: Some(1.5),
            fill_factor: 1.0,
            snr_db: Some(40.0),
            seed,
        }
    }

    /// Checks the design and returns the scale `r = 1/M`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the bad field.
    pub fn validate(&self) -> Result<usize> {
        if self.apertures_per_axis == 0 || self.apertures_per_axis > 64 {
            return Err(Error::invalid(
                "apertures_per_axis",
                self.apertures_per_axis,
                "must be from 1 to 64",
            ));
        }
        let m = require_positive("magnification", self.magnification)?;
        let r = (1.0 / m).round();
        if m > 1.0 || (1.0 / m - r).abs() > 1e-9 * r {
            return Err(Error::invalid(
                "magnification",
                m,
                "1/magnification must be an integer scale factor (e.g. 0.25, 0.5, 1)",
            ));
        }
        let r = check_scale(r as usize)?;
        if self.lowres.0 == 0 || self.lowres.1 == 0 {
            return Err(Error::invalid(
                "lowres",
                format!("{:?}", self.lowres),
                "sub-images must have at least one pixel",
            ));
        }
        if let Some(c) = self.cutoff_cyc_per_lowres_px {
            require_positive("cutoff_cyc_per_lowres_px", c)?;
        }
        if !(self.fill_factor > 0.0 && self.fill_factor <= 1.0) {
            return Err(Error::invalid(
                "fill_factor",
                self.fill_factor,
                "must be in (0, 1]",
            ));
        }
        if let Some(s) = self.snr_db {
            crate::error::require_finite("snr_db", s)?;
        }
        Ok(r)
    }

    /// Number of sub-imagers `K = n²`.
    pub fn frame_count(&self) -> usize {
        self.apertures_per_axis * self.apertures_per_axis
    }

    /// The designed shifts: frame `k = a·n + b` is shifted by `(b/n, a/n)`
    /// low-resolution pixels (`dx`, `dy`).
    pub fn shifts(&self) -> Vec<Shift> {
        let n = self.apertures_per_axis;
        (0..n * n)
            .map(|k| Shift::new((k % n) as f64 / n as f64, (k / n) as f64 / n as f64))
            .collect()
    }

    /// The optics of every frame (each sub-imager has its own; here they
    /// are all the same diffraction-limited lens).
    pub fn optics(&self) -> Vec<Optics> {
        let o = match self.cutoff_cyc_per_lowres_px {
            Some(c) => Optics::Diffraction {
                cutoff_cyc_per_lowres_px: c,
            },
            None => Optics::None,
        };
        vec![o; self.frame_count()]
    }

    /// Size of the fine (reconstruction) grid, `r × lowres`.
    ///
    /// # Errors
    /// As [`TomboDesign::validate`].
    pub fn fine_dim(&self) -> Result<(usize, usize)> {
        let r = self.validate()?;
        Ok((r * self.lowres.0, r * self.lowres.1))
    }
}

/// A simulated capture, ready for reconstruction.
#[derive(Debug, Clone, PartialEq)]
pub struct Capture {
    /// The measured sub-images.
    pub frames: Vec<Array2<f64>>,
    /// Their true shifts.
    pub shifts: Vec<Shift>,
    /// The reconstruction scale r.
    pub scale: usize,
    /// The pixels' area fill factor.
    pub fill_factor: f64,
    /// The optics of each frame.
    pub optics: Vec<Optics>,
    /// Standard deviation of the added noise (0 when noise-free).
    pub noise_sigma: f64,
    /// Standard deviation of the clean sub-images pooled.
    pub clean_std: f64,
    /// The seed used.
    pub seed: u64,
}

impl Capture {
    /// The forward operator of this capture with the given shifts (e.g.
    /// estimated ones) in place of the true ones.
    ///
    /// # Errors
    /// As [`MultiFrameOperator::new`].
    pub fn operator_with(&self, shifts: &[Shift]) -> Result<MultiFrameOperator> {
        if shifts.len() != self.frames.len() {
            return Err(Error::invalid(
                "shifts",
                format!("{} shifts for {} frames", shifts.len(), self.frames.len()),
                "give exactly one shift per frame",
            ));
        }
        MultiFrameOperator::new(
            self.frames[0].dim(),
            self.scale,
            self.fill_factor,
            shifts,
            &self.optics,
        )
    }

    /// The forward operator with the true shifts.
    ///
    /// # Errors
    /// As [`MultiFrameOperator::new`].
    pub fn operator(&self) -> Result<MultiFrameOperator> {
        self.operator_with(&self.shifts)
    }
}

/// Averages `img` over `factor × factor` blocks (its size must be a multiple).
///
/// # Errors
/// [`Error::InvalidInput`] for a zero factor, a size that is not a multiple
/// or non-finite samples.
pub fn box_downsample(img: &Array2<f64>, factor: usize) -> Result<Array2<f64>> {
    check_array("scene", img)?;
    let (r, c) = img.dim();
    if factor == 0 || !r.is_multiple_of(factor) || !c.is_multiple_of(factor) {
        return Err(Error::invalid(
            "scene",
            format!("{r}×{c} for a factor {factor}"),
            "the size must be a positive multiple of the factor",
        ));
    }
    let inv = 1.0 / (factor * factor) as f64;
    Ok(Array2::from_shape_fn((r / factor, c / factor), |(i, j)| {
        let mut s = 0.0;
        for a in 0..factor {
            for b in 0..factor {
                s += img[[i * factor + a, j * factor + b]];
            }
        }
        s * inv
    }))
}

/// The scene on the reconstruction grid: what a perfect reconstruction
/// returns. `scene` is on the fine grid or an integer multiple of it.
///
/// # Errors
/// As [`TomboDesign::validate`], and for a scene whose size is not an
/// integer multiple of the fine grid.
pub fn truth(design: &TomboDesign, scene: &Array2<f64>) -> Result<Array2<f64>> {
    let (fr, fc) = design.fine_dim()?;
    check_array("scene", scene)?;
    let (sr, sc) = scene.dim();
    let q = sr / fr;
    if q == 0 || sr != q * fr || sc != q * fc {
        return Err(Error::invalid(
            "scene",
            format!("{sr}×{sc}"),
            format!("the scene must be the fine grid {fr}×{fc} or an integer multiple of it"),
        ));
    }
    if q == 1 {
        Ok(scene.clone())
    } else {
        box_downsample(scene, q)
    }
}

/// Simulates the capture of `scene` by `design`.
///
/// # Errors
/// As [`truth`] and [`MultiFrameOperator::new`].
pub fn simulate(design: &TomboDesign, scene: &Array2<f64>) -> Result<Capture> {
    let r = design.validate()?;
    let fine = truth(design, scene)?;
    let shifts = design.shifts();
    let optics = design.optics();
    let mut op = MultiFrameOperator::new(design.lowres, r, design.fill_factor, &shifts, &optics)?;
    let frames = op.frames_of(&fine)?;
    Ok(noisy_capture(design, r, frames, shifts, optics))
}

/// The capture of clean `frames` with the design's noise added.
fn noisy_capture(
    design: &TomboDesign,
    scale: usize,
    mut frames: Vec<Array2<f64>>,
    shifts: Vec<Shift>,
    optics: Vec<Optics>,
) -> Capture {
    let (noise_sigma, clean_std) = add_noise(&mut frames, design.snr_db, design.seed);
    Capture {
        frames,
        shifts,
        scale,
        fill_factor: design.fill_factor,
        optics,
        noise_sigma,
        clean_std,
        seed: design.seed,
    }
}

/// Adds the design's noise to `frames`; returns `(σ, std of the clean frames)`.
fn add_noise(frames: &mut [Array2<f64>], snr_db: Option<f64>, seed: u64) -> (f64, f64) {
    let n = frames.iter().map(|f| f.len()).sum::<usize>() as f64;
    let mean = frames.iter().map(|f| f.sum()).sum::<f64>() / n;
    let var = frames
        .iter()
        .flat_map(|f| f.iter())
        .map(|v| (v - mean) * (v - mean))
        .sum::<f64>()
        / n;
    let clean_std = var.sqrt();
    let mut sigma = 0.0;
    if let Some(snr) = snr_db {
        sigma = clean_std * 10f64.powf(-snr / 20.0);
        let mut rng = StdRng::seed_from_u64(seed);
        for f in frames.iter_mut() {
            f.iter_mut()
                .for_each(|v| *v += sigma * rng.sample::<f64, _>(StandardNormal));
        }
    }
    (sigma, clean_std)
}

/// The geometry that turns range into shift (see the module conventions).
#[derive(Debug, Clone, PartialEq)]
pub struct Parallax {
    /// Lens baseline of each sub-imager from the reference lens, `(bx, by)` in metres.
    pub baselines_m: Vec<(f64, f64)>,
    /// Focal length of the sub-imagers in metres.
    pub focal_m: f64,
    /// Pixel pitch in metres.
    pub pitch_m: f64,
}

impl Parallax {
    /// Baselines on the regular `n × n` lens grid of pitch `lens_pitch_m`,
    /// centred on the reference lens 0 (frame `k = a·n + b` at
    /// `(b·p, a·p)`).
    pub fn grid(n: usize, lens_pitch_m: f64, focal_m: f64, pitch_m: f64) -> Self {
        Parallax {
            baselines_m: (0..n * n)
                .map(|k| ((k % n) as f64 * lens_pitch_m, (k / n) as f64 * lens_pitch_m))
                .collect(),
            focal_m,
            pitch_m,
        }
    }
}

/// An object distance: `> 0`, `+inf` for the sky (the rule of
/// [`crate::imaging::depth::DepthMap`]).
fn require_distance(field: &str, z: f64) -> Result<f64> {
    if z > 0.0 {
        Ok(z)
    } else {
        Err(Error::invalid(
            field,
            z,
            "must be an object distance in metres, > 0 (inf for the sky)",
        ))
    }
}

/// Most distinct ranges [`simulate_with_depth`] accepts.
pub const MAX_DEPTH_LAYERS: usize = 64;

/// Simulates `design` looking at a scene with a depth map: each fine pixel
/// of `scene` (on the fine grid) lies at the range `range_m` gives for it,
/// and frame `k` sees it shifted by its designed shift plus the parallax
/// shift of that range ([`parallax_shifts_px`]). The scene is split into
/// layers of equal range (at most [`MAX_DEPTH_LAYERS`]: quantise the depth
/// map first), each layer is captured with its own shifts and the frames
/// are summed (layers add; occlusion is not modelled). Noise as in
/// [`simulate`]. The returned shifts are the designed ones (they hold for
/// an object at infinity).
///
/// # Errors
/// As [`simulate`]; [`Error::InvalidInput`] for a depth map of another
/// size than the fine grid, with ranges that are not distances (> 0, `+inf`
/// for the sky, as [`crate::imaging::depth::DepthMap`]) or too many distinct
/// values, or a baseline list that does not match the frame count.
pub fn simulate_with_depth(
    design: &TomboDesign,
    scene: &Array2<f64>,
    range_m: &Array2<f64>,
    parallax: &Parallax,
) -> Result<Capture> {
    let r = design.validate()?;
    let fine = design.fine_dim()?;
    check_array("scene", scene)?;
    if scene.dim() != fine || range_m.dim() != fine {
        return Err(Error::invalid(
            "range_m",
            format!("scene {:?}, depth map {:?}", scene.dim(), range_m.dim()),
            format!("scene and depth map must both be on the fine grid {fine:?}"),
        ));
    }
    if parallax.baselines_m.len() != design.frame_count() {
        return Err(Error::invalid(
            "parallax.baselines_m",
            format!(
                "{} baselines for {} sub-imagers",
                parallax.baselines_m.len(),
                design.frame_count()
            ),
            "give one baseline per sub-imager",
        ));
    }
    let mut ranges: Vec<f64> = Vec::new();
    for &z in range_m.iter() {
        require_distance("range_m", z)?;
        if !ranges.contains(&z) {
            ranges.push(z);
            if ranges.len() > MAX_DEPTH_LAYERS {
                return Err(Error::invalid(
                    "range_m",
                    format!("more than {MAX_DEPTH_LAYERS} distinct ranges"),
                    "quantise the depth map into layers",
                ));
            }
        }
    }
    let shifts = design.shifts();
    let optics = design.optics();
    let mut frames = vec![Array2::zeros(design.lowres); shifts.len()];
    for &z in &ranges {
        let par = parallax_shifts_px(&parallax.baselines_m, parallax.focal_m, z, parallax.pitch_m)?;
        let layer_shifts: Vec<Shift> = shifts
            .iter()
            .zip(&par)
            .map(|(s, p)| Shift::new(s.dx_px + p.dx_px, s.dy_px + p.dy_px))
            .collect();
        let layer =
            Array2::from_shape_fn(fine, |ij| if range_m[ij] == z { scene[ij] } else { 0.0 });
        let mut op =
            MultiFrameOperator::new(design.lowres, r, design.fill_factor, &layer_shifts, &optics)?;
        for (f, l) in frames.iter_mut().zip(op.frames_of(&layer)?) {
            *f += &l;
        }
    }
    Ok(noisy_capture(design, r, frames, shifts, optics))
}

/// Parallax shifts of sub-imagers with lens baselines `baselines_m`
/// (`(bx, by)` in metres from the reference lens), focal length `focal_m`,
/// object range `range_m` and pixel pitch `pitch_m`:
/// `s = −b·f/(z·Δ)` low-resolution pixels (see the module conventions),
/// added to nothing else (add the designed sub-pixel offsets yourself).
/// `range_m = +inf` (the sky) gives no parallax.
///
/// # Errors
/// [`Error::InvalidInput`] for a non-positive focal length or pitch, a range
/// that is not a distance (> 0 or `+inf`), or a non-finite baseline.
pub fn parallax_shifts_px(
    baselines_m: &[(f64, f64)],
    focal_m: f64,
    range_m: f64,
    pitch_m: f64,
) -> Result<Vec<Shift>> {
    require_positive("focal_length_m", focal_m)?;
    require_distance("range_m", range_m)?;
    require_positive("pixel_pitch_m", pitch_m)?;
    let k = if range_m.is_infinite() {
        0.0
    } else {
        focal_m / (range_m * pitch_m)
    };
    baselines_m
        .iter()
        .enumerate()
        .map(|(i, (bx, by))| {
            crate::error::require_finite(&format!("baselines_m[{i}].x"), *bx)?;
            crate::error::require_finite(&format!("baselines_m[{i}].y"), *by)?;
            Ok(Shift::new(-bx * k, -by * k))
        })
        .collect()
}
