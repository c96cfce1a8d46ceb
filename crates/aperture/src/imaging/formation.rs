//! Image formation over depth: a scene with a depth map (or a stack of depth
//! planes) is blurred layer by layer with the defocus PSF of each layer's
//! distance, composited with occlusion, integrated over detector pixels and
//! passed through the detector's noise chain.
//!
//! This module owns the layered forward model of a three-dimensional scene
//! seen by a lens focused at one distance (D. J. Brady, *Optical Imaging and
//! Spectroscopy*, Wiley 2009, §10.2: defocus over the depth of a scene). It does not
//! compute PSFs: the caller passes a closure `psf_for_w20` that returns the
//! PSF for a defocus `W20` in waves (for example from
//! [`crate::psf::system_psf`] or a [`crate::psf::PsfEngine`]).
//!
//! ## The model
//! 1. **Layers.** The depth map is quantised into `L` layers
//!    ([`assign_layers`]). With [`LayerSpec::EvenDiopters`] the layer
//!    distances are evenly spaced in inverse distance `1/z` (diopters)
//!    between the farthest and the nearest depth of the map, both included;
//!    defocus is linear in `1/z`, so equal diopter steps are equal `W20`
//!    steps. With [`LayerSpec::Distances`] the caller names them. Every
//!    pixel goes to the layer nearest to it in `1/z` (bin edges half-way in
//!    `1/z` between neighbouring layers; a depth exactly on an edge goes to
//!    the farther layer; depths beyond the outer layers go to them).
//! 2. **Defocus.** Layer distance `z_k` → `W20_k` by
//!    [`crate::dof::w20_waves`] for the lens focused at
//!    [`FocusedLens::focus_m`]: 0 at the focus distance, positive nearer.
//! 3. **PSFs.** `h_k = psf_for_w20(W20_k)`, centred at `(rows/2, cols/2)`
//!    and sampled at the scene spacing `dx_m`. **The caller is responsible
//!    for matching the PSF's sample spacing to `dx_m`**; the module cannot
//!    check it. It checks that the PSF is finite, non-negative, of positive
//!    sum and no larger than the scene, and scales it to unit sum.
//! 4. **Compositing.** With `α_k` the layer's coverage (the 0/1 mask of the
//!    pixels assigned to it, or a plane's own alpha) and `x_k` its radiance,
//!    the standard layered-occlusion ("alpha compositing", Porter & Duff's
//!    *over*) model of S. W. Hasinoff & K. N. Kutulakos, "A layer-based
//!    restoration framework for variable-aperture photography", ICCV 2007:
//!
//!    ```text
//!    I = Σ_k [(α_k·x_k) ⊛ h_k] · Π_{j nearer than k} (1 − α_j ⊛ h_j)
//!    ```
//!
//!    evaluated far to near as `I ← I·(1 − α_k ⊛ h_k) + (α_k·x_k) ⊛ h_k`
//!    (the attenuation is clamped to `[0, 1]`). Without occlusion it is the
//!    plain sum `Σ_k (α_k·x_k) ⊛ h_k`, computed by [`crate::imaging::ConvolutionSum`]
//!    (the layer spectra are summed before one inverse FFT). With a depth map, the scene behind a
//!    near object is unknown, so the blurred edge of a near layer darkens
//!    the background next to it (the known limitation of the layered model
//!    with a single image; supply planes with full background radiance via
//!    [`form_from_planes`] to avoid it).
//! 5. **Edges** ([`Edges`]). `Periodic` wraps the PSF around the scene
//!    ([`crate::restore::convolve_periodic`]) and conserves the total flux
//!    of the plain sum exactly. `Zero` treats the scene outside its borders
//!    as black ([`crate::imaging::fft_convolve_same`]): light blurred out
//!    of the frame is lost, so the flux is conserved only for content more
//!    than half a PSF away from the borders.
//! 6. **Detector.** The blurred image is integrated over square pixels of
//!    pitch `pixel_factor · dx_m` by the mean of each
//!    `pixel_factor × pixel_factor` block ([`integrate_pixels`]): a 100 %
//!    fill-factor box pixel. A smaller fill factor, the pixel MTF on its own,
//!    cross-talk and sub-pixel phase are out of scope. Then, optionally, the
//!    crate's [`NoiseModel`] (shot noise, read noise, full-well clipping,
//!    quantisation, seeded; input in units of the full well, so radiance 1
//!    fills the well).
//!
//! 7. **Precision** ([`FormationOptions::precision`]). `F32` runs the
//!    convolutions' transforms and spectrum products in single precision
//!    (layers, masks, PSFs, the compositing, the pixel sums and the noise
//!    stay `f64`); tested (tests/precision_formation_f32.rs) within 1e-6
//!    of the f64 image's peak. `F64` is the default and the reference.
//!
//! ## Conventions
//! - Arrays are `[row][column] = [y][x]`; the scene image is radiance in
//!   `[0, 1]` sampled at `dx_m` in the image plane (already magnified).
//! - Depths and distances are object distances from the lens in metres,
//!   positive; `f64::INFINITY` is accepted for an object at infinity.
//! - Layer lists are ordered **far to near** (index 0 is the farthest).

use crate::dof;
use crate::error::{require_positive, Error, Result};
use crate::fft::real2::Pooled;
use crate::fft::Precision;
use crate::imaging::{fft_convolve_same_in, ConvolutionSum};
use crate::noise::NoiseModel;
use crate::restore::convolve_periodic_in;
use ndarray::{Array2, Zip};

/// Largest number of layers accepted.
pub const MAX_LAYERS: usize = 1024;

/// A thin lens focused at one distance, with the wavelength at which the
/// defocus is expressed in waves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FocusedLens {
    /// Focal length in metres.
    pub focal_length_m: f64,
    /// f-number `N = F/D`.
    pub f_number: f64,
    /// Focus (object) distance in metres; `f64::INFINITY` for infinity focus.
    pub focus_m: f64,
    /// Wavelength in metres at which `W20` is counted in waves.
    pub wavelength_m: f64,
}

impl FocusedLens {
    /// A lens (unchecked; see [`FocusedLens::validate`]).
    pub fn new(focal_length_m: f64, f_number: f64, focus_m: f64, wavelength_m: f64) -> Self {
        FocusedLens {
            focal_length_m,
            f_number,
            focus_m,
            wavelength_m,
        }
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a non-positive or non-finite focal
    /// length, f-number or wavelength, or a focus distance that is not
    /// positive (infinity is allowed).
    pub fn validate(&self) -> Result<()> {
        require_positive("lens.focal_length_m", self.focal_length_m)?;
        require_positive("lens.f_number", self.f_number)?;
        require_positive("lens.wavelength_m", self.wavelength_m)?;
        check_distance("lens.focus_m", self.focus_m)?;
        Ok(())
    }

    /// Defocus `W20` in waves of an object at `object_m`
    /// ([`crate::dof::w20_waves`]).
    pub fn w20_waves(&self, object_m: f64) -> f64 {
        dof::w20_waves(
            self.focal_length_m,
            self.f_number,
            self.focus_m,
            object_m,
            self.wavelength_m,
        )
    }
}

/// How a depth map is cut into layers.
#[derive(Debug, Clone, PartialEq)]
pub enum LayerSpec {
    /// `count` layers evenly spaced in `1/z` between the farthest and the
    /// nearest depth of the map, both included. One layer (at the mean
    /// `1/z`) for `count = 1` or a map of a single depth.
    EvenDiopters {
        /// Number of layers, 1 to [`MAX_LAYERS`].
        count: usize,
    },
    /// Layers at these object distances in metres (any order, distinct,
    /// positive; infinity allowed).
    Distances(Vec<f64>),
}

/// Treatment of the scene's borders by the convolutions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Edges {
    /// The scene is one period of a periodic scene: flux is conserved.
    #[default]
    Periodic,
    /// Black outside the scene: light blurred past the border is lost.
    Zero,
}

/// Settings of the compositing and the detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormationOptions {
    /// Nearer layers attenuate what lies behind them (see the module doc).
    pub occlusion: bool,
    /// Border treatment of the convolutions.
    pub edges: Edges,
    /// Detector pixel pitch in scene samples (1 keeps the scene sampling).
    pub pixel_factor: usize,
    /// Detector noise; `None` gives `measured == clean`.
    pub noise: Option<NoiseModel>,
    /// Width of the convolutions' transforms (module doc, step 7).
    pub precision: Precision,
}

impl Default for FormationOptions {
    /// Occlusion on, periodic edges, pixel factor 1, no noise, `f64`.
    fn default() -> Self {
        FormationOptions {
            occlusion: true,
            edges: Edges::Periodic,
            pixel_factor: 1,
            noise: None,
            precision: Precision::F64,
        }
    }
}

/// The layers of a depth map and the layer of every pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerAssignment {
    /// Layer distances in metres, far to near.
    pub distances_m: Vec<f64>,
    /// Layer index (into `distances_m`) of every pixel.
    pub index: Array2<usize>,
    /// Number of pixels in each layer.
    pub pixels: Vec<usize>,
}

/// One plane of a layered scene.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthPlane {
    /// Object distance in metres (positive; infinity allowed).
    pub distance_m: f64,
    /// Radiance of the plane, in `[0, 1]`.
    pub radiance: Array2<f64>,
    /// Coverage (opacity) of the plane, in `[0, 1]`, same shape.
    pub alpha: Array2<f64>,
}

/// One layer as used in a formation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerInfo {
    /// Object distance in metres.
    pub distance_m: f64,
    /// Defocus in waves at the lens wavelength.
    pub w20_waves: f64,
    /// Sum of the layer's coverage `α` (its pixel count for a depth map).
    /// Layers of zero coverage are skipped (their PSF is not computed).
    pub coverage: f64,
}

/// The result of a formation.
#[derive(Debug, Clone, PartialEq)]
pub struct FormedImage {
    /// Composited blurred image at the scene sampling, before the detector.
    pub blurred: Array2<f64>,
    /// `blurred` integrated over detector pixels, noiseless.
    pub clean: Array2<f64>,
    /// `clean` through the noise model (normalised to `[0, 1]`), or a copy
    /// of `clean` without one.
    pub measured: Array2<f64>,
    /// The layers, far to near.
    pub layers: Vec<LayerInfo>,
    /// Layer of every scene sample (depth-map formation only).
    pub layer_index: Option<Array2<usize>>,
    /// Detector pixel pitch in metres, `pixel_factor · dx_m`.
    pub pixel_pitch_m: f64,
    /// Seed of the noise draws, if noise was applied.
    pub seed: Option<u64>,
}

/// A positive object distance; infinity allowed, NaN not.
fn check_distance(field: &str, z: f64) -> Result<f64> {
    if z > 0.0 {
        Ok(z)
    } else {
        Err(Error::invalid(
            field,
            z,
            "must be a positive distance in metres (f64::INFINITY for infinity)",
        ))
    }
}

/// Non-empty array with every sample finite and in `[0, 1]`.
fn check_unit_array(field: &str, a: &Array2<f64>) -> Result<()> {
    if a.is_empty() {
        return Err(Error::invalid(
            field,
            format!("{:?}", a.dim()),
            "the array must hold at least one sample",
        ));
    }
    if let Some(v) = a.iter().find(|v| !(**v >= 0.0 && **v <= 1.0)) {
        return Err(Error::invalid(
            field,
            v,
            "every sample must be finite and in [0, 1]",
        ));
    }
    Ok(())
}

/// Checks a PSF from the caller against the scene shape; returns it at unit sum.
fn checked_psf(psf: Array2<f64>, scene: (usize, usize), w20: f64) -> Result<Array2<f64>> {
    let field = format!("psf_for_w20({w20})");
    let (pr, pc) = psf.dim();
    if pr == 0 || pc == 0 || pr > scene.0 || pc > scene.1 {
        return Err(Error::invalid(
            field,
            format!("{pr}×{pc} for a {}×{} scene", scene.0, scene.1),
            "the PSF must be non-empty and no larger than the scene; crop it about (rows/2, cols/2)",
        ));
    }
    if let Some(v) = psf.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        return Err(Error::invalid(
            field,
            v,
            "every PSF sample must be finite and >= 0 (clip interpolation ripple to 0)",
        ));
    }
    let total = psf.sum();
    if !(total.is_finite() && total > 0.0) {
        return Err(Error::invalid(
            field,
            format!("sum {total}"),
            "the PSF must have a positive finite sum",
        ));
    }
    Ok(psf / total)
}

/// Layer diopters (ascending, i.e. far to near) and distances for a spec.
fn layer_table(spec: &LayerSpec, far_m: f64, near_m: f64) -> Result<(Vec<f64>, Vec<f64>)> {
    match spec {
        LayerSpec::EvenDiopters { count } => {
            let count = *count;
            if count == 0 || count > MAX_LAYERS {
                return Err(Error::invalid(
                    "layers.count",
                    count,
                    format!("must be in 1..={MAX_LAYERS}"),
                ));
            }
            let (q_far, q_near) = (1.0 / far_m, 1.0 / near_m);
            if count == 1 || q_far == q_near {
                let q = 0.5 * (q_far + q_near);
                let z = if q_far == q_near { near_m } else { 1.0 / q };
                return Ok((vec![q], vec![z]));
            }
            let step = (q_near - q_far) / (count - 1) as f64;
            let q: Vec<f64> = (0..count).map(|k| q_far + step * k as f64).collect();
            let mut z: Vec<f64> = q.iter().map(|p| 1.0 / p).collect();
            z[0] = far_m;
            z[count - 1] = near_m;
            Ok((q, z))
        }
        LayerSpec::Distances(d) => {
            if d.is_empty() || d.len() > MAX_LAYERS {
                return Err(Error::invalid(
                    "layers.distances_m",
                    format!("{} distances", d.len()),
                    format!("give 1 to {MAX_LAYERS} layer distances"),
                ));
            }
            for &z in d {
                check_distance("layers.distances_m", z)?;
            }
            let mut z = d.clone();
            // far to near = descending distance
            z.sort_by(|a, b| b.total_cmp(a));
            let q: Vec<f64> = z.iter().map(|v| 1.0 / v).collect();
            if let Some(w) = q.windows(2).find(|w| w[0] == w[1]) {
                return Err(Error::invalid(
                    "layers.distances_m",
                    1.0 / w[0],
                    "layer distances must be distinct",
                ));
            }
            Ok((q, z))
        }
    }
}

/// Quantises a depth map (object distances in metres) into layers; see the
/// module doc for the rule.
///
/// # Errors
/// [`Error::InvalidInput`] for an empty map, a depth that is not a positive
/// distance (infinity is allowed), a layer count outside `1..=MAX_LAYERS`,
/// or layer distances that are not positive or not distinct.
pub fn assign_layers(depth_m: &Array2<f64>, spec: &LayerSpec) -> Result<LayerAssignment> {
    if depth_m.is_empty() {
        return Err(Error::invalid(
            "depth_m",
            format!("{:?}", depth_m.dim()),
            "the depth map must hold at least one sample",
        ));
    }
    let mut far = 0.0_f64;
    let mut near = f64::INFINITY;
    for &z in depth_m {
        check_distance("depth_m", z)?;
        far = far.max(z);
        near = near.min(z);
    }
    let (q, distances_m) = layer_table(spec, far, near)?;
    // bin edges half-way in 1/z; a value on an edge goes to the farther layer
    let edges: Vec<f64> = q.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let index = depth_m.mapv(|z| {
        let p = 1.0 / z;
        edges.partition_point(|&e| e < p)
    });
    let mut pixels = vec![0usize; distances_m.len()];
    for &k in &index {
        pixels[k] += 1;
    }
    Ok(LayerAssignment {
        distances_m,
        index,
        pixels,
    })
}

/// Checks that `factor ≥ 1` divides both non-zero sides of `shape`.
fn check_pixel_factor(shape: (usize, usize), factor: usize) -> Result<()> {
    let (rows, cols) = shape;
    if factor == 0 {
        return Err(Error::invalid("pixel_factor", factor, "must be at least 1"));
    }
    if rows == 0 || cols == 0 || !rows.is_multiple_of(factor) || !cols.is_multiple_of(factor) {
        return Err(Error::invalid(
            "pixel_factor",
            format!("{factor} for a {rows}×{cols} image"),
            "the image sides must be non-zero multiples of pixel_factor; crop or pad the scene",
        ));
    }
    Ok(())
}

/// Mean of each `factor × factor` block: a box pixel of pitch `factor`
/// samples and 100 % fill factor.
///
/// # Errors
/// [`Error::InvalidInput`] for `factor = 0`, an empty image, or a side that
/// is not a multiple of `factor`.
pub fn integrate_pixels(image: &Array2<f64>, factor: usize) -> Result<Array2<f64>> {
    check_pixel_factor(image.dim(), factor)?;
    let (rows, cols) = image.dim();
    let scale = 1.0 / (factor * factor) as f64;
    Ok(Array2::from_shape_fn(
        (rows / factor, cols / factor),
        |(i, j)| {
            let block = image.slice(ndarray::s![
                i * factor..(i + 1) * factor,
                j * factor..(j + 1) * factor
            ]);
            block.sum() * scale
        },
    ))
}

/// One layer handed to the compositor: `α·x` and `α`.
struct LayerData {
    weighted: Array2<f64>,
    alpha: Array2<f64>,
}

/// Blurs and composites the layers far to near; `layer(k)` yields layer
/// `k` (or `None` when its coverage is zero).
fn composite(
    shape: (usize, usize),
    w20s: &[f64],
    options: &FormationOptions,
    psf_for_w20: &dyn Fn(f64) -> Result<Array2<f64>>,
    mut layer: impl FnMut(usize) -> Option<LayerData>,
) -> Result<Array2<f64>> {
    let precision = options.precision;
    let convolve = |x: &Array2<f64>, h: &Array2<f64>| match options.edges {
        Edges::Periodic => convolve_periodic_in(x, h, precision),
        Edges::Zero => fft_convolve_same_in(x, h, precision),
    };
    if !options.occlusion {
        return match precision {
            Precision::F64 => plain_sum::<f64>(shape, w20s, options, psf_for_w20, &mut layer),
            Precision::F32 => plain_sum::<f32>(shape, w20s, options, psf_for_w20, &mut layer),
        };
    }
    let mut acc = Array2::<f64>::zeros(shape);
    for (k, &w20) in w20s.iter().enumerate() {
        let Some(data) = layer(k) else { continue };
        let psf = checked_psf(psf_for_w20(w20)?, shape, w20)?;
        let light = convolve(&data.weighted, &psf)?;
        let cover = convolve(&data.alpha, &psf)?;
        Zip::from(&mut acc)
            .and(&light)
            .and(&cover)
            .for_each(|a, &l, &c| *a = *a * (1.0 - c).clamp(0.0, 1.0) + l);
    }
    Ok(acc)
}

/// The plain sum `Σ_k (α_k·x_k) ⊛ h_k` without occlusion, on transforms of
/// precision `T`: layer spectra times OTFs are summed and transformed back
/// once (a new sum is started when a larger PSF arrives).
fn plain_sum<T: Pooled>(
    shape: (usize, usize),
    w20s: &[f64],
    options: &FormationOptions,
    psf_for_w20: &dyn Fn(f64) -> Result<Array2<f64>>,
    layer: &mut dyn FnMut(usize) -> Option<LayerData>,
) -> Result<Array2<f64>> {
    let mut acc = Array2::<f64>::zeros(shape);
    let mut sum: Option<ConvolutionSum<T>> = None;
    for (k, &w20) in w20s.iter().enumerate() {
        let Some(data) = layer(k) else { continue };
        let psf = checked_psf(psf_for_w20(w20)?, shape, w20)?;
        let (pr, pc) = psf.dim();
        let fits = sum.as_ref().is_some_and(|s| {
            let (mr, mc) = s.max_kernel();
            pr <= mr && pc <= mc
        });
        if !fits {
            if let Some(mut s) = sum.take() {
                acc += &s.finish();
            }
            sum = Some(ConvolutionSum::new_in(shape, psf.dim(), options.edges)?);
        }
        if let Some(s) = sum.as_mut() {
            s.add(&data.weighted, &psf)?;
        }
    }
    if let Some(mut s) = sum {
        acc += &s.finish();
    }
    Ok(acc)
}

/// The detector stage: pixel integration and noise.
fn detect(
    blurred: Array2<f64>,
    layers: Vec<LayerInfo>,
    layer_index: Option<Array2<usize>>,
    dx_m: f64,
    options: &FormationOptions,
) -> Result<FormedImage> {
    let clean = integrate_pixels(&blurred, options.pixel_factor)?;
    let (measured, seed) = match &options.noise {
        Some(noise) => {
            // FFT round-off can leave −1e-17 where the scene is black
            let input = clean.mapv(|v| v.max(0.0));
            (noise.apply(&input)?, Some(noise.seed))
        }
        None => (clean.clone(), None),
    };
    Ok(FormedImage {
        blurred,
        clean,
        measured,
        layers,
        layer_index,
        pixel_pitch_m: dx_m * options.pixel_factor as f64,
        seed,
    })
}

/// Checks the settings shared by both entry points.
fn check_common(
    shape: (usize, usize),
    dx_m: f64,
    lens: &FocusedLens,
    options: &FormationOptions,
) -> Result<()> {
    require_positive("dx_m", dx_m)?;
    lens.validate()?;
    // checked before the convolutions, not after them
    check_pixel_factor(shape, options.pixel_factor)?;
    if let Some(noise) = &options.noise {
        noise.validate()?;
    }
    Ok(())
}

/// Forms the image of `image` (radiance in `[0, 1]`, spacing `dx_m` in the
/// image plane) whose object distances are `depth_m` (same shape), seen by
/// `lens`, with the layers of `layers` and PSFs from `psf_for_w20` (unit
/// sum, centred, sampled at `dx_m`; see the module doc).
///
/// # Errors
/// [`Error::InvalidInput`] for bad parameters or arrays (shapes that
/// differ, radiance outside `[0, 1]`, depths that are not positive, a PSF
/// larger than the scene or not finite and non-negative, image sides not
/// multiples of the pixel factor); any error of `psf_for_w20`, of the
/// convolutions or of the noise model.
pub fn form_from_depth_map(
    image: &Array2<f64>,
    depth_m: &Array2<f64>,
    dx_m: f64,
    lens: &FocusedLens,
    layers: &LayerSpec,
    options: &FormationOptions,
    psf_for_w20: &dyn Fn(f64) -> Result<Array2<f64>>,
) -> Result<FormedImage> {
    check_unit_array("image", image)?;
    check_common(image.dim(), dx_m, lens, options)?;
    if depth_m.dim() != image.dim() {
        return Err(Error::invalid(
            "depth_m",
            format!("{:?} for a {:?} image", depth_m.dim(), image.dim()),
            "the depth map must have the shape of the image",
        ));
    }
    let assignment = assign_layers(depth_m, layers)?;
    let w20s: Vec<f64> = assignment
        .distances_m
        .iter()
        .map(|&z| lens.w20_waves(z))
        .collect();
    let index = &assignment.index;
    let blurred = composite(image.dim(), &w20s, options, psf_for_w20, |k| {
        if assignment.pixels[k] == 0 {
            return None;
        }
        let alpha = index.mapv(|i| if i == k { 1.0 } else { 0.0 });
        let weighted = &alpha * image;
        Some(LayerData { weighted, alpha })
    })?;
    let infos = assignment
        .distances_m
        .iter()
        .zip(&w20s)
        .zip(&assignment.pixels)
        .map(|((&distance_m, &w20_waves), &n)| LayerInfo {
            distance_m,
            w20_waves,
            coverage: n as f64,
        })
        .collect();
    detect(blurred, infos, Some(assignment.index), dx_m, options)
}

/// Forms the image of a stack of planes (any order; sorted far to near,
/// planes at equal distance keep their order with later ones in front),
/// each with its own radiance and coverage, at spacing `dx_m`.
///
/// # Errors
/// As [`form_from_depth_map`]; also for an empty or over-long stack,
/// planes of different shapes, or alpha outside `[0, 1]`.
pub fn form_from_planes(
    planes: &[DepthPlane],
    dx_m: f64,
    lens: &FocusedLens,
    options: &FormationOptions,
    psf_for_w20: &dyn Fn(f64) -> Result<Array2<f64>>,
) -> Result<FormedImage> {
    if planes.is_empty() || planes.len() > MAX_LAYERS {
        return Err(Error::invalid(
            "planes",
            format!("{} planes", planes.len()),
            format!("give 1 to {MAX_LAYERS} planes"),
        ));
    }
    let shape = planes[0].radiance.dim();
    check_common(shape, dx_m, lens, options)?;
    for (i, p) in planes.iter().enumerate() {
        check_distance(&format!("planes[{i}].distance_m"), p.distance_m)?;
        check_unit_array(&format!("planes[{i}].radiance"), &p.radiance)?;
        check_unit_array(&format!("planes[{i}].alpha"), &p.alpha)?;
        if p.radiance.dim() != shape || p.alpha.dim() != shape {
            return Err(Error::invalid(
                format!("planes[{i}]"),
                format!("radiance {:?}, alpha {:?}", p.radiance.dim(), p.alpha.dim()),
                format!("every radiance and alpha must have the shape {shape:?} of planes[0]"),
            ));
        }
    }
    let mut order: Vec<usize> = (0..planes.len()).collect();
    // far to near; stable, so equal distances keep the given order
    order.sort_by(|&a, &b| planes[b].distance_m.total_cmp(&planes[a].distance_m));
    let w20s: Vec<f64> = order
        .iter()
        .map(|&i| lens.w20_waves(planes[i].distance_m))
        .collect();
    let coverage: Vec<f64> = order.iter().map(|&i| planes[i].alpha.sum()).collect();
    let blurred = composite(shape, &w20s, options, psf_for_w20, |k| {
        if coverage[k] <= 0.0 {
            return None;
        }
        let p = &planes[order[k]];
        Some(LayerData {
            weighted: &p.alpha * &p.radiance,
            alpha: p.alpha.clone(),
        })
    })?;
    let infos = order
        .iter()
        .zip(&w20s)
        .zip(&coverage)
        .map(|((&i, &w20_waves), &c)| LayerInfo {
            distance_m: planes[i].distance_m,
            w20_waves,
            coverage: c,
        })
        .collect();
    detect(blurred, infos, None, dx_m, options)
}
