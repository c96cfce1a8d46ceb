//! The lens's wavefront: optical path difference to the reference sphere in
//! the exit pupil, on a pupil grid.
//!
//! The reference sphere is centred on the reference image point `C` (the
//! chief ray's intersection with the image plane, moved along the chief ray
//! to a focus shift δz when asked) and passes through the point `E` where the
//! chief ray crosses the paraxial exit-pupil plane. Each ray, continued in
//! image space, meets the sphere after an optical path `OPL`; the OPD is
//! `W = (OPL_chief − OPL)/λ` waves, so a wavefront ahead of the sphere is
//! positive and an under-corrected lens has W ≈ W040·ρ⁴ > 0 at the paraxial
//! focus (the sign of the Seidel W040). Piston (the mean over the pupil) is
//! removed; tilt is **not**: the chief ray defines the reference point, so a
//! tilt left in W is the centroid's offset from the chief ray.
//!
//! The grid is that of the core's user pupil maps: n × n samples at the
//! pixel centres `x_j = (2j − (n−1))/n` of the normalised entrance pupil,
//! each traced exactly (no interpolation); samples outside the unit circle,
//! or whose ray is lost, are masked and hold 0. The pupil coordinates are
//! those of the entrance pupil: pupil distortion between entrance and exit
//! pupils is neglected in the map's geometry (not in the OPD values).

use rayon::prelude::*;

use crate::error::{LensError, Result};
use crate::launch::Launcher;
use crate::paraxial::FirstOrder;
use crate::prescription::Lens;
use crate::sampling::pixel_centre;
use crate::spot::{chief_ray_lost, count, trace_points, traced_chief, RayCounts};
use crate::trace::{Ray, Tracer};

/// An OPD map, row-major `[y][x]`, waves at its wavelength.
#[derive(Debug, Clone, PartialEq)]
pub struct OpdMap {
    /// Samples across the pupil.
    pub n: usize,
    /// OPD, waves (0 where masked).
    pub waves: Vec<f64>,
    /// True where the sample is inside the pupil and its ray reached the image.
    pub mask: Vec<bool>,
    /// RMS of W over the mask, waves.
    pub rms_waves: f64,
    /// Peak to valley, waves.
    pub pv_waves: f64,
    /// Ray counts of the grid.
    pub counts: RayCounts,
    /// Radius of the reference sphere, mm.
    pub reference_radius_mm: f64,
}

/// Path from `ray` (image-space line) to the sphere (centre `c`, radius `r`)
/// on the side of `e`.
fn to_sphere(ray: &Ray, c: [f64; 3], r: f64, pupil_side_before: bool) -> Option<f64> {
    let w = [ray.p[0] - c[0], ray.p[1] - c[1], ray.p[2] - c[2]];
    let b = ray.d[0] * w[0] + ray.d[1] * w[1] + ray.d[2] * w[2];
    let q = w[0] * w[0] + w[1] * w[1] + w[2] * w[2] - r * r;
    let disc = b * b - q;
    if disc < 0.0 {
        return None;
    }
    let s = if pupil_side_before {
        -b - disc.sqrt()
    } else {
        -b + disc.sqrt()
    };
    Some(s)
}

/// The OPD map of one field and wavelength, referred to the chief ray's
/// point at a focus shift `focus_shift_mm` from the image plane.
///
/// # Errors
/// [`LensError::Paraxial`] when the exit pupil is at infinity;
/// [`LensError::NoValidRays`] when the chief ray or every ray is lost.
pub fn opd_map(
    lens: &Lens,
    fo: &FirstOrder,
    field_deg: f64,
    wavelength_nm: f64,
    n: usize,
    focus_shift_mm: f64,
) -> Result<OpdMap> {
    opd_map_about(
        lens,
        fo,
        field_deg,
        wavelength_nm,
        n,
        Reference::Chief(focus_shift_mm),
    )
}

/// The centre of the reference sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reference {
    /// The map's own chief ray, moved along it by this focus shift (mm, +
    /// away from the lens) from the image plane: tilt-free by construction.
    Chief(f64),
    /// A fixed point `(x, y, z)` in mm, `z` from the image plane: for
    /// several wavelengths referred to one image point (the primary
    /// wavelength's chief ray), so that lateral colour is kept as tilt.
    Point([f64; 3]),
}

/// Where the chief ray of one field and wavelength meets the plane at
/// `focus_shift_mm` from the image plane, `(x, y, z)` mm (`z` = the shift).
///
/// # Errors
/// As [`opd_map`].
pub fn chief_point_mm(
    lens: &Lens,
    fo: &FirstOrder,
    field_deg: f64,
    wavelength_nm: f64,
    focus_shift_mm: f64,
) -> Result<[f64; 3]> {
    let (_, _, chief) = traced_chief(lens, fo, field_deg, wavelength_nm)?;
    let (p, d) = (chief.p, chief.d);
    let t = focus_shift_mm / d[2];
    Ok([p[0] + t * d[0], p[1] + t * d[1], focus_shift_mm])
}

/// The OPD map of one field and wavelength about the reference sphere
/// centred on `reference` and passing through the point where this
/// wavelength's chief ray crosses the paraxial exit-pupil plane (see the
/// module docs; [`opd_map`] is the chief-ray case).
///
/// # Errors
/// As [`opd_map`].
pub fn opd_map_about(
    lens: &Lens,
    fo: &FirstOrder,
    field_deg: f64,
    wavelength_nm: f64,
    n: usize,
    reference: Reference,
) -> Result<OpdMap> {
    let tracer = Tracer::new(lens, wavelength_nm);
    let launcher = Launcher::for_lens(lens, fo, &tracer, field_deg)?;
    let z_xp = fo
        .exit_pupil_position_mm
        .ok_or_else(|| LensError::Paraxial {
            what: "exit pupil".into(),
            fix: "the lens is telecentric in image space; an OPD needs a finite exit pupil".into(),
        })?
        - lens.surfaces[lens.surfaces.len() - 1].thickness_mm;
    let mut chief = launcher.ray(0.0, 0.0);
    let lost = |counts: RayCounts| LensError::NoValidRays {
        field_deg,
        wavelength_nm,
        missed: counts.missed,
        tir: counts.tir,
        clipped: counts.clipped,
        first_surface: counts.first_surface,
    };
    let st = tracer.trace(&mut chief);
    if !st.is_valid() {
        return Err(chief_ray_lost(st, lens, field_deg, wavelength_nm));
    }
    let ni = tracer.n_image();
    let (p, d) = (chief.p, chief.d);
    let along = |dz: f64| [p[0] + dz / d[2] * d[0], p[1] + dz / d[2] * d[1], dz];
    let c = match reference {
        Reference::Chief(shift) => along(shift),
        Reference::Point(q) => q,
    };
    let e = along(z_xp);
    let radius = ((e[0] - c[0]).powi(2) + (e[1] - c[1]).powi(2) + (e[2] - c[2]).powi(2)).sqrt();
    let before = (e[0] - c[0]) * d[0] + (e[1] - c[1]) * d[1] + (e[2] - c[2]) * d[2] < 0.0;
    let opl_ref = chief.opl_mm + ni * (z_xp / d[2]);
    let grid: Vec<[f64; 2]> = (0..n * n)
        .map(|k| {
            let (i, j) = (k / n, k % n);
            [pixel_centre(j, n), pixel_centre(i, n)]
        })
        .collect();
    let inside: Vec<[f64; 2]> = grid
        .iter()
        .copied()
        .filter(|q| q[0] * q[0] + q[1] * q[1] <= 1.0)
        .collect();
    let rays = trace_points(&tracer, &launcher, &inside);
    let lambda_mm = wavelength_nm * 1e-6;
    let vals: Vec<Option<f64>> = rays
        .par_iter()
        .map(|r| {
            if !r.status.is_valid() {
                return None;
            }
            to_sphere(&r.ray, c, radius, before)
                .map(|s| (opl_ref - (r.ray.opl_mm + ni * s)) / lambda_mm)
        })
        .collect();
    let mut counts = count(&rays);
    let at_image = counts.valid;
    counts.valid = vals.iter().filter(|v| v.is_some()).count();
    if at_image == 0 {
        return Err(lost(counts));
    }
    if counts.valid == 0 {
        return Err(LensError::Paraxial {
            what: "OPD reference sphere".into(),
            fix: format!(
                "no ray that reached the image meets the sphere through the exit pupil about \
                 the image point (radius {radius:.6} mm): the exit pupil lies at or next to the \
                 image plane; put the image plane away from it (the last thickness_mm)"
            ),
        });
    }
    if vals.iter().flatten().any(|w| !w.is_finite()) {
        return Err(LensError::Paraxial {
            what: "OPD".into(),
            fix: "a traced path length is not finite (the prescription's distances overflow): \
                  check its radii and thicknesses"
                .into(),
        });
    }
    let mean = vals.iter().flatten().sum::<f64>() / counts.valid as f64;
    let mut waves = vec![0.0; n * n];
    let mut mask = vec![false; n * n];
    let mut it = vals.iter();
    let (mut s2, mut lo, mut hi) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
    for (k, q) in grid.iter().enumerate() {
        if q[0] * q[0] + q[1] * q[1] > 1.0 {
            continue;
        }
        if let Some(Some(w)) = it.next() {
            let w = w - mean;
            waves[k] = w;
            mask[k] = true;
            s2 += w * w;
            lo = f64::min(lo, w);
            hi = f64::max(hi, w);
        }
    }
    Ok(OpdMap {
        n,
        waves,
        mask,
        rms_waves: (s2 / counts.valid as f64).sqrt(),
        pv_waves: hi - lo,
        counts,
        reference_radius_mm: radius,
    })
}

impl OpdMap {
    /// Strehl ratio at the reference point, `|⟨exp(i2πW)⟩|²` over the
    /// (uniformly weighted) pupil samples: the peak of the PSF at the
    /// reference sphere's centre relative to the aberration-free peak (Born &
    /// Wolf §9.1).
    pub fn strehl(&self) -> f64 {
        let (mut re, mut im, mut k) = (0.0, 0.0, 0usize);
        for (w, &m) in self.waves.iter().zip(&self.mask) {
            if m {
                let ph = std::f64::consts::TAU * w;
                re += ph.cos();
                im += ph.sin();
                k += 1;
            }
        }
        if k == 0 {
            return 0.0;
        }
        (re * re + im * im) / (k * k) as f64
    }
}

impl OpdMap {
    /// The largest OPD step between neighbouring valid samples along x or
    /// y, waves. Above 0.5 wave (a phase step of π) the map does not
    /// resolve its wavefront: the pupil average behind [`OpdMap::strehl`]
    /// and any FFT PSF of the map alias (the core's phase-sampling rule).
    pub fn max_step_waves(&self) -> f64 {
        let n = self.n;
        let mut worst: f64 = 0.0;
        for i in 0..n {
            for j in 0..n {
                let k = i * n + j;
                if !self.mask[k] {
                    continue;
                }
                if j + 1 < n && self.mask[k + 1] {
                    worst = worst.max((self.waves[k + 1] - self.waves[k]).abs());
                }
                if i + 1 < n && self.mask[k + n] {
                    worst = worst.max((self.waves[k + n] - self.waves[k]).abs());
                }
            }
        }
        worst
    }
}

/// The Maréchal estimate of the Strehl ratio, `exp(−(2πσ)²)` for an RMS
/// wavefront error σ in waves (Mahajan, JOSA 72, 1258 (1982)).
pub fn marechal_strehl(rms_waves: f64) -> f64 {
    (-(std::f64::consts::TAU * rms_waves).powi(2)).exp()
}
