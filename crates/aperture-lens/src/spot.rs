//! Ray bundles at the image plane: spot sizes, the closed-form best focus,
//! through-focus RMS and ray fans.
//!
//! A ray leaves the last surface as a straight line; at a focus shift δz
//! (mm, + away from the lens) from the image plane it meets the plane at
//! `x + δz·K/M`, `y + δz·L/M`. With `a` the positions and `b` the slopes
//! about their means, the mean squared radius about the centroid is
//! `⟨|a + δz·b|²⟩`, a quadratic in δz whose minimum, the RMS best focus, is
//! at `δz* = −⟨a·b⟩/⟨b·b⟩`. RMS radius = √⟨|r − r̄|²⟩; GEO radius = max |r − r̄|;
//! both also about the chief ray instead of the centroid.

use rayon::prelude::*;

use crate::error::{LensError, LensWarning, Result};
use crate::launch::Launcher;
use crate::paraxial::{first_order, FirstOrder};
use crate::prescription::Lens;
use crate::sampling::Sampling;
use crate::trace::{Ray, RayStatus, Tracer};
use crate::trace_lanes::{trace_chunk, Path};

/// One ray at the image plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageRay {
    /// Normalised pupil coordinates it was launched from.
    pub pupil: [f64; 2],
    /// The ray at the image plane (image-plane frame, z = 0).
    pub ray: Ray,
    /// Its fate.
    pub status: RayStatus,
}

/// Counts of lost rays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RayCounts {
    /// Rays traced.
    pub traced: usize,
    /// Rays that reached the image.
    pub valid: usize,
    /// Missed a surface.
    pub missed: usize,
    /// Totally internally reflected.
    pub tir: usize,
    /// Clipped by a semi-diameter.
    pub clipped: usize,
    /// First surface (from 1) where a ray was lost, 0 if none.
    pub first_surface: usize,
}

/// A traced bundle of one field and wavelength.
#[derive(Debug, Clone)]
pub struct Bundle {
    /// Field angle, degrees.
    pub field_deg: f64,
    /// Wavelength, nm.
    pub wavelength_nm: f64,
    /// Every traced ray, valid or not.
    pub rays: Vec<ImageRay>,
    /// The chief ray (aimed at the stop centre), at the image plane.
    pub chief: Ray,
    /// Ray counts.
    pub counts: RayCounts,
    /// The launcher used (with its aim).
    pub launcher: Launcher,
}

/// Traces every point of `pupil` through `tracer` in parallel.
pub fn trace_points(tracer: &Tracer, launcher: &Launcher, pupil: &[[f64; 2]]) -> Vec<ImageRay> {
    let empty = ImageRay {
        pupil: [0.0; 2],
        ray: Ray {
            p: [0.0; 3],
            d: [0.0; 3],
            opl_mm: 0.0,
        },
        status: RayStatus::Valid,
    };
    let mut out = vec![empty; pupil.len()];
    trace_points_into(tracer, launcher, pupil, &mut out);
    out
}

/// Rays per parallel task: large enough to amortise the scheduling, small
/// enough to balance two to many cores.
const RAYS_PER_TASK: usize = 4096;

/// As [`trace_points`], into a caller's buffer (`out.len()` must equal
/// `pupil.len()`): no allocation at all, for repeated traces. The rays run
/// in blocks side by side ([`crate::trace_lanes`]), with the same bits as
/// [`Tracer::trace`] ray by ray.
///
/// # Panics
/// If the lengths differ (a programmer's contract).
pub fn trace_points_into(
    tracer: &Tracer,
    launcher: &Launcher,
    pupil: &[[f64; 2]],
    out: &mut [ImageRay],
) {
    assert_eq!(pupil.len(), out.len(), "one output per pupil point");
    let path = Path::detect();
    out.par_chunks_mut(RAYS_PER_TASK)
        .zip(pupil.par_chunks(RAYS_PER_TASK))
        .for_each(|(o, p)| trace_chunk(path, tracer, launcher, p, o));
}

/// The tracer and launcher of one field and wavelength, with its chief ray
/// traced to the image plane.
///
/// # Errors
/// The launcher's errors; [`LensError::ChiefRayLost`] when the chief ray is lost.
pub(crate) fn traced_chief(
    lens: &Lens,
    fo: &FirstOrder,
    field_deg: f64,
    wavelength_nm: f64,
) -> Result<(Tracer, Launcher, Ray)> {
    let tracer = Tracer::new(lens, wavelength_nm);
    let launcher = Launcher::for_lens(lens, fo, &tracer, field_deg)?;
    let mut chief = launcher.ray(0.0, 0.0);
    let st = tracer.trace(&mut chief);
    if !st.is_valid() {
        return Err(chief_ray_lost(st, lens, field_deg, wavelength_nm));
    }
    Ok((tracer, launcher, chief))
}

/// [`LensError::ChiefRayLost`] for a chief ray that ended with `st`.
pub(crate) fn chief_ray_lost(
    st: RayStatus,
    lens: &Lens,
    field_deg: f64,
    wavelength_nm: f64,
) -> LensError {
    let (how, surface) = match st {
        RayStatus::Missed(s) => ("missed", s),
        RayStatus::Tir(s) => ("was totally internally reflected at", s),
        RayStatus::Clipped(s) => ("was clipped by", s),
        RayStatus::Valid => ("was lost at", 0),
    };
    LensError::ChiefRayLost {
        field_deg,
        wavelength_nm,
        how,
        surface: surface as usize,
        image: lens.surfaces.len() + 1,
    }
}

/// The rays' fates, tallied.
pub(crate) fn count(rays: &[ImageRay]) -> RayCounts {
    let mut c = RayCounts {
        traced: rays.len(),
        ..RayCounts::default()
    };
    for r in rays {
        let s = match r.status {
            RayStatus::Valid => {
                c.valid += 1;
                continue;
            }
            RayStatus::Missed(s) => {
                c.missed += 1;
                s
            }
            RayStatus::Tir(s) => {
                c.tir += 1;
                s
            }
            RayStatus::Clipped(s) => {
                c.clipped += 1;
                s
            }
        } as usize;
        if c.first_surface == 0 || s < c.first_surface {
            c.first_surface = s;
        }
    }
    c
}

impl Bundle {
    /// Traces `sampling` at one field and wavelength, with the chief ray
    /// aimed at the stop centre.
    ///
    /// # Errors
    /// [`LensError::NoValidRays`] when no ray reaches the image, or when the
    /// chief ray does not; the paraxial and aiming errors.
    pub fn trace(
        lens: &Lens,
        field_deg: f64,
        wavelength_nm: f64,
        sampling: Sampling,
    ) -> Result<Bundle> {
        let fo = first_order(lens, lens.primary_wavelength_nm)?;
        Bundle::trace_with(lens, &fo, field_deg, wavelength_nm, &sampling.points())
    }

    /// As [`Bundle::trace`], with the first-order data and pupil points given.
    ///
    /// # Errors
    /// As [`Bundle::trace`].
    pub fn trace_with(
        lens: &Lens,
        fo: &FirstOrder,
        field_deg: f64,
        wavelength_nm: f64,
        pupil: &[[f64; 2]],
    ) -> Result<Bundle> {
        let tracer = Tracer::new(lens, wavelength_nm);
        let launcher = Launcher::for_lens(lens, fo, &tracer, field_deg)?;
        let rays = trace_points(&tracer, &launcher, pupil);
        let counts = count(&rays);
        let mut chief = launcher.ray(0.0, 0.0);
        let st = tracer.trace(&mut chief);
        if counts.valid > 0 && !st.is_valid() {
            return Err(chief_ray_lost(st, lens, field_deg, wavelength_nm));
        }
        if counts.valid == 0 {
            return Err(LensError::NoValidRays {
                field_deg,
                wavelength_nm,
                missed: counts.missed,
                tir: counts.tir,
                clipped: counts.clipped,
                first_surface: counts.first_surface,
            });
        }
        Ok(Bundle {
            field_deg,
            wavelength_nm,
            rays,
            chief,
            counts,
            launcher,
        })
    }

    /// A warning when some rays were lost.
    pub fn warning(&self) -> Option<LensWarning> {
        let c = self.counts;
        (c.valid < c.traced).then_some(LensWarning::RaysLost {
            field_deg: self.field_deg,
            wavelength_nm: self.wavelength_nm,
            missed: c.missed,
            tir: c.tir,
            clipped: c.clipped,
            first_surface: c.first_surface,
            traced: c.traced,
        })
    }

    /// Positions (mm) and slopes (K/M, L/M) of the valid rays.
    fn lines(&self) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
        self.rays.iter().filter(|r| r.status.is_valid()).map(|r| {
            let d = r.ray.d;
            ([r.ray.p[0], r.ray.p[1]], [d[0] / d[2], d[1] / d[2]])
        })
    }

    /// The spot statistics at the image plane and at the best focus.
    pub fn spot(&self) -> Spot {
        let n = self.counts.valid as f64;
        let (mut pm, mut sm) = ([0.0; 2], [0.0; 2]);
        for (p, s) in self.lines() {
            for i in 0..2 {
                pm[i] += p[i] / n;
                sm[i] += s[i] / n;
            }
        }
        let (mut ab, mut bb) = (0.0, 0.0);
        for (p, s) in self.lines() {
            for i in 0..2 {
                ab += (p[i] - pm[i]) * (s[i] - sm[i]);
                bb += (s[i] - sm[i]) * (s[i] - sm[i]);
            }
        }
        let best_focus_shift_mm = if bb > 0.0 { -ab / bb } else { 0.0 };
        let at = |dz: f64, about: Option<[f64; 2]>| -> (f64, f64) {
            let centre = about.unwrap_or([pm[0] + dz * sm[0], pm[1] + dz * sm[1]]);
            let (mut s2, mut g2) = (0.0_f64, 0.0_f64);
            for (p, s) in self.lines() {
                let dx = p[0] + dz * s[0] - centre[0];
                let dy = p[1] + dz * s[1] - centre[1];
                let r2 = dx * dx + dy * dy;
                s2 += r2;
                g2 = g2.max(r2);
            }
            ((s2 / n).sqrt() * 1e3, g2.sqrt() * 1e3)
        };
        let c = self.chief.p;
        let (rms_um, geo_um) = at(0.0, None);
        let (rms_chief_um, geo_chief_um) = at(0.0, Some([c[0], c[1]]));
        let (rms_best_um, geo_best_um) = at(best_focus_shift_mm, None);
        Spot {
            centroid_mm: pm,
            chief_mm: [c[0], c[1]],
            rms_um,
            geo_um,
            rms_chief_um,
            geo_chief_um,
            best_focus_shift_mm,
            rms_best_um,
            geo_best_um,
            rays: self.counts.valid,
        }
    }

    /// RMS radius about the centroid (µm) at each focus shift (mm).
    pub fn through_focus_rms_um(&self, shifts_mm: &[f64]) -> Vec<f64> {
        let n = self.counts.valid as f64;
        shifts_mm
            .iter()
            .map(|&dz| {
                let pts: Vec<[f64; 2]> = self
                    .lines()
                    .map(|(p, s)| [p[0] + dz * s[0], p[1] + dz * s[1]])
                    .collect();
                let mx = pts.iter().map(|p| p[0]).sum::<f64>() / n;
                let my = pts.iter().map(|p| p[1]).sum::<f64>() / n;
                let s2: f64 = pts
                    .iter()
                    .map(|p| (p[0] - mx).powi(2) + (p[1] - my).powi(2))
                    .sum();
                (s2 / n).sqrt() * 1e3
            })
            .collect()
    }
}

/// Spot statistics of a bundle. Radii in µm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spot {
    /// Centroid at the image plane, mm.
    pub centroid_mm: [f64; 2],
    /// Chief ray at the image plane, mm.
    pub chief_mm: [f64; 2],
    /// RMS radius about the centroid at the image plane.
    pub rms_um: f64,
    /// GEO (largest) radius about the centroid at the image plane.
    pub geo_um: f64,
    /// RMS radius about the chief ray at the image plane.
    pub rms_chief_um: f64,
    /// GEO radius about the chief ray at the image plane.
    pub geo_chief_um: f64,
    /// The RMS best focus, mm from the image plane (+ away from the lens).
    pub best_focus_shift_mm: f64,
    /// RMS radius about the centroid at the best focus.
    pub rms_best_um: f64,
    /// GEO radius about the centroid at the best focus.
    pub geo_best_um: f64,
    /// Rays that reached the image.
    pub rays: usize,
}

/// Transverse ray aberration fans: tangential (`py` from −1 to 1, `εy`) and
/// sagittal (`px` from −1 to 1, `εx`), relative to the chief ray, µm. Lost
/// rays are left out.
#[derive(Debug, Clone, PartialEq)]
pub struct RayFan {
    /// Field angle, degrees.
    pub field_deg: f64,
    /// Wavelength, nm.
    pub wavelength_nm: f64,
    /// `(py, εy)` pairs.
    pub tangential_um: Vec<(f64, f64)>,
    /// `(px, εx)` pairs.
    pub sagittal_um: Vec<(f64, f64)>,
}

/// The ray fans of one field and wavelength, `n` points per fan.
///
/// # Errors
/// As [`Bundle::trace`].
pub fn ray_fan(
    lens: &Lens,
    fo: &FirstOrder,
    field_deg: f64,
    wavelength_nm: f64,
    n: usize,
) -> Result<RayFan> {
    let n = n.max(2);
    let line: Vec<f64> = (0..n)
        .map(|i| -1.0 + 2.0 * i as f64 / (n - 1) as f64)
        .collect();
    let mut pts: Vec<[f64; 2]> = line.iter().map(|&t| [0.0, t]).collect();
    pts.extend(line.iter().map(|&t| [t, 0.0]));
    let b = Bundle::trace_with(lens, fo, field_deg, wavelength_nm, &pts)?;
    let c = b.chief.p;
    let fan = |range: std::ops::Range<usize>, axis: usize| -> Vec<(f64, f64)> {
        b.rays[range]
            .iter()
            .filter(|r| r.status.is_valid())
            .map(|r| (r.pupil[axis], (r.ray.p[axis] - c[axis]) * 1e3))
            .collect()
    };
    Ok(RayFan {
        field_deg,
        wavelength_nm,
        tangential_um: fan(0..n, 1),
        sagittal_um: fan(n..2 * n, 0),
    })
}
