//! Launching rays from the object through the entrance pupil, and aiming the
//! chief ray at the centre of the stop.
//!
//! A pupil coordinate `(px, py)` (unit circle) is the point
//! `(px·r, py·r + a, z_ep)` of the paraxial entrance-pupil plane, with
//! `r = EPD/2`, `z_ep` the paraxial entrance pupil position and `a` the aim
//! offset. For an object at infinity every ray of a field has the direction
//! `(0, sin θ, cos θ)` and starts on the plane through the pupil centre
//! normal to it, so that all rays start with the same phase; for a finite
//! object every ray starts at the object point `(0, −(d + z_ep)·tan θ, −d)`.
//!
//! Ray aiming: off axis the real chief ray through the paraxial pupil centre
//! misses the centre of the stop (pupil aberration). The offset `a` is
//! iterated (a Newton step with the paraxial slope `∂y_stop/∂a`, then
//! secant steps) until the real chief ray crosses the stop within 1e-10 of
//! the stop's paraxial radius; the whole pupil grid is translated by `a`
//! (the sampled pupil is the paraxial pupil, re-centred on the real chief
//! ray). On axis `a = 0`. Rays are aimed in y only: fields lie in the y–z plane.
//!
//! With `aim = "paraxial"` ([`crate::prescription::Aim::Paraxial`]) the
//! offset stays 0: the chief ray passes through the paraxial entrance-pupil
//! centre, as in tracers without ray aiming. Off axis the two differ by the
//! pupil aberration: for the Cooke triplet at 20° and 550 nm the hexapolar
//! (6 rings) RMS spot about the chief ray is 13.31 µm stop-aimed and
//! 12.12 µm paraxially aimed (optiland 0.6.3's figure).

use crate::error::{LensError, Result};
use crate::paraxial::FirstOrder;
use crate::prescription::{Lens, Object};
use crate::trace::{Ray, RayStatus, Tracer};

/// Launches the rays of one field at one wavelength.
#[derive(Debug, Clone, Copy)]
pub struct Launcher {
    z_ep_mm: f64,
    r_ep_mm: f64,
    aim_mm: f64,
    sin_t: f64,
    cos_t: f64,
    object: Object,
    tan_t: f64,
}

impl Launcher {
    /// A launcher with the paraxial aim (a = 0).
    pub fn paraxial(lens: &Lens, fo: &FirstOrder, field_deg: f64) -> Launcher {
        let t = field_deg.to_radians();
        Launcher {
            z_ep_mm: fo.entrance_pupil_position_mm,
            r_ep_mm: lens.entrance_pupil_diameter_mm / 2.0,
            aim_mm: 0.0,
            sin_t: t.sin(),
            cos_t: t.cos(),
            tan_t: t.tan(),
            object: lens.object,
        }
    }

    /// The aim offset in the entrance pupil, mm.
    pub fn aim_mm(&self) -> f64 {
        self.aim_mm
    }

    /// The ray through normalised pupil point `(px, py)`.
    #[inline]
    pub fn ray(&self, px: f64, py: f64) -> Ray {
        let q = [
            px * self.r_ep_mm,
            py * self.r_ep_mm + self.aim_mm,
            self.z_ep_mm,
        ];
        match self.object {
            Object::Infinite => {
                let d = [0.0, self.sin_t, self.cos_t];
                // back to the plane through the pupil centre normal to d
                let along = q[1] * d[1];
                Ray {
                    p: [q[0], q[1] - along * d[1], q[2] - along * d[2]],
                    d,
                    opl_mm: 0.0,
                }
            }
            Object::Finite(dist) => {
                let o = [0.0, -(dist + self.z_ep_mm) * self.tan_t, -dist];
                let v = [q[0] - o[0], q[1] - o[1], q[2] - o[2]];
                let inv = 1.0 / (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                Ray {
                    p: o,
                    d: [v[0] * inv, v[1] * inv, v[2] * inv],
                    opl_mm: 0.0,
                }
            }
        }
    }

    /// The launcher of the lens's own aiming ([`crate::prescription::Aim`]):
    /// [`Launcher::aimed`] or [`Launcher::paraxial`].
    ///
    /// # Errors
    /// As [`Launcher::aimed`].
    pub fn for_lens(
        lens: &Lens,
        fo: &FirstOrder,
        tracer: &Tracer,
        field_deg: f64,
    ) -> Result<Launcher> {
        match lens.aim {
            crate::prescription::Aim::Stop => Launcher::aimed(lens, fo, tracer, field_deg),
            crate::prescription::Aim::Paraxial => Ok(Launcher::paraxial(lens, fo, field_deg)),
        }
    }

    /// Aims the chief ray at the centre of the stop (see the module docs).
    ///
    /// # Errors
    /// [`LensError::InvalidInput`] when the chief ray cannot reach the stop
    /// or the iteration does not converge.
    pub fn aimed(
        lens: &Lens,
        fo: &FirstOrder,
        tracer: &Tracer,
        field_deg: f64,
    ) -> Result<Launcher> {
        let mut l = Launcher::paraxial(lens, fo, field_deg);
        if field_deg == 0.0 {
            return Ok(l);
        }
        let stop = lens.stop;
        let stop_radius = fo.marginal.y_mm[stop].abs().max(1e-12);
        let slope = fo.marginal.y_mm[stop] / l.r_ep_mm;
        let fail = |why: &str| LensError::InvalidInput {
            field: "field_angles_deg".into(),
            value: field_deg.to_string(),
            fix: format!(
                "the real chief ray cannot be aimed at the stop ({why}); reduce the field angle"
            ),
        };
        let mut height = |a: f64| -> Result<f64> {
            l.aim_mm = a;
            let mut r = l.ray(0.0, 0.0);
            match tracer.trace_to(&mut r, stop) {
                RayStatus::Valid => Ok(r.p[1]),
                _ => Err(fail("it misses a surface before the stop")),
            }
        };
        let (mut a0, mut f0) = (0.0, height(0.0)?);
        let mut a1 = -f0 / slope;
        for _ in 0..50 {
            let f1 = height(a1)?;
            if f1.abs() <= 1e-10 * stop_radius {
                l.aim_mm = a1;
                return Ok(l);
            }
            let d = f1 - f0;
            if d == 0.0 {
                break;
            }
            let a2 = a1 - f1 * (a1 - a0) / d;
            (a0, f0, a1) = (a1, f1, a2);
        }
        Err(fail("the iteration did not converge"))
    }
}
