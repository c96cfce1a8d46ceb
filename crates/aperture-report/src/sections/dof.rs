//! "Depth of field": thin lens in air, the exact hyperfocal distance
//! H = F²/(N·C) + F (Brady eq. 10.3 drops the + F), the near limit when
//! focused at H, the geometric depth of focus, and the diffraction-limited
//! depth of focus: the image-space range over which the Strehl ratio stays
//! at or above 0.8 (W20 = Δz/(8N²)).

use crate::html::{Block, Section};
use crate::results::DesignResult;
use crate::section::ReportSection;
use crate::ReportResult;
use aperture::dof::{depth_of_focus_m, dof_limits, hyperfocal_m};
use serde::Serialize;

/// One design's entry of `depth_of_field` in `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct DofEntry {
    /// Design name.
    pub name: String,
    /// Circle of confusion C, µm.
    pub coc_um: f64,
    /// How C was chosen: two pixels, or the Airy diameter without a detector.
    pub coc_rule: &'static str,
    /// Hyperfocal distance H, m.
    pub hyperfocal_m: f64,
    /// Near limit when focused at H, m.
    pub near_at_hyperfocal_m: f64,
    /// Geometric depth of focus 2·N·C, µm.
    pub geometric_depth_of_focus_um: f64,
    /// Image-space depth of focus with Strehl ≥ 0.8, µm.
    pub strehl_0_8_depth_of_focus_um: Option<f64>,
    /// The W20 interval with Strehl ≥ 0.8, waves.
    pub strehl_0_8_w20_range_waves: Option<(f64, f64)>,
}

/// The W20 interval around the best plane over which the Strehl ratio stays
/// at or above `level`, linearly interpolated between planes.
pub fn strehl_range(w20: &[f64], strehl: &[f64], level: f64) -> Option<(f64, f64)> {
    let best = (0..strehl.len()).max_by(|a, b| strehl[*a].total_cmp(&strehl[*b]))?;
    if strehl[best] < level {
        return None;
    }
    let cross = |a: usize, b: usize| {
        w20[a] + (strehl[a] - level) / (strehl[a] - strehl[b]) * (w20[b] - w20[a])
    };
    let (mut lo, mut hi) = (best, best);
    while lo > 0 && strehl[lo - 1] >= level {
        lo -= 1;
    }
    while hi + 1 < strehl.len() && strehl[hi + 1] >= level {
        hi += 1;
    }
    let l = if lo > 0 { cross(lo, lo - 1) } else { w20[0] };
    let h = if hi + 1 < strehl.len() {
        cross(hi, hi + 1)
    } else {
        w20[w20.len() - 1]
    };
    Some((l, h))
}

/// The depth-of-field numbers of every design.
pub fn entries(results: &[DesignResult]) -> Vec<DofEntry> {
    results
        .iter()
        .map(|r| {
            let s = &r.design.system;
            let lam = s.spectrum.reference_m;
            // circle of confusion: two pixels, or the Airy diameter without a detector
            let (coc_m, coc_rule) = match s.detector {
                Some(d) => (2.0 * d.pixel_pitch_m, "2 pixels"),
                None => (
                    2.0 * aperture::analytic::J1_FIRST_ZERO / std::f64::consts::PI
                        * lam
                        * s.f_number,
                    "Airy diameter",
                ),
            };
            let h = hyperfocal_m(s.focal_length_m, s.f_number, coc_m);
            let lim = dof_limits(s.focal_length_m, s.f_number, coc_m, h);
            let dz_per_wave_um = 8.0 * s.f_number * s.f_number * lam * 1e6;
            let range = strehl_range(&r.focus.tf.w20_waves, &r.focus.tf.strehl, 0.8);
            DofEntry {
                name: r.design.name.clone(),
                coc_um: coc_m * 1e6,
                coc_rule,
                hyperfocal_m: h,
                near_at_hyperfocal_m: lim.near_m,
                geometric_depth_of_focus_um: depth_of_focus_m(s.f_number, coc_m) * 1e6,
                strehl_0_8_depth_of_focus_um: range.map(|(a, b)| (b - a) * dz_per_wave_um),
                strehl_0_8_w20_range_waves: range,
            }
        })
        .collect()
}

/// The section.
///
/// # Errors
/// Serialising the entries.
pub fn section(results: &[DesignResult]) -> ReportResult<ReportSection> {
    let mut dof_rows = Vec::new();
    let entries = entries(results);
    for (r, e) in results.iter().zip(&entries) {
        let dl_dof_um = e.strehl_0_8_depth_of_focus_um;
        dof_rows.push(vec![
            r.design.name.clone(),
            format!("{:.1} ({})", e.coc_um, e.coc_rule),
            format!("{:.3}", e.hyperfocal_m),
            format!("{:.3}", e.near_at_hyperfocal_m),
            format!("±{:.2}", e.geometric_depth_of_focus_um * 0.5),
            dl_dof_um
                .map(|v| format!("{v:.2}"))
                .unwrap_or_else(|| "Strehl < 0.8 everywhere".into()),
        ]);
    }
    let section = Section {
        id: "dof".into(),
        title: "Depth of field".into(),
        blocks: vec![
            Block::Text("Thin lens in air, exact hyperfocal distance H = F²/(N·C) + F (Brady eq. 10.3 drops the + F); focused at H, everything from the near limit to infinity is within the circle of confusion C. The diffraction-limited depth of focus is the image-space range over which the Strehl ratio stays at or above 0.8 (W20 = Δz/(8N²)).".into()),
            Block::Table {
                header: ["design", "C (µm)", "hyperfocal H (m)", "near limit at H (m)", "geometric depth of focus ±N·C (µm)", "Strehl ≥ 0.8 depth of focus (µm)"].iter().map(|s| s.to_string()).collect(),
                rows: dof_rows,
            },
        ],
    };
    ReportSection::with_json(section, Vec::new(), "depth_of_field", &entries)
}
