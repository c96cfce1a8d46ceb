//! End-to-end tests of `aperture edof`: the files it writes,
//! their consistency with each other and with the defocus geometry, the
//! acceptance case on natural images, and bad input.

use serde_json::Value;
use std::path::{Path, PathBuf};

mod common;
use common::{aperture_in as aperture, read_json, repo};

/// `(design, distance_m, w20_waves, psnr_db, ssim)` rows of edof.csv.
fn edof_rows(out: &Path) -> Vec<(String, f64, f64, f64, f64)> {
    let text = std::fs::read_to_string(out.join("edof.csv")).expect("edof.csv missing");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("design,distance_m,w20_waves,psnr_db,ssim")
    );
    lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let f = |i: usize| c[i].parse::<f64>().expect("number");
            (c[0].to_string(), f(1), f(2), f(3), f(4))
        })
        .collect()
}

fn small_design(dir: &Path, extra: &str) -> PathBuf {
    let camera = repo("data/images/camera.png");
    let text = format!(
        r#"name = "small"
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
focus_m = 2.0
w20_range_waves = 2.0
distances = 5
scene = "{}"
scene_size = 96
optimise_steps = 3
regimes_full_well_e = [1000, 20000]
regimes_read_noise_e = [3]
{extra}
"#,
        camera.display()
    );
    // a key given in `extra` replaces the default line
    let mut text = text;
    for key in ["w20_range_waves", "focus_m"] {
        if extra.contains(key) {
            let line = text
                .lines()
                .find(|l| l.starts_with(key))
                .unwrap()
                .to_string()
                + "\n";
            text = text.replacen(&line, "", 1);
        }
    }
    let p = dir.join("small.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `aperture edof DESIGN [extra…] --out DIR/out --quiet`, asserts
/// success and returns the output folder.
fn run_study_with(dir: &Path, design: &Path, extra: &[&str]) -> PathBuf {
    let out = dir.join("out");
    let mut args = vec!["edof", design.to_str().unwrap()];
    args.extend(extra);
    args.extend(["--out", out.to_str().unwrap(), "--quiet"]);
    let r = aperture(dir, &args);
    assert_eq!(r.code, Some(0), "{}\n{}", r.stdout, r.stderr);
    out
}

/// [`run_study_with`] without extra arguments.
fn run_study(dir: &Path, design: &Path) -> PathBuf {
    run_study_with(dir, design, &[])
}

#[test]
fn small_study_writes_consistent_files() {
    let dir = tempfile::tempdir().unwrap();
    let design = small_design(dir.path(), "");
    let out = run_study(dir.path(), &design);
    let rows = edof_rows(&out);
    let kinds = [
        "clear",
        "stopped",
        "stopped_optimal",
        "cubic",
        "log_asphere",
    ];
    assert_eq!(rows.len(), kinds.len() * 5);
    let sum = read_json(&out.join("summary.json"));
    for k in kinds {
        let mine: Vec<_> = rows.iter().filter(|r| r.0 == k).collect();
        assert_eq!(mine.len(), 5, "{k}");
        // distances near → far, the W20 of the design's own f-number
        for w in mine.windows(2) {
            assert!(w[1].1 > w[0].1, "{k}: distances not increasing");
        }
        for r in &mine {
            assert!(
                r.3.is_finite() && r.3 > 5.0 && r.3 < 80.0,
                "{k}: psnr {}",
                r.3
            );
            assert!(r.4 > -1.0 && r.4 <= 1.0, "{k}: ssim {}", r.4);
        }
        let d = sum["designs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|d| d["name"] == k)
            .unwrap_or_else(|| panic!("{k} missing from summary.json"));
        let worst = mine.iter().map(|r| r.3).fold(f64::INFINITY, f64::min);
        assert!(
            (d["worst_psnr_db"].as_f64().unwrap() - worst).abs() < 1e-3,
            "{k}"
        );
        for tag in ["near", "far"] {
            for kind in ["measured", "restored"] {
                let png = out.join("images").join(format!("{k}_{tag}_{kind}.png"));
                assert!(png.exists(), "{} missing", png.display());
            }
        }
    }
    // the clear lens at f/2 reaches exactly ±2 waves at the ends; the stopped lens (N0/N)² of it
    let clear: Vec<_> = rows.iter().filter(|r| r.0 == "clear").collect();
    assert!((clear[0].2 - 2.0).abs() < 1e-6 && (clear[4].2 + 2.0).abs() < 1e-6);
    assert!(clear[2].2.abs() < 1e-9, "mid-range is the focus");
    let n_stop = sum["stopped_f_number"].as_f64().unwrap();
    let stopped: Vec<_> = rows.iter().filter(|r| r.0 == "stopped").collect();
    assert!((stopped[0].2 - 2.0 * (2.0 / n_stop).powi(2)).abs() < 1e-6);
    // regimes: one row per design and regime
    let reg = std::fs::read_to_string(out.join("regimes.csv")).unwrap();
    assert!(reg.starts_with("design,full_well_e,read_noise_e,worst_psnr_db\n"));
    assert_eq!(reg.lines().count(), 1 + kinds.len() * 2);
    // more light never makes the stopped-down lenses' worst case much worse:
    // their PSF hardly changes over the range, so the one filter fits every
    // distance. (Not asserted for the full-aperture designs: a filter built
    // for mid-range is applied to other PSFs, and with more light the Wiener
    // filter trusts the data more and amplifies that mismatch, so their
    // worst case can fall as the light grows; e.g. the log asphere here.)
    for k in ["stopped", "stopped_optimal"] {
        let at = |fw: &str| -> f64 {
            reg.lines()
                .find(|l| l.starts_with(&format!("{k},{fw},")))
                .and_then(|l| l.rsplit(',').next())
                .unwrap()
                .parse()
                .unwrap()
        };
        assert!(
            at("20000") > at("1000") - 0.3,
            "{k}: {} vs {}",
            at("20000"),
            at("1000")
        );
    }
    assert!(out.join("optimisation.csv").exists());
}

/// The acceptance case on one scene: the optimised cubic
/// mask's worst-case PSNR beats the clear lens's by at least 1.5 dB.
/// `guard_db` is a regression guard a little below today's gain (the study
/// is seeded); the 1.5 dB requirement stays.
fn acceptance(scene: Option<&str>, guard_db: f64) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let design = repo("examples/edof.toml");
    let mut args = vec![
        "edof",
        design.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    let scene_path = scene.map(repo);
    if let Some(p) = &scene_path {
        args.extend(["--scene", p.to_str().unwrap()]);
    }
    let r = aperture(dir.path(), &args);
    assert_eq!(r.code, Some(0), "{}\n{}", r.stdout, r.stderr);
    let sum = read_json(&out.join("summary.json"));
    let gain = sum["gain_db"]["cubic_over_clear"].as_f64().unwrap();
    eprintln!("{scene:?}: {}", sum["gain_db"]);
    assert!(
        gain >= 1.5,
        "{scene:?}: cubic over clear {gain} dB < 1.5 dB"
    );
    assert!(
        gain >= guard_db,
        "{scene:?}: cubic over clear {gain} dB regressed below {guard_db} dB"
    );
    sum
}

#[test]
fn acceptance_camera() {
    // measured: cubic over clear +4.97 dB (tests/golden/edof_camera.json)
    let sum = acceptance(None, 4.6);
    assert!(sum["scene"]["source"]
        .as_str()
        .unwrap()
        .ends_with("camera.png"));
    assert_eq!(sum["w20_at_ends_waves"][0].as_f64().unwrap().round(), 2.0);
}

#[test]
fn acceptance_brick_and_astronaut() {
    // measured: cubic over clear +6.52 dB (brick), +4.93 dB (astronaut)
    acceptance(Some("data/images/brick.png"), 6.1);
    acceptance(Some("data/images/astronaut.png"), 4.6);
}

fn rejected(extra: &str, cli: &[&str], fragments: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let design = small_design(dir.path(), extra);
    let out = dir.path().join("out");
    let mut args = vec![
        "edof",
        design.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(cli);
    let r = aperture(dir.path(), &args);
    assert_eq!(
        r.code,
        Some(2),
        "{extra} {cli:?}\n{}\n{}",
        r.stdout,
        r.stderr
    );
    for f in fragments {
        assert!(
            r.stderr.contains(f),
            "{extra}: stderr lacks {f:?}\n{}",
            r.stderr
        );
    }
    assert!(!out.exists(), "{extra}: output written despite the error");
}

#[test]
fn bad_edof_input_exits_2_and_writes_nothing() {
    rejected("threshold_db = 500", &[], &["edof.threshold_db", "line"]);
    rejected("near_m = -1.0\nfar_m = 3.0", &[], &["edof.near_m"]);
    rejected("focus_m = nan", &[], &["edof.focus_m"]);
    rejected(
        "designs = [\"clear\", \"pinhole\"]",
        &[],
        &["edof.designs", "pinhole"],
    );
    rejected("cubic_alpha_waves = [180]", &[], &["samples"]);
    rejected("focus_m = 100.0", &[], &["beyond infinity"]);
    rejected("", &["--target", "moon"], &["moon"]);
    rejected(
        "\n[detector]\npixel_pitch_um = 50.0",
        &[],
        &["detector.pixel_pitch_um", "10·λ·N"],
    );
}

/// A `[detector]` turns on box pixels of its pitch: the study records the
/// model and its alias-free oversampling (2 µm at f/2, λ = 550 nm: 0.55
/// pixels per λN, so 4 PSF samples per pixel), and the cubic mask keeps
/// its advantage over the clear lens with real pixels.
#[test]
fn detector_pixels_are_integrated_and_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let design = small_design(
        dir.path(),
        "designs = [\"clear\", \"cubic\"]\n[detector]\npixel_pitch_um = 2.0\nfill_factor = 1.0",
    );
    let out = run_study(dir.path(), &design);
    let s = read_json(&out.join("summary.json"));
    let det = &s["detector"];
    assert_eq!(det["pixel"], "box");
    assert_eq!(det["psf_samples_per_pixel"], 4);
    assert!((det["pitch_um"].as_f64().unwrap() - 2.0).abs() < 1e-9);
    assert!((det["pixels_per_lambda_n"].as_f64().unwrap() - 0.55).abs() < 1e-9);
    let gain = s["gain_db"]["cubic_over_clear"].as_f64().unwrap();
    eprintln!("2 µm box pixels: cubic over clear {gain:.2} dB");
    assert!(gain > 1.5, "cubic over clear {gain} dB with 2 µm pixels");
    // regression guard: measured +4.88 dB
    assert!(
        gain >= 4.5,
        "cubic over clear {gain} dB regressed from 4.88 dB"
    );
}

#[test]
fn bad_scenes_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let bogus = dir.path().join("bogus.png");
    std::fs::write(&bogus, b"not a png").unwrap();
    rejected("", &["--scene", bogus.to_str().unwrap()], &["bogus.png"]);
    rejected("scene_size = 4000", &[], &["scene_size"]);
}

/// Runs `aperture edof DESIGN --scene camera.png --depth z.npy`, asserts
/// success and returns the output folder.
fn run_depth_study(dir: &Path, design: &Path, z: &ndarray::Array2<f64>) -> PathBuf {
    let depth = dir.join("depth.npy");
    ndarray_npy::write_npy(&depth, z).unwrap();
    let scene = repo("data/images/camera.png");
    run_study_with(
        dir,
        design,
        &[
            "--scene",
            scene.to_str().unwrap(),
            "--depth",
            depth.to_str().unwrap(),
        ],
    )
}

#[test]
fn depth_map_scene_is_scored_per_layer() {
    let dir = tempfile::tempdir().unwrap();
    let design = small_design(dir.path(), "");
    // camera.png is 512², cropped to its centre 96² (columns 208..304): a near, a focused and a far strip
    let z = ndarray::Array2::from_shape_fn((512, 512), |(_, j)| {
        if j < 240 {
            1.95
        } else if j >= 272 {
            2.06
        } else {
            2.0
        }
    });
    let out = run_depth_study(dir.path(), &design, &z);
    let rows = edof_rows(&out);
    let clear: Vec<_> = rows.iter().filter(|r| r.0 == "clear").collect();
    // the 96² centre crop spans the three strips: three layers, near to far
    assert_eq!(clear.len(), 3, "{clear:?}");
    assert!((clear[0].1 - 1.95).abs() < 1e-9 && (clear[2].1 - 2.06).abs() < 1e-9);
    // the in-focus layer of the clear lens restores best
    assert!(
        clear[1].3 > clear[0].3 && clear[1].3 > clear[2].3,
        "{clear:?}"
    );
    let sum = read_json(&out.join("summary.json"));
    let dm = sum["depth_map"].as_array().expect("depth_map in summary");
    assert_eq!(dm.len(), 5);
    let pixels: u64 = dm[0]["layers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["pixels"].as_u64().unwrap())
        .sum();
    assert_eq!(pixels, 96 * 96);
    assert!(out.join("edof_planar.csv").exists());
    assert!(out.join("images/cubic_depth_scene_restored.png").exists());
    // a map of the wrong shape, and a negative depth
    let bad = dir.path().join("bad.npy");
    ndarray_npy::write_npy(&bad, &z.slice(ndarray::s![..100, ..]).to_owned()).unwrap();
    let neg = dir.path().join("neg.npy");
    ndarray_npy::write_npy(&neg, &z.mapv(|v| if v > 2.05 { -1.0 } else { v })).unwrap();
    let scene = repo("data/images/camera.png");
    for (file, frag) in [(&bad, "does not match"), (&neg, "positive")] {
        let out2 = dir.path().join("out2");
        let r = aperture(
            dir.path(),
            &[
                "edof",
                design.to_str().unwrap(),
                "--scene",
                scene.to_str().unwrap(),
                "--depth",
                file.to_str().unwrap(),
                "--out",
                out2.to_str().unwrap(),
            ],
        );
        assert_eq!(r.code, Some(2), "{}", r.stderr);
        assert!(r.stderr.contains(frag), "{}", r.stderr);
        assert!(!out2.exists());
    }
}

/// Brady's EDOF problem reaches infinity: `far_m = inf` works, the last
/// distance is written as `inf` with the analytic defocus
/// `W20(∞) = −D²/(8·s·λ)` (s = the harmonic focus 2·near), and JSON, which
/// has no infinity, gets the string "inf".
#[test]
fn range_to_infinity_is_studied() {
    let dir = tempfile::tempdir().unwrap();
    let design = small_design(
        dir.path(),
        "designs = [\"clear\", \"cubic\"]\nnear_m = 30.0\nfar_m = inf\nfocus_m = 60.0",
    );
    // the helper drops its default focus_m line when extra has one; drop
    // the W20 range too, the explicit ends replace it
    let text = std::fs::read_to_string(&design).unwrap();
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with("w20_range_waves"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&design, text).unwrap();
    let out = run_study(dir.path(), &design);
    let rows = edof_rows(&out);
    let (d_m, s_m, lam) = (0.05 / 2.0, 60.0, 550e-9);
    let w_inf = -d_m * d_m / (8.0 * s_m * lam);
    let far: Vec<_> = rows.iter().filter(|r| r.1.is_infinite()).collect();
    assert_eq!(far.len(), 2, "one infinite row per design: {rows:?}");
    for r in &far {
        assert!((r.2 - w_inf).abs() < 1e-5, "W20(inf) {} vs {w_inf}", r.2);
        assert!(r.3.is_finite() && r.3 > 0.0);
    }
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["range_m"][1], "inf");
    assert_eq!(s["distances_m"].as_array().unwrap().last().unwrap(), "inf");
}

/// `validate` states the study's pixel model and refuses a pitch the study
/// cannot take, as `edof` does.
#[test]
fn validate_reports_the_study_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let ok = small_design(dir.path(), "\n[detector]\npixel_pitch_um = 2.0");
    let r = aperture(dir.path(), &["validate", ok.to_str().unwrap()]);
    assert_eq!(r.code, Some(0), "{}\n{}", r.stdout, r.stderr);
    assert!(
        r.stdout
            .contains("edof pixels: box, fill factor 1, 0.5500 per λN"),
        "{}",
        r.stdout
    );
    let bad = small_design(dir.path(), "\n[detector]\npixel_pitch_um = 30.0");
    let r = aperture(dir.path(), &["validate", bad.to_str().unwrap()]);
    assert_eq!(r.code, Some(2), "{}\n{}", r.stdout, r.stderr);
    assert!(
        r.stderr.contains("detector.pixel_pitch_um = 30:"),
        "{}",
        r.stderr
    );
}

/// A depth map may hold `inf` (the sky): the pixels at infinity form their
/// own layer, scored with the PSF of W20(∞), and JSON writes "inf".
#[test]
fn depth_map_with_sky_at_infinity() {
    let dir = tempfile::tempdir().unwrap();
    let design = small_design(dir.path(), "designs = [\"clear\", \"cubic\"]");
    // the 96² centre crop (rows and columns 208..304): the upper 16 rows are sky
    let z = ndarray::Array2::from_shape_fn(
        (512, 512),
        |(i, _)| if i < 224 { f64::INFINITY } else { 2.0 },
    );
    let out = run_depth_study(dir.path(), &design, &z);
    let sum = read_json(&out.join("summary.json"));
    assert_eq!(sum["range_m"][1], "inf");
    let layers = sum["depth_map"][0]["layers"].as_array().unwrap();
    let sky = layers
        .iter()
        .find(|l| l["distance_m"] == "inf")
        .expect("a layer at inf");
    assert_eq!(sky["pixels"], 16 * 96);
    assert!(sky["psnr_db"].as_f64().unwrap().is_finite());
    // the clear lens focused at 2 m blurs the sky: it restores worse than the 2 m layer
    let focused = layers
        .iter()
        .find(|l| l["distance_m"].as_f64() == Some(2.0))
        .expect("2 m layer");
    assert!(sky["psnr_db"].as_f64().unwrap() < focused["psnr_db"].as_f64().unwrap());
}
