//! Scene inputs of the capture simulations: a scene image as full-well
//! fractions in `[0, 1]` (`--scene`), and a depth map of object distances in
//! metres, one per scene pixel (`--depth`, a 2D float `.npy`). Arrays are
//! `[row][column]`; the depth rule itself (`> 0`, `inf` = the sky) is the
//! core's [`aperture::imaging::depth::DepthMap`], applied by the caller.

use crate::error::IoError;
use crate::images::{read_channel, ColorMode};
use ndarray::Array2;
use std::path::Path;

/// Reads `--scene` as one channel (`mode`; `command` names the command in
/// the error for `per-channel`) and checks that every pixel lies in `[0, 1]`.
///
/// # Errors
/// As [`read_channel`]; [`IoError::Input`] (field `--scene`) naming the
/// first pixel outside `[0, 1]` (NaN included) and the fix.
pub fn read_unit_scene(
    path: &Path,
    mode: ColorMode,
    command: &str,
) -> Result<Array2<f64>, IoError> {
    let scene = read_channel(path, mode, command)?;
    if let Some(((i, j), v)) = scene
        .indexed_iter()
        .find(|(_, v)| !(0.0..=1.0).contains(*v))
    {
        return Err(IoError::input(
            "--scene",
            path.display(),
            format!(
                "--scene {}: pixel ({i}, {j}) = {v} is outside [0, 1]; scale the scene to [0, 1]",
                path.display()
            ),
        ));
    }
    Ok(scene)
}

/// Reads `--depth`: a 2D float64/float32 `.npy` of object distances in
/// metres, one per scene pixel (values are checked by the caller's depth rule).
///
/// # Errors
/// [`IoError::Input`] (field `--depth`) for a path that is not a file;
/// [`IoError::While`] saying what the file must hold, around the error of a
/// file that is not such an array.
pub fn read_depth_npy(path: &Path) -> Result<Array2<f64>, IoError> {
    if !path.is_file() {
        return Err(IoError::input(
            "--depth",
            path.display(),
            format!(
                "--depth {}: no such file; give the path of a .npy depth map (2D float, object distances in metres, one per scene pixel)",
                path.display()
            ),
        ));
    }
    crate::arrays::read_npy2(path).map_err(|e| {
        e.while_reading(format!(
            "--depth {}: give a 2D float64/float32 .npy array of object distances in metres, one per scene pixel (numpy: np.save(\"depth.npy\", z.astype(np.float64)))",
            path.display()
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arrays::write_npy2;

    #[test]
    fn scenes_must_lie_in_the_unit_interval() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("scene.npy");
        write_npy2(&p, &Array2::from_elem((2, 2), 0.5)).unwrap();
        let s = read_unit_scene(&p, ColorMode::Luminance, "multiaperture simulate").unwrap();
        assert_eq!(s[[1, 1]], 0.5);
        let mut a = Array2::from_elem((2, 2), 0.5);
        a[[1, 0]] = 1.5;
        write_npy2(&p, &a).unwrap();
        let e = read_unit_scene(&p, ColorMode::Luminance, "multiaperture simulate").unwrap_err();
        assert!(matches!(&e, IoError::Input { field, .. } if field == "--scene"));
        let m = e.to_string();
        assert!(
            m.ends_with(": pixel (1, 0) = 1.5 is outside [0, 1]; scale the scene to [0, 1]"),
            "{m}"
        );
        let m = read_unit_scene(&p, ColorMode::PerChannel, "multiaperture simulate")
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("not supported by `multiaperture simulate`"),
            "{m}"
        );
    }

    #[test]
    fn depth_maps_are_2d_npy_files() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("depth.npy");
        let m = read_depth_npy(&p).unwrap_err().to_string();
        assert!(
            m.starts_with("--depth ")
                && m.contains(": no such file; give the path of a .npy depth map"),
            "{m}"
        );
        std::fs::write(&p, b"not an array").unwrap();
        let m = read_depth_npy(&p).unwrap_err().to_string();
        assert!(
            m.contains("give a 2D float64/float32 .npy array") && m.contains(": cannot read "),
            "{m}"
        );
        write_npy2(&p, &Array2::from_elem((2, 3), f64::INFINITY)).unwrap();
        assert_eq!(read_depth_npy(&p).unwrap().dim(), (2, 3));
    }
}
