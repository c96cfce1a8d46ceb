//! TOMBO simulate → register → reconstruct on the embedded camera image,
//! printing the PSNR gain over the aligned bicubic upsampling of one
//! sub-image. `cargo run --release -p aperture-workflows --example tombo_superres`
use aperture_workflows::superres::{self, ForwardModel, LambdaRule, Method, Register, Shifts};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let design =
        aperture_io::multiaperture::parse(include_str!("../../../examples/tombo.toml"), "tombo")
            .map_err(|p| format!("{p:?}"))?;
    let camera = aperture_io::images::embedded_camera()?;
    let (scene, _) = aperture::imaging::centre_crop(&camera, 256, 256);
    let r = aperture_workflows::tombo::scale_of(&design)?;
    let (tombo, _) = aperture_workflows::tombo::design_for(&design, (256 / r, 256 / r), 1)?;
    let capture = aperture::superres::simulate(&tombo, &scene)?;
    let spec = superres::SuperresSpec {
        frames: capture.frames,
        channels: None,
        scale: r,
        method: Method::Tikhonov,
        shifts: Shifts::Register(Register::Phase),
        forward: ForwardModel {
            cutoff_cyc_per_lowres_px: tombo.cutoff_cyc_per_lowres_px,
            fill_factor: tombo.fill_factor,
        },
        sigma: None,
        lambda: None,
        lambda_rule: LambdaRule::GradientPrior,
        iterations: None,
        flat_field: None,
        truth: Some(aperture::superres::simulate::truth(&tombo, &scene)?),
    };
    let result = superres::run(&spec)?;
    let s = result.scores.expect("a truth was given");
    println!(
        "{}: PSNR {:.2} dB, bicubic {:.2} dB, gain {:+.2} dB",
        result.method, s.psnr_db, s.bicubic_psnr_db, s.gain_over_bicubic_db
    );
    Ok(())
}
