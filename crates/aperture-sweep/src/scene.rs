//! The scene of an EDOF study, as the design's `[edof]` section names it:
//! an image file centre-cropped to `scene_size`, or a generated target
//! rendered at the study's sample spacing.

use crate::error::SweepError;
use aperture::imaging::centre_crop;
use aperture_io::design::Design;
use aperture_workflows::edof::{check_scene, study_pixels, Target};
use ndarray::Array2;

/// The scene of `design`'s EDOF study.
///
/// # Errors
/// An unreadable image, a `scene_size` larger than the image, an unknown
/// target.
pub fn edof_scene(design: &Design) -> Result<Array2<f64>, SweepError> {
    let sys = &design.system;
    let sample_m = sys.spectrum.reference_m * sys.f_number / study_pixels(sys)?.0;
    let settings = design.edof.clone().unwrap_or_default();
    if let Some(path) = &settings.scene {
        let img = aperture_io::images::read_gray(path)?;
        let (r, c) = img.dim();
        let side = settings.scene_size.unwrap_or(r.min(c));
        if side > r || side > c {
            return Err(SweepError::spec(
                &design.name,
                "edof.scene_size",
                format!("{side}, larger than the scene {} ({r}×{c})", path.display()),
                format!("use at most {}", r.min(c)),
            ));
        }
        let (crop, _) = centre_crop(&img, side, side);
        check_scene(&crop, &path.display().to_string())?;
        return Ok(crop);
    }
    let target: Target = settings.target.parse()?;
    Ok(target.render(settings.scene_size.unwrap_or(256), sample_m)?)
}
