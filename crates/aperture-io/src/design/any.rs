//! A design file of any kind, told apart by its sections: a text with a
//! `[multiaperture]` section is a lenslet-array design, any other an
//! imaging design. Both are parsed and validated as `aperture validate`
//! does, the imaging design including its pupil phase sampling at focus.

use super::Design;
use crate::error::IoError;
use crate::multiaperture::MultiapertureDesign;
use std::path::Path;

/// A validated design of either kind.
#[derive(Debug, Clone)]
pub enum AnyDesign {
    /// `[optics]` + `[pupil]`: one lens.
    Imaging(Box<Design>),
    /// `[multiaperture]`: a lenslet array.
    Multiaperture(Box<MultiapertureDesign>),
}

impl AnyDesign {
    /// The design's name.
    pub fn name(&self) -> &str {
        match self {
            AnyDesign::Imaging(d) => &d.name,
            AnyDesign::Multiaperture(d) => &d.name,
        }
    }

    /// `"imaging"` or `"multiaperture"`.
    pub fn kind(&self) -> &'static str {
        match self {
            AnyDesign::Imaging(_) => "imaging",
            AnyDesign::Multiaperture(_) => "multiaperture",
        }
    }
}

/// True when `text` has a `[multiaperture]` section.
pub fn is_multiaperture(text: &str) -> bool {
    text.lines().any(|l| l.trim() == "[multiaperture]")
}

/// Parses and validates `text` (files it names are relative to `base`);
/// `label` names the source in errors, `default_name` is the design's name
/// when the file sets none.
///
/// # Errors
/// [`IoError::Design`] listing every problem, the phase-sampling check
/// among them.
pub fn parse_any(
    text: &str,
    base: &Path,
    label: &str,
    default_name: &str,
) -> Result<AnyDesign, IoError> {
    let design_error = |problems| IoError::Design {
        path: label.to_string(),
        problems,
    };
    if is_multiaperture(text) {
        let d = crate::multiaperture::parse(text, default_name).map_err(design_error)?;
        return Ok(AnyDesign::Multiaperture(Box::new(d)));
    }
    let d = super::parse(text, base, default_name).map_err(design_error)?;
    aperture::psf::check_system_sampling(&d.system, 0.0).map_err(|e| {
        design_error(vec![crate::error::Diagnostic::invalid(
            "sampling",
            None,
            e.to_string(),
        )])
    })?;
    Ok(AnyDesign::Imaging(Box::new(d)))
}
