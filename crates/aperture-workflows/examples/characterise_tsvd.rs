//! Characterise a small lenslet array (its measurement matrix H by a
//! point-source scan), then reconstruct a test object by truncated SVD.
//! `cargo run --release -p aperture-workflows --example characterise_tsvd`
use aperture_workflows::characterise::{run, CharacteriseSpec};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let design =
        aperture_io::multiaperture::parse(include_str!("../../../examples/tombo.toml"), "tombo")
            .map_err(|p| format!("{p:?}"))?;
    let spec = CharacteriseSpec {
        design,
        object_side: 32,
        drop: 0,
        seed: 1,
        scene: aperture_io::images::embedded_camera()?,
    };
    let result = run(&spec)?;
    println!(
        "H {:?}, rank {}, condition {:.3e}",
        result.h_shape, result.numerical_rank, result.condition_number
    );
    for s in &result.solutions {
        println!(
            "  {:<40} {:>5} terms  PSNR {:.2} dB",
            s.solution, s.terms, s.psnr_db
        );
    }
    Ok(())
}
