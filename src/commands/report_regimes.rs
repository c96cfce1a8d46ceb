//! The report's EDOF design-search and noise-regime section: the study of
//! `aperture edof` run on the first design's lens (its `[edof]` settings when
//! it has them, else the defaults on a 128² crop of the embedded camera
//! image), with the searched mask parameters, the restored quality against
//! distance, the noise-regime map and sample images.

use super::report_page::ExtraSection;
use anyhow::Result;
use aperture_io::design::Design;
use aperture_io::edof::EdofSettings;
use aperture_report::html::{Block, Section};
use aperture_report::image_map::gray_png;
use aperture_report::plots::{line_chart_log_x_svg, line_chart_svg, Chart, Marker, Series};
use aperture_workflows::edof::{CandidateKind, EdofSpec, EdofStudy};
use ndarray::Array2;
use serde_json::Value;

/// Side of the crop of the embedded scene (report speed).
pub const SCENE_SIDE: usize = 128;

/// The study and what the page needs of it.
pub struct RegimeStudy {
    /// Everything computed.
    pub result: EdofStudy,
    /// Its summary (also in report.json).
    pub summary: Value,
    /// Where the scene came from.
    pub scene_note: String,
}

/// Runs the study for the report.
pub fn run(design: &Design, progress: &indicatif::ProgressBar) -> Result<RegimeStudy> {
    let mut settings: EdofSettings = design.edof.clone().unwrap_or_default();
    settings.optimise_steps = settings.optimise_steps.min(7);
    let (scene, scene_note) = if let Some(p) = &settings.scene {
        let sys = &design.system;
        let sample = sys.spectrum.reference_m * sys.f_number / sys.sampling.padding;
        (
            super::edof::load_scene(&settings, sample, Default::default())?,
            format!("{}", p.display()),
        )
    } else {
        // the scene when the design names none: the centre of the embedded camera image
        let (crop, _) =
            super::scenes::centre_crop(&super::scenes::embedded_camera()?, SCENE_SIDE, SCENE_SIDE);
        let n = crop.nrows();
        (
            crop,
            format!("the centre {n}² of the embedded camera image (CC0)"),
        )
    };
    let spec = EdofSpec::new(design.clone(), settings, scene, None)?;
    let result = aperture_workflows::edof::run(&spec, &super::edof::Bar(progress))?;
    let summary = serde_json::to_value(result.summary())?;
    Ok(RegimeStudy {
        result,
        summary,
        scene_note,
    })
}

fn png_of(a: &Array2<f64>) -> Result<Vec<u8>, String> {
    let std = a.as_standard_layout();
    gray_png(
        std.as_slice().unwrap_or(&[]),
        a.nrows(),
        a.ncols(),
        0.0,
        1.0,
    )
    .map_err(String::from)
}

/// The section, the files it references and the console lines.
pub fn section(st: &RegimeStudy) -> Result<ExtraSection, String> {
    let r = &st.result;
    let f = &r.frame;
    let lens = f.camera.lens;
    let mut files = Vec::new();
    let mut blocks = Vec::new();
    let mut console = Vec::new();
    blocks.push(Block::Text(format!(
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
        st.scene_note,
        f.camera.sample_m() * 1e6,
        f.settings.full_well_e,
        f.settings.read_noise_e,
        f.settings.bits,
        f.settings.seed,
        f.settings.prior,
        lens.f_number,
    )));
    // quality against distance
    let mut series = Vec::new();
    for (c, sc) in r.candidates.iter().zip(&r.scored) {
        series.push(Series {
            label: c.name.clone(),
            points: sc
                .iter()
                .map(|s| (s.row.distance_m, s.row.psnr_db))
                .collect(),
            dashed: c.kind.is_stopped(),
        });
    }
    let chart = Chart {
        title: "Restored PSNR against object distance (searched designs)".into(),
        x_label: "object distance (m)".into(),
        y_label: "PSNR (dB)".into(),
        series,
        markers: vec![Marker {
            label: "focus = filter distance".into(),
            x: lens.focus_m,
        }],
        log_y: false,
        y_range: None,
    };
    files.push(("edof_search.csv".into(), r.quality_csv().into_bytes()));
    blocks.push(Block::Figure {
        svg: line_chart_svg(&chart, 620, 380)?,
        caption:
            "Restored PSNR against distance for the searched designs and both stopped-down lenses."
                .into(),
        data_file: Some("edof_search.csv".into()),
    });
    // design table
    let mut rows = Vec::new();
    for d in st.summary["designs"].as_array().into_iter().flatten() {
        let num = |k: &str| {
            d[k].as_f64()
                .map(|v| format!("{v:.2}"))
                .unwrap_or("—".into())
        };
        let range = d["range_above_threshold_m"]
            .as_array()
            .map(|a| {
                format!(
                    "{:.4}–{:.4}",
                    a[0].as_f64().unwrap_or(f64::NAN),
                    a[1].as_f64().unwrap_or(f64::NAN)
                )
            })
            .unwrap_or_else(|| "—".into());
        rows.push(vec![
            d["name"].as_str().unwrap_or("").to_string(),
            num("f_number"),
            d["light_fraction"]
                .as_f64()
                .map(|v| format!("{v:.3}"))
                .unwrap_or_default(),
            d["parameters"]
                .as_object()
                .map(|m| {
                    m.iter()
                        .filter(|(k, _)| k.as_str() != "searched")
                        .map(|(k, v)| match v.as_f64() {
                            Some(x) => format!("{k} = {x:.4}"),
                            None => format!("{k} = {}", v.as_str().unwrap_or("")),
                        })
                        .collect::<Vec<_>>()
                        .join("; ")
                })
                .unwrap_or_default(),
            num("worst_psnr_db"),
            d["worst_ssim"]
                .as_f64()
                .map(|v| format!("{v:.3}"))
                .unwrap_or_default(),
            num("psnr_at_focus_db"),
            range,
        ]);
        console.push(format!(
            "EDOF {:<16} worst PSNR {} dB",
            d["name"].as_str().unwrap_or(""),
            num("worst_psnr_db")
        ));
    }
    blocks.push(Block::Table {
        header: [
            "design",
            "f-number",
            "light (relative)",
            "parameters",
            "worst PSNR (dB)",
            "worst SSIM",
            "PSNR at focus (dB)",
            &format!("range with PSNR ≥ {} dB (m)", f.settings.threshold_db),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows,
    });
    // search curves
    let mut search_series = Vec::new();
    for kind in [CandidateKind::Cubic, CandidateKind::LogAsphere] {
        let mut pts: Vec<(f64, f64)> = r
            .search
            .iter()
            .filter(|s| s.kind == kind)
            .map(|s| (s.value, s.worst_psnr_db))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        if !pts.is_empty() {
            search_series.push(Series {
                label: match kind {
                    CandidateKind::Cubic => "cubic: α (waves)".into(),
                    _ => "log asphere: designed half-range (waves of W20)".into(),
                },
                points: pts,
                dashed: false,
            });
        }
    }
    files.push(("edof_optimisation.csv".into(), r.search_csv().into_bytes()));
    if !search_series.is_empty() {
        let chart = Chart {
            title: "Mask search: worst-case PSNR over the range".into(),
            x_label: "parameter (waves)".into(),
            y_label: "worst PSNR (dB)".into(),
            series: search_series,
            markers: vec![],
            log_y: false,
            y_range: None,
        };
        blocks.push(Block::Figure {
            svg: line_chart_svg(&chart, 620, 340)?,
            caption: "Every candidate scored in the search (grid and golden-section points); the best is kept. The stopped-down lens's f-number search is in edof_optimisation.csv.".into(),
            data_file: Some("edof_optimisation.csv".into()),
        });
    }
    // regime sweep: worst PSNR against full well at the nominal read noise, per design
    let rn0 = f
        .settings
        .regimes_read_noise_e
        .iter()
        .copied()
        .min_by(|a, b| {
            (a - f.settings.read_noise_e)
                .abs()
                .total_cmp(&(b - f.settings.read_noise_e).abs())
        })
        .unwrap_or(f.settings.read_noise_e);
    let mut reg_series = Vec::new();
    for (i, c) in r.candidates.iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = r
            .regimes
            .iter()
            .filter(|x| x.design == i && x.read_noise_e == rn0)
            .map(|x| (x.full_well_e, x.worst_psnr_db))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        reg_series.push(Series {
            label: c.name.clone(),
            points: pts,
            dashed: c.kind.is_stopped(),
        });
    }
    files.push(("edof_regimes.csv".into(), r.regimes_csv().into_bytes()));
    let chart = Chart {
        title: format!("Worst-case PSNR against light level (read noise {rn0} e⁻)"),
        x_label: "full well = signal at scene value 1 (e⁻)".into(),
        y_label: "worst PSNR (dB)".into(),
        series: reg_series,
        markers: vec![Marker {
            label: "nominal".into(),
            x: f.settings.full_well_e,
        }],
        log_y: false,
        y_range: None,
    };
    blocks.push(Block::Figure {
        svg: line_chart_log_x_svg(&chart, 620, 380)?,
        caption: "The noise regime decides: with little light and much read noise the coded designs' full aperture pays; when shot noise dominates, stopping down is hard to beat (Cossairt, Gupta & Nayar, IEEE TIP 2013).".into(),
        data_file: Some("edof_regimes.csv".into()),
    });
    // regime map table: rows = full well, columns = read noise
    let mut map_rows = Vec::new();
    for &fw in &f.settings.regimes_full_well_e {
        let mut row = vec![format!("{fw}")];
        for &rn in &f.settings.regimes_read_noise_e {
            let cell = st.summary["regime_map"]
                .as_array()
                .into_iter()
                .flatten()
                .find(|m| {
                    m["full_well_e"].as_f64() == Some(fw) && m["read_noise_e"].as_f64() == Some(rn)
                });
            let text = match cell {
                Some(m) => {
                    let best = m["best"].as_str().unwrap_or("—");
                    let beats: Vec<&str> = m["coded_designs_beating_stopped"]
                        .as_array()
                        .into_iter()
                        .flatten()
                        .filter_map(|v| v.as_str())
                        .collect();
                    if beats.is_empty() {
                        format!("best: {best}; no coded design beats stopping down")
                    } else {
                        format!("best: {best}; beat stopping down: {}", beats.join(", "))
                    }
                }
                None => "—".into(),
            };
            row.push(text);
        }
        map_rows.push(row);
    }
    blocks.push(Block::Table {
        header: std::iter::once("full well (e⁻) \\ read noise (e⁻)".to_string())
            .chain(
                f.settings
                    .regimes_read_noise_e
                    .iter()
                    .map(|v| format!("{v}")),
            )
            .collect(),
        rows: map_rows,
    });
    // sample images: the scene, then each design's restored image at its worst distance
    files.push(("edof_scene.png".into(), png_of(&f.scene)?));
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
        let name = format!(
            "edof_{}_worst_restored.png",
            crate::output::file_safe(&c.name)
        );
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
    blocks.push(Block::Row(panels));
    Ok(ExtraSection {
        section: Section {
            id: "edof-search".into(),
            title: "EDOF: mask search, stopping down and noise regimes".into(),
            blocks,
        },
        files,
        console,
        json: ("edof_study".into(), st.summary.clone()),
        after: Some("edof"),
    })
}
