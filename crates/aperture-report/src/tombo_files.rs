//! The file set of `aperture multiaperture simulate`: the frames
//! (`frame_NN.tiff` or `.png`), `shifts.csv` (the true shifts, read back by
//! `aperture superres --shifts`), the truth on the reconstruction grid
//! (`truth.png`, `truth.tiff`) and, when asked, the flat field (`gain.npy`,
//! `offset.npy`, `(frames, rows, columns)`). Every file is written
//! atomically through aperture-io into a folder the caller has created.

use crate::error::ReportResult;
use aperture_io::images::{write_png, write_tiff_f32, IntDepth};
use aperture_io::lightfield::write_stack;
use aperture_io::superres::shifts_csv;
use aperture_workflows::tombo::{Capture, FrameFormat};
use std::path::Path;

/// Writes the frames, `shifts.csv`, the truth and (with `write_flat_field`
/// and a fixed pattern in the capture) the flat field into `out`, which
/// must exist. Returns the frame samples outside [0, 1] that the format
/// clamped: 0 for float TIFF, which stores them exactly.
///
/// # Errors
/// [`crate::ReportError::Io`] for a file that cannot be written.
pub fn write_capture(
    out: &Path,
    cap: &Capture,
    format: FrameFormat,
    write_flat_field: bool,
) -> ReportResult<usize> {
    let mut names = Vec::new();
    let mut clamped = 0usize;
    for (k, (f, _)) in cap.frames.iter().zip(&cap.shifts).enumerate() {
        let name = format!("frame_{k:02}.{}", format.extension());
        clamped += f.iter().filter(|v| !(0.0..=1.0).contains(*v)).count();
        let path = out.join(&name);
        match format {
            FrameFormat::Tiff32 => write_tiff_f32(&path, f)?,
            FrameFormat::Png16 => {
                write_png(&path, f, IntDepth::Sixteen, 0.0, 1.0)?;
            }
        }
        names.push(name);
    }
    let csv = shifts_csv(&names, &cap.shifts);
    aperture_io::atomic::write_bytes(&out.join("shifts.csv"), csv.as_bytes())?;
    write_png(
        &out.join("truth.png"),
        &cap.truth,
        IntDepth::Sixteen,
        0.0,
        1.0,
    )?;
    write_tiff_f32(&out.join("truth.tiff"), &cap.truth)?;
    if let (Some(p), true) = (&cap.fixed_pattern, write_flat_field) {
        write_stack(&out.join("gain.npy"), &p.gain)?;
        write_stack(&out.join("offset.npy"), &p.offset)?;
    }
    Ok(match format {
        FrameFormat::Tiff32 => 0,
        FrameFormat::Png16 => clamped,
    })
}
