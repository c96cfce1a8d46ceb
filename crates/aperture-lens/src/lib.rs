//! aperture-lens: real lenses, traced.
//!
//! A sequential prescription ([`prescription::LensSpec`] → [`prescription::Lens`])
//! of spheres and conics between glasses of a built-in catalogue
//! ([`glass`]) is analysed to first order ([`paraxial`], the y–nu trace), to
//! third order ([`seidel`]), and by exact rays ([`trace`], Spencer & Murty's
//! vector refraction): spot diagrams and ray fans ([`spot`]), the wavefront in
//! the exit pupil ([`opd`]) and Brady's lens-scale law ([`scale`], Brady
//! §10.4.1).
//!
//! # Conventions
//! - Lengths in mm (names end in `_mm`), spot radii in µm, wavelengths in nm
//!   (vacuum; glass indices are relative to air, taken as n = 1), angles in
//!   degrees at the API.
//! - Light travels towards +z; a radius is positive when its centre of
//!   curvature is to the right of the vertex; thicknesses run from a vertex
//!   to the next (the last one to the image plane).
//! - Field angles lie in the y–z plane; a positive angle is a ray travelling
//!   towards +y (from an object below the axis), imaged at y ≈ +f·tan θ.
//! - Pupil coordinates are normalised to the entrance pupil radius.
//! - The OPD is positive where the wavefront leads the reference sphere
//!   (the sign of the Seidel W040 for an under-corrected lens).
//!
//! # Example
//! ```
//! use aperture_lens::glass::Material;
//! use aperture_lens::prescription::{Lens, LensSpec, Object, SurfaceSpec};
//! use aperture_lens::paraxial::first_order;
//!
//! let surface = |r: f64, t: Option<f64>, m: Material, stop: bool| SurfaceSpec {
//!     radius_mm: r, conic: 0.0, thickness_mm: t, material: m, stop, semi_diameter_mm: None,
//! };
//! let spec = LensSpec {
//!     surfaces: vec![
//!         surface(50.0, Some(5.0), Material::Index(1.5), true),
//!         surface(f64::INFINITY, None, Material::Air, false),
//!     ],
//!     entrance_pupil_diameter_mm: 10.0,
//!     field_angles_deg: vec![0.0],
//!     wavelengths_nm: vec![550.0],
//!     primary_wavelength_nm: 550.0,
//!     object: Object::Infinite,
//!     aim: Default::default(),
//! };
//! let lens = Lens::new(&spec).unwrap();
//! let fo = first_order(&lens, 550.0).unwrap();
//! assert!((fo.efl_mm - 100.0).abs() < 1e-9); // f = R/(n − 1) for a plano-convex lens
//! ```
#![deny(missing_docs)]

pub mod bundle;
pub mod error;
pub mod glass;
pub mod launch;
pub mod opd;
pub mod paraxial;
pub mod prescription;
pub mod sampling;
pub mod scale;
pub mod seidel;
pub mod spot;
pub mod trace;
pub mod trace_lanes;
pub mod wavefront_focus;

pub use error::{LensError, LensWarning};
