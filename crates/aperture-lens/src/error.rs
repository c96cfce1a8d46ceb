//! Errors and warnings of the lens crate.
//!
//! Every error names the quantity at fault (with the surface index, counted
//! from 1 in the order of the prescription), the value found and the fix.
//! Warnings are typed too, so callers can count and match them.

use thiserror::Error;

/// An error of the lens crate: the prescription or a request cannot be traced.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum LensError {
    /// A parameter is out of its accepted range.
    #[error("invalid {field} = {value}: {fix}")]
    InvalidInput {
        /// The parameter, as the design file names it.
        field: String,
        /// The value found, formatted.
        value: String,
        /// The accepted range, or how to fix it.
        fix: String,
    },
    /// A material name not in the built-in glass table.
    #[error(
        "unknown glass {name:?} at surface {surface}: use \"air\", `index = n`, or one of {known}"
    )]
    UnknownGlass {
        /// The name as written.
        name: String,
        /// Surface index (from 1).
        surface: usize,
        /// The known glass names, comma separated.
        known: String,
    },
    /// Not exactly one surface is the aperture stop.
    #[error("the prescription has {found} stop surfaces (at {surfaces:?}); mark exactly one surface with stop = true")]
    StopCount {
        /// How many surfaces are marked as stop.
        found: usize,
        /// Which surfaces (from 1).
        surfaces: Vec<usize>,
    },
    /// A negative thickness inside a glass.
    #[error("surface {surface}: thickness_mm = {thickness_mm} into {material} is negative; a glass must have a thickness >= 0")]
    NegativeThicknessInGlass {
        /// Surface index (from 1).
        surface: usize,
        /// The thickness found.
        thickness_mm: f64,
        /// The material that follows the surface.
        material: String,
    },
    /// The paraxial system has no focus (afocal) or a degenerate pupil.
    #[error("paraxial {what} is undefined: {fix}")]
    Paraxial {
        /// What could not be computed.
        what: String,
        /// Why, and what to change.
        fix: String,
    },
    /// No ray of a bundle reached the image.
    #[error(
        "no ray reached the image at field {field_deg} deg, wavelength {wavelength_nm} nm: \
         {missed} missed a surface (first at surface {first_surface}), {tir} were totally internally reflected, \
         {clipped} were clipped; reduce entrance_pupil_diameter_mm or the field angle"
    )]
    NoValidRays {
        /// Field angle in degrees.
        field_deg: f64,
        /// Wavelength in nm.
        wavelength_nm: f64,
        /// Rays that missed a surface.
        missed: usize,
        /// Rays totally internally reflected.
        tir: usize,
        /// Rays clipped by a semi-diameter.
        clipped: usize,
        /// First surface (from 1) at which a ray was lost.
        first_surface: usize,
    },
    /// The chief ray of a field, which the OPD and the image point are
    /// referred to, is lost.
    #[error(
        "the chief ray at field {field_deg} deg, wavelength {wavelength_nm} nm {how} surface \
         {surface} (surface {image} is the image plane); reduce the field angle or check that \
         surface's radius and semi-diameter"
    )]
    ChiefRayLost {
        /// Field angle in degrees.
        field_deg: f64,
        /// Wavelength in nm.
        wavelength_nm: f64,
        /// "missed", "was totally internally reflected at" or "was clipped by".
        how: &'static str,
        /// Surface (from 1) where it was lost.
        surface: usize,
        /// The image plane's index in the same count.
        image: usize,
    },
}

/// A problem that does not stop the analysis but must be reported.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum LensWarning {
    /// A wavelength outside the range of a glass's dispersion formula.
    WavelengthOutsideRange {
        /// The glass name.
        glass: &'static str,
        /// The wavelength used, nm.
        wavelength_nm: f64,
        /// The formula's range, nm.
        range_nm: (f64, f64),
    },
    /// The paraxial marginal plus chief ray height exceeds a surface's aperture.
    ApertureExceeded {
        /// Surface index (from 1).
        surface: usize,
        /// Paraxial |y| + |ȳ| at the surface, mm.
        height_mm: f64,
        /// The surface's semi-diameter (or |R| when none is given), mm.
        semi_diameter_mm: f64,
    },
    /// Some rays of a bundle were lost.
    RaysLost {
        /// Field angle in degrees.
        field_deg: f64,
        /// Wavelength in nm.
        wavelength_nm: f64,
        /// Rays that missed a surface.
        missed: usize,
        /// Rays totally internally reflected.
        tir: usize,
        /// Rays clipped by a semi-diameter.
        clipped: usize,
        /// First surface (from 1) at which a ray was lost.
        first_surface: usize,
        /// Rays traced in all.
        traced: usize,
    },
}

impl std::fmt::Display for LensWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LensWarning::WavelengthOutsideRange {
                glass,
                wavelength_nm,
                range_nm,
            } => write!(
                f,
                "wavelength {wavelength_nm} nm is outside the {:.0}–{:.0} nm range of the dispersion formula of {glass}; its index is extrapolated",
                range_nm.0, range_nm.1
            ),
            LensWarning::ApertureExceeded {
                surface,
                height_mm,
                semi_diameter_mm,
            } => write!(
                f,
                "surface {surface}: the paraxial beam reaches {height_mm:.4} mm, beyond its aperture {semi_diameter_mm:.4} mm; reduce entrance_pupil_diameter_mm or the field"
            ),
            LensWarning::RaysLost {
                field_deg,
                wavelength_nm,
                missed,
                tir,
                clipped,
                first_surface,
                traced,
            } => write!(
                f,
                "field {field_deg} deg, {wavelength_nm} nm: {} of {traced} rays lost ({missed} missed a surface, {tir} totally internally reflected, {clipped} clipped; first at surface {first_surface})",
                missed + tir + clipped
            ),
        }
    }
}

/// Result alias of the lens crate.
pub type Result<T> = std::result::Result<T, LensError>;
