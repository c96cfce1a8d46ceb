//! Spectral cube files.
//!
//! - `.npy`: a float64 or float32 array `(rows, columns, bands)`, with a JSON
//!   sidecar `NAME.json` beside `NAME.npy` holding `{"bands_nm": [...]}`;
//!   without a sidecar the band centres come from `--bands-nm
//!   START:STOP:COUNT` (both ends included, see [`parse_bands_arg`]).
//!   [`write_cube_npy`] writes both files atomically.
//!
//! - multi-page TIFF (`.tif`/`.tiff`), ENVI (`.hdr`; its `wavelength` field
//!   gives the bands) and a folder of one PNG per band: see [`formats`].
//!   Without ENVI wavelengths the bands come from a sidecar `NAME.json`
//!   (`bands.json` inside a PNG folder) or `--bands-nm`.

use crate::arrays::write_npy3;
use crate::atomic::write_bytes;
use crate::error::IoError;
use aperture_cassi::Cube;
use ndarray::Array3;
use ndarray_npy::ReadNpyExt;
use std::path::{Path, PathBuf};

pub mod formats;

/// The sidecar path `NAME.json` of `NAME.npy`.
pub fn sidecar_path(npy: &Path) -> PathBuf {
    npy.with_extension("json")
}

fn read_err(path: &Path, reason: impl Into<String>) -> IoError {
    IoError::Read {
        path: path.display().to_string(),
        reason: reason.into(),
    }
}

/// Parses `START:STOP:COUNT` (nm, both ends included) into band centres.
///
/// # Errors
/// [`IoError::Read`] naming `--bands-nm` with the expected form.
pub fn parse_bands_arg(text: &str) -> Result<Vec<f64>, IoError> {
    let bad = |why: String| IoError::Read {
        path: "--bands-nm".into(),
        reason: format!("{text:?}: {why}; write START:STOP:COUNT in nm, e.g. 450:650:28"),
    };
    let parts: Vec<&str> = text.split(':').collect();
    if parts.len() != 3 {
        return Err(bad("expected three fields".into()));
    }
    let start: f64 = parts[0]
        .trim()
        .parse()
        .map_err(|_| bad("START is not a number".into()))?;
    let stop: f64 = parts[1]
        .trim()
        .parse()
        .map_err(|_| bad("STOP is not a number".into()))?;
    let count: usize = parts[2]
        .trim()
        .parse()
        .map_err(|_| bad("COUNT is not a whole number".into()))?;
    aperture_cassi::cube::linspace_bands(start, stop, count).map_err(|e| bad(e.to_string()))
}

/// Reads the sidecar's `bands_nm`.
fn read_sidecar(path: &Path) -> Result<Vec<f64>, IoError> {
    let text = std::fs::read_to_string(path).map_err(|e| read_err(path, e.to_string()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| read_err(path, format!("not JSON ({e})")))?;
    let list = v
        .get("bands_nm")
        .and_then(|b| b.as_array())
        .ok_or_else(|| read_err(path, "bands_nm: expected {\"bands_nm\": [450.0, ...]}"))?;
    list.iter()
        .enumerate()
        .map(|(k, x)| {
            x.as_f64()
                .ok_or_else(|| read_err(path, format!("bands_nm[{k}] = {x} is not a number")))
        })
        .collect()
}

fn read_npy3(path: &Path) -> Result<Array3<f64>, IoError> {
    let bytes = std::fs::read(path).map_err(|e| read_err(path, e.to_string()))?;
    if let Ok(a) = Array3::<f64>::read_npy(&bytes[..]) {
        return Ok(a);
    }
    Array3::<f32>::read_npy(&bytes[..])
        .map(|a| a.mapv(f64::from))
        .map_err(|e| {
            read_err(
                path,
                format!("not a 3D (rows, columns, bands) float64/float32 .npy array ({e})"),
            )
        })
}

/// Reads a cube; `bands_nm` (from `--bands-nm`) overrides a sidecar.
///
/// # Errors
/// [`IoError::Read`] for an unreadable file, a missing band list, a band
/// count that differs from the cube's, or a non-finite sample (named by
/// its index).
pub fn read_cube(path: &Path, bands_nm: Option<&[f64]>) -> Result<Cube, IoError> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase());
    let mut embedded = None;
    let data = match ext.as_deref() {
        Some("npy") => read_npy3(path)?,
        Some("tif") | Some("tiff") => formats::read_tiff_stack(path)?,
        Some("hdr") => {
            let (c, wl) = formats::read_envi(path)?;
            embedded = wl.filter(|w| !w.is_empty());
            c
        }
        _ if path.is_dir() => formats::read_png_folder(path)?,
        _ => {
            return Err(read_err(path, "unknown cube format: give a .npy (rows, columns, bands) cube with a NAME.json sidecar, a multi-page .tiff, an ENVI .hdr or a folder of PNGs"));
        }
    };
    let bands = match (bands_nm, embedded) {
        (Some(b), _) => b.to_vec(),
        (None, Some(w)) => w,
        (None, None) => {
            let side = if path.is_dir() {
                path.join("bands.json")
            } else {
                sidecar_path(path)
            };
            if !side.exists() {
                return Err(read_err(
                    path,
                    format!("bands_nm: no sidecar {} with {{\"bands_nm\": [...]}}; write one or pass --bands-nm START:STOP:COUNT", side.display()),
                ));
            }
            read_sidecar(&side)?
        }
    };
    Cube::new(data, bands).map_err(|e| read_err(path, e.to_string()))
}

/// Writes `NAME.npy` (float64 `(rows, columns, bands)`) and its sidecar
/// `NAME.json`, each atomically.
///
/// # Errors
/// [`IoError::Write`].
pub fn write_cube_npy(path: &Path, cube: &Cube) -> Result<(), IoError> {
    write_npy3(path, &cube.data)?;
    let json = serde_json::json!({ "bands_nm": cube.bands_nm });
    write_bytes(&sidecar_path(path), format!("{json}\n").as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_and_sidecar_round_trip_and_errors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.npy");
        let data = Array3::from_shape_fn((3, 4, 2), |(i, j, k)| (i + 2 * j + 5 * k) as f64);
        let cube = Cube::new(data.clone(), vec![500.0, 600.0]).unwrap();
        write_cube_npy(&p, &cube).unwrap();
        assert_eq!(read_cube(&p, None).unwrap(), cube);
        let over = read_cube(&p, Some(&[510.0, 520.0])).unwrap();
        assert_eq!(over.bands_nm, vec![510.0, 520.0]);
        let e = read_cube(&p, Some(&[510.0])).unwrap_err().to_string();
        assert!(e.contains("bands_nm"), "{e}");
        std::fs::remove_file(sidecar_path(&p)).unwrap();
        let e = read_cube(&p, None).unwrap_err().to_string();
        assert!(e.contains("--bands-nm"), "{e}");
        assert_eq!(parse_bands_arg("450:650:28").unwrap().len(), 28);
        assert!(parse_bands_arg("450:650").is_err());
        assert!(parse_bands_arg("650:450:3").is_err());
    }
}
