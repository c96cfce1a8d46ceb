//! The EDOF design-search and noise-regime section: the study of
//! `aperture edof` ([`aperture_workflows::edof::run`]) on the first design's
//! lens, with the searched mask parameters, the restored quality against
//! distance, the noise-regime map (Cossairt, Gupta & Nayar, IEEE TIP 2013)
//! and sample images.

use crate::error::{ReportError, ReportResult};
use crate::html::{Block, Section};
use crate::image_map::gray_png;
use crate::plots::{line_chart_log_x_svg, line_chart_svg, Chart, Marker, Series};
use crate::section::ReportSection;
use aperture_workflows::edof::{CandidateKind, EdofStudy, Parameters};
use aperture_workflows::table::file_safe;
use ndarray::Array2;

/// Id of the section on the page.
pub const ID: &str = "edof-search";
/// Title of the section.
pub const TITLE: &str = "EDOF: mask search, stopping down and noise regimes";

/// Renders the section of `study`; `scene_note` says where its scene came
/// from. The report.json entry `edof_study` is the study's summary.
///
/// # Errors
/// A figure or image that could not be drawn.
pub fn section(study: &EdofStudy, scene_note: &str) -> ReportResult<ReportSection> {
    let mut files = Vec::new();
    let mut blocks = vec![Block::Text(intro(study, scene_note))];
    files.push(("edof_search.csv".into(), study.quality_csv().into_bytes()));
    blocks.push(quality_figure(study)?);
    let (table, console) = design_table(study);
    blocks.push(table);
    files.push((
        "edof_optimisation.csv".into(),
        study.search_csv().into_bytes(),
    ));
    if let Some(fig) = search_figure(study)? {
        blocks.push(fig);
    }
    // no regime rows: an empty regimes list skipped the sweep
    if study.regimes.is_empty() {
        blocks.push(Block::Text("The noise-regime sweep was not run: the design's [edof] section gives an empty regimes_full_well_e or regimes_read_noise_e list.".into()));
    } else {
        files.push(("edof_regimes.csv".into(), study.regimes_csv().into_bytes()));
        blocks.push(regime_figure(study)?);
        blocks.push(regime_table(study));
    }
    blocks.push(sample_images(study, &mut files)?);
    Ok(ReportSection {
        section: Section {
            id: ID.into(),
            title: TITLE.into(),
            blocks,
        },
        files,
        console,
        json: (
            "edof_study".into(),
            serde_json::to_value(study.summary()).map_err(|e| ReportError::Json {
                key: "edof_study".into(),
                reason: e.to_string(),
            })?,
        ),
        after: Some("edof"),
    })
}

fn intro(r: &EdofStudy, scene_note: &str) -> String {
    let f = &r.frame;
    let lens = f.camera.lens;
    format!(
        "The lens of the first design ({:.0} mm, f/{}, {:.0} nm) focused at {} m; object range {:.4}–{:.4} m, W20 = {:+.2} … {:+.2} waves, {} distances uniform in 1/z. Scene: {}; sample {:.3} µm = λN/Q. Noise {} e⁻ full well, {} e⁻ read noise, {}-bit, seed {}. Every design is restored with ONE Wiener filter built for its own PSF at the focus distance (prior: {}). The cubic strength α and the log asphere's designed range are searched to maximise the worst-case PSNR over the range at this noise (grid, then golden section); the stopped-down lens appears twice: at the f-number where its geometric depth of field covers the range (C = Airy diameter at f/{}), and at the f-number searched for the best worst case (diffraction against defocus). In the regime sweep each searched parameter (α, the designed range, the stopped f-number) is re-chosen per regime among its grid candidates, so every design competes at its best for that light level.",
        lens.focal_length_m * 1e3,
        lens.f_number,
        lens.wavelength_m * 1e9,
        lens.focus_m,
        f.near_m,
        f.far_m,
        lens.w20_waves(f.near_m),
        lens.w20_waves(f.far_m),
        f.distances_m.len(),
        scene_note,
        f.camera.sample_m() * 1e6,
        f.settings.full_well_e,
        f.settings.read_noise_e,
        f.settings.bits,
        f.settings.seed,
        f.settings.prior,
        lens.f_number,
    )
}

fn quality_figure(r: &EdofStudy) -> ReportResult<Block> {
    let series = r
        .candidates
        .iter()
        .zip(&r.scored)
        .map(|(c, sc)| Series {
            label: c.name.clone(),
            points: sc
                .iter()
                .map(|s| (s.row.distance_m, s.row.psnr_db))
                .collect(),
            dashed: c.kind.is_stopped(),
        })
        .collect();
    let chart = Chart {
        title: "Restored PSNR against object distance (searched designs)".into(),
        x_label: "object distance (m)".into(),
        y_label: "PSNR (dB)".into(),
        series,
        markers: vec![Marker {
            label: "focus = filter distance".into(),
            x: r.frame.camera.lens.focus_m,
        }],
        log_y: false,
        y_range: None,
    };
    Ok(Block::Figure {
        svg: line_chart_svg(&chart, 620, 380)?,
        caption:
            "Restored PSNR against distance for the searched designs and both stopped-down lenses."
                .into(),
        data_file: Some("edof_search.csv".into()),
    })
}

/// A parameter value with four decimals.
fn num(name: &str, v: f64) -> String {
    if v.is_infinite() {
        format!("{name} = inf")
    } else {
        format!("{name} = {v:.4}")
    }
}

/// The end of the searched interval the best value sits on, or "none".
fn edge(e: &Option<aperture::edof::search::SearchEdge>) -> String {
    format!("search_edge = {}", e.map_or("none", |e| e.as_str()))
}

/// The parameters of one design as the table prints them: every value,
/// "none" for an absent one.
pub fn parameters_text(p: &Parameters) -> String {
    let parts: Vec<String> = match p {
        Parameters::Clear { f_number } => vec![num("f_number", *f_number)],
        Parameters::Stopped {
            f_number,
            coc_um,
            light_fraction,
        } => vec![
            num("f_number", *f_number),
            num("coc_um", *coc_um),
            num("light_fraction", *light_fraction),
        ],
        Parameters::StoppedOptimal {
            f_number,
            light_fraction,
            search_edge,
            ..
        } => vec![
            num("f_number", *f_number),
            num("light_fraction", *light_fraction),
            edge(search_edge),
        ],
        Parameters::Cubic {
            alpha_waves,
            alpha_rad,
            aperture,
            search_edge,
            ..
        } => vec![
            num("alpha_waves", *alpha_waves),
            num("alpha_rad", *alpha_rad),
            format!("aperture = {aperture}"),
            edge(search_edge),
        ],
        Parameters::LogAsphere {
            span_waves,
            designed_near_m,
            designed_far_m,
            search_edge,
            span_cap_waves,
            ..
        } => vec![
            num("span_waves", *span_waves),
            num("designed_near_m", *designed_near_m),
            num("designed_far_m", *designed_far_m),
            edge(search_edge),
            span_cap_waves.map_or("span_cap_waves = none".into(), |v| num("span_cap_waves", v)),
        ],
        Parameters::Design { pupil } => vec![format!("pupil = {pupil}")],
    };
    parts.join("; ")
}

fn design_table(r: &EdofStudy) -> (Block, Vec<String>) {
    let summary = r.summary();
    let mut rows = Vec::new();
    let mut console = Vec::new();
    let two = |v: f64| {
        if v.is_finite() {
            format!("{v:.2}")
        } else {
            "—".into()
        }
    };
    for d in &summary.designs {
        let range = d
            .range_above_threshold_m
            .map(|(a, b)| format!("{a:.4}–{b:.4}"))
            .unwrap_or_else(|| "—".into());
        rows.push(vec![
            d.name.clone(),
            two(d.f_number),
            format!("{:.3}", d.light_fraction),
            parameters_text(&d.parameters),
            two(d.worst_psnr_db),
            format!("{:.3}", d.worst_ssim),
            two(d.psnr_at_focus_db),
            range,
        ]);
        console.push(format!(
            "EDOF {:<16} worst PSNR {} dB",
            d.name,
            two(d.worst_psnr_db)
        ));
    }
    let header = [
        "design",
        "f-number",
        "light (relative)",
        "parameters",
        "worst PSNR (dB)",
        "worst SSIM",
        "PSNR at focus (dB)",
        &format!("range with PSNR ≥ {} dB (m)", r.frame.settings.threshold_db),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    (Block::Table { header, rows }, console)
}

fn search_figure(r: &EdofStudy) -> ReportResult<Option<Block>> {
    let mut series = Vec::new();
    for kind in [CandidateKind::Cubic, CandidateKind::LogAsphere] {
        let mut pts: Vec<(f64, f64)> = r
            .search
            .iter()
            .filter(|s| s.kind == kind)
            .map(|s| (s.value, s.worst_psnr_db))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        if !pts.is_empty() {
            series.push(Series {
                label: match kind {
                    CandidateKind::Cubic => "cubic: α (waves)".into(),
                    _ => "log asphere: designed half-range (waves of W20)".into(),
                },
                points: pts,
                dashed: false,
            });
        }
    }
    if series.is_empty() {
        return Ok(None);
    }
    let chart = Chart {
        title: "Mask search: worst-case PSNR over the range".into(),
        x_label: "parameter (waves)".into(),
        y_label: "worst PSNR (dB)".into(),
        series,
        markers: vec![],
        log_y: false,
        y_range: None,
    };
    Ok(Some(Block::Figure {
        svg: line_chart_svg(&chart, 620, 340)?,
        caption: "Every candidate scored in the search (grid and golden-section points); the best is kept. The stopped-down lens's f-number search is in edof_optimisation.csv.".into(),
        data_file: Some("edof_optimisation.csv".into()),
    }))
}

/// The swept read noise nearest the nominal one.
fn nominal_read_noise(r: &EdofStudy) -> f64 {
    let s = &r.frame.settings;
    s.regimes_read_noise_e
        .iter()
        .copied()
        .min_by(|a, b| {
            (a - s.read_noise_e)
                .abs()
                .total_cmp(&(b - s.read_noise_e).abs())
        })
        .unwrap_or(s.read_noise_e)
}

fn regime_figure(r: &EdofStudy) -> ReportResult<Block> {
    let rn0 = nominal_read_noise(r);
    let series = r
        .candidates
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mut pts: Vec<(f64, f64)> = r
                .regimes
                .iter()
                .filter(|x| x.design == i && x.read_noise_e == rn0)
                .map(|x| (x.full_well_e, x.worst_psnr_db))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series {
                label: c.name.clone(),
                points: pts,
                dashed: c.kind.is_stopped(),
            }
        })
        .collect();
    let chart = Chart {
        title: format!("Worst-case PSNR against light level (read noise {rn0} e⁻)"),
        x_label: "full well = signal at scene value 1 (e⁻)".into(),
        y_label: "worst PSNR (dB)".into(),
        series,
        markers: vec![Marker {
            label: "nominal".into(),
            x: r.frame.settings.full_well_e,
        }],
        log_y: false,
        y_range: None,
    };
    Ok(Block::Figure {
        svg: line_chart_log_x_svg(&chart, 620, 380)?,
        caption: "The noise regime decides: with little light and much read noise the coded designs' full aperture pays; when shot noise dominates, stopping down is hard to beat (Cossairt, Gupta & Nayar, IEEE TIP 2013).".into(),
        data_file: Some("edof_regimes.csv".into()),
    })
}

/// The regime map: rows = full well, columns = read noise; each cell the
/// best design and the coded designs that beat stopping down.
fn regime_table(r: &EdofStudy) -> Block {
    let s = &r.frame.settings;
    let map = r.summary().regime_map;
    let rows = s
        .regimes_full_well_e
        .iter()
        .map(|&fw| {
            let mut row = vec![format!("{fw}")];
            for &rn in &s.regimes_read_noise_e {
                let cell = map
                    .iter()
                    .find(|m| m.full_well_e == fw && m.read_noise_e == rn);
                row.push(match cell {
                    Some(m) => {
                        let best = m.best.as_deref().unwrap_or("—");
                        if m.coded_designs_beating_stopped.is_empty() {
                            format!("best: {best}; no coded design beats stopping down")
                        } else {
                            format!(
                                "best: {best}; beat stopping down: {}",
                                m.coded_designs_beating_stopped.join(", ")
                            )
                        }
                    }
                    None => "—".into(),
                });
            }
            row
        })
        .collect();
    Block::Table {
        header: std::iter::once("full well (e⁻) \\ read noise (e⁻)".to_string())
            .chain(s.regimes_read_noise_e.iter().map(|v| format!("{v}")))
            .collect(),
        rows,
    }
}

fn png_of(a: &Array2<f64>) -> ReportResult<Vec<u8>> {
    let std = a.as_standard_layout();
    gray_png(
        std.as_slice().unwrap_or(&[]),
        a.nrows(),
        a.ncols(),
        0.0,
        1.0,
    )
}

/// The scene, then each design's restored image at its worst distance.
fn sample_images(r: &EdofStudy, files: &mut Vec<(String, Vec<u8>)>) -> ReportResult<Block> {
    files.push(("edof_scene.png".into(), png_of(&r.frame.scene)?));
    let mut panels = vec![Block::Image {
        file: "edof_scene.png".into(),
        alt: "scene".into(),
        caption: "scene".into(),
        width: 150,
    }];
    for (c, sc) in r.candidates.iter().zip(&r.scored) {
        let Some(w) = sc
            .iter()
            .min_by(|a, b| a.row.psnr_db.total_cmp(&b.row.psnr_db))
        else {
            continue;
        };
        let name = format!("edof_{}_worst_restored.png", file_safe(&c.name));
        files.push((name.clone(), png_of(&w.restored)?));
        panels.push(Block::Image {
            file: name,
            alt: format!("{} restored", c.name),
            caption: format!(
                "{}: {:.2} dB at {:.4} m",
                c.name, w.row.psnr_db, w.row.distance_m
            ),
            width: 150,
        });
    }
    Ok(Block::Row(panels))
}

#[cfg(test)]
mod tests {
    use super::*;
    use aperture::edof::search::SearchEdge;

    #[test]
    fn parameters_print_every_value_and_none_for_absent_ones() {
        let p = Parameters::LogAsphere {
            span_waves: 4.2,
            designed_near_m: 1.5,
            designed_far_m: f64::INFINITY,
            searched: true,
            search_edge: None,
            span_cap_waves: None,
        };
        let t = parameters_text(&p);
        assert_eq!(
            t,
            "span_waves = 4.2000; designed_near_m = 1.5000; designed_far_m = inf; search_edge = none; span_cap_waves = none"
        );
        assert!(!t.contains("= ;") && !t.ends_with("= "), "{t}");
        let c = Parameters::Cubic {
            alpha_waves: 14.0,
            alpha_rad: 88.0,
            aperture: "square",
            searched: true,
            search_edge: Some(SearchEdge::Upper),
        };
        assert!(parameters_text(&c).ends_with("search_edge = upper"));
    }
}
