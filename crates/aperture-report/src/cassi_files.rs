//! The file sets of `aperture cassi simulate`, `reconstruct` and `compare`:
//! typed results in; the previews (`truth_rgb.png`, `rgb.png`, the labelled
//! `bands.png`, `spectra.svg`, `regime.svg`), the CSV and the summaries are
//! all built first (`…Files::new`), then every file is written atomically
//! into the output folder (`write`), so bad input writes nothing.

use crate::band_strip::band_strip;
use crate::error::{ReportError, ReportResult};
use crate::spectral_plots::{regime_map_svg, spectra_svg, Spectrum};
use aperture_cassi::colour::render_srgb_with_peak;
use aperture_cassi::{Cube, Planes};
use aperture_io::atomic::write_bytes;
use aperture_io::cube::{write_cube, CubeFormat};
use aperture_workflows::cassi::compare::CompareResult;
use aperture_workflows::cassi::{Reconstruction, Simulation};
use ndarray::{Array2, Array3};
use std::path::Path;

/// Tiles of `bands.png` at most.
pub const STRIP_TILES: usize = 8;

fn json(key: &str, v: impl serde::Serialize) -> ReportResult<serde_json::Value> {
    serde_json::to_value(v).map_err(|e| ReportError::Json {
        key: key.into(),
        reason: e.to_string(),
    })
}

/// Creates the output folder.
///
/// # Errors
/// [`ReportError::Io`] naming the folder.
pub fn ensure_dir(dir: &Path) -> ReportResult<()> {
    std::fs::create_dir_all(dir).map_err(|e| {
        ReportError::Io(aperture_io::IoError::Write {
            path: dir.display().to_string(),
            reason: format!("cannot create the output folder ({e})"),
        })
    })
}

fn write_json(path: &Path, v: &serde_json::Value) -> ReportResult<()> {
    let text = serde_json::to_string_pretty(v).map_err(|e| ReportError::Json {
        key: path.display().to_string(),
        reason: e.to_string(),
    })?;
    Ok(write_bytes(path, (text + "\n").as_bytes())?)
}

/// The sRGB preview of a cube as three channels in [0, 1], normalised by
/// `peak` (default: the cube's own maximum).
fn rgb_channels(cube: &Cube, peak: Option<f64>) -> [Array2<f64>; 3] {
    let rgb = render_srgb_with_peak(cube, peak.unwrap_or_else(|| cube.max()));
    let chan = |c: usize| rgb.index_axis(ndarray::Axis(2), c).to_owned();
    [chan(0), chan(1), chan(2)]
}

fn write_rgb(path: &Path, rgb: &[Array2<f64>; 3]) -> ReportResult<()> {
    aperture_io::images::write_png_rgb16(path, [&rgb[0], &rgb[1], &rgb[2]], 0.0, 1.0)?;
    Ok(())
}

/// A 2-D `.npy` for one plane, `(planes, rows, columns)` otherwise.
fn write_planes(path: &Path, p: &Planes) -> ReportResult<()> {
    if p.planes == 1 {
        aperture_io::arrays::write_npy2(path, &p.plane_array(0))?;
    } else {
        let stack = Array3::from_shape_vec((p.planes, p.rows, p.cols), p.data.clone())
            .expect("planes fit their shape");
        aperture_io::arrays::write_npy3(path, &stack)?;
    }
    Ok(())
}

/// What `cassi simulate` writes: `measurement.npy` and `.tiff` (shot 0,
/// float32), `mask.npy`, `truth` in the chosen formats, `truth_rgb.png`,
/// `design.toml` (the design as given) and `summary.json`.
#[derive(Debug)]
pub struct SimulationFiles<'a> {
    sim: &'a Simulation,
    cube: &'a Cube,
    design_text: &'a str,
    masks: Planes,
    rgb: [Array2<f64>; 3],
    /// `summary.json`.
    pub summary: serde_json::Value,
}

impl<'a> SimulationFiles<'a> {
    /// Builds everything but the files.
    ///
    /// # Errors
    /// Masks of unequal shapes, a summary that does not serialise.
    pub fn new(sim: &'a Simulation, cube: &'a Cube, design_text: &'a str) -> ReportResult<Self> {
        Ok(Self {
            sim,
            cube,
            design_text,
            masks: Planes::from_arrays("mask", &sim.masks)?,
            rgb: rgb_channels(cube, None),
            summary: json("summary", &sim.summary)?,
        })
    }

    /// Writes the files into `out` (created if needed); returns the names of
    /// the truth cube's files.
    ///
    /// # Errors
    /// [`ReportError::Io`] naming the file that could not be written.
    pub fn write(&self, out: &Path, formats: &[CubeFormat]) -> ReportResult<Vec<String>> {
        ensure_dir(out)?;
        write_planes(&out.join("measurement.npy"), &self.sim.measurement)?;
        aperture_io::images::write_tiff_f32(
            &out.join("measurement.tiff"),
            &self.sim.measurement.plane_array(0),
        )?;
        write_planes(&out.join("mask.npy"), &self.masks)?;
        let truth = write_cube(out, "truth", self.cube, formats)?;
        write_rgb(&out.join("truth_rgb.png"), &self.rgb)?;
        write_bytes(&out.join("design.toml"), self.design_text.as_bytes())?;
        write_json(&out.join("summary.json"), &self.summary)?;
        Ok(truth)
    }
}

/// Reconstructed (and true) spectra at four pixels around the centre.
///
/// # Errors
/// As [`spectra_svg`].
pub fn spectra_plot(cube: &Cube, truth: Option<&Cube>) -> ReportResult<String> {
    let (r, c, _) = cube.dim();
    let mut curves = Vec::new();
    for (i, j) in [
        (3 * r / 8, 3 * c / 8),
        (3 * r / 8, 5 * c / 8),
        (5 * r / 8, 3 * c / 8),
        (5 * r / 8, 5 * c / 8),
    ] {
        curves.push(Spectrum {
            label: format!("({i}, {j}) reconstructed"),
            values: cube.spectrum(i, j),
            dashed: false,
        });
        if let Some(t) = truth {
            curves.push(Spectrum {
                label: format!("({i}, {j}) true"),
                values: t.spectrum(i, j),
                dashed: true,
            });
        }
    }
    spectra_svg("spectra at four pixels", &cube.bands_nm, &curves)
}

/// What `cassi reconstruct` writes: `cube` in the chosen formats, `rgb.png`
/// (scaled by the truth cube's maximum when one is given, as `truth_rgb.png`
/// is, so the two compare; by its own maximum otherwise),
/// `bands.png` (labelled strip, its band centres as `bands_png_nm` in the
/// summary), `spectra.svg` and `summary.json`.
#[derive(Debug)]
pub struct ReconstructionFiles<'a> {
    rec: &'a Reconstruction,
    rgb: [Array2<f64>; 3],
    strip_png: Vec<u8>,
    spectra_svg: String,
    /// `summary.json`.
    pub summary: serde_json::Value,
}

impl<'a> ReconstructionFiles<'a> {
    /// Builds everything but the files.
    ///
    /// # Errors
    /// A drawing or encoding failure.
    pub fn new(rec: &'a Reconstruction, truth: Option<&Cube>) -> ReportResult<Self> {
        let strip = band_strip(rec.cube.data.view(), &rec.cube.bands_nm, STRIP_TILES, true)?;
        let mut summary = json("summary", &rec.summary)?;
        summary["bands_png_nm"] = serde_json::json!(strip.bands_nm);
        Ok(Self {
            rec,
            // with a truth cube, rgb.png shares truth_rgb.png's scale
            rgb: rgb_channels(&rec.cube, truth.map(Cube::max)),
            strip_png: strip.png()?,
            spectra_svg: spectra_plot(&rec.cube, truth)?,
            summary,
        })
    }

    /// Writes the files into `out` (created if needed); returns the names of
    /// the cube's files.
    ///
    /// # Errors
    /// [`ReportError::Io`] naming the file that could not be written.
    pub fn write(&self, out: &Path, formats: &[CubeFormat]) -> ReportResult<Vec<String>> {
        ensure_dir(out)?;
        let cube = write_cube(out, "cube", &self.rec.cube, formats)?;
        write_rgb(&out.join("rgb.png"), &self.rgb)?;
        write_bytes(&out.join("bands.png"), &self.strip_png)?;
        write_bytes(&out.join("spectra.svg"), self.spectra_svg.as_bytes())?;
        write_json(&out.join("summary.json"), &self.summary)?;
        Ok(cube)
    }
}

/// `regime.csv` of `cassi compare`: one row per (light, read noise) cell.
pub fn compare_csv(result: &CompareResult) -> String {
    let mut csv = String::from("light_e,read_noise_e,snapshot_psnr_db,pushbroom_psnr_db,filter_wheel_psnr_db,snapshot_sam_deg,pushbroom_sam_deg,filter_wheel_sam_deg,winner\n");
    for c in &result.cells {
        csv += &format!(
            "{},{},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{}\n",
            c.light_e,
            c.read_noise_e,
            c.snapshot.psnr_db,
            c.pushbroom.psnr_db,
            c.filter_wheel.psnr_db,
            c.snapshot.sam_deg,
            c.pushbroom.sam_deg,
            c.filter_wheel.sam_deg,
            c.winner
        );
    }
    csv
}

/// What `cassi compare` writes: `regime.csv`, `summary.json`, `regime.svg`.
#[derive(Debug)]
pub struct CompareFiles {
    /// `regime.csv`.
    pub csv: String,
    /// `summary.json`.
    pub summary: serde_json::Value,
    svg: String,
}

impl CompareFiles {
    /// Builds everything but the files.
    ///
    /// # Errors
    /// A summary that does not serialise.
    pub fn new(result: &CompareResult) -> ReportResult<Self> {
        Ok(Self {
            csv: compare_csv(result),
            summary: json("summary", result)?,
            svg: regime_map_svg(result),
        })
    }

    /// Writes the files into `out` (created if needed).
    ///
    /// # Errors
    /// [`ReportError::Io`] naming the file that could not be written.
    pub fn write(&self, out: &Path) -> ReportResult<()> {
        ensure_dir(out)?;
        write_bytes(&out.join("regime.csv"), self.csv.as_bytes())?;
        write_json(&out.join("summary.json"), &self.summary)?;
        write_bytes(&out.join("regime.svg"), self.svg.as_bytes())?;
        Ok(())
    }
}
