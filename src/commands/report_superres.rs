//! The report's superresolution section: the issue-4 acceptance array
//! (`examples/tombo.toml`: 4×4 lenslets at M = 1/4 on the quarter-pixel
//! grid, optical cutoff 1.5 cycles per low-resolution pixel, box pixels,
//! 40 dB) simulated on a crop of the embedded camera image, reconstructed by
//! every method, against the aligned bicubic upsampling of one sub-image.

use super::report_page::ExtraSection;
use aperture::restore::{psnr, ssim};
use aperture::superres::registration::{register_all, Method};
use aperture::superres::{
    bicubic_upsample, shift_and_add, simulate, Combine, Lambda, LeastSquares, Shift,
};
use aperture_report::html::{Block, Section};
use aperture_report::image_map::gray_png;
use ndarray::Array2;
use serde_json::json;

const TOMBO: &str = include_str!("../../examples/tombo.toml");

/// Side of the fine (reconstruction) grid of the report's case.
pub const FINE_SIDE: usize = 256;

fn png(a: &Array2<f64>) -> Result<Vec<u8>, String> {
    let a = a.as_standard_layout();
    gray_png(a.as_slice().unwrap_or(&[]), a.nrows(), a.ncols(), 0.0, 1.0).map_err(String::from)
}

fn run() -> Result<ExtraSection, String> {
    let e = |x: aperture::Error| x.to_string();
    let d = aperture_io::multiaperture::parse(TOMBO, "tombo").map_err(|p| format!("{p:?}"))?;
    let img = super::scenes::embedded_camera().map_err(|x| x.to_string())?;
    let (scene, _) = super::scenes::centre_crop(&img, FINE_SIDE, FINE_SIDE);
    let sys = &d.system;
    let r = super::scenes::scale_of(&d).map_err(|x| x.to_string())?;
    let (design, _) = super::scenes::tombo_design(&d, (FINE_SIDE / r, FINE_SIDE / r), 1)
        .map_err(|x| x.to_string())?;
    let cap = simulate(&design, &scene).map_err(e)?;
    let truth = scene;
    let score = |x: &Array2<f64>| -> Result<(f64, f64), String> {
        let c = x.mapv(|v| v.clamp(0.0, 1.0));
        Ok((
            psnr(&c, &truth, 1.0).map_err(e)?,
            ssim(&c, &truth, 1.0).map_err(e)?,
        ))
    };
    let regs = register_all(&cap.frames[0], &cap.frames, Method::default()).map_err(e)?;
    let registered: Vec<Shift> = regs
        .iter()
        .map(|g| Shift::new(g.shift_x_px, g.shift_y_px))
        .collect();
    let rule = Lambda::GradientPrior {
        sigma: cap.noise_sigma,
    };
    let mut results: Vec<(String, Array2<f64>, String)> = Vec::new();
    let bicubic = bicubic_upsample(&cap.frames[0], cap.shifts[0], r).map_err(e)?;
    results.push(("aligned bicubic of sub-image 0".into(), bicubic, "—".into()));
    let sa = shift_and_add(&cap.frames, &cap.shifts, r, Combine::Mean).map_err(e)?;
    results.push(("shift-and-add (mean)".into(), sa, "—".into()));
    let mut op = cap.operator().map_err(e)?;
    let (tik, rep) = LeastSquares::tikhonov(rule)
        .solve(&mut op, &cap.frames)
        .map_err(e)?;
    results.push((
        "CG Tikhonov, known shifts".into(),
        tik,
        format!(
            "{} iterations, λ = {:.3e} ({})",
            rep.iterations, rep.lambda, rep.lambda_rule
        ),
    ));
    let (tv, rep) = LeastSquares::total_variation(rule)
        .solve(&mut op, &cap.frames)
        .map_err(e)?;
    results.push((
        "CG TV, known shifts".into(),
        tv,
        format!("{} iterations, λ = {:.3e}", rep.iterations, rep.lambda),
    ));
    let mut op_reg = cap.operator_with(&registered).map_err(e)?;
    let (tik_reg, rep) = LeastSquares::tikhonov(rule)
        .solve(&mut op_reg, &cap.frames)
        .map_err(e)?;
    results.push((
        "CG Tikhonov, registered shifts".into(),
        tik_reg,
        format!("{} iterations, λ = {:.3e}", rep.iterations, rep.lambda),
    ));
    let max_err = regs
        .iter()
        .zip(&cap.shifts)
        .map(|(g, t)| ((g.shift_x_px - t.dx_px).powi(2) + (g.shift_y_px - t.dy_px).powi(2)).sqrt())
        .fold(0.0, f64::max);
    let mut files = vec![
        ("superres_truth.png".to_string(), png(&truth)?),
        ("superres_subimage.png".to_string(), png(&cap.frames[0])?),
    ];
    let mut rows = Vec::new();
    let mut json_rows = Vec::new();
    let mut panels = vec![
        Block::Image {
            file: "superres_truth.png".into(),
            alt: "truth".into(),
            caption: format!("truth ({FINE_SIDE}²)"),
            width: 180,
        },
        Block::Image {
            file: "superres_subimage.png".into(),
            alt: "sub-image".into(),
            caption: format!("sub-image 0 ({}²)", design.lowres.0),
            width: 180,
        },
    ];
    let base = score(&results[0].1)?.0;
    for (k, (name, x, note)) in results.iter().enumerate() {
        let (p, q) = score(x)?;
        rows.push(vec![
            name.clone(),
            format!("{p:.2}"),
            format!("{q:.4}"),
            format!("{:+.2}", p - base),
            note.clone(),
        ]);
        json_rows.push(
            json!({ "method": name, "psnr_db": p, "ssim": q, "gain_over_bicubic_db": p - base }),
        );
        if k != 1 {
            let f = format!("superres_{k}.png");
            files.push((f.clone(), png(x)?));
            panels.push(Block::Image {
                file: f,
                alt: name.clone(),
                caption: format!("{name}: {p:.2} dB"),
                width: 180,
            });
        }
    }
    let blocks = vec![
        Block::Text(format!("The acceptance array of issue 4 (examples/tombo.toml): {k} = {n}×{n} sub-imagers at M = {m}, shifts on the 1/{n}-pixel grid, each sub-image blurred by a diffraction-limited PSF with cutoff {c} cycles per low-resolution pixel, box pixels, Gaussian noise σ = {sg:.2e} (40 dB against the std of the clean sub-images), circular boundaries; the scene is the centre {FINE_SIDE}² of the embedded camera image on the reconstruction grid. λ of the least-squares reconstructions by the gradient-prior rule λ = σ²/ŝ² (ŝ² from the frames), never from the truth. Registration: phase correlation with a Hann window and 1/100-pixel refinement; largest error {max_err:.4} px.", k = cap.frames.len(), n = design.apertures_per_axis, m = design.magnification, c = sys.pixel_pitch_lambda_fnum(), sg = cap.noise_sigma)),
        Block::Table {
            header: ["method", "PSNR (dB)", "SSIM", "gain over bicubic (dB)", "solver"].iter().map(|s| s.to_string()).collect(),
            rows,
        },
        Block::Row(panels),
    ];
    Ok(ExtraSection {
        section: Section {
            id: "superres".into(),
            title: "Multiaperture: the superresolved image".into(),
            blocks,
        },
        files,
        console: vec![format!(
            "superresolution: CG Tikhonov {:+.2} dB over bicubic",
            json_rows[2]["gain_over_bicubic_db"]
                .as_f64()
                .unwrap_or(f64::NAN)
        )],
        json: (
            "superresolution".into(),
            json!({ "case": "examples/tombo.toml on the embedded camera image", "fine_side": FINE_SIDE, "noise_sigma": cap.noise_sigma, "max_registration_error_px": max_err, "methods": json_rows }),
        ),
        after: Some("multiaperture"),
    })
}

/// The section (its failure becomes a paragraph, never a missing report).
pub fn section() -> ExtraSection {
    run().unwrap_or_else(|msg| ExtraSection {
        section: Section {
            id: "superres".into(),
            title: "Multiaperture: the superresolved image".into(),
            blocks: vec![Block::Text(format!("not computed: {msg}"))],
        },
        files: Vec::new(),
        console: vec![format!("superresolution section not computed: {msg}")],
        json: ("superresolution".into(), json!({ "error": msg })),
        after: Some("multiaperture"),
    })
}
