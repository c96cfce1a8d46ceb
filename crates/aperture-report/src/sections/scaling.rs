//! The report's aperture-scaling section (Brady §10.3–10.4.1): resolvable
//! spots per axis against lens scale, ideal and under Lohmann's empirical
//! f/# ∝ F^(1/3) rule, with every design and lenslet array placed on it.
//! Model and conventions: [`aperture::scaling`]. (Its `report.json` entry,
//! `aperture_scaling`, is still built with `json!`.)

use crate::html::{Block, Section};
use crate::plots::{line_chart_log_x_svg, Chart, Series};
use crate::section::ReportSection;
use crate::ReportResult;
use aperture::scaling::{
    place_array, place_design, scaling_curve, ArrayDesign, LensDesign, ScalingModel,
};
use aperture_io::design::Design;
use aperture_io::multiaperture::MultiapertureDesign;
use serde_json::json;

/// Field width over focal length used for every design (about a 28° full
/// field): the designs do not state a detector size.
pub const FIELD_RATIO: f64 = 0.5;

/// The section and its data.
///
/// # Errors
/// A design the scaling model refuses, drawing the chart.
pub fn section(designs: &[Design], arrays: &[MultiapertureDesign]) -> ReportResult<ReportSection> {
    let lam = designs
        .first()
        .map_or(550e-9, |d| d.system.spectrum.reference_m);
    let model = ScalingModel {
        wavelength_m: lam,
        field_ratio: FIELD_RATIO,
        ..ScalingModel::default()
    };
    let rule = model.rule;
    let curve = scaling_curve(&model, 1e-3, 1.0, 61)?;
    let mut csv = String::from(
        "focal_length_m,field_width_m,ideal_f_number,ideal_spots_per_axis,lohmann_f_number,lohmann_spots_per_axis\n",
    );
    for r in &curve {
        csv.push_str(&format!(
            "{:.6e},{:.6e},{},{:.6e},{:.6},{:.6e}\n",
            r.focal_length_m,
            r.field_width_m,
            r.ideal_f_number,
            r.ideal_spots_per_axis,
            r.lohmann_f_number,
            r.lohmann_spots_per_axis
        ));
    }
    let mut series = vec![
        Series {
            label: format!("ideal, f/{} at every scale", rule.f_number_ref),
            points: curve
                .iter()
                .map(|r| (r.focal_length_m * 1e3, r.ideal_spots_per_axis))
                .collect(),
            dashed: true,
        },
        Series {
            label: "Lohmann: f/# ∝ F^(1/3)".into(),
            points: curve
                .iter()
                .map(|r| (r.focal_length_m * 1e3, r.lohmann_spots_per_axis))
                .collect(),
            dashed: false,
        },
    ];
    let mut rows = Vec::new();
    let mut placed = Vec::new();
    for d in designs {
        let s = &d.system;
        let ld = LensDesign {
            focal_length_m: s.focal_length_m,
            f_number: s.f_number,
            field_width_m: FIELD_RATIO * s.focal_length_m,
            wavelength_m: s.spectrum.reference_m,
            pixel_pitch_m: s.detector.map(|dt| dt.pixel_pitch_m),
        };
        let p = place_design(&ld, &rule)?;
        series.push(Series {
            label: d.name.clone(),
            // a vertical mark spanning a factor two around the design's spots
            points: vec![
                (p.focal_length_m * 1e3, p.optical_spots_per_axis / 1.6),
                (p.focal_length_m * 1e3, p.optical_spots_per_axis * 1.6),
            ],
            dashed: false,
        });
        rows.push(vec![
            d.name.clone(),
            format!("{:.1}", p.camera_length_m * 1e3),
            format!("{:.2}", p.f_number),
            format!("{:.0}", p.optical_spots_per_axis),
            p.detector_spots_per_axis
                .map(|v| format!("{v:.0}"))
                .unwrap_or_else(|| "—".into()),
            format!("{:.0}", p.spots_per_axis),
            format!("{:.2}", p.lohmann_f_number),
            format!("{:.0}", p.lohmann_spots_per_axis),
            format!("{:.2}", p.relative_to_lohmann),
        ]);
        placed.push(json!({ "name": d.name, "camera_length_mm": p.camera_length_m * 1e3, "f_number": p.f_number, "field_width_mm": p.field_width_m * 1e3, "optical_spots_per_axis": p.optical_spots_per_axis, "detector_spots_per_axis": p.detector_spots_per_axis, "spots_per_axis": p.spots_per_axis, "lohmann_f_number": p.lohmann_f_number, "lohmann_spots_per_axis": p.lohmann_spots_per_axis, "relative_to_lohmann": p.relative_to_lohmann }));
    }
    // a lenslet array: K sub-lenses of focal length M·F of the first design, same f/#,
    // pixels of Δ·λN, combined by digital superresolution up to √K per axis
    if let (Some(d0), true) = (designs.first(), !arrays.is_empty()) {
        for a in arrays {
            let sys = &a.system;
            let s0 = &d0.system;
            let f_sub = sys.magnification() * s0.focal_length_m;
            let sub = LensDesign {
                focal_length_m: f_sub,
                f_number: s0.f_number,
                field_width_m: FIELD_RATIO * f_sub,
                wavelength_m: s0.spectrum.reference_m,
                pixel_pitch_m: Some(
                    sys.pixel_pitch_lambda_fnum() * s0.spectrum.reference_m * s0.f_number,
                ),
            };
            let k = sys.aperture_count();
            let ad = ArrayDesign {
                sub,
                apertures: k,
                superresolution_factor: (k as f64).sqrt(),
            };
            let p = place_array(&ad, &rule)?;
            rows.push(vec![
                format!("{} ({k} lenslets at M = {})", a.name, sys.magnification()),
                format!("{:.1}", p.camera_length_m * 1e3),
                format!("{:.2}", p.sub.f_number),
                format!("{:.0} per lenslet", p.sub.optical_spots_per_axis),
                p.sub
                    .detector_spots_per_axis
                    .map(|v| format!("{v:.0} per lenslet"))
                    .unwrap_or_else(|| "—".into()),
                format!(
                    "{:.0} combined ({:?}-limited)",
                    p.combined_spots_per_axis, p.limit
                ),
                format!("{:.2}", p.sub.lohmann_f_number),
                format!("{:.0}", p.sub.lohmann_spots_per_axis),
                format!("{:.2}", p.sub.relative_to_lohmann),
            ]);
            placed.push(json!({ "name": a.name, "lenslets": k, "camera_length_mm": p.camera_length_m * 1e3, "sub_optical_spots_per_axis": p.sub.optical_spots_per_axis, "sub_detector_spots_per_axis": p.sub.detector_spots_per_axis, "combined_spots_per_axis": p.combined_spots_per_axis, "limit": format!("{:?}", p.limit) }));
        }
    }
    let chart = Chart {
        title: "Resolvable spots per axis against lens scale".into(),
        x_label: "focal length F ≈ camera length (mm)".into(),
        y_label: "spots per axis W/(λN)".into(),
        series,
        markers: vec![],
        log_y: true,
        y_range: None,
    };
    let blocks = vec![
        Block::Text(format!(
            "Spots per axis N = W/(λ·f/#): the field width W over the diffraction spot λN, the space–bandwidth product of the field (Nyquist sampling needs twice as many pixels). At a fixed angular field (W = {FIELD_RATIO}·F here, about 28°) an ideal lens family at constant f/# gains spots in proportion to its size; Lohmann's empirical scaling (A. W. Lohmann, Appl. Opt. 28, 4996 (1989)) lets the f-number grow as F^(1/3) to hold aberrations, so the spots grow only as F^(2/3). Anchor of the rule: f/{} at F = {:.0} mm (an assumption, stated). Each design is placed at its own focal length; a lenslet array is shorter by M and recovers resolution digitally (at most √K per axis).",
            rule.f_number_ref,
            rule.focal_length_ref_m * 1e3
        )),
        Block::Figure {
            svg: line_chart_log_x_svg(&chart, 620, 400)?,
            caption: "Log–log: slope 1 for the ideal family, 2/3 under Lohmann's rule; each design is a vertical mark (×1.6 about its optical spots per axis) at its focal length.".into(),
            data_file: Some("scaling.csv".into()),
        },
        Block::Table {
            header: [
                "design",
                "camera length ≈ F (mm)",
                "f/#",
                "optical spots per axis",
                "detector spots per axis W/(2p)",
                "delivered",
                "Lohmann f/# at this F",
                "Lohmann spots per axis",
                "design / Lohmann",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            rows,
        },
    ];
    Ok(ReportSection {
        section: Section {
            id: "scaling".into(),
            title: "Aperture scaling".into(),
            blocks,
        },
        files: vec![("scaling.csv".into(), csv.into_bytes())],
        console: Vec::new(),
        json: (
            "aperture_scaling".into(),
            json!({ "field_ratio": FIELD_RATIO, "lohmann_f_number_ref": rule.f_number_ref, "lohmann_focal_length_ref_mm": rule.focal_length_ref_m * 1e3, "lohmann_exponent": rule.exponent, "designs": placed }),
        ),
        after: None,
    })
}
