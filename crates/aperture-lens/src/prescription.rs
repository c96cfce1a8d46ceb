//! The sequential prescription: surfaces in order from the object, each with
//! its radius, conic constant, the thickness to the next surface and the
//! medium that follows it, one of them the aperture stop.
//!
//! Conventions (those of every lens-design code): light travels towards +z;
//! a radius is positive when the centre of curvature lies to the right of the
//! vertex (+z); the sag of a conic is `z = c r²/(1 + √(1 − (1+k)c²r²))` with
//! `c = 1/R`, `k = 0` a sphere, `k = −1` a paraboloid. Lengths are in mm, and
//! surfaces are counted from 1 in messages.

use crate::error::{LensError, LensWarning, Result};
use crate::glass::Material;

/// One refracting surface, as written in a prescription.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceSpec {
    /// Radius of curvature, mm (`f64::INFINITY` for a plane).
    pub radius_mm: f64,
    /// Conic constant k (0 = sphere).
    pub conic: f64,
    /// Distance to the next surface (for the last one: to the image plane), mm;
    /// `None` on the last surface solves for the paraxial image plane.
    pub thickness_mm: Option<f64>,
    /// The medium after the surface.
    pub material: Material,
    /// Whether this surface is the aperture stop.
    pub stop: bool,
    /// Clear semi-diameter, mm; rays beyond it are clipped (none: only the
    /// surface's own extent limits the rays).
    pub semi_diameter_mm: Option<f64>,
}

/// Where the object is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Object {
    /// At infinity: each field is a plane wave at its field angle.
    Infinite,
    /// At this distance before the first surface's vertex, mm.
    Finite(f64),
}

/// How the chief ray of an off-axis field is launched (see
/// [`crate::launch`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Aim {
    /// Aimed by iteration at the centre of the real stop (the default).
    #[default]
    Stop,
    /// Through the centre of the paraxial entrance pupil, as most tracers
    /// do without ray aiming (optiland's default): off axis it misses the
    /// stop centre by the pupil aberration.
    Paraxial,
}

/// A whole lens as written: surfaces plus the first-order specification.
#[derive(Debug, Clone, PartialEq)]
pub struct LensSpec {
    /// Surfaces in order from the object.
    pub surfaces: Vec<SurfaceSpec>,
    /// Entrance pupil diameter, mm.
    pub entrance_pupil_diameter_mm: f64,
    /// Field angles (object space, in the y–z plane), degrees.
    pub field_angles_deg: Vec<f64>,
    /// Wavelengths, nm.
    pub wavelengths_nm: Vec<f64>,
    /// The wavelength of the first-order and Seidel analysis, nm.
    pub primary_wavelength_nm: f64,
    /// The object position.
    pub object: Object,
    /// Chief-ray aiming.
    pub aim: Aim,
}

/// A validated surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Curvature `c = 1/R`, 1/mm (0 for a plane).
    pub curvature_per_mm: f64,
    /// Conic constant k.
    pub conic: f64,
    /// Thickness to the next surface or to the image plane, mm.
    pub thickness_mm: f64,
    /// Medium after the surface.
    pub material: Material,
    /// Clear semi-diameter, mm, if given.
    pub semi_diameter_mm: Option<f64>,
}

impl Surface {
    /// Radius of curvature, mm (infinite for a plane).
    pub fn radius_mm(&self) -> f64 {
        if self.curvature_per_mm == 0.0 {
            f64::INFINITY
        } else {
            1.0 / self.curvature_per_mm
        }
    }
}

/// A validated lens, ready to trace. The image distance is resolved (the
/// last surface's thickness is the distance to the image plane).
#[derive(Debug, Clone, PartialEq)]
pub struct Lens {
    /// Surfaces in order from the object.
    pub surfaces: Vec<Surface>,
    /// Index (from 0) of the stop surface.
    pub stop: usize,
    /// Entrance pupil diameter, mm.
    pub entrance_pupil_diameter_mm: f64,
    /// Field angles, degrees.
    pub field_angles_deg: Vec<f64>,
    /// Wavelengths, nm.
    pub wavelengths_nm: Vec<f64>,
    /// Primary wavelength, nm.
    pub primary_wavelength_nm: f64,
    /// Object position.
    pub object: Object,
    /// True when the image distance was solved paraxially.
    pub image_solved: bool,
    /// Chief-ray aiming.
    pub aim: Aim,
}

fn bad(field: String, value: impl std::fmt::Display, fix: &str) -> LensError {
    LensError::InvalidInput {
        field,
        value: value.to_string(),
        fix: fix.to_string(),
    }
}

fn check_surface(i: usize, s: &SurfaceSpec, last: bool) -> Result<Surface> {
    let at = |k: &str| format!("surface {}: {k}", i + 1);
    if s.radius_mm.is_nan() || s.radius_mm == 0.0 {
        return Err(bad(
            at("radius_mm"),
            s.radius_mm,
            "use a non-zero radius, or inf for a plane",
        ));
    }
    if !s.conic.is_finite() {
        return Err(bad(at("conic"), s.conic, "use a finite conic constant"));
    }
    let thickness_mm = match s.thickness_mm {
        Some(t) if !t.is_finite() => {
            return Err(bad(at("thickness_mm"), t, "use a finite thickness"))
        }
        Some(t) => t,
        None if last => f64::NAN, // solved below
        None => {
            return Err(bad(
                at("thickness_mm"),
                "missing",
                "only the last surface may omit it",
            ))
        }
    };
    if let Material::Index(n) = s.material {
        if !(n.is_finite() && n >= 1.0) {
            return Err(bad(at("index"), n, "use a refractive index >= 1"));
        }
    }
    if s.material.is_glass() && thickness_mm < 0.0 {
        return Err(LensError::NegativeThicknessInGlass {
            surface: i + 1,
            thickness_mm,
            material: s.material.name(),
        });
    }
    if let Some(sd) = s.semi_diameter_mm {
        if !(sd.is_finite() && sd > 0.0) {
            return Err(bad(at("semi_diameter_mm"), sd, "use a semi-diameter > 0"));
        }
    }
    Ok(Surface {
        curvature_per_mm: if s.radius_mm.is_infinite() {
            0.0
        } else {
            1.0 / s.radius_mm
        },
        conic: s.conic,
        thickness_mm,
        material: s.material,
        semi_diameter_mm: s.semi_diameter_mm,
    })
}

fn check_first_order(spec: &LensSpec) -> Result<()> {
    let epd = spec.entrance_pupil_diameter_mm;
    if !(epd.is_finite() && epd > 0.0) {
        return Err(bad(
            "entrance_pupil_diameter_mm".into(),
            epd,
            "use a diameter > 0",
        ));
    }
    if spec.wavelengths_nm.is_empty() {
        return Err(bad(
            "wavelengths_nm".into(),
            "[]",
            "give at least one wavelength",
        ));
    }
    for &w in spec
        .wavelengths_nm
        .iter()
        .chain([&spec.primary_wavelength_nm])
    {
        if !(w.is_finite() && w > 0.0) {
            return Err(bad("wavelengths_nm".into(), w, "use wavelengths > 0 nm"));
        }
    }
    if spec.field_angles_deg.is_empty() {
        return Err(bad(
            "field_angles_deg".into(),
            "[]",
            "give at least one field angle (0 for on axis)",
        ));
    }
    for &f in &spec.field_angles_deg {
        if !(f.is_finite() && f.abs() < 89.0) {
            return Err(bad(
                "field_angles_deg".into(),
                f,
                "use field angles with |angle| < 89 deg",
            ));
        }
    }
    if let Object::Finite(d) = spec.object {
        if !(d.is_finite() && d > 0.0) {
            return Err(bad(
                "object_distance_mm".into(),
                d,
                "use a distance > 0, or inf",
            ));
        }
    }
    Ok(())
}

impl Lens {
    /// Validates a prescription and, when the last thickness is omitted,
    /// places the image at the paraxial focus of the primary wavelength.
    ///
    /// # Errors
    /// [`LensError::StopCount`] unless exactly one stop,
    /// [`LensError::NegativeThicknessInGlass`], [`LensError::InvalidInput`]
    /// for non-finite or out-of-range values, [`LensError::Paraxial`] for an
    /// afocal lens whose image cannot be solved.
    pub fn new(spec: &LensSpec) -> Result<Lens> {
        if spec.surfaces.is_empty() {
            return Err(bad(
                "lens.surface".into(),
                "none",
                "give at least one [[lens.surface]]",
            ));
        }
        check_first_order(spec)?;
        let stops: Vec<usize> = (0..spec.surfaces.len())
            .filter(|&i| spec.surfaces[i].stop)
            .map(|i| i + 1)
            .collect();
        if stops.len() != 1 {
            return Err(LensError::StopCount {
                found: stops.len(),
                surfaces: stops,
            });
        }
        let n = spec.surfaces.len();
        let surfaces = spec
            .surfaces
            .iter()
            .enumerate()
            .map(|(i, s)| check_surface(i, s, i + 1 == n))
            .collect::<Result<Vec<_>>>()?;
        let mut lens = Lens {
            surfaces,
            stop: stops[0] - 1,
            entrance_pupil_diameter_mm: spec.entrance_pupil_diameter_mm,
            field_angles_deg: spec.field_angles_deg.clone(),
            wavelengths_nm: spec.wavelengths_nm.clone(),
            primary_wavelength_nm: spec.primary_wavelength_nm,
            object: spec.object,
            image_solved: false,
            aim: spec.aim,
        };
        if lens.surfaces[n - 1].thickness_mm.is_nan() {
            lens.surfaces[n - 1].thickness_mm = 0.0;
            let fo = crate::paraxial::first_order(&lens, lens.primary_wavelength_nm)?;
            lens.surfaces[n - 1].thickness_mm = fo.image_distance_mm;
            lens.image_solved = true;
        }
        Ok(lens)
    }

    /// The refractive indices for `wavelength_nm`: `n[0]` the object space,
    /// `n[j + 1]` the medium after surface `j`; plus any range warnings.
    pub fn indices(&self, wavelength_nm: f64) -> (Vec<f64>, Vec<LensWarning>) {
        let mut n = Vec::with_capacity(self.surfaces.len() + 1);
        let mut warnings = Vec::new();
        n.push(1.0);
        for s in &self.surfaces {
            let (idx, w) = s.material.index(wavelength_nm);
            n.push(idx);
            if let Some(w) = w {
                if !warnings.contains(&w) {
                    warnings.push(w);
                }
            }
        }
        (n, warnings)
    }

    /// The same lens with every radius, thickness, semi-diameter, the entrance
    /// pupil and a finite object distance multiplied by `s` (all ray
    /// geometry scales by `s`; angles and f-numbers are unchanged).
    pub fn scaled(&self, s: f64) -> Lens {
        let mut out = self.clone();
        for surf in &mut out.surfaces {
            surf.curvature_per_mm /= s;
            surf.thickness_mm *= s;
            surf.semi_diameter_mm = surf.semi_diameter_mm.map(|d| d * s);
        }
        out.entrance_pupil_diameter_mm *= s;
        if let Object::Finite(d) = out.object {
            out.object = Object::Finite(d * s);
        }
        out
    }

    /// The same lens with another entrance pupil diameter (mm).
    pub fn with_entrance_pupil(&self, diameter_mm: f64) -> Lens {
        Lens {
            entrance_pupil_diameter_mm: diameter_mm,
            ..self.clone()
        }
    }

    /// The same lens with one field angle and one wavelength (also primary).
    pub fn monochromatic(&self, field_deg: f64, wavelength_nm: f64) -> Lens {
        Lens {
            field_angles_deg: vec![field_deg],
            wavelengths_nm: vec![wavelength_nm],
            primary_wavelength_nm: wavelength_nm,
            ..self.clone()
        }
    }

    /// Largest |field angle|, degrees.
    pub fn max_field_deg(&self) -> f64 {
        self.field_angles_deg
            .iter()
            .fold(0.0, |m, f| m.max(f.abs()))
    }
}
