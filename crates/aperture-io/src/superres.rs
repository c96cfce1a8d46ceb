//! Superresolution inputs: the frame files (a list, or the `frame*` files of
//! one folder), the frames themselves (one channel each, one size), the
//! shift table `shifts.csv`, the flat-field maps and the truth, plus the
//! `summary.json` that `multiaperture simulate` leaves beside its frames.
//!
//! Conventions are those of [`aperture::superres`]: shifts in low-resolution
//! pixels, `dx_px` along +x (columns), `dy_px` along +y (rows), frame 0 the
//! reference; arrays `[row][column]`. Every error names the flag (or
//! `FRAMES`), the value and the fix, in the words the command line has
//! always printed.

use crate::error::IoError;
use crate::images::{read_channel, ColorMode};
use aperture::superres::{FixedPattern, Shift};
use ndarray::Array2;
use std::path::{Path, PathBuf};

/// The frame files: `args` as given, or the `frame*.png/.tif/.tiff/.npy`
/// files of the one folder given, sorted by name.
///
/// # Errors
/// [`IoError::Input`] (field `FRAMES`) for a folder that cannot be listed or
/// holds no frame file.
pub fn frame_paths(args: &[PathBuf]) -> Result<Vec<PathBuf>, IoError> {
    let [dir] = args else {
        return Ok(args.to_vec());
    };
    if !dir.is_dir() {
        return Ok(args.to_vec());
    }
    let shown = dir.display();
    let v = crate::lightfield::list_frames(dir)
        .map_err(|e| IoError::input("FRAMES", &shown, format!("cannot list {shown}: {e}")))?;
    if v.is_empty() {
        return Err(IoError::input(
            "FRAMES",
            &shown,
            format!("{shown}: no frame*.png/.tif/.tiff/.npy files in the folder"),
        ));
    }
    Ok(v)
}

/// Reads the frames as one channel each (`mode`: luminance or one channel)
/// and checks that they share the first frame's size.
///
/// # Errors
/// As [`read_channel`] for a file that cannot be read; [`IoError::Input`]
/// (field `FRAMES`) naming both files and sizes when the sizes differ.
pub fn read_frames(paths: &[PathBuf], mode: ColorMode) -> Result<Vec<Array2<f64>>, IoError> {
    let frames = paths
        .iter()
        .map(|p| read_channel(p, mode, "superres"))
        .collect::<Result<Vec<_>, _>>()?;
    let (Some(first), Some(first_path)) = (frames.first(), paths.first()) else {
        return Ok(frames);
    };
    let dim = first.dim();
    if let Some((p, f)) = paths.iter().zip(&frames).find(|(_, f)| f.dim() != dim) {
        return Err(IoError::input(
            "FRAMES",
            p.display(),
            format!(
                "frame {} is {}×{}, but {} is {}×{}: all frames must have one size",
                p.display(),
                f.nrows(),
                f.ncols(),
                first_path.display(),
                dim.0,
                dim.1
            ),
        ));
    }
    Ok(frames)
}

/// Reads `--shifts`: a CSV with a header row naming the columns `dx_px` and
/// `dy_px` (low-resolution pixels; other columns ignored), one row per frame
/// in frame order. See [`parse_shifts`].
///
/// # Errors
/// [`IoError::Input`] (field `--shifts`) for an unreadable file, and as
/// [`parse_shifts`].
pub fn read_shifts(path: &Path, frames: usize) -> Result<Vec<Shift>, IoError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        IoError::input(
            "--shifts",
            path.display(),
            format!("cannot read the shift file {}: {e}", path.display()),
        )
    })?;
    parse_shifts(&text, &path.display().to_string(), frames)
}

/// The shifts of a `shifts.csv` text (`file` names it in messages): the
/// header's `dx_px` and `dy_px` columns (names trimmed, case ignored), blank
/// lines skipped, rows counted from 2 (the header is row 1).
///
/// # Errors
/// [`IoError::Input`] (field `--shifts`) for a header without both columns,
/// a cell that is not a number or not finite, or a row count other than
/// `frames`.
pub fn parse_shifts(text: &str, file: &str, frames: usize) -> Result<Vec<Shift>, IoError> {
    let bad = |message: String| IoError::input("--shifts", file, message);
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(|h| h.trim().to_lowercase())
        .collect();
    let col = |name: &str| header.iter().position(|h| h == name);
    let (Some(ix), Some(iy)) = (col("dx_px"), col("dy_px")) else {
        return Err(bad(format!(
            "--shifts {file}: the header must name the columns dx_px and dy_px (as in the shifts.csv of `multiaperture simulate`)"
        )));
    };
    let mut out = Vec::new();
    for (k, l) in lines.enumerate() {
        let row = k + 2;
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        let get = |i: usize| -> Result<f64, IoError> {
            let Some(v) = cells.get(i).and_then(|c| c.parse::<f64>().ok()) else {
                return Err(bad(format!(
                    "--shifts {file}: row {row} has no number in column {}",
                    header[i]
                )));
            };
            if !v.is_finite() {
                return Err(bad(format!(
                    "--shifts {file}: row {row}: {v} is not finite"
                )));
            }
            Ok(v)
        };
        out.push(Shift::new(get(ix)?, get(iy)?));
    }
    if out.len() != frames {
        return Err(bad(format!(
            "--shifts {file}: {} shifts for {frames} frames; give one row per frame, in the frames' order",
            out.len()
        )));
    }
    Ok(out)
}

/// The text of `shifts.csv` as `multiaperture simulate` writes it beside
/// its frames: the header `frame,file,dx_px,dy_px`, then one row per frame
/// (its index, its file name, its shift with 9 decimals), for as many
/// frames as there are both names and shifts. [`parse_shifts`] reads it back.
pub fn shifts_csv(files: &[String], shifts: &[Shift]) -> String {
    let mut csv = String::from("frame,file,dx_px,dy_px\n");
    for (k, (name, sh)) in files.iter().zip(shifts).enumerate() {
        csv.push_str(&format!("{k},{name},{:.9},{:.9}\n", sh.dx_px, sh.dy_px));
    }
    csv
}

/// Reads `--flat-field GAIN.npy,OFFSET.npy` for `frames` frames of `dim`
/// (rows, columns): each file a `(frames, rows, columns)` stack (as
/// `multiaperture simulate --write-flat-field` writes) or one `(rows,
/// columns)` map repeated for every frame. Gains are factors (1 = nominal),
/// offsets in the frames' units; a frame is corrected as (frame − offset)/gain.
///
/// # Errors
/// [`IoError::Input`] (field `--flat-field`) for anything but two
/// comma-separated files, a plane count or size that does not fit the
/// frames, a non-finite sample, or a gain ≤ 0; [`IoError::While`] around
/// the error of a file that cannot be read.
pub fn read_flat_field(
    spec: &str,
    frames: usize,
    dim: (usize, usize),
) -> Result<FixedPattern, IoError> {
    let parts: Vec<&str> = spec.split(',').map(str::trim).collect();
    let [gain_path, offset_path] = parts[..] else {
        return Err(IoError::input(
            "--flat-field",
            spec,
            format!("--flat-field {spec}: give GAIN.npy,OFFSET.npy (two files, comma-separated)"),
        ));
    };
    let load = |what: &str, path: &str| -> Result<Vec<Array2<f64>>, IoError> {
        let planes = crate::arrays::read_npy_planes(Path::new(path))
            .map_err(|e| e.while_reading(format!("--flat-field: the {what} map")))?;
        flat_maps(what, path, planes, frames, dim)
    };
    let gain = load("gain", gain_path)?;
    if let Some(v) = gain.iter().flatten().find(|v| **v <= 0.0) {
        return Err(IoError::input(
            "--flat-field",
            gain_path,
            format!("--flat-field: the gain map {gain_path} holds {v}; gains must be positive (1 = nominal)"),
        ));
    }
    let offset = load("offset", offset_path)?;
    Ok(FixedPattern { gain, offset })
}

/// The planes of one flat-field map (`what` = gain or offset, read from
/// `path`) as one per frame: a single plane is repeated; each must be `dim`
/// and finite.
fn flat_maps(
    what: &str,
    path: &str,
    planes: Vec<Array2<f64>>,
    frames: usize,
    dim: (usize, usize),
) -> Result<Vec<Array2<f64>>, IoError> {
    let bad = |message: String| IoError::input("--flat-field", path, message);
    let planes = match planes.as_slice() {
        [one] => vec![one.clone(); frames],
        p if p.len() == frames => planes,
        p => {
            return Err(bad(format!(
                "--flat-field: the {what} map {path} has {} planes for {frames} frames; give one per frame, or one (rows, columns) map for all",
                p.len()
            )))
        }
    };
    if let Some(p) = planes.iter().find(|p| p.dim() != dim) {
        return Err(bad(format!(
            "--flat-field: the {what} map {path} is {}×{}, the frames {}×{}",
            p.nrows(),
            p.ncols(),
            dim.0,
            dim.1
        )));
    }
    if let Some(v) = planes.iter().flatten().find(|v| !v.is_finite()) {
        return Err(bad(format!(
            "--flat-field: the {what} map {path} holds {v}; maps must be finite"
        )));
    }
    Ok(planes)
}

/// The text of `FOLDER/summary.json` (with its path) when the frames were
/// given as one folder that holds one, as `multiaperture simulate` writes
/// it (its forward model is parsed by the workflows); `None` otherwise.
///
/// # Errors
/// [`IoError::Read`] for a summary that exists but cannot be read.
pub fn recorded_summary(args: &[PathBuf]) -> Result<Option<(PathBuf, String)>, IoError> {
    let [dir] = args else {
        return Ok(None);
    };
    let p = dir.join("summary.json");
    if !dir.is_dir() || !p.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&p).map_err(|e| IoError::Read {
        path: p.display().to_string(),
        reason: e.to_string(),
    })?;
    Ok(Some((p, text)))
}

/// Reads `--truth`, the high-resolution image the reconstruction is scored
/// against, as one channel (`mode`), and checks it is `scale` times the
/// frames' size `lowres` (rows, columns).
///
/// # Errors
/// As [`read_channel`]; [`IoError::Input`] (field `--truth`) naming both
/// sizes and the scale when it does not fit.
pub fn read_truth(
    path: &Path,
    mode: ColorMode,
    lowres: (usize, usize),
    scale: usize,
) -> Result<Array2<f64>, IoError> {
    let t = read_channel(path, mode, "superres")?;
    let want = (lowres.0 * scale, lowres.1 * scale);
    if t.dim() != want {
        return Err(IoError::input(
            "--truth",
            path.display(),
            format!(
                "--truth {}: {}×{} but the reconstruction is {}×{} (scale {scale} × {}×{})",
                path.display(),
                t.nrows(),
                t.ncols(),
                want.0,
                want.1,
                lowres.0,
                lowres.1
            ),
        ));
    }
    Ok(t)
}

/// Writes a reconstruction into the existing folder `out`: `superres.png`
/// (16-bit over [0, 1]) and `superres.tiff` (float32) of `image`; with the
/// `channels` of a per-channel run, `superres_{r,g,b}.tiff` (`c` past the
/// third) and, for three channels, the RGB preview `superres_rgb.png`.
/// Each file is written atomically.
///
/// # Errors
/// [`IoError::Write`] for a file that cannot be written.
pub fn write_reconstruction(
    out: &Path,
    image: &Array2<f64>,
    channels: Option<&[Array2<f64>]>,
) -> Result<(), IoError> {
    use crate::images::{write_png, write_png_rgb16, write_tiff_f32, IntDepth};
    write_png(
        &out.join("superres.png"),
        image,
        IntDepth::Sixteen,
        0.0,
        1.0,
    )?;
    write_tiff_f32(&out.join("superres.tiff"), image)?;
    let Some(ch) = channels else {
        return Ok(());
    };
    for (c, img) in ch.iter().enumerate() {
        let tag = ["r", "g", "b"].get(c).copied().unwrap_or("c");
        write_tiff_f32(&out.join(format!("superres_{tag}.tiff")), img)?;
    }
    if let [r, g, b] = ch {
        write_png_rgb16(&out.join("superres_rgb.png"), [r, g, b], 0.0, 1.0)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arrays::{write_npy2, write_npy3};
    use ndarray::Array3;

    fn message(e: IoError) -> String {
        e.to_string()
    }

    #[test]
    fn shifts_are_read_by_column_name_in_frame_order() {
        let csv = "frame,file,DX_PX , dy_px\n0,a.tiff,0.0,0.0\n\n1,b.tiff,0.5,-0.25\n";
        let s = parse_shifts(csv, "s.csv", 2).unwrap();
        assert_eq!((s[1].dx_px, s[1].dy_px), (0.5, -0.25));
        assert_eq!((s[0].dx_px, s[0].dy_px), (0.0, 0.0));
    }

    #[test]
    fn written_shifts_read_back() {
        let shifts = [Shift::new(0.0, 0.0), Shift::new(0.25, -1.5)];
        let names = ["frame_00.tiff".to_string(), "frame_01.tiff".to_string()];
        let csv = shifts_csv(&names, &shifts);
        assert_eq!(
            csv,
            "frame,file,dx_px,dy_px\n0,frame_00.tiff,0.000000000,0.000000000\n1,frame_01.tiff,0.250000000,-1.500000000\n"
        );
        let back = parse_shifts(&csv, "shifts.csv", 2).unwrap();
        assert_eq!((back[1].dx_px, back[1].dy_px), (0.25, -1.5));
    }

    #[test]
    fn bad_shift_tables_name_the_flag_the_file_and_the_row() {
        let cases = [
            (
                "dx,dy\n0,0\n",
                1,
                "the header must name the columns dx_px and dy_px",
            ),
            ("", 1, "the header must name"),
            (
                "dx_px,dy_px\n0,x\n",
                1,
                "row 2 has no number in column dy_px",
            ),
            ("dx_px,dy_px\n0\n", 1, "row 2 has no number in column dy_px"),
            ("dx_px,dy_px\n0,0\ninf,0\n", 2, "row 3: inf is not finite"),
            ("dx_px,dy_px\n0,0\n", 3, "1 shifts for 3 frames"),
        ];
        for (text, frames, want) in cases {
            let e = parse_shifts(text, "s.csv", frames).unwrap_err();
            assert!(
                matches!(&e, IoError::Input { field, value, .. } if field == "--shifts" && value == "s.csv")
            );
            let m = message(e);
            assert!(
                m.starts_with("--shifts s.csv: ") && m.contains(want),
                "{text:?}: {m}"
            );
        }
    }

    #[test]
    fn a_missing_shift_file_is_named() {
        let e = read_shifts(Path::new("/no/such/shifts.csv"), 2).unwrap_err();
        assert!(message(e).starts_with("cannot read the shift file /no/such/shifts.csv: "));
    }

    #[test]
    fn flat_field_maps_repeat_one_plane_and_refuse_bad_ones() {
        let dir = tempfile::tempdir().unwrap();
        let gain = dir.path().join("gain.npy");
        let offset = dir.path().join("offset.npy");
        write_npy2(&gain, &Array2::from_elem((2, 3), 1.5)).unwrap();
        write_npy3(&offset, &Array3::from_elem((2, 2, 3), 0.1)).unwrap();
        let spec = format!("{}, {}", gain.display(), offset.display());
        let f = read_flat_field(&spec, 2, (2, 3)).unwrap();
        assert_eq!((f.gain.len(), f.offset.len()), (2, 2));
        assert_eq!((f.gain[1][[1, 2]], f.offset[0][[0, 0]]), (1.5, 0.1));

        let m = message(read_flat_field(&spec, 3, (2, 3)).unwrap_err());
        assert!(
            m.contains("the offset map") && m.contains("has 2 planes for 3 frames"),
            "{m}"
        );
        let m = message(read_flat_field(&spec, 2, (3, 3)).unwrap_err());
        assert!(
            m.contains("the gain map") && m.contains("is 2×3, the frames 3×3"),
            "{m}"
        );
        let m = message(read_flat_field("one.npy", 2, (2, 3)).unwrap_err());
        assert_eq!(
            m,
            "--flat-field one.npy: give GAIN.npy,OFFSET.npy (two files, comma-separated)"
        );

        write_npy2(&gain, &Array2::from_elem((2, 3), 0.0)).unwrap();
        let m = message(read_flat_field(&spec, 2, (2, 3)).unwrap_err());
        assert!(m.contains("holds 0; gains must be positive"), "{m}");
        write_npy2(&gain, &Array2::from_elem((2, 3), f64::NAN)).unwrap();
        let m = message(read_flat_field(&spec, 2, (2, 3)).unwrap_err());
        assert!(m.contains("holds NaN; maps must be finite"), "{m}");

        let m = message(read_flat_field("/no/g.npy,/no/o.npy", 2, (2, 3)).unwrap_err());
        assert!(
            m.starts_with("--flat-field: the gain map: cannot read /no/g.npy"),
            "{m}"
        );
    }

    #[test]
    fn a_folder_gives_its_frames_in_name_order() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["frame_01.npy", "frame_00.npy", "notes.txt", "summary.json"] {
            std::fs::write(dir.path().join(name), b"").unwrap();
        }
        let args = vec![dir.path().to_path_buf()];
        let p = frame_paths(&args).unwrap();
        let names: Vec<_> = p
            .iter()
            .map(|p| p.file_name().unwrap().to_owned())
            .collect();
        assert_eq!(names, ["frame_00.npy", "frame_01.npy"]);
        assert!(recorded_summary(&args).unwrap().is_some());

        let empty = tempfile::tempdir().unwrap();
        let m = message(frame_paths(&[empty.path().to_path_buf()]).unwrap_err());
        assert!(
            m.ends_with(": no frame*.png/.tif/.tiff/.npy files in the folder"),
            "{m}"
        );
        assert!(recorded_summary(&[empty.path().to_path_buf()])
            .unwrap()
            .is_none());
        let files = vec![PathBuf::from("a.png"), PathBuf::from("b.png")];
        assert_eq!(frame_paths(&files).unwrap(), files);
    }

    #[test]
    fn frames_and_truth_must_fit() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (
            dir.path().join("frame_0.npy"),
            dir.path().join("frame_1.npy"),
        );
        write_npy2(&a, &Array2::zeros((2, 3))).unwrap();
        write_npy2(&b, &Array2::zeros((3, 3))).unwrap();
        let m = message(read_frames(&[a.clone(), b.clone()], ColorMode::Luminance).unwrap_err());
        assert!(
            m.contains("is 3×3, but") && m.ends_with("is 2×3: all frames must have one size"),
            "{m}"
        );
        assert_eq!(
            read_frames(std::slice::from_ref(&a), ColorMode::Luminance)
                .unwrap()
                .len(),
            1
        );
        let m = message(read_frames(std::slice::from_ref(&a), ColorMode::PerChannel).unwrap_err());
        assert!(
            m.starts_with("--color per-channel is not supported by `superres`"),
            "{m}"
        );

        let truth = read_truth(&b, ColorMode::Luminance, (1, 1), 3).unwrap();
        assert_eq!(truth.dim(), (3, 3));
        let m = message(read_truth(&b, ColorMode::Luminance, (2, 3), 2).unwrap_err());
        assert!(
            m.ends_with("3×3 but the reconstruction is 4×6 (scale 2 × 2×3)"),
            "{m}"
        );
    }
}
