//! The report's aperture-scaling section (Brady §10.3–10.4.1): resolvable
//! spots per axis against lens scale, ideal and under Lohmann's empirical
//! f/# ∝ F^(1/3) rule, with every design and lenslet array placed on it as a
//! mark of its own shape and colour (coincident marks spread sideways, a
//! table of the marks with the chart). Model and conventions:
//! [`aperture::scaling`].

use crate::html::{Block, Section};
use crate::plots::{line_chart_log_x_marks_svg, Chart, MarkShape, PointMark, Series};
use crate::results::cells;
use crate::section::ReportSection;
use crate::ReportResult;
use aperture::scaling::{
    place_array, place_design, scaling_curve, ArrayDesign, ArrayPlacement, LensDesign, LohmannRule,
    Placement, ScalingModel, ScalingRow,
};
use aperture_io::design::Design;
use aperture_io::multiaperture::MultiapertureDesign;
use serde::Serialize;

/// Field width over focal length used for every design (about a 28° full
/// field): the designs do not state a detector size.
pub const FIELD_RATIO: f64 = 0.5;

/// Marks closer than this factor in x are coincident and spread sideways.
const COINCIDENT: f64 = 1.02;
/// The factor between neighbouring spread marks (log x axis).
const SPREAD: f64 = 1.25;

/// A design's entry in `aperture_scaling.designs`.
#[derive(Debug, Clone, Serialize)]
pub struct LensEntry {
    /// Design name.
    pub name: String,
    /// Camera length ≈ F, mm.
    pub camera_length_mm: f64,
    /// f-number.
    pub f_number: f64,
    /// Field width, mm.
    pub field_width_mm: f64,
    /// W/(λN).
    pub optical_spots_per_axis: f64,
    /// W/(2p), with a detector.
    pub detector_spots_per_axis: Option<f64>,
    /// The smaller of the two.
    pub spots_per_axis: f64,
    /// Lohmann's f-number at this F.
    pub lohmann_f_number: f64,
    /// Lohmann's spots per axis at this F.
    pub lohmann_spots_per_axis: f64,
    /// Design over Lohmann.
    pub relative_to_lohmann: f64,
}

/// A lenslet array's entry in `aperture_scaling.designs`.
#[derive(Debug, Clone, Serialize)]
pub struct ArrayEntry {
    /// Array name.
    pub name: String,
    /// Lenslets K.
    pub lenslets: usize,
    /// Camera length ≈ M·F, mm.
    pub camera_length_mm: f64,
    /// W/(λN) of one lenslet.
    pub sub_optical_spots_per_axis: f64,
    /// W/(2p) of one lenslet.
    pub sub_detector_spots_per_axis: Option<f64>,
    /// Spots per axis after digital superresolution.
    pub combined_spots_per_axis: f64,
    /// What limits the combined spots.
    pub limit: String,
}

/// One entry of `aperture_scaling.designs`.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum ScalingEntry {
    /// An imaging design.
    Lens(LensEntry),
    /// A lenslet array.
    Array(ArrayEntry),
}

/// The `aperture_scaling` entry of `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct ScalingJson {
    /// Field width over focal length.
    pub field_ratio: f64,
    /// Lohmann's anchor f-number.
    pub lohmann_f_number_ref: f64,
    /// Lohmann's anchor focal length, mm.
    pub lohmann_focal_length_ref_mm: f64,
    /// Lohmann's exponent (1/3).
    pub lohmann_exponent: f64,
    /// The designs and arrays placed.
    pub designs: Vec<ScalingEntry>,
}

fn curve_csv(curve: &[ScalingRow]) -> String {
    let mut csv = String::from(
        "focal_length_m,field_width_m,ideal_f_number,ideal_spots_per_axis,lohmann_f_number,lohmann_spots_per_axis\n",
    );
    for r in curve {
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
    csv
}

fn curve_series(curve: &[ScalingRow], rule: &LohmannRule) -> Vec<Series> {
    let pts = |f: &dyn Fn(&ScalingRow) -> f64| {
        curve
            .iter()
            .map(|r| (r.focal_length_m * 1e3, f(r)))
            .collect()
    };
    vec![
        Series {
            label: format!("ideal, f/{} at every scale", rule.f_number_ref),
            points: pts(&|r| r.ideal_spots_per_axis),
            dashed: true,
        },
        Series {
            label: "Lohmann: f/# ∝ F^(1/3)".into(),
            points: pts(&|r| r.lohmann_spots_per_axis),
            dashed: false,
        },
    ]
}

fn lens_row(name: &str, p: &Placement) -> (Vec<String>, ScalingEntry) {
    let row = vec![
        name.to_string(),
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
    ];
    let entry = ScalingEntry::Lens(LensEntry {
        name: name.to_string(),
        camera_length_mm: p.camera_length_m * 1e3,
        f_number: p.f_number,
        field_width_mm: p.field_width_m * 1e3,
        optical_spots_per_axis: p.optical_spots_per_axis,
        detector_spots_per_axis: p.detector_spots_per_axis,
        spots_per_axis: p.spots_per_axis,
        lohmann_f_number: p.lohmann_f_number,
        lohmann_spots_per_axis: p.lohmann_spots_per_axis,
        relative_to_lohmann: p.relative_to_lohmann,
    });
    (row, entry)
}

/// A lenslet array: K sub-lenses of focal length M·F of the first design,
/// same f/#, pixels of Δ·λN, combined by digital superresolution up to √K
/// per axis.
fn place_lenslets(
    a: &MultiapertureDesign,
    d0: &Design,
    rule: &LohmannRule,
) -> ReportResult<ArrayPlacement> {
    let sys = &a.system;
    let s0 = &d0.system;
    let f_sub = sys.magnification() * s0.focal_length_m;
    let sub = LensDesign {
        focal_length_m: f_sub,
        f_number: s0.f_number,
        field_width_m: FIELD_RATIO * f_sub,
        wavelength_m: s0.spectrum.reference_m,
        pixel_pitch_m: Some(sys.pixel_pitch_lambda_fnum() * s0.spectrum.reference_m * s0.f_number),
    };
    let k = sys.aperture_count();
    let ad = ArrayDesign {
        sub,
        apertures: k,
        superresolution_factor: (k as f64).sqrt(),
    };
    Ok(place_array(&ad, rule)?)
}

fn array_row(a: &MultiapertureDesign, p: &ArrayPlacement) -> (Vec<String>, ScalingEntry) {
    let (k, m) = (a.system.aperture_count(), a.system.magnification());
    let row = vec![
        format!("{} ({k} lenslets at M = {m})", a.name),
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
    ];
    let entry = ScalingEntry::Array(ArrayEntry {
        name: a.name.clone(),
        lenslets: k,
        camera_length_mm: p.camera_length_m * 1e3,
        sub_optical_spots_per_axis: p.sub.optical_spots_per_axis,
        sub_detector_spots_per_axis: p.sub.detector_spots_per_axis,
        combined_spots_per_axis: p.combined_spots_per_axis,
        limit: format!("{:?}", p.limit),
    });
    (row, entry)
}

/// Point marks at `(x, y)` with their labels, one shape and colour each;
/// marks whose x agree within [`COINCIDENT`] are spread by [`SPREAD`]
/// steps about their common x so that none hides another. Returns the marks
/// and, per mark, whether it was moved.
pub fn spread_marks(points: &[(String, f64, f64)]) -> Vec<(PointMark, bool)> {
    let mut out: Vec<(PointMark, bool)> = points
        .iter()
        .enumerate()
        .map(|(i, (label, x, y))| {
            let mark = PointMark {
                label: label.clone(),
                x: *x,
                y: *y,
                shape: MarkShape::ALL[i % MarkShape::ALL.len()],
                colour: i,
            };
            (mark, false)
        })
        .collect();
    let mut done = vec![false; points.len()];
    for i in 0..points.len() {
        if done[i] {
            continue;
        }
        let group: Vec<usize> = (i..points.len())
            .filter(|&j| {
                !done[j] && (points[j].1 / points[i].1).max(points[i].1 / points[j].1) < COINCIDENT
            })
            .collect();
        let n = group.len();
        for (k, &j) in group.iter().enumerate() {
            done[j] = true;
            if n > 1 {
                let step = k as f64 - (n as f64 - 1.0) / 2.0;
                out[j].0.x = points[i].1 * SPREAD.powf(step);
                out[j].1 = true;
            }
        }
    }
    out
}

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
    let (mut rows, mut placed, mut points) = (Vec::new(), Vec::new(), Vec::new());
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
        points.push((
            d.name.clone(),
            p.focal_length_m * 1e3,
            p.optical_spots_per_axis,
        ));
        let (row, entry) = lens_row(&d.name, &p);
        rows.push(row);
        placed.push(entry);
    }
    if let Some(d0) = designs.first() {
        for a in arrays {
            let p = place_lenslets(a, d0, &rule)?;
            let label = format!("{} (combined)", a.name);
            points.push((label, p.camera_length_m * 1e3, p.combined_spots_per_axis));
            let (row, entry) = array_row(a, &p);
            rows.push(row);
            placed.push(entry);
        }
    }
    let marks = spread_marks(&points);
    let chart = Chart {
        title: "Resolvable spots per axis against lens scale".into(),
        x_label: "focal length F ≈ camera length (mm)".into(),
        y_label: "spots per axis W/(λN)".into(),
        series: curve_series(&curve, &rule),
        markers: vec![],
        log_y: true,
        y_range: None,
    };
    let only_marks: Vec<PointMark> = marks.iter().map(|(m, _)| m.clone()).collect();
    let blocks = vec![
        Block::Text(format!(
            "Spots per axis N = W/(λ·f/#): the field width W over the diffraction spot λN, the space–bandwidth product of the field (Nyquist sampling needs twice as many pixels). At a fixed angular field (W = {FIELD_RATIO}·F here, about 28°) an ideal lens family at constant f/# gains spots in proportion to its size; Lohmann's empirical scaling (A. W. Lohmann, Appl. Opt. 28, 4996 (1989)) lets the f-number grow as F^(1/3) to hold aberrations, so the spots grow only as F^(2/3). Anchor of the rule: f/{} at F = {:.0} mm (an assumption, stated). Each design is placed at its own focal length; a lenslet array is shorter by M and recovers resolution digitally (at most √K per axis).",
            rule.f_number_ref,
            rule.focal_length_ref_m * 1e3
        )),
        Block::Row(vec![
            Block::Figure {
                svg: line_chart_log_x_marks_svg(&chart, &only_marks, 620, 400)?,
                caption: format!("Log–log: slope 1 for the ideal family, 2/3 under Lohmann's rule; each design is a mark of its own shape and colour at its focal length and optical spots per axis (an array at its camera length and combined spots). Marks at the same focal length are spread sideways by ×{SPREAD} steps so that none hides another; the table of marks gives their exact places."),
                data_file: Some("scaling.csv".into()),
            },
            marks_table(&marks, &points),
        ]),
        Block::Table {
            header: cells(&[
                "design",
                "camera length ≈ F (mm)",
                "f/#",
                "optical spots per axis",
                "detector spots per axis W/(2p)",
                "delivered",
                "Lohmann f/# at this F",
                "Lohmann spots per axis",
                "design / Lohmann",
            ]),
            rows,
        },
    ];
    let json = ScalingJson {
        field_ratio: FIELD_RATIO,
        lohmann_f_number_ref: rule.f_number_ref,
        lohmann_focal_length_ref_mm: rule.focal_length_ref_m * 1e3,
        lohmann_exponent: rule.exponent,
        designs: placed,
    };
    let section = Section {
        id: "scaling".into(),
        title: "Aperture scaling".into(),
        blocks,
    };
    let files = vec![("scaling.csv".into(), curve_csv(&curve).into_bytes())];
    ReportSection::with_json(section, files, "aperture_scaling", &json)
}

/// The table of the marks: shape and colour, name, true focal length and spots.
fn marks_table(marks: &[(PointMark, bool)], points: &[(String, f64, f64)]) -> Block {
    let rows = marks
        .iter()
        .zip(points)
        .map(|((m, moved), (label, x, y))| {
            vec![
                m.describe(),
                label.clone(),
                format!("{x:.1}{}", if *moved { " (spread)" } else { "" }),
                format!("{y:.0}"),
            ]
        })
        .collect();
    Block::Table {
        header: cells(&["mark", "design", "F (mm)", "spots per axis"]),
        rows,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coincident_marks_are_spread_and_distinct() {
        let pts = vec![
            ("a".to_string(), 50.0, 10.0),
            ("b".to_string(), 50.0, 10.0),
            ("c".to_string(), 50.0, 12.0),
            ("d".to_string(), 12.5, 3.0),
        ];
        let m = spread_marks(&pts);
        let xs: Vec<f64> = m.iter().map(|(p, _)| p.x).collect();
        assert!(xs[0] < xs[1] && xs[1] < xs[2], "{xs:?}");
        assert!((xs[1] - 50.0).abs() < 1e-9, "the group is centred");
        assert_eq!(xs[3], 12.5);
        assert!(m[0].1 && !m[3].1);
        let shapes: Vec<_> = m.iter().map(|(p, _)| (p.shape, p.colour)).collect();
        for i in 0..shapes.len() {
            for j in 0..i {
                assert_ne!(shapes[i], shapes[j]);
            }
        }
    }
}
