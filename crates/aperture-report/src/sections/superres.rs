//! The report's superresolution section: every method on the TOMBO
//! acceptance array (`examples/tombo.toml`: 4×4 lenslets at M = 1/4 on the
//! quarter-pixel grid, optical cutoff 1.5 cycles per low-resolution pixel,
//! box pixels, 40 dB) against the aligned bicubic upsampling of one
//! sub-image. The numbers come from
//! [`aperture_workflows::superres::compare_methods`].

use crate::error::ReportResult;
use crate::html::{Block, Section};
use crate::image_map::gray_png;
use crate::section::ReportSection;
use aperture_workflows::superres::MethodComparison;
use ndarray::Array2;

/// Id of the section.
pub const ID: &str = "superres";
/// Title of the section.
pub const TITLE: &str = "Multiaperture: the superresolved image";

fn png(a: &Array2<f64>) -> ReportResult<Vec<u8>> {
    let a = a.as_standard_layout();
    gray_png(a.as_slice().unwrap_or(&[]), a.nrows(), a.ncols(), 0.0, 1.0)
}

fn image(file: &str, alt: &str, caption: String) -> Block {
    Block::Image {
        file: file.into(),
        alt: alt.into(),
        caption,
        width: 180,
    }
}

/// Renders the comparison: the case, the table of scores and the images
/// (every method but shift-and-add).
///
/// # Errors
/// [`crate::ReportError::Image`] when an image cannot be encoded.
pub fn section(c: &MethodComparison) -> ReportResult<ReportSection> {
    let side = c.fine_side;
    let mut files = vec![
        ("superres_truth.png".to_string(), png(&c.truth)?),
        ("superres_subimage.png".to_string(), png(&c.subimage)?),
    ];
    let mut panels = vec![
        image("superres_truth.png", "truth", format!("truth ({side}²)")),
        image(
            "superres_subimage.png",
            "sub-image",
            format!("sub-image 0 ({}²)", c.subimage.nrows()),
        ),
    ];
    let mut rows = Vec::new();
    for (k, m) in c.methods.iter().enumerate() {
        rows.push(vec![
            m.method.clone(),
            format!("{:.2}", m.psnr_db),
            format!("{:.4}", m.ssim),
            format!("{:+.2}", m.gain_over_bicubic_db),
            m.solver.clone(),
        ]);
        if k != 1 {
            let f = format!("superres_{k}.png");
            files.push((f.clone(), png(&m.image)?));
            panels.push(image(
                &f,
                &m.method,
                format!("{}: {:.2} dB", m.method, m.psnr_db),
            ));
        }
    }
    let n = c.apertures_per_axis;
    let text = format!("The acceptance array (examples/tombo.toml): {k} = {n}×{n} sub-imagers at M = {m}, shifts on the 1/{n}-pixel grid, each sub-image blurred by a diffraction-limited PSF with cutoff {cut} cycles per low-resolution pixel, box pixels, Gaussian noise σ = {sg:.2e} (40 dB against the std of the clean sub-images), circular boundaries; the scene is the centre {side}² of the embedded camera image on the reconstruction grid. λ of the least-squares reconstructions by the gradient-prior rule λ = σ²/ŝ² (ŝ² from the frames), never from the truth. Registration: phase correlation with a Hann window and 1/100-pixel refinement; largest error {err:.4} px.", k = n * n, m = c.magnification, cut = c.cutoff_cyc_per_lowres_px, sg = c.noise_sigma, err = c.max_registration_error_px);
    let blocks = vec![
        Block::Text(text),
        Block::Table {
            header: [
                "method",
                "PSNR (dB)",
                "SSIM",
                "gain over bicubic (dB)",
                "solver",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            rows,
        },
        Block::Row(panels),
    ];
    let gain = c
        .methods
        .get(2)
        .map_or(f64::NAN, |m| m.gain_over_bicubic_db);
    Ok(ReportSection {
        section: Section {
            id: ID.into(),
            title: TITLE.into(),
            blocks,
        },
        files,
        console: vec![format!(
            "superresolution: CG Tikhonov {gain:+.2} dB over bicubic"
        )],
        json: (
            "superresolution".into(),
            serde_json::to_value(c).unwrap_or_default(),
        ),
        after: Some("multiaperture"),
    })
}

/// The section when its computation failed: the reason as a paragraph, on
/// the console and in report.json (`superresolution.error`).
pub fn not_computed(reason: &str) -> ReportSection {
    ReportSection {
        section: crate::html::Section {
            id: ID.into(),
            title: TITLE.into(),
            blocks: vec![crate::html::Block::Text(format!("not computed: {reason}"))],
        },
        files: Vec::new(),
        console: vec![format!("superresolution section not computed: {reason}")],
        json: (
            "superresolution".into(),
            serde_json::json!({ "error": reason }),
        ),
        after: Some("multiaperture"),
    }
}
