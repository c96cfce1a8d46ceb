//! Depth of field, PSF, MTF and through focus of a design.
//!
//! Conventions (those of the library, restated for the Python user):
//! - the PSF is the incoherent PSF at the design's reference wavelength (a
//!   weighted sum over `wavelengths_nm` when several are given), unit sum on
//!   its grid, sample spacing `λ·N/Q` (`sample_um`), peak at `[M//2, M//2]`;
//! - defocus `w20_waves` is the wavefront coefficient W20 in waves at the
//!   pupil edge, positive for a focus behind the image plane
//!   (`W20 = Δz/(8N²λ)` for an image-plane shift Δz);
//! - the MTF is `|OTF|` normalised to 1 at zero frequency; frequencies in
//!   cycles/mm; the incoherent cutoff is `1/(λN)`.

use crate::arrays::{out1, out2, vector, AnyArray};
use crate::design::PyDesign;
use crate::errors::{compute, invalid, Failure};
use aperture::fft::Precision;
use aperture::otf::mtf_of_psf_in;
use aperture::psf::system_psf;
use aperture_workflows::dof::{dof as dof_workflow, DofSpec};
use aperture_workflows::through_focus::{
    through_focus as tf_workflow, Planes, Range, ThroughFocusSpec,
};
use numpy::{PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// dof(focal_length_mm, f_number, coc_um, focus_m=None) -> dict
///
/// Thin-lens depth of field in air (Brady, Optical Imaging and
/// Spectroscopy, §10.2, eq. 10.3, with the exact + F term):
/// hyperfocal distance H = F²/(N·C) + F; focused at s, the near limit
/// s·(H − F)/(H + s − 2F) and the far limit s·(H − F)/(H − s) (infinite
/// for s ≥ H); image-side depth of focus 2·N·C.
///
/// Args:
///     focal_length_mm: focal length F, mm.
///     f_number: f-number N = F/D.
///     coc_um: circle of confusion C, µm.
///     focus_m: focus distance s, m (default: the hyperfocal distance;
///         float("inf") for infinity).
///
/// Returns a dict with hyperfocal_m, hyperfocal_approx_m, near_m, far_m
/// (None for infinity), depth_of_field_m (None when infinite),
/// depth_of_focus_um and the inputs.
///
/// Example:
///     >>> aperture.dof(50, 2.8, 30)["hyperfocal_m"]   # 50 mm f/2.8, C = 30 µm
///     29.81...
#[pyfunction]
#[pyo3(signature = (focal_length_mm, f_number, coc_um, focus_m=None))]
pub fn dof(
    py: Python<'_>,
    focal_length_mm: f64,
    f_number: f64,
    coc_um: f64,
    focus_m: Option<f64>,
) -> PyResult<Py<PyDict>> {
    let r = dof_workflow(&DofSpec {
        focal_length_mm,
        f_number,
        coc_um,
        focus_m,
    })
    .map_err(Failure::from)?;
    let d = PyDict::new(py);
    d.set_item("focal_length_mm", r.focal_length_mm)?;
    d.set_item("f_number", r.f_number)?;
    d.set_item("coc_um", r.coc_um)?;
    d.set_item("focus_m", r.focus_m)?;
    d.set_item("hyperfocal_m", r.hyperfocal_m)?;
    d.set_item("hyperfocal_approx_m", r.hyperfocal_approx_m)?;
    d.set_item("near_m", r.near_m)?;
    d.set_item("far_m", r.far_m)?;
    d.set_item("depth_of_field_m", r.depth_of_field_m)?;
    d.set_item("depth_of_focus_um", r.depth_of_focus_um)?;
    Ok(d.unbind())
}

/// A sampled incoherent PSF (see `aperture.psf`).
#[pyclass(frozen, get_all, module = "aperture")]
pub struct Psf {
    /// Intensity, float64 (M, M), unit sum, peak sample at [M//2, M//2].
    data: Py<numpy::PyArray2<f64>>,
    /// Sample spacing in the image plane, µm (λN/Q at the reference wavelength).
    sample_um: f64,
    /// Strehl ratio |Σ A·e^{i2πW}|² / (Σ A)² of the pupil field.
    strehl: f64,
    /// Fraction of the pupil energy inside the grid (1 − aliased energy estimate).
    energy_in_grid: f64,
    /// Reference wavelength, nm.
    wavelength_nm: f64,
    /// Working f-number.
    f_number: f64,
    /// The defocus the PSF was computed at, waves.
    w20_waves: f64,
    /// A traced lens's off-axis stretch (s_x, s_y), sagittal and
    /// tangential, (1, 1) on axis; None for pupil designs.
    pub(crate) image_stretch: Option<(f64, f64)>,
    /// Non-fatal sampling problems found.
    warnings: Vec<String>,
}

#[pymethods]
impl Psf {
    fn __repr__(&self, py: Python<'_>) -> String {
        let m = self.data.bind(py).len().unwrap_or(0);
        format!(
            "Psf({m}×{m} samples of {:.4} µm, Strehl {:.6}, energy in grid {:.6})",
            self.sample_um, self.strehl, self.energy_in_grid
        )
    }
}

fn memory_check(what: &str, bytes: f64, limit_gb: f64) -> Result<(), Failure> {
    aperture::memory::check(what, bytes, limit_gb).map_err(Failure::from)
}

fn finite_keyword(name: &str, v: f64) -> Result<(), Failure> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(name, v, "must be a finite number"))
    }
}

/// The FFT precision of the `precision` keyword: `None` keeps the design's
/// `[sampling] precision`, else `"f64"` or `"f32"`.
pub(crate) fn precision_keyword(
    value: Option<&str>,
    design: Precision,
) -> Result<Precision, Failure> {
    match value {
        None => Ok(design),
        Some(s) => Precision::parse(s).ok_or_else(|| {
            invalid(
                "precision",
                format!("'{s}'"),
                "use precision=\"f64\" (default) or precision=\"f32\"",
            )
        }),
    }
}

fn compute_psf(
    d: &PyDesign,
    w20_waves: f64,
    max_memory_gb: f64,
    precision: Option<&str>,
) -> Result<(aperture::psf::Psf, Precision), Failure> {
    finite_keyword("w20_waves", w20_waves)?;
    let mut sys = d.imaging("psf")?.system.clone();
    sys.sampling.precision = precision_keyword(precision, sys.sampling.precision)?;
    memory_check("the PSF", aperture::memory::psf_bytes(&sys), max_memory_gb)?;
    Ok((system_psf(&sys, w20_waves)?, sys.sampling.precision))
}

/// psf(design, w20_waves=0.0, max_memory_gb=8.0, precision=None) -> Psf
///
/// The incoherent PSF of an imaging design, by FFT of the sampled pupil
/// (Goodman, Introduction to Fourier Optics, §6.2) at the design's
/// sampling (pupil_samples across the pupil, padding Q); several
/// wavelengths are summed with their weights on a common grid (matrix
/// Fourier transform). An undersampled pupil phase (a step over π between
/// neighbouring samples) raises ValueError with the pupil_samples needed.
///
/// Args:
///     design: an aperture.Design (imaging).
///     w20_waves: extra defocus W20, waves at the pupil edge.
///     max_memory_gb: refuse (RuntimeError) above this memory estimate.
///     precision: "f64" or "f32" FFTs (None: the design's [sampling]
///         precision). f32 keeps the output float64 and its sums in f64,
///         within 1e-6 of the f64 peak.
///
/// Returns a Psf with .data (2D float64, unit sum), .sample_um, .strehl,
/// .energy_in_grid, .wavelength_nm, .f_number, .warnings.
///
/// Example:
///     >>> p = aperture.psf(aperture.Design.from_toml("examples/clear_f2.toml"))
///     >>> p.strehl, round(p.data.sum(), 12)
///     (1.0, 1.0)
#[pyfunction]
#[pyo3(signature = (design, w20_waves=0.0, max_memory_gb=8.0, precision=None))]
pub fn psf(
    py: Python<'_>,
    design: PyRef<'_, PyDesign>,
    w20_waves: f64,
    max_memory_gb: f64,
    precision: Option<String>,
) -> PyResult<Psf> {
    let d = design.clone();
    let (p, _) = compute(py, move || {
        compute_psf(&d, w20_waves, max_memory_gb, precision.as_deref())
    })?;
    Ok(psf_object(py, p, w20_waves))
}

/// The Python `Psf` of a library PSF computed at defocus `w20_waves`.
pub(crate) fn psf_object(py: Python<'_>, p: aperture::psf::Psf, w20_waves: f64) -> Psf {
    Psf {
        sample_um: p.sample_um(),
        strehl: p.strehl,
        energy_in_grid: p.energy_in_grid,
        wavelength_nm: p.reference_wavelength_m * 1e9,
        f_number: p.f_number,
        w20_waves,
        image_stretch: None,
        warnings: p.warnings,
        data: out2(py, p.data),
    }
}

/// The MTF of a design (see `aperture.mtf`).
#[pyclass(frozen, get_all, module = "aperture")]
pub struct Mtf {
    /// Frequencies from 0 to the grid's Nyquist, cycles/mm.
    freq_cyc_per_mm: Py<numpy::PyArray1<f64>>,
    /// The same frequencies over the cutoff 1/(λN).
    freq_norm: Py<numpy::PyArray1<f64>>,
    /// MTF along +x (the row through zero frequency).
    x: Py<numpy::PyArray1<f64>>,
    /// MTF along +y (the column through zero frequency).
    y: Py<numpy::PyArray1<f64>>,
    /// Azimuthal average over rings one frequency sample wide.
    radial: Py<numpy::PyArray1<f64>>,
    /// The 2D MTF (M, M), 1 at [M//2, M//2].
    data: Py<numpy::PyArray2<f64>>,
    /// Frequency sample spacing, cycles/mm.
    sample_cyc_per_mm: f64,
    /// Incoherent cutoff 1/(λN), cycles/mm.
    cutoff_cyc_per_mm: f64,
}

#[pymethods]
impl Mtf {
    fn __repr__(&self) -> String {
        format!(
            "Mtf(cutoff {:.4} cycles/mm, sampled every {:.4} cycles/mm)",
            self.cutoff_cyc_per_mm, self.sample_cyc_per_mm
        )
    }
}

/// mtf(design, w20_waves=0.0, max_memory_gb=8.0, precision=None) -> Mtf
///
/// The optical MTF |OTF| of an imaging design, the modulus of the DFT of
/// its PSF normalised to 1 at zero frequency (Goodman §6.3), with 1D cuts
/// along x and y and the azimuthal average. Detector pixels are not
/// included (the pixel MTF is |sinc(p·f)|, multiply it in). `precision`
/// as for `aperture.psf` (PSF and MTF transforms alike).
///
/// Returns an Mtf with .freq_cyc_per_mm, .freq_norm, .x, .y, .radial
/// (1D, from 0 to the grid's Nyquist), .data (2D), .cutoff_cyc_per_mm.
///
/// Example:
///     >>> m = aperture.mtf(aperture.Design.from_toml("examples/clear_f2.toml"))
///     >>> m.cutoff_cyc_per_mm      # 1/(0.55 µm · 2)
///     909.09...
#[pyfunction]
#[pyo3(signature = (design, w20_waves=0.0, max_memory_gb=8.0, precision=None))]
pub fn mtf(
    py: Python<'_>,
    design: PyRef<'_, PyDesign>,
    w20_waves: f64,
    max_memory_gb: f64,
    precision: Option<String>,
) -> PyResult<Mtf> {
    let d = design.clone();
    let (m, s) = compute(py, move || {
        let (p, precision) = compute_psf(&d, w20_waves, max_memory_gb, precision.as_deref())?;
        let m = mtf_of_psf_in(&p, precision);
        let s = m.slices();
        Ok((m, s))
    })?;
    let mm = |v: &[f64]| v.iter().map(|f| f * 1e-3).collect::<Vec<_>>();
    Ok(Mtf {
        freq_cyc_per_mm: out1(py, mm(&s.freq_cyc_per_m)),
        freq_norm: out1(py, s.freq_norm),
        x: out1(py, s.x),
        y: out1(py, s.y),
        radial: out1(py, s.radial),
        sample_cyc_per_mm: m.grid.dx * 1e-3,
        cutoff_cyc_per_mm: m.cutoff_cyc_per_m * 1e-3,
        data: out2(py, m.data),
    })
}

/// A through-focus stack (see `aperture.through_focus`).
#[pyclass(frozen, get_all, module = "aperture")]
pub struct ThroughFocus {
    /// Defocus of each plane, waves.
    w20_waves: Py<numpy::PyArray1<f64>>,
    /// Image-plane shift of each plane, µm (8N²λ·W20).
    dz_um: Py<numpy::PyArray1<f64>>,
    /// PSFs (planes, M, M), each unit sum.
    stack: Py<PyArray3<f64>>,
    /// Strehl ratio of each plane.
    strehl: Py<numpy::PyArray1<f64>>,
    /// The MTF frequencies, cycles/mm.
    frequencies_cyc_per_mm: Py<numpy::PyArray1<f64>>,
    /// MTF (planes, frequencies, 2): [..., 0] along x, [..., 1] along y.
    mtf: Py<PyArray3<f64>>,
    /// PSF sample spacing, µm.
    sample_um: f64,
    /// Smallest energy-in-grid estimate over the planes.
    energy_in_grid: f64,
    /// W20 of the plane with the highest Strehl ratio.
    best_focus_w20_waves: f64,
    /// A traced lens's off-axis stretch (s_x, s_y), as `Psf.image_stretch`.
    image_stretch: Option<(f64, f64)>,
    /// Non-fatal problems.
    warnings: Vec<String>,
}

#[pymethods]
impl ThroughFocus {
    fn __repr__(&self, py: Python<'_>) -> String {
        let planes = self.strehl.bind(py).len().unwrap_or(0);
        format!(
            "ThroughFocus({planes} planes, best focus at W20 = {} waves)",
            self.best_focus_w20_waves
        )
    }
}

/// The planes of `through_focus`: exactly one of the two keywords.
fn planes(w20: Option<Vec<f64>>, dz: Option<Vec<f64>>, d: &PyDesign) -> Result<Vec<f64>, Failure> {
    match (w20, dz) {
        (Some(w), None) => Ok(w),
        (None, Some(dz)) => {
            let design = d.imaging("through_focus")?;
            // the library's conversion, one plane at a time
            Ok(dz
                .iter()
                .flat_map(|z| {
                    Planes::ImageShiftUm(Range {
                        start: *z,
                        stop: *z,
                        count: 1,
                    })
                    .w20_waves(design)
                })
                .collect())
        }
        _ => Err(invalid(
            "w20_waves / dz_um",
            "both or neither given",
            "give the planes as w20_waves (waves) or as dz_um (image-plane shifts, µm)",
        )),
    }
}

/// through_focus(design, w20_waves=None, dz_um=None, frequencies_cyc_per_mm=None, max_memory_gb=8.0, precision=None) -> ThroughFocus
///
/// The PSF stack of a monochromatic design over defocus, with the Strehl
/// ratio and the MTF along x and y at chosen frequencies per plane (planes
/// in parallel). Give the planes as W20 in waves, or as image-plane shifts
/// Δz in µm (W20 = Δz/(8N²λ)).
///
/// Args:
///     design: an aperture.Design (imaging, one wavelength).
///     w20_waves: defocus of each plane, waves (e.g. numpy.linspace(-2, 2, 41)).
///     dz_um: or image-plane shifts, µm.
///     frequencies_cyc_per_mm: MTF frequencies (default: the design's
///         [analysis] frequencies, or 0.1, 0.25, 0.5 of the cutoff).
///     precision: "f64" or "f32" FFTs (None: the design's [sampling]
///         precision); the stack stays float64.
///
/// Returns a ThroughFocus with .stack (planes, M, M), .strehl, .mtf
/// (planes, frequencies, 2 for x/y), .w20_waves, .dz_um, .sample_um.
///
/// Example:
///     >>> tf = aperture.through_focus(d, w20_waves=numpy.linspace(-2, 2, 41))
///     >>> tf.w20_waves[tf.strehl.argmax()]
///     0.0
#[pyfunction]
#[pyo3(signature = (design, w20_waves=None, dz_um=None, frequencies_cyc_per_mm=None, max_memory_gb=8.0, precision=None))]
#[allow(clippy::too_many_arguments)]
pub fn through_focus(
    py: Python<'_>,
    design: PyRef<'_, PyDesign>,
    w20_waves: Option<AnyArray<'_>>,
    dz_um: Option<AnyArray<'_>>,
    frequencies_cyc_per_mm: Option<AnyArray<'_>>,
    max_memory_gb: f64,
    precision: Option<String>,
) -> PyResult<ThroughFocus> {
    let w20 = w20_waves.map(|a| vector("w20_waves", &a)).transpose()?;
    let dz = dz_um.map(|a| vector("dz_um", &a)).transpose()?;
    let freqs = frequencies_cyc_per_mm
        .map(|a| vector("frequencies_cyc_per_mm", &a))
        .transpose()?;
    let d = design.clone();
    let r = compute(py, move || {
        let w20_waves = planes(w20, dz, &d)?;
        let mut design = d.imaging("through_focus")?.clone();
        design.system.sampling.precision =
            precision_keyword(precision.as_deref(), design.system.sampling.precision)?;
        if let Some(f) = freqs {
            if let Some(bad) = f.iter().find(|f| **f < 0.0) {
                return Err(invalid(
                    "frequencies_cyc_per_mm",
                    bad,
                    "frequencies must be >= 0",
                ));
            }
            design.mtf_frequencies_cyc_per_m = f.iter().map(|f| f * 1e3).collect();
        }
        Ok(tf_workflow(&ThroughFocusSpec {
            design,
            w20_waves,
            max_memory_gb,
        })?)
    })?;
    through_focus_object(py, r)
}

/// The Python `ThroughFocus` of a library through-focus result.
pub(crate) fn through_focus_object(
    py: Python<'_>,
    r: aperture_workflows::through_focus::ThroughFocusResult,
) -> PyResult<ThroughFocus> {
    let tf = r.tf;
    let (planes_n, m, nf) = (
        tf.w20_waves.len(),
        tf.grid.cols,
        tf.frequencies_cyc_per_m.len(),
    );
    let mut mtf = ndarray::Array3::<f64>::zeros((planes_n, nf, 2));
    for p in 0..planes_n {
        for k in 0..nf {
            mtf[[p, k, 0]] = tf.mtf_x[p][k];
            mtf[[p, k, 1]] = tf.mtf_y[p][k];
        }
    }
    let stack = numpy::PyArray1::from_vec(py, tf.stack).reshape([planes_n, m, m])?;
    Ok(ThroughFocus {
        dz_um: out1(py, r.rows.iter().map(|row| row.dz_um).collect()),
        w20_waves: out1(py, tf.w20_waves),
        stack: stack.unbind(),
        strehl: out1(py, tf.strehl),
        frequencies_cyc_per_mm: out1(
            py,
            tf.frequencies_cyc_per_m.iter().map(|f| f * 1e-3).collect(),
        ),
        mtf: crate::arrays::out3(py, mtf),
        sample_um: tf.grid.dx * 1e6,
        energy_in_grid: tf.energy_in_grid,
        best_focus_w20_waves: r.summary.best_focus_w20_waves,
        image_stretch: r.summary.image_stretch.map(|[x, y]| (x, y)),
        warnings: tf.warnings,
    })
}
