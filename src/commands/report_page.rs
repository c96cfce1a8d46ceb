//! Assembles the report page, its JSON and its side files from computed results.

use super::report_edof::{worst, EdofStudy};
use aperture::analytic::circular_mtf;
use aperture::dof::{depth_of_focus_m, dof_limits, hyperfocal_m};
use aperture::through_focus::ThroughFocus;
use aperture_io::design::Design;
use aperture_io::multiaperture::MultiapertureDesign;
use aperture_report::html::{render, Block, Page, Section};
use aperture_report::image_map::{colorbar_png, log_png};
use aperture_report::plots::{line_chart_svg, Chart, Marker, Series};
use aperture_workflows::multiaperture::Analysis;
use aperture_workflows::psf::PsfResult;
use serde_json::{json, Value};

/// Everything computed for one design.
pub struct DesignResult {
    pub design: Design,
    pub file_name: String,
    pub psf: PsfResult,
    pub tf: ThroughFocus,
    pub tf_csv: String,
    pub tf_summary: Value,
    pub mtf_csv: String,
}

/// The rendered report.
pub struct ReportPage {
    pub html: String,
    pub json: Value,
    pub files: Vec<(String, Vec<u8>)>,
    pub console: Vec<String>,
}

/// Decades of the log PSF images.
const DECADES: f64 = 4.0;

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

fn f3(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3}")
    } else {
        "—".into()
    }
}

fn f4(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "—".into()
    }
}

/// Central crop of a PSF holding 99% of its energy (with margin), at least ±16 λN.
fn crop(r: &DesignResult) -> (Vec<f64>, usize) {
    let p = &r.psf.psf;
    let m = p.grid.cols;
    let lam_n = p.reference_wavelength_m * p.f_number;
    let radius = (p.encircled_radius(0.99) * 1.3).max(16.0 * lam_n);
    let half = ((radius / p.grid.dx).ceil() as usize).min(m / 2);
    let c = m / 2;
    let (lo, n) = (c - half, (2 * half).min(m - (c - half)));
    let mut out = Vec::with_capacity(n * n);
    for i in lo..lo + n {
        for j in lo..lo + n {
            out.push(p.data[[i, j]]);
        }
    }
    (out, n)
}

/// Builds the report from the results, in the order given.
/// A section computed outside this file, placed after the EDOF section, with
/// its files, console lines and its entry of report.json.
pub struct ExtraSection {
    /// The section.
    pub section: Section,
    /// Files it references.
    pub files: Vec<(String, Vec<u8>)>,
    /// Console lines.
    pub console: Vec<String>,
    /// Key and value in report.json.
    pub json: (String, Value),
    /// Id of the section it follows (`None`: the end of the page).
    pub after: Option<&'static str>,
}

pub fn build_page(
    results: &[DesignResult],
    arrays: &[(MultiapertureDesign, Analysis)],
    edof: &EdofStudy,
    extras: Vec<ExtraSection>,
) -> Result<ReportPage, String> {
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    let mut console = Vec::new();
    let mut sections = Vec::new();
    let mut json_designs = Vec::new();

    // --- systems
    let header: Vec<String> = std::iter::once("quantity".to_string())
        .chain(results.iter().map(|r| r.design.name.clone()))
        .collect();
    let row = |name: &str, f: &dyn Fn(&DesignResult) -> String| -> Vec<String> {
        std::iter::once(name.to_string())
            .chain(results.iter().map(f))
            .collect()
    };
    let sys_rows = vec![
        row("wavelengths (nm)", &|r| {
            r.design
                .system
                .spectrum
                .wavelengths_m
                .iter()
                .map(|l| format!("{:.1}", l * 1e9))
                .collect::<Vec<_>>()
                .join(", ")
        }),
        row("focal length (mm)", &|r| {
            format!("{:.3}", r.design.system.focal_length_m * 1e3)
        }),
        row("f-number N = F/D", &|r| {
            format!("{:.3}", r.design.system.f_number)
        }),
        row("pupil width D (mm)", &|r| {
            format!("{:.3}", r.design.system.diameter_m() * 1e3)
        }),
        row("pupil shape", &|r| {
            r.design.system.pupil.aperture.name().to_string()
        }),
        row("phase terms", &|r| {
            let t: Vec<&str> = r
                .design
                .system
                .pupil
                .phase
                .iter()
                .map(|p| p.name())
                .collect();
            if t.is_empty() {
                "none".into()
            } else {
                t.join(" + ")
            }
        }),
        row("pupil samples × padding Q", &|r| {
            format!(
                "{} × {}",
                r.design.system.sampling.pupil_samples, r.design.system.sampling.padding
            )
        }),
        row("PSF sample (µm)", &|r| {
            format!("{:.4}", r.psf.psf.sample_um())
        }),
        row("cutoff 1/(λN) (cycles/mm)", &|r| {
            format!("{:.1}", r.design.system.cutoff_cyc_per_m() * 1e-3)
        }),
        row(
            "pixel pitch (µm), fill factor",
            &|r| match r.design.system.detector {
                Some(d) => format!("{:.2}, {:.2}", d.pixel_pitch_m * 1e6, d.fill_factor),
                None => "no detector".into(),
            },
        ),
    ];
    sections.push(Section {
        id: "systems".into(),
        title: "Systems as specified".into(),
        blocks: vec![Block::Table {
            header: header.clone(),
            rows: sys_rows,
        }],
    });

    // --- depth of field
    let mut dof_rows = Vec::new();
    let mut dof_json = Vec::new();
    for r in results {
        let s = &r.design.system;
        let lam = s.spectrum.reference_m;
        // circle of confusion: two pixels, or the Airy diameter without a detector
        let (coc_m, coc_rule) = match s.detector {
            Some(d) => (2.0 * d.pixel_pitch_m, "2 pixels"),
            None => (
                2.0 * aperture::analytic::J1_FIRST_ZERO / std::f64::consts::PI * lam * s.f_number,
                "Airy diameter",
            ),
        };
        let h = hyperfocal_m(s.focal_length_m, s.f_number, coc_m);
        let lim = dof_limits(s.focal_length_m, s.f_number, coc_m, h);
        let dz_per_wave_um = 8.0 * s.f_number * s.f_number * lam * 1e6;
        let range = strehl_range(&r.tf.w20_waves, &r.tf.strehl, 0.8);
        let dl_dof_um = range.map(|(a, b)| (b - a) * dz_per_wave_um);
        dof_rows.push(vec![
            r.design.name.clone(),
            format!("{:.1} ({coc_rule})", coc_m * 1e6),
            format!("{h:.3}"),
            format!("{:.3}", lim.near_m),
            format!("±{:.2}", depth_of_focus_m(s.f_number, coc_m) * 0.5e6),
            dl_dof_um
                .map(|v| format!("{v:.2}"))
                .unwrap_or_else(|| "Strehl < 0.8 everywhere".into()),
        ]);
        dof_json.push(json!({
            "name": r.design.name, "coc_um": coc_m * 1e6, "coc_rule": coc_rule, "hyperfocal_m": h, "near_at_hyperfocal_m": lim.near_m,
            "geometric_depth_of_focus_um": depth_of_focus_m(s.f_number, coc_m) * 1e6,
            "strehl_0_8_depth_of_focus_um": dl_dof_um, "strehl_0_8_w20_range_waves": range.map(|(a, b)| vec![a, b]),
        }));
    }
    sections.push(Section {
        id: "dof".into(),
        title: "Depth of field".into(),
        blocks: vec![
            Block::Text("Thin lens in air, exact hyperfocal distance H = F²/(N·C) + F (Brady eq. 10.3 drops the + F); focused at H, everything from the near limit to infinity is within the circle of confusion C. The diffraction-limited depth of focus is the image-space range over which the Strehl ratio stays at or above 0.8 (W20 = Δz/(8N²)).".into()),
            Block::Table {
                header: ["design", "C (µm)", "hyperfocal H (m)", "near limit at H (m)", "geometric depth of focus ±N·C (µm)", "Strehl ≥ 0.8 depth of focus (µm)"].iter().map(|s| s.to_string()).collect(),
                rows: dof_rows,
            },
        ],
    });

    // --- PSF images
    let mut psf_blocks = Vec::new();
    for r in results {
        let (data, n) = crop(r);
        let png = log_png(&data, n, n, DECADES)?;
        let file = format!("psf_{}.png", r.file_name);
        files.push((file.clone(), png));
        let width_um = n as f64 * r.psf.psf.sample_um();
        psf_blocks.push(Block::Image {
            file,
            alt: format!("PSF of {}", r.design.name),
            caption: format!("{}: PSF at focus, central {:.1} µm × {:.1} µm ({n}² samples of {:.3} µm), log10 scale over {DECADES} decades below the peak; Strehl {:.4}.", r.design.name, width_um, width_um, r.psf.psf.sample_um(), r.psf.psf.strehl),
            width: 280,
        });
    }
    files.push(("colorbar.png".into(), colorbar_png(256, 16)?));
    sections.push(Section {
        id: "psf".into(),
        title: "Point-spread functions".into(),
        blocks: vec![
            Block::Row(psf_blocks),
            Block::Image {
                file: "colorbar.png".into(),
                alt: "colour scale".into(),
                caption: format!("Colour scale: left 10^-{DECADES} of the peak, right the peak."),
                width: 256,
            },
        ],
    });

    // --- MTF at focus
    let mut mtf_blocks = Vec::new();
    for r in results {
        let sl = r.psf.mtf.slices();
        let cutoff = r.psf.mtf.cutoff_cyc_per_m;
        let keep: Vec<usize> = (0..sl.freq_cyc_per_m.len())
            .filter(|k| sl.freq_norm[*k] <= 1.0 + 1e-9)
            .collect();
        let pts = |v: &[f64]| {
            keep.iter()
                .map(|k| (sl.freq_cyc_per_m[*k] * 1e-3, v[*k]))
                .collect::<Vec<_>>()
        };
        let mut series = vec![
            Series {
                label: "MTF x".into(),
                points: pts(&sl.x),
                dashed: false,
            },
            Series {
                label: "MTF y".into(),
                points: pts(&sl.y),
                dashed: false,
            },
        ];
        if r.design.system.pupil.aperture.is_circular()
            || r.design.system.pupil.aperture.name() == "circle"
        {
            series.push(Series {
                label: "diffraction limit (clear circle)".into(),
                points: keep
                    .iter()
                    .map(|k| (sl.freq_cyc_per_m[*k] * 1e-3, circular_mtf(sl.freq_norm[*k])))
                    .collect(),
                dashed: true,
            });
        }
        let mut markers = Vec::new();
        if let Some(d) = r.design.system.detector {
            series.push(Series {
                label: "system x (× pixel)".into(),
                points: keep
                    .iter()
                    .map(|k| {
                        (
                            sl.freq_cyc_per_m[*k] * 1e-3,
                            sl.x[*k] * d.mtf_1d(sl.freq_cyc_per_m[*k]),
                        )
                    })
                    .collect(),
                dashed: false,
            });
            if d.nyquist_cyc_per_m() < cutoff {
                markers.push(Marker {
                    label: format!("detector Nyquist {:.0}/mm", d.nyquist_cyc_per_m() * 1e-3),
                    x: d.nyquist_cyc_per_m() * 1e-3,
                });
            }
        }
        let chart = Chart {
            title: format!("{}: MTF at focus", r.design.name),
            x_label: "spatial frequency (cycles/mm)".into(),
            y_label: "MTF".into(),
            series,
            markers,
            log_y: false,
            y_range: Some((0.0, 1.05)),
        };
        let file = format!("mtf_{}.csv", r.file_name);
        files.push((file.clone(), r.mtf_csv.clone().into_bytes()));
        mtf_blocks.push(Block::Figure { svg: line_chart_svg(&chart, 520, 340)?, caption: format!("{}: optical MTF (1 at zero frequency) along x and y; cutoff 1/(λN) = {:.0} cycles/mm.", r.design.name, cutoff * 1e-3), data_file: Some(file) });
    }
    sections.push(Section {
        id: "mtf".into(),
        title: "MTF at focus".into(),
        blocks: vec![Block::Row(mtf_blocks)],
    });

    // --- through focus
    let mut tf_blocks = Vec::new();
    let strehl_chart = Chart {
        title: "Strehl ratio through focus".into(),
        x_label: "defocus W20 (waves at the pupil edge)".into(),
        y_label: "Strehl ratio".into(),
        series: results
            .iter()
            .map(|r| Series {
                label: r.design.name.clone(),
                points: r
                    .tf
                    .w20_waves
                    .iter()
                    .copied()
                    .zip(r.tf.strehl.iter().copied())
                    .collect(),
                dashed: false,
            })
            .collect(),
        markers: vec![],
        log_y: false,
        y_range: Some((0.0, 1.05)),
    };
    let mut strehl_csv = String::from("w20_waves");
    for r in results {
        strehl_csv.push_str(&format!(",strehl_{}", r.file_name));
    }
    strehl_csv.push('\n');
    for (k, w) in results[0].tf.w20_waves.iter().enumerate() {
        strehl_csv.push_str(&format!("{w:.6}"));
        for r in results {
            strehl_csv.push_str(&format!(
                ",{:.8e}",
                r.tf.strehl.get(k).copied().unwrap_or(f64::NAN)
            ));
        }
        strehl_csv.push('\n');
    }
    files.push(("strehl_through_focus.csv".into(), strehl_csv.into_bytes()));
    tf_blocks.push(Block::Figure { svg: line_chart_svg(&strehl_chart, 520, 340)?, caption: "Strehl ratio (intensity at the chief-ray point over the aberration-free peak) against defocus.".into(), data_file: Some("strehl_through_focus.csv".into()) });
    for r in results {
        let series =
            r.tf.frequencies_cyc_per_m
                .iter()
                .enumerate()
                .map(|(k, f)| Series {
                    label: format!("{:.0} cycles/mm", f * 1e-3),
                    points: r
                        .tf
                        .w20_waves
                        .iter()
                        .zip(&r.tf.mtf_x)
                        .map(|(w, m)| (*w, m[k]))
                        .collect(),
                    dashed: false,
                })
                .collect();
        let chart = Chart {
            title: format!("{}: MTF through focus", r.design.name),
            x_label: "defocus W20 (waves)".into(),
            y_label: "MTF along x".into(),
            series,
            markers: vec![],
            log_y: false,
            y_range: Some((0.0, 1.05)),
        };
        let file = format!("through_focus_{}.csv", r.file_name);
        files.push((file.clone(), r.tf_csv.clone().into_bytes()));
        tf_blocks.push(Block::Figure {
            svg: line_chart_svg(&chart, 520, 340)?,
            caption: format!(
                "{}: MTF along x at the design's frequencies against defocus.",
                r.design.name
            ),
            data_file: Some(file),
        });
    }
    sections.push(Section {
        id: "through-focus".into(),
        title: "Through focus".into(),
        blocks: vec![Block::Row(tf_blocks)],
    });

    // --- verdict: the common comparison frequency is the last one of every design's list (see report.rs)
    let f_ref = results[0]
        .tf
        .frequencies_cyc_per_m
        .last()
        .copied()
        .unwrap_or(f64::NAN);
    let mut verdict_rows = Vec::new();
    let mut verdict_json = Vec::new();
    let light0 = pupil_light(&results[0]);
    for r in results {
        let s = &r.design.system;
        let worst = worst_mtf_within(r, 1.0);
        let range = strehl_range(&r.tf.w20_waves, &r.tf.strehl, 0.8);
        let light = pupil_light(r) / light0;
        // worst restored PSNR over the EDOF range (the Siemens-star study, one filter per design)
        let worst_psnr = edof
            .curves
            .iter()
            .find(|c| c.name == r.design.name)
            .and_then(super::report_edof::worst)
            .map(|w| w.0);
        // depth-of-field range: the hyperfocal near limit to infinity, as in the depth-of-field table
        let near = dof_json
            .iter()
            .find(|d| d["name"] == r.design.name.as_str())
            .and_then(|d| d["near_at_hyperfocal_m"].as_f64());
        verdict_rows.push(vec![
            r.design.name.clone(),
            f4(r.psf.psf.strehl),
            range.map(|(a, b)| f3(b - a)).unwrap_or_else(|| "—".into()),
            f4(worst),
            worst_psnr
                .map(|p| format!("{p:.2}"))
                .unwrap_or_else(|| "—".into()),
            near.map(|n| format!("{n:.2} m – ∞"))
                .unwrap_or_else(|| "—".into()),
            f3(light),
            format!("{:.1}", s.focal_length_m * 1e3),
        ]);
        verdict_json.push(json!({ "name": r.design.name, "strehl_at_focus": r.psf.psf.strehl, "strehl_0_8_w20_width_waves": range.map(|(a, b)| b - a), "worst_mtf_within_1_wave": worst, "mtf_frequency_cyc_per_mm": f_ref * 1e-3, "worst_restored_psnr_db": worst_psnr, "depth_of_field_near_m": near, "light_collected_relative": light, "camera_length_mm": s.focal_length_m * 1e3 }));
        console.push(format!("{:<16} Strehl {:.4}  Strehl≥0.8 over {} waves  worst MTF@{:.0}/mm within ±1 wave {:.4}", r.design.name, r.psf.psf.strehl, range.map(|(a, b)| f3(b - a)).unwrap_or_else(|| "—".into()), f_ref * 1e-3, worst));
    }
    sections.push(Section {
        id: "verdict".into(),
        title: "Verdict".into(),
        blocks: vec![
            Block::Table {
                header: ["design", "Strehl at focus", "W20 width with Strehl ≥ 0.8 (waves)", &format!("worst MTF at {:.0} cycles/mm over |W20| ≤ 1 wave", f_ref * 1e-3), "worst restored PSNR over the EDOF range (dB)", "depth of field at the hyperfocal focus", "light collected (relative)", "camera length ≈ F (mm)"].iter().map(|s| s.to_string()).collect(),
                rows: verdict_rows,
            },
            Block::Text("Coded pupils (cubic, log asphere) trade peak contrast for contrast that holds through focus; their images need restoration: the EDOF sections below give the restored quality against object distance, the searched masks, the stopped-down alternative and the noise regimes where each wins.".into()),
        ],
    });

    // --- EDOF study
    let mut edof_json = Vec::new();
    {
        let mut series = Vec::new();
        let mut rows = Vec::new();
        let mut csv_text = String::from("design,distance_m,w20_waves,psnr_db,ssim\n");
        for c in &edof.curves {
            match &c.rows {
                Ok(r) => {
                    series.push(Series {
                        label: c.name.clone(),
                        points: r.iter().map(|q| (q.distance_m, q.psnr_db)).collect(),
                        dashed: c.name.starts_with("clear stopped"),
                    });
                    for q in r {
                        csv_text.push_str(&format!(
                            "{},{:.6},{:.6},{:.4},{:.5}\n",
                            c.name, q.distance_m, q.w20_waves, q.psnr_db, q.ssim
                        ));
                    }
                    let (wp, ws) = worst(c).unwrap_or((f64::NAN, f64::NAN));
                    rows.push(vec![c.name.clone(), format!("{wp:.2}"), format!("{ws:.3}")]);
                    edof_json.push(json!({ "design": c.name, "worst_psnr_db": wp, "worst_ssim": ws, "rows": r.iter().map(|q| json!({"distance_m": q.distance_m, "w20_waves": q.w20_waves, "psnr_db": q.psnr_db, "ssim": q.ssim})).collect::<Vec<_>>() }));
                }
                Err(e) => {
                    rows.push(vec![
                        c.name.clone(),
                        "—".into(),
                        format!("not computed: {e}"),
                    ]);
                    edof_json.push(json!({ "design": c.name, "error": e }));
                }
            }
        }
        files.push(("edof.csv".into(), csv_text.into_bytes()));
        let chart = Chart {
            title: "Restored PSNR against object distance".into(),
            x_label: "object distance (m)".into(),
            y_label: "PSNR (dB)".into(),
            series,
            markers: vec![Marker {
                label: "focus and filter distance".into(),
                x: super::report_edof::FOCUS_M,
            }],
            log_y: false,
            y_range: None,
        };
        sections.push(Section {
            id: "edof".into(),
            title: "Extended depth of field: restored quality".into(),
            blocks: vec![
                Block::Text(format!("A {n}² Siemens star (32 spokes) at each object distance, lens focused at {f} m, the range spanning W20 = +2 … −2 waves; {px}; noise {fw} e⁻ full well, {rn} e⁻ read noise, {b}-bit, seeded. Each design is restored with ONE Wiener filter built for its PSF at the focus distance, with the scene's own spectrum as prior (the same oracle prior for every design). The stopped-down clear lens covers the range geometrically (C = Airy diameter at the design f-number) and collects (N0/N)² of the light. Pupil sampling of the study: {ps} samples. Whether coding beats stopping down depends on the light level (Cossairt, Gupta & Nayar, IEEE TIP 2013): see the noise-regime map in the next section.", n = super::report_edof::SCENE, f = super::report_edof::FOCUS_M, fw = super::report_edof::NOISE.0, rn = super::report_edof::NOISE.1, b = super::report_edof::NOISE.2, ps = edof.pupil_samples, px = edof.pixel_note)),
                Block::Figure { svg: line_chart_svg(&chart, 620, 380)?, caption: "Restored PSNR against object distance, one filter per design.".into(), data_file: Some("edof.csv".into()) },
                Block::Table { header: ["design", "worst PSNR over the range (dB)", "worst SSIM"].iter().map(|s| s.to_string()).collect(), rows },
            ],
        });
    }

    let mut extra_json = Vec::new();
    let mut placed = Vec::new();
    for x in extras {
        placed.push((x.after, x.section));
        files.extend(x.files);
        console.extend(x.console);
        extra_json.push(x.json);
    }

    // --- multiaperture
    let mut ma_json = Vec::new();
    if !arrays.is_empty() {
        let mut blocks = vec![Block::Text("Lenslet arrays against the single full-size aperture with the same pixels (Brady §10.4, eqs. 10.47–10.48): system transfer function STF(u) = c·ĥ(u/M)·p̂(u/M) with equal étendue c = K·M² unless set, and the Wiener-filter error per frequency for flat signal and noise spectra, without and with aliasing noise (aliasing on the lattice of the sub-pixel-shifted array). Frequency u in units of the single aperture's cutoff 1/(λ f/#).".into())];
        let mut rows = Vec::new();
        for (d, an) in arrays {
            let fname = crate::output::file_safe(&d.name);
            let sys = &d.system;
            let lim = sys.single_aperture_aliasing_limit();
            let u = an.u();
            let plain: Vec<_> = an.mse.iter().map(|m| m.plain).collect();
            let aliased: Vec<_> = an.mse.iter().map(|m| m.aliased).collect();
            let stf_array: Vec<f64> = an.stf.iter().map(|r| r.stf_array).collect();
            let stf_single: Vec<f64> = an.stf.iter().map(|r| r.stf_single).collect();
            let sm = serde_json::to_value(&an.summary).map_err(|e| e.to_string())?;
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
            blocks.push(Block::Row(vec![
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
            ]));
            let g = |v: &Value| v.as_f64().map(f4).unwrap_or_else(|| "—".into());
            rows.push(vec![
                d.name.clone(),
                format!(
                    "{} × {}",
                    sys.apertures_per_axis(),
                    sys.apertures_per_axis()
                ),
                format!("{}", sys.magnification()),
                format!("{}", sys.pixel_pitch_lambda_fnum()),
                format!("{}", d.snr_db),
                g(&sm["excess_noise_factor_passes_2"]["of_cutoff"]),
                g(&sm["excess_noise_factor_passes_10"]["of_cutoff"]),
                g(&sm["fraction_of_aliasing_band_with_mse_below_0_1_sf"]),
                g(&sm["aliased_mse_crossover"]["of_cutoff"]),
            ]);
            ma_json.push(sm);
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
        sections.push(Section {
            id: "multiaperture".into(),
            title: "Multiaperture".into(),
            blocks,
        });
    }

    for (after, section) in placed {
        match after.and_then(|id| sections.iter().position(|s| s.id == id)) {
            Some(k) => sections.insert(k + 1, section),
            None => sections.push(section),
        }
    }
    for r in results {
        json_designs.push(
            json!({ "name": r.design.name, "psf": serde_json::to_value(&r.psf.summary).map_err(|e| e.to_string())?, "through_focus": r.tf_summary }),
        );
    }
    let mut json = json!({ "designs": json_designs, "depth_of_field": dof_json, "verdict": verdict_json, "w20_planes_waves": results[0].tf.w20_waves, "multiaperture": ma_json, "edof": edof_json, "edof_stopped_f_number": edof.stopped_f_number });
    for (k, v) in extra_json {
        json[k] = v;
    }
    let page = Page {
        title: "aperture: architect's report".into(),
        subtitle: format!("{} design(s): {}. All numbers are in report.json; each figure's data is in the CSV named under it.", results.len(), results.iter().map(|r| r.design.name.as_str()).collect::<Vec<_>>().join(", ")),
        sections,
    };
    Ok(ReportPage {
        html: render(&page),
        json,
        files,
        console,
    })
}

/// Light collected: the transmitting pupil area (m²), which for equal focal
/// lengths and object distances sets the flux on the detector.
fn pupil_light(r: &DesignResult) -> f64 {
    let s = &r.design.system;
    let n = s.sampling.pupil_samples;
    let dx = s.diameter_m() / n as f64;
    s.pupil.sample(n, s.diameter_m()).energy() * dx * dx
}

/// Smallest MTF along x at the common comparison frequency (the last of the
/// list) over the planes with |W20| ≤ `w_max`.
fn worst_mtf_within(r: &DesignResult, w_max: f64) -> f64 {
    r.tf.w20_waves
        .iter()
        .zip(&r.tf.mtf_x)
        .filter(|(w, _)| w.abs() <= w_max + 1e-12)
        .filter_map(|(_, m)| m.last().copied())
        .fold(f64::INFINITY, f64::min)
}
