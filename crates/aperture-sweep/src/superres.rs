//! One superresolution point: the multiaperture design's capture of the
//! scene (the embedded 512² camera image centre-cropped, or the image of
//! `[options] scene`), its detector noise seeded by the point, then the
//! reconstruction with its scores against the truth on the fine grid.

use crate::error::SweepError;
use crate::spec::SuperresOptions;
use aperture::imaging::centre_crop;
use aperture_io::multiaperture::MultiapertureDesign;
use aperture_workflows::superres::{
    self, ForwardModel, LambdaRule, Register, Shifts, SuperresSpec,
};
use aperture_workflows::tombo::{design_for, scale_of};

/// The summary of `superres` at design `d` with noise seed `seed`.
///
/// # Errors
/// An unreadable scene, a scene smaller than `scene_size`, a design the
/// capture or the reconstruction refuses.
pub fn summary(
    o: &SuperresOptions,
    d: &MultiapertureDesign,
    seed: u64,
) -> Result<serde_json::Value, SweepError> {
    let img = match &o.scene {
        Some(p) => aperture_io::images::read_gray(p)?,
        None => aperture_io::images::embedded_camera()?,
    };
    let side = o.scene_size;
    if img.nrows() < side || img.ncols() < side {
        return Err(SweepError::spec(
            &d.name,
            "options.scene_size",
            side.to_string(),
            format!(
                "the scene is {}×{}: use at most {}",
                img.nrows(),
                img.ncols(),
                img.nrows().min(img.ncols())
            ),
        ));
    }
    let (scene, _) = centre_crop(&img, side, side);
    let r = scale_of(d)?;
    let (tombo, _) = design_for(d, (side / r, side / r), seed)?;
    let capture = aperture::superres::simulate(&tombo, &scene)
        .map_err(aperture_workflows::WorkflowError::from)?;
    let truth = aperture::superres::simulate::truth(&tombo, &scene)
        .map_err(aperture_workflows::WorkflowError::from)?;
    let shifts = if o.register {
        Shifts::Register(Register::Phase)
    } else {
        Shifts::Known(capture.shifts.clone())
    };
    let spec = SuperresSpec {
        frames: capture.frames,
        channels: None,
        scale: r,
        method: o.method,
        shifts,
        forward: ForwardModel {
            cutoff_cyc_per_lowres_px: tombo.cutoff_cyc_per_lowres_px,
            fill_factor: tombo.fill_factor,
        },
        sigma: None,
        lambda: None,
        lambda_rule: LambdaRule::GradientPrior,
        iterations: None,
        flat_field: None,
        truth: Some(truth),
    };
    let result = superres::run(&spec)?;
    serde_json::to_value(&result).map_err(|e| {
        SweepError::Scheduler(format!("internal: the summary does not serialise: {e}"))
    })
}
