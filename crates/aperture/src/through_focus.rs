//! Through focus: PSF stack, Strehl and MTF at chosen frequencies vs defocus.
//!
//! Focus is given as W20 in waves at the reference wavelength, or as an
//! image-plane shift Δz with `W20 = Δz/(8N²)` ([`crate::dof::w20_from_image_shift_m`]
//! states the sign). Planes run in parallel, one FFT workspace per thread.
//! The FFTs run in `system.sampling.precision` (PSF and MTF alike).

use crate::error::{Error, Result};
use crate::grid::Grid;
use crate::otf::{frequency_grid, interpolate};
use crate::propagation::FocusWork;
use crate::psf::{sampling_warnings, PsfEngine};
use crate::system::System;
use rayon::prelude::*;

/// Result of a through-focus run.
#[derive(Debug, Clone)]
pub struct ThroughFocus {
    /// Defocus of each plane, waves.
    pub w20_waves: Vec<f64>,
    /// PSF planes, each unit sum, `planes × M × M` row-major.
    pub stack: Vec<f64>,
    /// Image grid of every plane.
    pub grid: Grid,
    /// Strehl ratio per plane.
    pub strehl: Vec<f64>,
    /// Requested frequencies (cycles/metre).
    pub frequencies_cyc_per_m: Vec<f64>,
    /// MTF along x at each frequency, per plane.
    pub mtf_x: Vec<Vec<f64>>,
    /// MTF along y at each frequency, per plane.
    pub mtf_y: Vec<Vec<f64>>,
    /// Smallest energy-in-grid estimate over the planes.
    pub energy_in_grid: f64,
    /// Non-fatal problems.
    pub warnings: Vec<String>,
}

/// Strehl, energy in grid, MTF along x and along y at the requested frequencies.
type PlaneSummary = (f64, f64, Vec<f64>, Vec<f64>);

/// One plane's PSF (written into `psf_out`) and its full 2D MTF (into `mtf_out`),
/// returning (Strehl, energy in grid).
///
/// # Errors
/// Undersampling of the plane's phase.
pub fn plane_psf_mtf(
    engine: &PsfEngine<'_>,
    w20: f64,
    work: &mut FocusWork,
    psf_out: &mut [f64],
    mtf_out: &mut [f64],
    parallel: bool,
) -> Result<(f64, f64)> {
    // field, PSF, |FFT| and the division by its DC fused (bit-identical to
    // psf_into, then mtf_real, then normalise_dc)
    engine.psf_mtf_into(1.0, w20, work, psf_out, Some(mtf_out), parallel)
}

/// Runs through focus for a monochromatic system.
///
/// # Errors
/// [`Error::InvalidInput`] for an empty plane list or a polychromatic system
/// (not supported yet), or undersampling at any plane.
pub fn through_focus(
    system: &System,
    w20_waves: &[f64],
    frequencies_cyc_per_m: &[f64],
) -> Result<ThroughFocus> {
    system.validate()?;
    if w20_waves.is_empty() {
        return Err(Error::invalid(
            "--w20",
            "no planes",
            "give START:STOP:COUNT with COUNT >= 1",
        ));
    }
    if !system.spectrum.is_mono() {
        return Err(Error::invalid(
            "optics.wavelengths_nm",
            "several wavelengths",
            "through-focus runs one wavelength; use wavelength_nm",
        ));
    }
    if let Some(w) = w20_waves.iter().find(|w| !w.is_finite()) {
        return Err(Error::invalid(
            "--w20",
            w,
            "every plane's W20 must be finite",
        ));
    }
    let lambda = system.spectrum.wavelengths_m[0];
    let pupil = system
        .pupil
        .sample(system.sampling.pupil_samples, system.diameter_m());
    let engine = PsfEngine::new_in(
        &pupil,
        system.sampling.padding,
        lambda,
        system.f_number,
        system.sampling.precision,
    )?;
    let m = engine.plan().m();
    let planes = w20_waves.len();
    // fresh per call (86 MB at 41 × 512²): huge pages spare its page faults
    let mut stack = crate::fft::pages::zeros_fresh(planes * m * m);
    let fgrid = frequency_grid(&engine.grid());
    let c = m / 2;
    let freq_axis: Vec<f64> = (0..m - c).map(|k| k as f64 * fgrid.dx).collect();
    let per_plane: Vec<Result<PlaneSummary>> = stack
        .par_chunks_mut(m * m)
        .zip(w20_waves.par_iter())
        // a few jobs per thread, so a workspace (its zeroed buffers) serves many planes
        .with_min_len(planes.div_ceil(2 * rayon::current_num_threads()).max(1))
        .map_init(
            || (engine.plan().workspace(), vec![0.0; m * m]),
            |(work, mtf), (psf, w20)| {
                let (s, e) = plane_psf_mtf(&engine, *w20, work, psf, mtf, false)?;
                let xs: Vec<f64> = (0..m - c).map(|k| mtf[c * m + c + k]).collect();
                let ys: Vec<f64> = (0..m - c).map(|k| mtf[(c + k) * m + c]).collect();
                let at = |v: &[f64]| {
                    frequencies_cyc_per_m
                        .iter()
                        .map(|f| interpolate(&freq_axis, v, *f))
                        .collect::<Vec<_>>()
                };
                Ok((s, e, at(&xs), at(&ys)))
            },
        )
        .collect();
    let mut out = ThroughFocus {
        w20_waves: w20_waves.to_vec(),
        stack: Vec::new(),
        grid: engine.grid(),
        strehl: Vec::with_capacity(planes),
        frequencies_cyc_per_m: frequencies_cyc_per_m.to_vec(),
        mtf_x: Vec::with_capacity(planes),
        mtf_y: Vec::with_capacity(planes),
        energy_in_grid: 1.0,
        warnings: Vec::new(),
    };
    for r in per_plane {
        let (s, e, x, y) = r?;
        out.strehl.push(s);
        out.energy_in_grid = out.energy_in_grid.min(e);
        out.mtf_x.push(x);
        out.mtf_y.push(y);
    }
    out.stack = stack;
    out.warnings = sampling_warnings(system.sampling.padding, out.energy_in_grid);
    Ok(out)
}

/// Evenly spaced W20 values `START:STOP:COUNT` (inclusive ends, like numpy.linspace).
pub fn linspace(start: f64, stop: f64, count: usize) -> Vec<f64> {
    match count {
        0 => Vec::new(),
        1 => vec![start],
        _ => (0..count)
            .map(|k| start + (stop - start) * k as f64 / (count - 1) as f64)
            .collect(),
    }
}
