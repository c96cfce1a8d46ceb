//! The TOMBO capture (Tanida et al., Appl. Opt. 40, 1806 (2001); Brady
//! §10.4): a lenslet array of `n × n` sub-imagers at magnification `M`,
//! each sampling the scene on a grid shifted by a sub-pixel amount. This
//! module turns a validated [`MultiapertureDesign`] into the simulation
//! design of the core ([`aperture::superres::TomboDesign`]) and captures
//! a scene with it ([`simulate`]: depth parallax in [`depth`]).

pub mod capture;
pub mod depth;

pub use capture::{
    fixed_pattern_seed, simulate, Capture, CaptureRunSummary, CaptureSummary, DepthSpec,
    FixedPatternSpec, FixedPatternSummary, FlatFieldFiles, FrameFormat, SceneCrop, SimulateSpec,
};
pub use depth::{depth_map, DepthSummary, LensletGeometry, Warning, PARALLAX_SPREAD_LIMIT_PX};

use crate::error::{WorkflowError, WorkflowResult};
use aperture::superres::TomboDesign;
use aperture_io::multiaperture::MultiapertureDesign;

/// The reconstruction scale `r = 1/M` of a lenslet array.
///
/// # Errors
/// [`WorkflowError::InvalidSpec`] when `1/M` is not an integer.
pub fn scale_of(d: &MultiapertureDesign) -> WorkflowResult<usize> {
    let m = d.system.magnification();
    let r = (1.0 / m).round();
    if (1.0 / m - r).abs() > 1e-9 * r || r < 1.0 {
        return Err(WorkflowError::invalid(
            format!("{}: multiaperture.magnification", d.name),
            m,
            "1/M must be an integer (the reconstruction scale: the fine grid is 1/M times the sub-image grid), e.g. 0.25 or 0.5",
        ));
    }
    Ok(r as usize)
}

/// The simulation design of a lenslet array for sub-images of `lowres`:
/// shifts on the 1/n grid, each sub-imager diffraction limited with cutoff
/// Δ cycles per pixel (the cutoff 1/(λN) times the pitch Δ·λN), the file's
/// fill factor and SNR; returns it with its scale.
///
/// # Errors
/// As [`scale_of`] and [`TomboDesign::validate`].
pub fn design_for(
    d: &MultiapertureDesign,
    lowres: (usize, usize),
    seed: u64,
) -> WorkflowResult<(TomboDesign, usize)> {
    let r = scale_of(d)?;
    let sys = &d.system;
    let design = TomboDesign {
        apertures_per_axis: sys.apertures_per_axis(),
        magnification: sys.magnification(),
        lowres,
        cutoff_cyc_per_lowres_px: Some(sys.pixel_pitch_lambda_fnum()),
        fill_factor: sys.fill_factor(),
        snr_db: Some(d.snr_db),
        seed,
    };
    design.validate()?;
    Ok((design, r))
}
