//! `through-focus`: the PSF stack of a design over defocus planes, with the
//! Strehl ratio and the MTF along x and y at the design's frequencies per
//! plane. Defocus is the Seidel coefficient W20 in waves at the pupil edge,
//! positive for nearer objects; the image-plane shift is Δz = 8N²·W20·λ
//! (Brady §10.2; `aperture::dof::w20_from_image_shift_m`).

use crate::design_summary::DesignSummary;
use crate::table::{sig, CsvRow};
use crate::{WorkflowError, WorkflowResult};
use aperture::dof::w20_from_image_shift_m;
use aperture::memory;
use aperture::through_focus::{linspace, through_focus as stack_through_focus, ThroughFocus};
use aperture_io::design::Design;
use serde::Serialize;

/// Evenly spaced values from `start` to `stop` (both included), `count` of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// First value.
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of values (1 ..= 10 000).
    pub count: usize,
}

impl Range {
    /// Parses `START:STOP:COUNT` (spaces allowed around each part) for the
    /// flag `flag`: START and STOP finite, COUNT from 1 to 10 000.
    ///
    /// # Errors
    /// [`WorkflowError::InvalidSpec`] naming the flag, the text and the
    /// expected form (with the parser's reason for a part that is not a number).
    pub fn parse(flag: &str, s: &str) -> WorkflowResult<Range> {
        let bad = |fix: String| WorkflowError::invalid(flag, s, fix);
        let form = format!("expected START:STOP:COUNT, e.g. {flag} -2:2:41");
        let [start, stop, count] = s.split(':').collect::<Vec<_>>()[..] else {
            return Err(bad(form));
        };
        let start: f64 = start
            .trim()
            .parse()
            .map_err(|e| bad(format!("{form}: {e}")))?;
        let stop: f64 = stop
            .trim()
            .parse()
            .map_err(|e| bad(format!("{form}: {e}")))?;
        let count: usize = count
            .trim()
            .parse()
            .map_err(|e| bad(format!("{form}: {e}")))?;
        if !start.is_finite() || !stop.is_finite() {
            return Err(bad("START and STOP must be finite".into()));
        }
        if count == 0 || count > 10_000 {
            return Err(bad("COUNT must be between 1 and 10000".into()));
        }
        Ok(Range { start, stop, count })
    }
}

/// The defocus planes, as given by the user.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Planes {
    /// W20 in waves.
    W20Waves(Range),
    /// Image-plane shift Δz in µm, converted with W20 = Δz/(8N²λ).
    ImageShiftUm(Range),
}

impl Planes {
    /// The planes' W20 (waves) for `design`.
    pub fn w20_waves(&self, design: &Design) -> Vec<f64> {
        match *self {
            Planes::W20Waves(r) => linspace(r.start, r.stop, r.count),
            Planes::ImageShiftUm(r) => {
                let lambda = design.system.spectrum.reference_m;
                linspace(r.start, r.stop, r.count)
                    .iter()
                    .map(|dz| w20_from_image_shift_m(dz * 1e-6, design.system.f_number) / lambda)
                    .collect()
            }
        }
    }
}

/// What to compute: the through-focus stack of `design` at `w20_waves`.
#[derive(Debug, Clone)]
pub struct ThroughFocusSpec {
    /// The validated design (its MTF frequencies are the ones reported).
    pub design: Design,
    /// Defocus of each plane, waves.
    pub w20_waves: Vec<f64>,
    /// Refuse when the memory estimate exceeds this many GB.
    pub max_memory_gb: f64,
}

/// The numbers of `summary.json` (values rounded to ten significant digits).
#[derive(Debug, Clone, Serialize)]
pub struct ThroughFocusSummary {
    /// The system.
    pub design: DesignSummary,
    /// Number of planes.
    pub planes: usize,
    /// W20 of each plane, waves.
    pub w20_waves: Vec<f64>,
    /// Strehl ratio of each plane.
    pub strehl: Vec<f64>,
    /// W20 of the plane with the highest Strehl ratio, waves.
    pub best_focus_w20_waves: f64,
    /// That Strehl ratio.
    pub best_strehl: f64,
    /// PSF sample spacing, µm.
    pub psf_sample_um: f64,
    /// Samples per side of each plane.
    pub grid_size: usize,
    /// Smallest energy-in-grid estimate over the planes.
    pub energy_in_grid: f64,
    /// The MTF frequencies, cycles/mm.
    pub mtf_frequencies_cyc_per_mm: Vec<f64>,
    /// Image shift per wave of W20, 8N²λ, µm.
    pub dz_per_w20_um: f64,
    /// The off-axis stretch `[s_x, s_y]` of a traced lens's planes, as in
    /// [`crate::psf::PsfSummary::image_stretch`]; absent for pupil designs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub image_stretch: Option<[f64; 2]>,
    /// Non-fatal problems.
    pub warnings: Vec<String>,
}

/// One row of `through_focus.csv`: a plane.
#[derive(Debug, Clone, Serialize)]
pub struct ThroughFocusRow {
    /// W20, waves.
    pub w20_waves: f64,
    /// Image-plane shift, µm.
    pub dz_um: f64,
    /// Strehl ratio.
    pub strehl: f64,
    /// MTF along x and along y at each frequency, in pairs.
    pub mtf_xy: Vec<(f64, f64)>,
}

impl CsvRow for ThroughFocusRow {
    fn cells(&self) -> Vec<f64> {
        let mut r = vec![self.w20_waves, self.dz_um, self.strehl];
        for (x, y) in &self.mtf_xy {
            r.extend([*x, *y]);
        }
        r
    }
}

/// The stack, its summary and its table.
#[derive(Debug, Clone)]
pub struct ThroughFocusResult {
    /// Planes, PSFs, Strehl and MTF (the core's result).
    pub tf: ThroughFocus,
    /// `summary.json`.
    pub summary: ThroughFocusSummary,
    /// The rows of `through_focus.csv`.
    pub rows: Vec<ThroughFocusRow>,
}

impl ThroughFocusResult {
    /// The header of `through_focus.csv`.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["w20_waves".to_string(), "dz_um".into(), "strehl".into()];
        for f in &self.tf.frequencies_cyc_per_m {
            let fm = trim(f * 1e-3);
            h.push(format!("mtf_x_{fm}cpmm"));
            h.push(format!("mtf_y_{fm}cpmm"));
        }
        h
    }

    /// The text of `through_focus.csv`.
    pub fn csv(&self) -> String {
        crate::table::csv(&self.header(), &self.rows)
    }
}

/// A frequency for a column name: three decimals, trailing zeros dropped.
fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Computes the through-focus stack of a design.
///
/// # Errors
/// No planes, the memory limit, or undersampling of the defocused phase.
pub fn through_focus(spec: &ThroughFocusSpec) -> WorkflowResult<ThroughFocusResult> {
    let design = &spec.design;
    let sys = &design.system;
    if spec.w20_waves.is_empty() {
        return Err(WorkflowError::invalid(
            "planes",
            0,
            "give at least one defocus plane",
        ));
    }
    memory::check(
        "the through-focus stack",
        memory::through_focus_bytes(sys, spec.w20_waves.len()),
        spec.max_memory_gb,
    )?;
    let tf = stack_through_focus(sys, &spec.w20_waves, &design.mtf_frequencies_cyc_per_m)?;
    Ok(result_of(design, tf))
}

/// The summary and table of a computed stack `tf` of `design` (its planes'
/// W20 in waves of the design's reference wavelength).
pub fn result_of(design: &Design, tf: ThroughFocus) -> ThroughFocusResult {
    let sys = &design.system;
    let n2 = 8.0 * sys.f_number * sys.f_number;
    let lambda = sys.spectrum.reference_m;
    let rows = (0..tf.w20_waves.len())
        .map(|p| ThroughFocusRow {
            w20_waves: tf.w20_waves[p],
            dz_um: tf.w20_waves[p] * lambda * n2 * 1e6,
            strehl: tf.strehl[p],
            mtf_xy: (0..tf.frequencies_cyc_per_m.len())
                .map(|k| (tf.mtf_x[p][k], tf.mtf_y[p][k]))
                .collect(),
        })
        .collect();
    let best = (0..tf.strehl.len())
        .max_by(|a, b| tf.strehl[*a].total_cmp(&tf.strehl[*b]))
        .unwrap_or(0);
    let summary = ThroughFocusSummary {
        design: DesignSummary::of(design),
        planes: tf.w20_waves.len(),
        w20_waves: tf.w20_waves.iter().map(|v| sig(*v)).collect(),
        strehl: tf.strehl.iter().map(|v| sig(*v)).collect(),
        best_focus_w20_waves: tf.w20_waves[best],
        best_strehl: sig(tf.strehl[best]),
        psf_sample_um: sig(tf.grid.dx * 1e6),
        grid_size: tf.grid.cols,
        energy_in_grid: sig(tf.energy_in_grid),
        mtf_frequencies_cyc_per_mm: tf
            .frequencies_cyc_per_m
            .iter()
            .map(|f| sig(f * 1e-3))
            .collect(),
        dz_per_w20_um: sig(lambda * n2 * 1e6),
        image_stretch: None,
        warnings: tf.warnings.clone(),
    };
    ThroughFocusResult { tf, summary, rows }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_ranges_are_parsed_and_checked() {
        let r = Range::parse("--w20", " -2 : 2 : 41 ").unwrap();
        assert_eq!(
            r,
            Range {
                start: -2.0,
                stop: 2.0,
                count: 41
            }
        );
        for (bad, says) in [
            ("-2:2", "expected START:STOP:COUNT, e.g. --w20 -2:2:41"),
            ("-2:2:41:1", "expected START:STOP:COUNT, e.g. --w20 -2:2:41"),
            (
                "a:2:41",
                "expected START:STOP:COUNT, e.g. --w20 -2:2:41: invalid float literal",
            ),
            (
                "0:2:x",
                "expected START:STOP:COUNT, e.g. --w20 -2:2:41: invalid digit found in string",
            ),
            ("0:inf:3", "START and STOP must be finite"),
            ("0:2:0", "COUNT must be between 1 and 10000"),
            ("0:2:10001", "COUNT must be between 1 and 10000"),
        ] {
            let m = Range::parse("--w20", bad).unwrap_err().to_string();
            assert_eq!(m, format!("invalid --w20 = {bad}: {says}"));
        }
    }
}
