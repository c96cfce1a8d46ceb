//! "Multiaperture": each lenslet array against the single full-size aperture
//! with the same pixels (Brady §10.4, eqs. 10.47–10.48): the STF of both,
//! the Wiener MSE per frequency without and with aliasing noise, the excess
//! noise factor, and a table of the crossings
//! ([`aperture_workflows::multiaperture`]). Its entry of `report.json` is
//! `multiaperture`, the analyses' summaries.

use crate::html::{Block, Section};
use crate::plots::{line_chart_svg, Chart, Marker, Series};
use crate::results::{f4, file_safe};
use crate::section::ReportSection;
use crate::ReportResult;
use aperture_io::multiaperture::MultiapertureDesign;
use aperture_workflows::multiaperture::{Analysis, AnalysisSummary, BothUnits};

/// The STF, MSE and excess-noise figures of one array, with their CSV files.
fn figures(
    d: &MultiapertureDesign,
    an: &Analysis,
    files: &mut Vec<(String, Vec<u8>)>,
) -> ReportResult<Block> {
    let fname = file_safe(&d.name);
    let sys = &d.system;
    let lim = sys.single_aperture_aliasing_limit();
    let u = an.u();
    let plain: Vec<_> = an.mse.iter().map(|m| m.plain).collect();
    let aliased: Vec<_> = an.mse.iter().map(|m| m.aliased).collect();
    let stf_array: Vec<f64> = an.stf.iter().map(|r| r.stf_array).collect();
    let stf_single: Vec<f64> = an.stf.iter().map(|r| r.stf_single).collect();
    let markers = vec![
        Marker {
            label: format!("single-aperture aliasing limit 1/(2Δ) = {lim:.4}"),
            x: lim,
        },
        Marker {
            label: format!("array cutoff M = {}", sys.magnification()),
            x: sys.optical_cutoff(),
        },
    ];
    let pts = |v: &[f64]| u.iter().copied().zip(v.iter().copied()).collect::<Vec<_>>();
    let stf_chart = Chart {
        title: format!("{}: system transfer function", d.name),
        x_label: "u (units of 1/(λ f/#))".into(),
        y_label: "STF".into(),
        series: vec![
            Series {
                label: format!("array (K = {})", sys.aperture_count()),
                points: pts(&stf_array),
                dashed: false,
            },
            Series {
                label: "single aperture".into(),
                points: pts(&stf_single),
                dashed: false,
            },
        ],
        markers: markers.clone(),
        log_y: false,
        y_range: None,
    };
    let col = |f: &dyn Fn(&aperture::multiaperture::ComparisonRow) -> f64,
               v: &[aperture::multiaperture::ComparisonRow]| {
        v.iter().map(f).collect::<Vec<_>>()
    };
    let mse_chart = Chart {
        title: format!("{}: Wiener MSE (units of S_f), SNR {} dB", d.name, d.snr_db),
        x_label: "u (units of 1/(λ f/#))".into(),
        y_label: "MSE / S_f".into(),
        series: vec![
            Series {
                label: "array".into(),
                points: pts(&col(&|r| r.mse_array, &plain)),
                dashed: false,
            },
            Series {
                label: "single".into(),
                points: pts(&col(&|r| r.mse_reference, &plain)),
                dashed: false,
            },
            Series {
                label: "array, with aliasing".into(),
                points: pts(&col(&|r| r.mse_array, &aliased)),
                dashed: false,
            },
            Series {
                label: "single, with aliasing".into(),
                points: pts(&col(&|r| r.mse_reference, &aliased)),
                dashed: false,
            },
        ],
        markers: markers.clone(),
        log_y: true,
        y_range: None,
    };
    let enf_chart = Chart {
        title: format!("{}: excess noise factor", d.name),
        x_label: "u (units of 1/(λ f/#))".into(),
        y_label: "MSE array / MSE single".into(),
        series: vec![
            Series {
                label: "without aliasing".into(),
                points: pts(&col(&|r| r.excess_noise_factor, &plain)),
                dashed: false,
            },
            Series {
                label: "with aliasing".into(),
                points: pts(&col(&|r| r.excess_noise_factor, &aliased)),
                dashed: false,
            },
        ],
        markers,
        log_y: true,
        y_range: None,
    };
    let (stf_file, mse_file) = (format!("stf_{fname}.csv"), format!("mse_{fname}.csv"));
    files.push((stf_file.clone(), an.stf_csv().into_bytes()));
    files.push((mse_file.clone(), an.mse_csv().into_bytes()));
    Ok(Block::Row(vec![
        Block::Figure {
            svg: line_chart_svg(&stf_chart, 520, 340)?,
            caption: format!("{}: STF of the array and of the single aperture.", d.name),
            data_file: Some(stf_file),
        },
        Block::Figure {
            svg: line_chart_svg(&mse_chart, 520, 340)?,
            caption: format!("{}: Wiener MSE per frequency, log scale.", d.name),
            data_file: Some(mse_file.clone()),
        },
        Block::Figure {
            svg: line_chart_svg(&enf_chart, 520, 340)?,
            caption: format!("{}: excess noise factor, log scale.", d.name),
            data_file: Some(mse_file),
        },
    ]))
}

/// One array's row of the table.
fn table_row(d: &MultiapertureDesign, an: &Analysis) -> Vec<String> {
    let sys = &d.system;
    let sm = &an.summary;
    let g = |v: Option<BothUnits>| v.map(|b| f4(b.of_cutoff)).unwrap_or_else(|| "—".into());
    vec![
        d.name.clone(),
        format!(
            "{} × {}",
            sys.apertures_per_axis(),
            sys.apertures_per_axis()
        ),
        format!("{}", sys.magnification()),
        format!("{}", sys.pixel_pitch_lambda_fnum()),
        format!("{}", d.snr_db),
        g(sm.excess_noise_factor_passes_2),
        g(sm.excess_noise_factor_passes_10),
        f4(sm.fraction_of_aliasing_band_with_mse_below_0_1_sf),
        g(sm.aliased_mse_crossover),
    ]
}

/// The section, for at least one array.
///
/// # Errors
/// Drawing a chart, serialising the summaries.
pub fn section(arrays: &[(MultiapertureDesign, Analysis)]) -> ReportResult<ReportSection> {
    let mut files = Vec::new();
    let mut blocks = vec![Block::Text("Lenslet arrays against the single full-size aperture with the same pixels (Brady §10.4, eqs. 10.47–10.48): system transfer function STF(u) = c·ĥ(u/M)·p̂(u/M) with equal étendue c = K·M² unless set, and the Wiener-filter error per frequency for flat signal and noise spectra, without and with aliasing noise (aliasing on the lattice of the sub-pixel-shifted array). Frequency u in units of the single aperture's cutoff 1/(λ f/#).".into())];
    let mut rows = Vec::new();
    for (d, an) in arrays {
        blocks.push(figures(d, an, &mut files)?);
        rows.push(table_row(d, an));
    }
    blocks.push(Block::Table {
        header: [
            "array",
            "K",
            "M",
            "Δ (λf/#)",
            "SNR (dB)",
            "ENF passes 2 at u",
            "ENF passes 10 at u",
            "fraction of [0, 1/(2Δ)] with MSE ≤ 0.1 S_f",
            "aliased MSE crossover u",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows,
    });
    let section = Section {
        id: "multiaperture".into(),
        title: "Multiaperture".into(),
        blocks,
    };
    let summaries: Vec<&AnalysisSummary> = arrays.iter().map(|(_, an)| &an.summary).collect();
    ReportSection::with_json(section, files, "multiaperture", &summaries)
}
