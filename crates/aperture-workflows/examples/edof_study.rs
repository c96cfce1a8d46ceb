//! The digital-EDOF study on an array, from a design written inline:
//! clear, stopped-down and cubic designs over W20 = ±2 waves, the cubic
//! strength searched, then the summary as JSON.
//!   cargo run --release -p aperture-workflows --example edof_study
use aperture_workflows::edof::{self, study_pixels, EdofSpec, Target};
use aperture_workflows::Silent;

const DESIGN: &str = r#"
name = "f2_example"
[optics]
wavelength_nm = 550
focal_length_mm = 50
f_number = 2.0
[pupil]
shape = "circle"
[sampling]
pupil_samples = 128
padding = 2
[edof]
designs = ["clear", "stopped", "cubic"]
cubic_alpha_waves = [2, 12]
optimise_steps = 4
regimes_full_well_e = [1000, 20000]
regimes_read_noise_e = [3]
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let design = aperture_io::design::parse(DESIGN, ".".as_ref(), "example")
        .map_err(|p| format!("{p:?}"))?;
    let settings = design.edof.clone().unwrap_or_default();
    let sys = &design.system;
    let sample_m = sys.spectrum.reference_m * sys.f_number / study_pixels(sys)?.0;
    let scene = Target::SiemensStar.render(64, sample_m)?;
    let spec = EdofSpec::new(design, settings, scene, None)?;
    let study = edof::run(&spec, &Silent)?;
    for (c, w) in study.candidates.iter().zip(study.worst_cases()) {
        println!(
            "{:<8} worst PSNR {:.2} dB",
            c.name,
            w.map_or(f64::NAN, |w| w.0)
        );
    }
    println!("{}", serde_json::to_string_pretty(&study.summary())?);
    Ok(())
}
