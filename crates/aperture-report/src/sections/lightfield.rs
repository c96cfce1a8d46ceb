//! The report's light-field section, for each multiaperture design with a
//! `[camera]` and its lens pitch: the disparity per metre of range, the
//! depth resolution against range, a refocus strip and the depth map of the
//! embedded camera image split into three planes (2.2, 3.1 and 4.6 m, thirds
//! of the columns), captured by the design's array as `multiaperture
//! simulate --depth` does. The numbers come from
//! [`aperture_workflows::lightfield::demo`].

use crate::error::ReportResult;
use crate::html::{Block, Section};
use crate::image_map::gray_png;
use crate::section::ReportSection;
use aperture_workflows::lightfield::{LightfieldDemo, RESOLUTION_STEP_PX};
use ndarray::Array2;

/// Id of the section.
pub const ID: &str = "lightfield";
/// Title of the section.
pub const TITLE: &str = "Multiaperture: the light field (refocus and depth)";

fn png(a: &Array2<f64>, lo: f64, hi: f64) -> ReportResult<Vec<u8>> {
    let a = a.as_standard_layout();
    gray_png(a.as_slice().unwrap_or(&[]), a.nrows(), a.ncols(), lo, hi)
}

fn image(file: &str, alt: &str, caption: String) -> Block {
    Block::Image {
        file: file.into(),
        alt: alt.into(),
        caption,
        width: 180,
    }
}

/// Renders one design's light field; `tag` keeps its file names apart.
///
/// # Errors
/// [`crate::ReportError::Image`] when an image cannot be encoded.
pub fn section(demo: &LightfieldDemo, tag: &str) -> ReportResult<ReportSection> {
    let c = &demo.camera;
    let (lo, hi) = demo
        .strip
        .iter()
        .flat_map(|(_, p)| p.iter())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let hi = if hi > lo { hi } else { lo + 1.0 };
    let mut files = Vec::new();
    let mut panels = Vec::new();
    for (k, (z, p)) in demo.strip.iter().enumerate() {
        let f = format!("lightfield_{tag}_refocus_{k}.png");
        files.push((f.clone(), png(p, lo, hi)?));
        panels.push(image(&f, "refocused", format!("refocused at {z} m")));
    }
    // depth as 1/z, near bright, unknown black
    let d = &demo.depth;
    let (wn, wf) = (
        1.0 / d.near_m,
        if d.far_m.is_finite() {
            1.0 / d.far_m
        } else {
            0.0
        },
    );
    let inv = d.depth_m.mapv(|z| {
        if z.is_finite() {
            ((1.0 / z - wf) / (wn - wf)).clamp(0.0, 1.0)
        } else {
            0.0
        }
    });
    let f = format!("lightfield_{tag}_depth.png");
    files.push((f.clone(), png(&inv, 0.0, 1.0)?));
    panels.push(image(
        &f,
        "depth map",
        format!(
            "depth: brightness ∝ 1/z from {} m (black) to {} m (white); unknown black",
            d.far_m, d.near_m
        ),
    ));
    let rows = demo
        .resolution
        .iter()
        .map(|r| {
            vec![
                format!("{}", r.range_m),
                format!("{:.2}", r.disparity_longest_px),
                format!("{:.4}", r.depth_step_m),
            ]
        })
        .collect();
    let planes: Vec<String> = demo
        .planes_m
        .iter()
        .zip(&demo.estimated_planes_m)
        .map(|(t, e)| format!("{t} m → {e:.3} m"))
        .collect();
    let n = c.views_per_axis;
    let text = format!(
        "{name}: {n}×{n} lenslets at pitch p = {p} mm, lenslet focal length f = {f} mm, pixel pitch Δ = {dl} µm. Frame k = a·n + b sees a point at range z displaced by −b_k·f/(z·Δ) px (b_k = (b·p, a·p)): one lens pitch gives p·f/Δ = {ppd:.3} px per dioptre, i.e. {ppd:.3} px at 1 m, {half:.3} px at 2 m. The table gives the disparity on the longest baseline and the depth step of a {RESOLUTION_STEP_PX} px disparity error, Δz = z²·δ·Δ/(B·f). The scene: the embedded camera image on three planes (thirds of the columns) captured by this array (diffraction, box pixels, its SNR); refocused by shift-and-add at each plane, and its depth estimated by matching the frames (median per plane: {planes}; {unk:.1} % of the pixels unknown).",
        name = demo.design,
        p = c.lens_pitch_mm,
        f = c.lenslet_focal_length_mm,
        dl = c.pixel_pitch_um,
        ppd = c.disparity_px_per_diopter,
        half = c.disparity_px_per_diopter / 2.0,
        planes = planes.join(", "),
        unk = 100.0 * d.unknown_fraction,
    );
    let blocks = vec![
        Block::Text(text),
        Block::Table {
            header: [
                "range (m)",
                "disparity, longest baseline (px)",
                "depth step (m)",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            rows,
        },
        Block::Row(panels),
    ];
    Ok(ReportSection {
        section: Section {
            id: format!("{ID}-{tag}"),
            title: format!("{TITLE}: {}", demo.design),
            blocks,
        },
        files,
        console: vec![format!(
            "light field of {}: planes {}",
            demo.design,
            planes.join(", ")
        )],
        json: (
            format!("lightfield_{tag}"),
            serde_json::to_value(demo).unwrap_or_default(),
        ),
        after: Some("superres"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_acceptance_array_recovers_the_three_planes() {
        let d = aperture_io::multiaperture::parse(crate::build::SUPERRES_ARRAY, "tombo").unwrap();
        let camera = aperture_io::images::embedded_camera().unwrap();
        let (scene, _) = aperture::imaging::centre_crop(&camera, 256, 256);
        let demo = aperture_workflows::lightfield::demo(&d, &scene, "tombo").unwrap();
        let step = demo.depth.candidate_step_per_m;
        for (t, e) in demo.planes_m.iter().zip(&demo.estimated_planes_m) {
            assert!((t - e).abs() <= t * t * step, "{t} vs {e}");
        }
        // p·f/Δ of the acceptance array, and Δz = z²·δ·Δ/(B·f) at 2 m
        assert!((demo.camera.disparity_px_per_diopter - 2.5e-3 * 5e-3 / 1.65e-6).abs() < 1e-6);
        let r = &demo.resolution[1];
        let b = 3.0 * std::f64::consts::SQRT_2 * 2.5e-3;
        assert!((r.depth_step_m - 4.0 * 0.1 * 1.65e-6 / (b * 5e-3)).abs() < 1e-9);
        let s = section(&demo, "0").unwrap();
        assert_eq!(s.files.len(), 4);
        assert_eq!(s.json.0, "lightfield_0");
    }
}
