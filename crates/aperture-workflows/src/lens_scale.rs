//! `lens-scale`: Brady's lens-scale law (§10.4.1, Figs. 10.23–10.24). Every
//! radius and thickness of a lens is multiplied by s, its entrance pupil set
//! to EFL/N, and the RMS spot at the RMS best focus compared with the Airy
//! radius `1.21967·λN`; the Strehl ratio comes from the OPD referred to the
//! same focus. Per scale, the f-number N* where the spot equals the Airy
//! radius (log–log interpolation), and over the scales the exponent p of
//! `N* ∝ s^p`, beside Lohmann's empirical 1/3 (third-order spherical
//! aberration alone gives 1/4). All at the primary wavelength.

use crate::table::sig;
use crate::{WorkflowError, WorkflowResult};
use aperture_io::lens::LensDesign;
use aperture_lens::scale::{crossover_f_number, fit_exponent, scale_point, ScalePoint};
use rayon::prelude::*;
use serde::Serialize;

/// What to compute.
#[derive(Debug, Clone)]
pub struct LensScaleSpec {
    /// The validated design.
    pub design: LensDesign,
    /// Scale factors s (> 0).
    pub scales: Vec<f64>,
    /// f-numbers N (≥ 0.5).
    pub f_numbers: Vec<f64>,
    /// Field angle, degrees.
    pub field_deg: f64,
    /// Uniform samples across the pupil for the spot (≥ 3).
    pub rays: usize,
    /// Samples across the OPD map (≥ 8).
    pub opd_samples: usize,
}

/// One (s, N) point.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ScaleRow {
    /// Scale s.
    pub scale: f64,
    /// f-number N.
    pub f_number: f64,
    /// RMS spot radius at the best focus, µm.
    pub rms_best_um: f64,
    /// Airy radius, µm.
    pub airy_radius_um: f64,
    /// Strehl ratio from the OPD at the best focus; none when the OPD map
    /// is not resolved even at the largest sampling (a phase step above π
    /// between samples makes the pupil average meaningless).
    pub strehl: Option<f64>,
    /// Samples across the OPD map used (grown until resolved).
    pub opd_samples: usize,
    /// Largest OPD step between neighbouring samples, waves (≤ 0.5: resolved).
    pub max_step_waves: f64,
}

/// N* of one scale (none when the f-numbers do not bracket it).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Crossover {
    /// Scale s.
    pub scale: f64,
    /// f-number where the RMS spot equals the Airy radius.
    pub f_number_star: Option<f64>,
}

/// The result (and `summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct LensScaleResult {
    /// Design name.
    pub name: String,
    /// Field angle, degrees.
    pub field_deg: f64,
    /// Wavelength, nm.
    pub wavelength_nm: f64,
    /// Every (s, N) point, scales outer.
    pub rows: Vec<ScaleRow>,
    /// N* per scale.
    pub crossover: Vec<Crossover>,
    /// Fitted p of N* ∝ s^p (none with fewer than two crossovers).
    pub exponent: Option<f64>,
    /// Lohmann's rule, 1/3.
    pub lohmann_exponent: f64,
}

impl LensScaleResult {
    /// The text of `lens_scale.csv`: one line per (s, N) point, numbers as
    /// in every CSV of the workflows ([`crate::table::csv`]); the Strehl
    /// cell is empty where the OPD is not resolved.
    pub fn csv(&self) -> String {
        let mut out = String::from(
            "scale,f_number,rms_best_um,airy_radius_um,strehl,opd_samples,max_step_waves\n",
        );
        for r in &self.rows {
            let strehl = r.strehl.map(|v| format!("{v:.10e}")).unwrap_or_default();
            out.push_str(&format!(
                "{:.10e},{:.10e},{:.10e},{:.10e},{strehl},{},{:.10e}\n",
                r.scale,
                r.f_number,
                r.rms_best_um,
                r.airy_radius_um,
                r.opd_samples,
                r.max_step_waves
            ));
        }
        out
    }

    /// Points whose OPD stayed unresolved, for the command's warnings.
    pub fn unresolved(&self) -> Vec<String> {
        self.rows
            .iter()
            .filter(|r| r.strehl.is_none())
            .map(|r| {
                format!(
                    "scale {} at f/{}: the OPD steps {:.3} wave between samples even on {} samples; its Strehl is left out (the spot is still reported)",
                    r.scale, r.f_number, r.max_step_waves, r.opd_samples
                )
            })
            .collect()
    }
}

fn check(spec: &LensScaleSpec) -> WorkflowResult<()> {
    if spec.scales.is_empty()
        || spec
            .scales
            .iter()
            .any(|s| !(s.is_finite() && *s > 0.0 && *s <= 1e6))
    {
        return Err(WorkflowError::invalid(
            "--scales",
            format!("{:?}", spec.scales),
            "give scale factors in (0, 1e6], e.g. 0.5,1,2,4",
        ));
    }
    if spec.f_numbers.is_empty()
        || spec
            .f_numbers
            .iter()
            .any(|n| !(n.is_finite() && *n >= 0.5 && *n <= 1e4))
    {
        return Err(WorkflowError::invalid(
            "--f-numbers",
            format!("{:?}", spec.f_numbers),
            "give f-numbers in [0.5, 10000], e.g. 2,4,8,16",
        ));
    }
    if !(spec.field_deg.is_finite() && spec.field_deg.abs() < 89.0) {
        return Err(WorkflowError::invalid(
            "--field-deg",
            spec.field_deg,
            "use |angle| < 89 deg",
        ));
    }
    if !(3..=2048).contains(&spec.rays) || !(8..=1024).contains(&spec.opd_samples) {
        return Err(WorkflowError::invalid(
            "--rays",
            spec.rays,
            "use 3..=2048 rays and 8..=1024 OPD samples",
        ));
    }
    Ok(())
}

/// Runs the lens-scale study: see the module docs.
///
/// # Errors
/// Out-of-range spec values; the lens's paraxial or tracing errors at any
/// point (a stopped-down pupil that some surface cannot pass).
pub fn run(spec: &LensScaleSpec) -> WorkflowResult<LensScaleResult> {
    check(spec)?;
    let lens = &spec.design.lens;
    let grid: Vec<(f64, f64)> = spec
        .scales
        .iter()
        .flat_map(|&s| spec.f_numbers.iter().map(move |&n| (s, n)))
        .collect();
    let points: Vec<ScalePoint> = grid
        .par_iter()
        .map(|&(s, n)| scale_point(lens, s, n, spec.field_deg, spec.rays, spec.opd_samples))
        .collect::<Result<_, _>>()?;
    let crossover: Vec<Crossover> = spec
        .scales
        .iter()
        .map(|&s| {
            let pts: Vec<ScalePoint> = points.iter().copied().filter(|p| p.scale == s).collect();
            Crossover {
                scale: s,
                f_number_star: crossover_f_number(&pts).map(sig),
            }
        })
        .collect();
    let (xs, ys): (Vec<f64>, Vec<f64>) = crossover
        .iter()
        .filter_map(|c| c.f_number_star.map(|n| (c.scale, n)))
        .unzip();
    Ok(LensScaleResult {
        name: spec.design.name.clone(),
        field_deg: spec.field_deg,
        wavelength_nm: lens.primary_wavelength_nm,
        rows: points
            .iter()
            .map(|p| ScaleRow {
                scale: p.scale,
                f_number: p.f_number,
                rms_best_um: sig(p.rms_best_um),
                airy_radius_um: sig(p.airy_radius_um),
                strehl: p.opd_resolved.then(|| sig(p.strehl)),
                opd_samples: p.opd_samples,
                max_step_waves: sig(p.max_step_waves),
            })
            .collect(),
        crossover,
        exponent: fit_exponent(&xs, &ys).map(sig),
        lohmann_exponent: 1.0 / 3.0,
    })
}
