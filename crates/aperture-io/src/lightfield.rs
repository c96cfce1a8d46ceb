//! Light-field files. In: the frames of a camera array, a list of files or
//! a folder given alone (its `frame*.png/.tif/.tiff/.npy` files in name
//! order, the files `aperture multiaperture simulate` writes), each read as
//! one channel (colour → luminance) and checked to share one size. Out: a
//! stack of planes as one `(planes, rows, columns)` `.npy`, and a depth map
//! as a colour PNG with its colour bar.

use crate::error::IoError;
use crate::images::read_gray_or_npy;
use ndarray::{Array2, Array3};
use std::path::{Path, PathBuf};

const EXTENSIONS: [&str; 4] = [".png", ".tif", ".tiff", ".npy"];

/// The frame files: `args` as given, or the frames inside the one folder
/// given, sorted by name.
///
/// # Errors
/// [`IoError::Read`] for an unreadable folder, one without frames, or no
/// argument at all.
pub fn frame_paths(args: &[PathBuf]) -> Result<Vec<PathBuf>, IoError> {
    if args.is_empty() {
        return Err(IoError::Read {
            path: "FRAMES".into(),
            reason: "no frames given: pass the frame files in lens order, or one folder".into(),
        });
    }
    if !(args.len() == 1 && args[0].is_dir()) {
        return Ok(args.to_vec());
    }
    let dir = &args[0];
    let v = list_frames(dir).map_err(|e| IoError::Read {
        path: dir.display().to_string(),
        reason: e.to_string(),
    })?;
    if v.is_empty() {
        return Err(IoError::Read {
            path: dir.display().to_string(),
            reason: "no frame*.png/.tif/.tiff/.npy files in the folder".into(),
        });
    }
    Ok(v)
}

/// The `frame*.png/.tif/.tiff/.npy` files of `dir` (names compared without
/// case), sorted by name; empty when there is none. Shared by the light-field
/// and the superresolution readers, which word their errors differently.
pub(crate) fn list_frames(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().to_lowercase())
                .unwrap_or_default();
            name.starts_with("frame") && EXTENSIONS.iter().any(|e| name.ends_with(e))
        })
        .collect();
    v.sort();
    Ok(v)
}

/// Reads the frames (one channel each) and checks they share one size.
///
/// # Errors
/// [`IoError::Read`] for a file that cannot be read, or one whose size
/// differs from the first frame's (both files and sizes named).
pub fn read_frames(paths: &[PathBuf]) -> Result<Vec<Array2<f64>>, IoError> {
    let mut frames: Vec<Array2<f64>> = Vec::with_capacity(paths.len());
    for p in paths {
        let f = read_gray_or_npy(p)?;
        if let Some(first) = frames.first() {
            if f.dim() != first.dim() {
                return Err(IoError::Read {
                    path: p.display().to_string(),
                    reason: format!(
                        "frame is {}×{}, but {} is {}×{}: all frames must have one size",
                        f.nrows(),
                        f.ncols(),
                        paths[0].display(),
                        first.nrows(),
                        first.ncols()
                    ),
                });
            }
        }
        frames.push(f);
    }
    Ok(frames)
}

/// Writes planes of one shape as a `(planes, rows, columns)` float64 `.npy`,
/// atomically.
///
/// # Errors
/// [`IoError::Write`] for no planes, planes of different shapes, or a file
/// that cannot be written.
pub fn write_stack(path: &Path, planes: &[Array2<f64>]) -> Result<(), IoError> {
    let err = |reason: String| IoError::Write {
        path: path.display().to_string(),
        reason,
    };
    let Some(first) = planes.first() else {
        return Err(err("no planes to write".into()));
    };
    let (h, w) = first.dim();
    if planes.iter().any(|p| p.dim() != (h, w)) {
        return Err(err("planes of different shapes".into()));
    }
    let a = Array3::from_shape_fn((planes.len(), h, w), |(k, i, j)| planes[k][[i, j]]);
    crate::arrays::write_npy3(path, &a)
}

/// Anchors of the viridis colour map (van der Walt & Smith, matplotlib
/// 2015) at 0, ¼, ½, ¾ and 1, sRGB in [0, 1].
const VIRIDIS: [[f64; 3]; 5] = [
    [0.267, 0.005, 0.329],
    [0.230, 0.322, 0.546],
    [0.128, 0.567, 0.551],
    [0.369, 0.789, 0.383],
    [0.993, 0.906, 0.144],
];

fn colour(t: f64) -> [f64; 3] {
    let x = t.clamp(0.0, 1.0) * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    [
        a[0] + f * (b[0] - a[0]),
        a[1] + f * (b[1] - a[1]),
        a[2] + f * (b[2] - a[2]),
    ]
}

/// Width of the colour bar and of the gap before it (px).
const BAR_PX: usize = 12;
const GAP_PX: usize = 4;

/// Writes a depth map (m) as a 16-bit RGB PNG: viridis even in `1/z` from
/// `far_m` (dark) to `near_m` (bright), unknown (`+inf`) pixels black, and
/// a colour bar on the right, `near_m` at the top and `far_m` at the bottom
/// (a white gap between). Atomic.
///
/// # Errors
/// [`IoError::Write`] for an empty map, `near_m` not below `far_m` or not
/// positive, or a file that cannot be written.
pub fn write_depth_png(
    path: &Path,
    depth_m: &Array2<f64>,
    near_m: f64,
    far_m: f64,
) -> Result<(), IoError> {
    if depth_m.is_empty() || !(near_m > 0.0 && far_m > near_m) {
        return Err(IoError::Write {
            path: path.display().to_string(),
            reason: format!("a depth map needs pixels and 0 < near < far (got {near_m} … {far_m})"),
        });
    }
    let (h, w) = depth_m.dim();
    let (wn, wf) = (
        1.0 / near_m,
        if far_m.is_finite() { 1.0 / far_m } else { 0.0 },
    );
    let t_of = |z: f64| (1.0 / z - wf) / (wn - wf);
    let width = w + GAP_PX + BAR_PX;
    let mut rgb = [
        Array2::<f64>::ones((h, width)),
        Array2::ones((h, width)),
        Array2::ones((h, width)),
    ];
    for i in 0..h {
        for j in 0..width {
            let c = if j < w {
                let z = depth_m[[i, j]];
                if z.is_finite() && z > 0.0 {
                    colour(t_of(z))
                } else {
                    [0.0; 3]
                }
            } else if j >= w + GAP_PX {
                colour(1.0 - i as f64 / (h.max(2) - 1) as f64)
            } else {
                [1.0; 3]
            };
            for (ch, v) in rgb.iter_mut().zip(c) {
                ch[[i, j]] = v;
            }
        }
    }
    crate::images::write_png_rgb16(path, [&rgb[0], &rgb[1], &rgb[2]], 0.0, 1.0)?;
    Ok(())
}
