//! `aperture edof --precision` and `[sampling] precision` of an EDOF
//! design: a small study (camera image 64², clear and cubic designs) in
//! f32 against f64 (stated accuracy: worst-case PSNR within 0.01 dB), the
//! design key the same as the flag, and the lens-design error.

use std::path::Path;

mod common;
use common::{aperture_in, example, read_json, repo, s, tmp};

/// `examples/edof.toml` cut down to a quick study.
fn small_design(dir: &Path, precision: Option<&str>) -> std::path::PathBuf {
    let text = std::fs::read_to_string(example("edof.toml")).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let key = line.split('=').next().unwrap_or("").trim();
        let replaced = match key {
            "scene_size" => "scene_size = 64".to_string(),
            "distances" => "distances = 5".to_string(),
            "designs" => "designs = [\"clear\", \"cubic\"]".to_string(),
            "optimise_steps" => "optimise_steps = 3".to_string(),
            "regimes_full_well_e" => "regimes_full_well_e = [1000]".to_string(),
            "regimes_read_noise_e" => "regimes_read_noise_e = [3]".to_string(),
            "pupil_samples" => "pupil_samples = 64".to_string(),
            "scene" => format!("scene = {:?}", s(&repo("data/images/camera.png"))),
            _ => line.to_string(),
        };
        out.push_str(&replaced);
        out.push('\n');
        if line.trim() == "[sampling]" {
            if let Some(p) = precision {
                out.push_str(&format!("precision = \"{p}\"\n"));
            }
        }
    }
    let path = dir.join(format!("edof_{}.toml", precision.unwrap_or("default")));
    std::fs::write(&path, out).unwrap();
    path
}

/// Worst-case PSNR (dB) of each design of a run.
fn worst(dir: &Path, design: &Path, name: &str, extra: &[&str]) -> Vec<f64> {
    let out = dir.join(name);
    let mut args = vec!["edof", s(design), "--out", s(&out)];
    args.extend_from_slice(extra);
    aperture_in(dir, &args).expect_code(0);
    read_json(&out.join("summary.json"))["designs"]
        .as_array()
        .expect("designs")
        .iter()
        .map(|d| d["worst_psnr_db"].as_f64().expect("worst_psnr_db"))
        .collect()
}

#[test]
fn edof_precision_f32_flag_and_key_agree_with_f64() {
    let dir = tmp();
    let plain = small_design(dir.path(), None);
    let w64 = worst(dir.path(), &plain, "f64", &[]);
    let w32 = worst(dir.path(), &plain, "f32", &["--precision", "f32"]);
    assert_eq!(w64.len(), 2);
    for (a, b) in w32.iter().zip(&w64) {
        assert!((a - b).abs() < 0.01, "worst PSNR f32 {a} vs f64 {b} dB");
    }
    assert_ne!(w32, w64, "--precision f32 gave the f64 numbers bit for bit");
    let keyed = small_design(dir.path(), Some("f32"));
    assert_eq!(worst(dir.path(), &keyed, "keyed", &[]), w32);
    // the flag overrides the file
    assert_eq!(
        worst(dir.path(), &keyed, "over", &["--precision", "f64"]),
        w64
    );
}

#[test]
fn edof_precision_with_a_lens_design_is_an_error() {
    let dir = tmp();
    let lens = example("cooke_triplet.toml");
    let out = dir.path().join("lens");
    aperture_in(
        dir.path(),
        &["edof", s(&lens), "--out", s(&out), "--precision", "f32"],
    )
    .expect_code(2)
    .stderr_has(&["--precision", "[lens]"]);
}
