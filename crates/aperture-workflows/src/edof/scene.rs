//! The study's scene when no image is given: a synthetic target drawn on
//! the study's pixel grid; the scene cut from an image (its centred square)
//! with the depth map cut as it was; and the check every scene passes.

use crate::{WorkflowError, WorkflowResult};
use aperture::imaging::centre_crop;
use aperture::imaging::depth::DepthMap;
use aperture::imaging::targets::{point_grid, siemens_star, slanted_edge, usaf_bars, PointShape};
use ndarray::Array2;
use serde::Serialize;

/// A synthetic target (`edof.target`, `--target`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "snake_case")
)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// A 32-spoke Siemens star of radius 0.45 of the side.
    #[default]
    SiemensStar,
    /// An edge slanted by 5°, from 0.2 to 0.8 of the full well.
    SlantedEdge,
    /// The USAF-1951 element whose bar width is four samples.
    Bars,
    /// A grid of single-pixel points every 16 samples.
    Points,
}

impl Target {
    /// Every target.
    pub const ALL: [Target; 4] = [
        Target::SiemensStar,
        Target::SlantedEdge,
        Target::Bars,
        Target::Points,
    ];

    /// The name in `edof.target`.
    pub fn as_str(self) -> &'static str {
        match self {
            Target::SiemensStar => "siemens_star",
            Target::SlantedEdge => "slanted_edge",
            Target::Bars => "bars",
            Target::Points => "points",
        }
    }

    /// The target on an `n × n` grid of pitch `sample_m`, clipped to
    /// `[0, 1]` (full-well fractions).
    ///
    /// # Errors
    /// The core's errors for a grid the target cannot be drawn on.
    pub fn render(self, n: usize, sample_m: f64) -> WorkflowResult<Array2<f64>> {
        let t = match self {
            Target::SiemensStar => {
                siemens_star(n, sample_m, 32, 0.45 * n as f64 * sample_m, 4)?.data
            }
            Target::SlantedEdge => slanted_edge(n, sample_m, 5.0, 0.2, 0.8)?.data,
            Target::Bars => {
                // the USAF element whose bar width is 4 samples
                let lp_per_mm = 1.0 / (8.0 * sample_m) * 1e-3;
                let g = (lp_per_mm.log2()).floor() as i32;
                let e = (((lp_per_mm.log2() - g as f64) * 6.0).floor() as u32 + 1).min(6);
                usaf_bars(g, e, sample_m, n)?.data
            }
            Target::Points => point_grid(n, sample_m, 16, PointShape::Pixel)?.data,
        };
        Ok(t.mapv(|v| v.clamp(0.0, 1.0)))
    }
}

impl std::str::FromStr for Target {
    type Err = WorkflowError;

    fn from_str(s: &str) -> WorkflowResult<Self> {
        Target::ALL
            .into_iter()
            .find(|t| t.as_str() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Target::ALL.iter().map(|t| t.as_str()).collect();
                WorkflowError::invalid(
                    "edof.target",
                    s,
                    format!("not a target; use one of {names:?}"),
                )
            })
    }
}

/// The study settings of a design (its `[edof]`, else the defaults) with
/// the command line's overrides: `scene` (`--scene`) replaces `edof.scene`;
/// `target` (`--target`) replaces `edof.target` and drops any scene.
pub fn study_settings(
    design: Option<&aperture_io::edof::EdofSettings>,
    scene: Option<&std::path::Path>,
    target: Option<Target>,
) -> aperture_io::edof::EdofSettings {
    let mut settings = design.cloned().unwrap_or_default();
    if let Some(p) = scene {
        settings.scene = Some(p.to_path_buf());
    }
    if let Some(t) = target {
        settings.scene = None;
        settings.target = t.as_str().into();
    }
    settings
}

/// Checks that a scene is finite and in `[0, 1]` (full-well fractions);
/// `what` names it in the error.
///
/// # Errors
/// [`WorkflowError::InvalidSpec`] naming the first bad pixel.
pub fn check_scene(a: &Array2<f64>, what: &str) -> WorkflowResult<()> {
    if let Some(((i, j), v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(WorkflowError::invalid(
            format!("scene {what} pixel ({i}, {j})"),
            v,
            "the scene must be finite",
        ));
    }
    if let Some(((i, j), v)) = a.indexed_iter().find(|(_, v)| !(0.0..=1.0).contains(*v)) {
        return Err(WorkflowError::invalid(
            format!("scene {what} pixel ({i}, {j})"),
            v,
            "outside [0, 1]; scale the scene to full-well fractions",
        ));
    }
    Ok(())
}

/// The study's scene cut from an image `img` (read from `file`): its
/// centred `side × side` square, `side` = `scene_size` (`edof.scene_size`)
/// or, by default, the image's shorter side; checked by [`check_scene`].
///
/// # Errors
/// [`WorkflowError::InvalidInput`] (field `edof.scene_size`) for a side
/// larger than the image, naming the largest side accepted; as
/// [`check_scene`].
pub fn crop_scene(
    img: &Array2<f64>,
    scene_size: Option<usize>,
    file: &str,
) -> WorkflowResult<Array2<f64>> {
    let (r, c) = img.dim();
    let side = scene_size.unwrap_or(r.min(c));
    if side > r || side > c {
        return Err(WorkflowError::InvalidInput {
            field: "edof.scene_size".into(),
            value: side.to_string(),
            message: format!(
                "edof.scene_size = {side} is larger than the scene {file} ({r}×{c}); use at most {}",
                r.min(c)
            ),
        });
    }
    let (crop, _) = centre_crop(img, side, side);
    check_scene(&crop, file)?;
    Ok(crop)
}

/// The depth map `z` of `--depth` (read from `file`; metres, one per pixel
/// of the scene image of shape `full`) cut as [`crop_scene`] cut the scene
/// to `scene` (rows, columns), as a [`DepthMap`] (`> 0`, `inf` = the sky).
///
/// # Errors
/// [`WorkflowError::InvalidInput`] (field `--depth`) for a map of another
/// shape than the scene image; [`WorkflowError::Core`] for a depth the rule
/// refuses.
pub fn crop_depth(
    z: &Array2<f64>,
    file: &str,
    full: (usize, usize),
    scene: (usize, usize),
) -> WorkflowResult<DepthMap> {
    if z.dim() != full {
        return Err(WorkflowError::InvalidInput {
            field: "--depth".into(),
            value: file.into(),
            message: format!(
                "--depth {file}: shape {:?} does not match the scene's {full:?}; give one depth (m) per scene pixel",
                z.dim()
            ),
        });
    }
    let (crop, _) = centre_crop(z, scene.0, scene.1);
    Ok(DepthMap::new("--depth", crop)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenes_are_cut_to_their_centred_square() {
        let img = Array2::from_shape_fn((4, 6), |(i, j)| (i * 6 + j) as f64 / 24.0);
        let s = crop_scene(&img, None, "s.png").unwrap();
        assert_eq!(s.dim(), (4, 4));
        assert_eq!(s[[0, 0]], img[[0, 1]]);
        assert_eq!(
            crop_scene(&img, Some(2), "s.png").unwrap()[[0, 0]],
            img[[1, 2]]
        );
        let e = crop_scene(&img, Some(5), "s.png").unwrap_err();
        assert_eq!(
            e.to_string(),
            "edof.scene_size = 5 is larger than the scene s.png (4×6); use at most 4"
        );
        let e = crop_scene(&img.mapv(|v| v + 2.0), None, "s.png").unwrap_err();
        assert!(e.to_string().contains("outside [0, 1]"), "{e}");
    }

    #[test]
    fn flags_override_the_design_settings() {
        let s = study_settings(None, Some(std::path::Path::new("a.png")), None);
        assert_eq!(s.scene.as_deref(), Some(std::path::Path::new("a.png")));
        let t = study_settings(Some(&s), None, Some(Target::Bars));
        assert_eq!((t.scene, t.target.as_str()), (None, "bars"));
        assert_eq!(
            study_settings(None, None, None).target,
            aperture_io::edof::EdofSettings::default().target
        );
    }

    #[test]
    fn depth_maps_are_cut_as_the_scene() {
        let z = Array2::from_shape_fn((4, 6), |(i, j)| 1.0 + (i * 6 + j) as f64);
        let d = crop_depth(&z, "z.npy", (4, 6), (2, 2)).unwrap();
        assert_eq!(d.dim(), (2, 2));
        let e = crop_depth(&z, "z.npy", (4, 4), (2, 2)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "--depth z.npy: shape (4, 6) does not match the scene's (4, 4); give one depth (m) per scene pixel"
        );
        assert!(crop_depth(&z.mapv(|v| -v), "z.npy", (4, 6), (2, 2)).is_err());
    }
}
