//! End-to-end tests of the multiaperture commands beyond the analysis
//! curves: the depth-of-field gain of the shorter lenslets (Brady §10.4).

use serde_json::Value;
use std::path::Path;

mod common;
use common::{aperture_parts as aperture, repo_str as repo};

#[test]
fn lenslets_keep_a_near_object_sharp_by_the_eq_10_3_factor() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let (code, stdout, stderr) = aperture(
        dir.path(),
        &[
            "multiaperture",
            "analyze",
            &repo("examples/tombo.toml"),
            "--out",
            out.to_str().unwrap(),
            "--json",
        ],
    );
    assert_eq!(code, Some(0), "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let d = &v["depth_of_field"];
    // pixel 1.5 λN = 1.65 µm, C = 2 pixels; H = F²/(N·C) + F
    let h1 = 0.02f64.powi(2) / (2.0 * 3.3e-6) + 0.02;
    let hk = 0.005f64.powi(2) / (2.0 * 3.3e-6) + 0.005;
    let get = |p: &str| d.pointer(p).and_then(Value::as_f64).unwrap();
    assert!((get("/single/hyperfocal_m") / h1 - 1.0).abs() < 1e-9);
    assert!((get("/sub_imager/hyperfocal_m") / hk - 1.0).abs() < 1e-9);
    // near point (H/2 when focused at H): reduced by M² = 1/16, to 0.1%
    assert!((get("/near_point_ratio") / 0.0625 - 1.0).abs() < 2e-3);
    // an object at 2 m: within the lenslets' depth of field (blur < C = 2 px), far outside the single lens's
    assert!(get("/sub_imager/near_object/blur_pixels") < 2.0);
    assert!(get("/single/near_object/blur_pixels") > 20.0);
    assert!(get("/sub_imager/near_object/strehl") > 0.5);
    assert!(get("/single/near_object/strehl") < 0.01);
}

fn json_of(stdout: &str) -> Value {
    serde_json::from_str(stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {stdout}"))
}

/// Simulates the acceptance capture of `image` into `dir/sim`.
fn simulate(dir: &Path, image: &str) -> std::path::PathBuf {
    let sim = dir.join("sim");
    let (code, _, stderr) = aperture(
        dir,
        &[
            "multiaperture",
            "simulate",
            &repo("examples/tombo.toml"),
            "--scene",
            &repo(image),
            "--out",
            sim.to_str().unwrap(),
            "--quiet",
        ],
    );
    assert_eq!(code, Some(0), "{stderr}");
    sim
}

fn superres(dir: &Path, sim: &Path, extra: &[&str]) -> Value {
    let out = dir.join(format!("sr{}", extra.len()));
    let truth = sim.join("truth.png");
    let mut args = vec![
        "superres",
        sim.to_str().unwrap(),
        "--scale",
        "4",
        "--cutoff",
        "1.5",
        "--truth",
        truth.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ];
    args.extend(extra);
    let (code, stdout, stderr) = aperture(dir, &args);
    assert_eq!(code, Some(0), "{extra:?}: {stderr}");
    assert!(out.join("superres.png").is_file() && out.join("superres.tiff").is_file());
    json_of(&stdout)
}

/// Issue 4 §4 acceptance on one image: the regularised reconstruction beats
/// aligned bicubic upsampling of one sub-image by ≥ 3 dB with the true
/// shifts, and with registered shifts stays within `registered_db` (0.5 dB,
/// see the brick case) of that. σ is estimated from the frames (no
/// `--sigma`): within 2 % of the simulated σ (cross-frame), as the README
/// states. With
/// `end_to_end`, also the reconstructions with the true σ and with the old
/// all-block Haar MAD given by `--sigma`: with the estimated σ the PSNR is
/// within 0.1 dB of the true σ's and no worse than the old estimate's, with
/// known and with registered shifts.
///
/// `guard_db` is a regression guard on the gain over bicubic, a little below
/// today's value (the simulation is seeded): the 3 dB requirement stays.
fn acceptance(image: &str, end_to_end: bool, registered_db: f64, guard_db: f64) {
    let dir = tempfile::tempdir().unwrap();
    let sim = simulate(dir.path(), image);
    // the simulation's files: 16 frames of 128², shifts on the quarter-pixel grid, truth 512²
    let shifts = std::fs::read_to_string(sim.join("shifts.csv")).unwrap();
    assert_eq!(shifts.lines().count(), 17);
    assert!(
        shifts
            .lines()
            .nth(6)
            .unwrap()
            .ends_with(",0.250000000,0.250000000"),
        "{shifts}"
    );
    let sum = json_of(&std::fs::read_to_string(sim.join("summary.json")).unwrap());
    assert_eq!(sum["lowres"], serde_json::json!([128, 128]));
    assert_eq!(sum["fine"], serde_json::json!([512, 512]));
    let sigma = sum["noise_sigma"].as_f64().unwrap();
    let std = sum["clean_std"].as_f64().unwrap();
    assert!((sigma / std - 0.01).abs() < 1e-9, "40 dB: σ = 0.01·std");
    let shift_file = sim.join("shifts.csv");
    let known = superres(
        dir.path(),
        &sim,
        &["--shifts", shift_file.to_str().unwrap()],
    );
    let registered = superres(dir.path(), &sim, &[]);
    let (p, b) = (
        known["psnr_db"].as_f64().unwrap(),
        known["bicubic_psnr_db"].as_f64().unwrap(),
    );
    let pr = registered["psnr_db"].as_f64().unwrap();
    eprintln!("{image}: known shifts {p:.2} dB, registered {pr:.2} dB, bicubic {b:.2} dB");
    for run in [&known, &registered] {
        let est = run["noise_sigma"].as_f64().unwrap();
        let e = &run["noise_estimate"];
        eprintln!(
            "{image}: σ̂/σ = {:.4} ({}, {} noise dimensions; single frame {:.4})",
            est / sigma,
            e["used"],
            e["noise_dimensions"],
            e["single_frame"].as_f64().unwrap() / sigma
        );
        assert!(
            (est / sigma - 1.0).abs() <= 0.02,
            "{image}: σ̂ {est} vs σ {sigma}"
        );
        assert_eq!(e["used"], "cross_frame", "{image}");
        assert!(run["noise_sigma_source"]
            .as_str()
            .unwrap()
            .starts_with("estimated from the frames"));
    }
    if end_to_end {
        let frames: Vec<_> = (0..16)
            .map(|k| {
                aperture_io::images::read_gray(&sim.join(format!("frame_{k:02}.tiff"))).unwrap()
            })
            .collect();
        let old = aperture::superres::reconstruct::all_blocks_haar_mad(&frames).unwrap();
        let with_sigma = |s: f64, known_shifts: bool| {
            let s = format!("{s:e}");
            let mut args = vec!["--sigma", &s];
            if known_shifts {
                args.extend(["--shifts", shift_file.to_str().unwrap()]);
            }
            let v = superres(dir.path(), &sim, &args);
            assert_eq!(v["noise_sigma_source"], "--sigma");
            assert!(v["noise_estimate"].is_null());
            v["psnr_db"].as_f64().unwrap()
        };
        for (shifts, est) in [("known", p), ("registered", pr)] {
            let known_shifts = shifts == "known";
            let (pt, po) = (
                with_sigma(sigma, known_shifts),
                with_sigma(old, known_shifts),
            );
            eprintln!(
                "{image} end to end ({shifts} shifts): σ estimated {est:.3} dB, true σ {pt:.3} dB, old estimate (σ̂/σ = {:.3}) {po:.3} dB",
                old / sigma
            );
            assert!(
                (est - pt).abs() <= 0.1,
                "{image} {shifts}: estimated σ {est} vs true σ {pt}"
            );
            assert!(
                est >= po,
                "{image} {shifts}: estimated σ {est} vs the old estimate {po}"
            );
        }
    }
    assert!(p >= b + 3.0, "{image}: {p} vs bicubic {b}");
    assert!(
        p - b >= guard_db,
        "{image}: gain {} dB over bicubic regressed below {guard_db} dB",
        p - b
    );
    assert!(
        (pr - p).abs() <= registered_db,
        "{image}: registered {pr} vs known {p}"
    );
    // the registered shifts are the quarter-pixel grid to 0.05 px
    for (k, s) in registered["shifts"].as_array().unwrap().iter().enumerate() {
        let (dx, dy) = (s[0].as_f64().unwrap(), s[1].as_f64().unwrap());
        let (ex, ey) = ((k % 4) as f64 * 0.25, (k / 4) as f64 * 0.25);
        assert!(
            ((dx - ex).powi(2) + (dy - ey).powi(2)).sqrt() < 0.05,
            "frame {k}: ({dx}, {dy})"
        );
    }
}

#[test]
fn superres_acceptance_camera() {
    // measured: 29.31 dB with known shifts, bicubic 25.02 dB (+4.29 dB)
    acceptance("data/images/camera.png", true, 0.5, 4.0);
}

#[test]
fn superres_acceptance_brick_and_astronaut() {
    // Brick: registered within 0.8 dB (was 0.5). The old noise estimate was
    // 3.9× the true σ on brick, so λ was 15× too large, and that
    // over-regularised reconstruction (36.94 dB with known shifts) hid the
    // 0.01 px errors of the phase-correlation shifts (36.90 dB registered).
    // With σ estimated to 1 % the reconstruction resolves the brick texture,
    // 37.76 dB with known shifts, and the same shift errors now cost 0.72 dB
    // (37.04 dB); registered, it is still better than either reconstruction
    // with the old estimate, which the end-to-end runs assert.
    //
    // Measured gains over bicubic: brick 37.76 − 26.27 = +11.49 dB,
    // astronaut 29.56 − 23.72 = +5.84 dB.
    acceptance("data/images/brick.png", true, 0.8, 11.0);
    acceptance("data/images/astronaut.png", false, 0.5, 5.5);
}

#[test]
fn superres_bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sim = simulate(d, "data/images/camera.png");
    let f0 = sim.join("frame_00.tiff");
    let f1 = sim.join("frame_01.tiff");
    let truth = sim.join("truth.png");
    let run = |args: &[&str], frag: &str| {
        let out = d.join("bad-out");
        let mut a = vec!["superres"];
        a.extend(args);
        a.extend(["--out", out.to_str().unwrap()]);
        let (code, _, stderr) = aperture(d, &a);
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(frag),
            "{args:?}: stderr lacks {frag:?}: {stderr}"
        );
        assert!(!out.exists(), "{args:?}: output written");
    };
    // frames of different sizes (the truth is 512², the frames 128²)
    run(&[f0.to_str().unwrap(), truth.to_str().unwrap()], "one size");
    // too few frames for the scale with a direct method
    run(
        &[
            f0.to_str().unwrap(),
            f1.to_str().unwrap(),
            "--scale",
            "4",
            "--method",
            "shift-add",
        ],
        "at least 16 frames",
    );
    // a shift file that does not match the frame count
    let sf = sim.join("shifts.csv");
    run(
        &[
            f0.to_str().unwrap(),
            f1.to_str().unwrap(),
            "--shifts",
            sf.to_str().unwrap(),
        ],
        "16 shifts for 2 frames",
    );
    // a noise σ that is not a standard deviation, even beside a given λ
    for bad in ["nan", "inf", "-0.1"] {
        let simdir = sim.to_str().unwrap();
        run(
            &[simdir, "--sigma", bad, "--lambda", "0.01"],
            "invalid --sigma",
        );
    }
    // NaN pixels
    let nan = d.join("frame_nan.npy");
    let mut a = ndarray::Array2::<f64>::from_elem((128, 128), 0.5);
    a[[3, 4]] = f64::NAN;
    ndarray_npy::write_npy(&nan, &a).unwrap();
    run(&[f0.to_str().unwrap(), nan.to_str().unwrap()], "non-finite");
    // flat, noise-free frames: the estimated σ is 0, so the gradient-prior
    // rule has no σ; the message says to give one (or λ)
    let flat = d.join("frame_flat.npy");
    ndarray_npy::write_npy(&flat, &ndarray::Array2::<f64>::from_elem((32, 32), 0.5)).unwrap();
    let half = d.join("half.csv");
    std::fs::write(&half, "dx_px,dy_px\n0,0\n0.5,0.5\n").unwrap();
    run(
        &[
            flat.to_str().unwrap(),
            flat.to_str().unwrap(),
            "--shifts",
            half.to_str().unwrap(),
        ],
        "give --sigma S or --lambda L",
    );
    // the same shift for every frame cannot be inverted without regularisation
    let same = d.join("same.csv");
    std::fs::write(&same, "dx_px,dy_px\n0,0\n0,0\n0,0\n0,0\n").unwrap();
    let frames: Vec<String> = (0..4)
        .map(|k| {
            sim.join(format!("frame_{k:02}.tiff"))
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    let mut args: Vec<&str> = frames.iter().map(String::as_str).collect();
    args.extend([
        "--scale",
        "2",
        "--shifts",
        same.to_str().unwrap(),
        "--lambda",
        "0",
    ]);
    run(&args, "shift");
    // a truth of the wrong size
    run(
        &[
            sim.to_str().unwrap(),
            "--scale",
            "2",
            "--truth",
            truth.to_str().unwrap(),
        ],
        "--truth",
    );
}

#[test]
fn characterise_builds_h_and_truncated_svd_beats_the_pseudo_inverse() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let (code, stdout, stderr) = aperture(
        dir.path(),
        &[
            "multiaperture",
            "characterise",
            &repo("examples/tombo.toml"),
            "--object",
            "32",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ],
    );
    assert_eq!(code, Some(0), "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    // 16 frames of 8² measure a 32² object: H is 1024 × 1024
    assert_eq!(v["h_shape"], serde_json::json!([1024, 1024]));
    let h: ndarray::Array2<f64> = ndarray_npy::read_npy(out.join("H.npy")).unwrap();
    assert_eq!(h.dim(), (1024, 1024));
    // light is conserved: a pixel is the mean of 4×4 fine pixels, so a unit point adds 1/16 to each of the 16 frames
    for j in [0usize, 517, 1023] {
        let col: f64 = h.column(j).sum();
        assert!((col - 1.0).abs() < 1e-9, "column {j} sums to {col}");
    }
    // beyond the optical cutoff (1.5 cycles per low-res pixel) H has no rank: about π(0.375·32)² of 1024 frequencies pass
    let rank = v["numerical_rank"].as_u64().unwrap() as f64;
    let passband = std::f64::consts::PI * (0.375f64 * 32.0).powi(2);
    assert!(
        rank < 1.05 * passband && rank > 0.6 * passband,
        "rank {rank} vs passband {passband}"
    );
    let sol = v["solutions"].as_array().unwrap();
    let err = |k: usize| sol[k]["relative_error"].as_f64().unwrap();
    assert!(
        err(1) < 0.2 && err(0) > 5.0 * err(1),
        "pseudo-inverse {} vs TSVD {}",
        err(0),
        err(1)
    );
    assert!(out.join("singular_values.csv").is_file() && out.join("tsvd.png").is_file());
    // an object grid that is not a multiple of the scale is refused
    let (code, _, stderr) = aperture(
        dir.path(),
        &[
            "multiaperture",
            "characterise",
            &repo("examples/tombo.toml"),
            "--object",
            "30",
            "--out",
            dir.path().join("d").to_str().unwrap(),
        ],
    );
    assert_eq!(code, Some(2));
    assert!(stderr.contains("multiple of the scale"), "{stderr}");
}

#[test]
fn colour_frames_per_channel_and_single_channel() {
    use aperture_io::images::{read_image, write_png_rgb16, ColorMode};
    use ndarray::Array2;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // a 64² colour scene with a different pattern per channel
    let scene: Vec<Array2<f64>> = (0..3)
        .map(|c| {
            Array2::from_shape_fn((64, 64), |(i, j)| {
                let (y, x) = (i as f64, j as f64);
                0.5 + 0.35
                    * ((0.21 + 0.1 * c as f64) * x + 0.17 * y).sin()
                    * (0.13 * y - 0.05 * c as f64 * x).cos()
            })
        })
        .collect();
    // four frames on the half-pixel grid at scale 2: shift by whole fine pixels, then 2×2 box means
    let mut shifts = String::from("dx_px,dy_px\n");
    let frames = d.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    for (k, (dx, dy)) in [(0, 0), (1, 0), (0, 1), (1, 1)].into_iter().enumerate() {
        let ch: Vec<Array2<f64>> = scene
            .iter()
            .map(|s| {
                Array2::from_shape_fn((32, 32), |(i, j)| {
                    let mut acc = 0.0;
                    for a in 0..2 {
                        for b in 0..2 {
                            // content moved by +(dx, dy) fine pixels: sample the scene at p − shift (circular)
                            let y = (2 * i + a + 64 - dy) % 64;
                            let x = (2 * j + b + 64 - dx) % 64;
                            acc += s[[y, x]];
                        }
                    }
                    acc / 4.0
                })
            })
            .collect();
        write_png_rgb16(
            &frames.join(format!("frame_{k:02}.png")),
            [&ch[0], &ch[1], &ch[2]],
            0.0,
            1.0,
        )
        .unwrap();
        shifts.push_str(&format!("{},{}\n", dx as f64 / 2.0, dy as f64 / 2.0));
    }
    let sf = d.join("shifts.csv");
    std::fs::write(&sf, shifts).unwrap();
    let run = |color: &str, out: &str| {
        let o = d.join(out);
        let (code, _, stderr) = aperture(
            d,
            &[
                "superres",
                frames.to_str().unwrap(),
                "--scale",
                "2",
                "--shifts",
                sf.to_str().unwrap(),
                "--sigma",
                "1e-4",
                "--color",
                color,
                "--out",
                o.to_str().unwrap(),
            ],
        );
        assert_eq!(code, Some(0), "{color}: {stderr}");
        o
    };
    let per = run("per-channel", "per");
    let red = run("red", "red");
    let psnr = |a: &Array2<f64>, b: &Array2<f64>| {
        let mse = (a - b).mapv(|v| v * v).mean().unwrap();
        -10.0 * mse.log10()
    };
    for (c, tag) in ["r", "g", "b"].iter().enumerate() {
        let img = read_image(
            &per.join(format!("superres_{tag}.tiff")),
            ColorMode::Luminance,
        )
        .unwrap()
        .into_single()
        .unwrap();
        let p = psnr(&img, &scene[c]);
        assert!(p > 35.0, "channel {tag}: {p:.2} dB");
    }
    let r_single = read_image(&red.join("superres.tiff"), ColorMode::Luminance)
        .unwrap()
        .into_single()
        .unwrap();
    let r_per = read_image(&per.join("superres_r.tiff"), ColorMode::Luminance)
        .unwrap()
        .into_single()
        .unwrap();
    assert!(
        (&r_single - &r_per)
            .mapv(f64::abs)
            .fold(0.0f64, |m, v| m.max(*v))
            < 1e-6
    );
    let rgb = read_image(&per.join("superres_rgb.png"), ColorMode::PerChannel).unwrap();
    assert_eq!(rgb.channels.len(), 3);
    assert_eq!(rgb.dim(), (64, 64));
}

// ---- multiaperture simulate --depth / --fixed-pattern ----

/// The lenslet geometry of `tombo_design`: lens pitch 2.5 mm, lenslet focal
/// length M·F = 5 mm, pixel pitch Δ = 1.5·λ·N = 1.65 µm; the parallax of one
/// lens pitch at range z is p·f/(z·Δ) pixels.
const LENS_PITCH_M: f64 = 2.5e-3;
const LENSLET_FOCAL_M: f64 = 5e-3;
const PIXEL_PITCH_M: f64 = 1.5 * 550e-9 * 2.0;

fn px_per_pitch(z_m: f64) -> f64 {
    LENS_PITCH_M * LENSLET_FOCAL_M / (z_m * PIXEL_PITCH_M)
}

/// The tombo example at 120 dB (noise ≈ 1e-6 of the signal std) with the
/// physical lenslets; `camera` replaces the [camera] section.
fn tombo_design(dir: &Path, name: &str, camera: &str) -> String {
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(
        &p,
        format!(
            "[multiaperture]\napertures_per_axis = 4\nmagnification = 0.25\npixel_pitch_lambda_fnum = 1.5\nfill_factor = 1.0\nsnr_db = 120\n{camera}"
        ),
    )
    .unwrap();
    p.to_string_lossy().into_owned()
}

const CAMERA: &str =
    "[camera]\nfocal_length_mm = 20\nf_number = 2.0\nwavelength_nm = 550\nlens_pitch_mm = 2.5\n";

/// A smooth scene in [0.1, 0.9] with detail at all scales.
fn test_scene(dim: (usize, usize)) -> ndarray::Array2<f64> {
    ndarray::Array2::from_shape_fn(dim, |(i, j)| {
        let (y, x) = (i as f64, j as f64);
        0.5 + 0.2 * (0.31 * x + 0.17 * y).sin() * (0.23 * y - 0.07 * x).cos()
            + 0.2 * (0.9 * x).sin() * (1.1 * y + 0.3).cos()
    })
}

fn save_npy(dir: &Path, name: &str, a: &ndarray::Array2<f64>) -> String {
    let p = dir.join(name);
    ndarray_npy::write_npy(&p, a).unwrap();
    p.to_string_lossy().into_owned()
}

/// Runs `multiaperture simulate DESIGN --scene SCENE --out DIR/out EXTRA…`;
/// asserts success and returns the output folder, the summary and stderr.
fn simulate_ok(
    dir: &Path,
    design: &str,
    scene: &str,
    out: &str,
    extra: &[&str],
) -> (std::path::PathBuf, Value, String) {
    let o = dir.join(out);
    let mut args = vec![
        "multiaperture",
        "simulate",
        design,
        "--scene",
        scene,
        "--out",
        o.to_str().unwrap(),
        "--quiet",
    ];
    args.extend(extra);
    let (code, _, stderr) = aperture(dir, &args);
    assert_eq!(code, Some(0), "{extra:?}: {stderr}");
    let sum = json_of(&std::fs::read_to_string(o.join("summary.json")).unwrap());
    (o, sum, stderr)
}

fn frames_of(out: &Path) -> Vec<ndarray::Array2<f64>> {
    (0..16)
        .map(|k| aperture_io::images::read_gray(&out.join(format!("frame_{k:02}.tiff"))).unwrap())
        .collect()
}

fn shifts_of(out: &Path) -> Vec<(f64, f64)> {
    std::fs::read_to_string(out.join("shifts.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[2].parse().unwrap(), c[3].parse().unwrap())
        })
        .collect()
}

fn max_abs_diff(a: &ndarray::Array2<f64>, b: &ndarray::Array2<f64>) -> f64 {
    assert_eq!(a.dim(), b.dim());
    (a - b).fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Design shift plus the analytic parallax −b·f/(z·Δ) of frame k = a·4 + b.
fn expected_shift(k: usize, z_m: f64) -> (f64, f64) {
    let (a, b) = ((k / 4) as f64, (k % 4) as f64);
    let q = px_per_pitch(z_m);
    (b / 4.0 - b * q, a / 4.0 - a * q)
}

/// The library's forward model of the design with these shifts (no noise):
/// the oracle of "no depth map, shifts offset by the parallax".
fn forward(scene: &ndarray::Array2<f64>, shifts: &[(f64, f64)]) -> Vec<ndarray::Array2<f64>> {
    use aperture::superres::{MultiFrameOperator, Optics, Shift};
    let s: Vec<Shift> = shifts.iter().map(|&(x, y)| Shift::new(x, y)).collect();
    let optics = vec![
        Optics::Diffraction {
            cutoff_cyc_per_lowres_px: 1.5
        };
        s.len()
    ];
    let lowres = (scene.nrows() / 4, scene.ncols() / 4);
    MultiFrameOperator::new(lowres, 4, 1.0, &s, &optics)
        .unwrap()
        .frames_of(scene)
        .unwrap()
}

#[test]
fn constant_depth_is_the_capture_shifted_by_the_analytic_parallax() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let design = tombo_design(d, "t", CAMERA);
    let scene = test_scene((64, 64));
    let scene_p = save_npy(d, "scene.npy", &scene);
    let (plain, _, _) = simulate_ok(d, &design, &scene_p, "plain", &[]);
    let f0 = frames_of(&plain);

    // 1. at z = p·f/Δ the parallax is exactly one pixel per lens pitch: frame
    // k = 4a + b is frame k of the plain capture moved by (−b, −a) pixels (circularly)
    let z1 = LENS_PITCH_M * LENSLET_FOCAL_M / PIXEL_PITCH_M;
    let depth = save_npy(d, "z1.npy", &ndarray::Array2::from_elem((64, 64), z1));
    let (o1, s1, stderr) = simulate_ok(d, &design, &scene_p, "z1", &["--depth", &depth]);
    assert!(!stderr.contains("warning"), "{stderr}");
    let f1 = frames_of(&o1);
    let mut worst = 0.0f64;
    for (k, (sx, sy)) in shifts_of(&o1).into_iter().enumerate() {
        let (ex, ey) = expected_shift(k, z1);
        assert!(
            (sx - ex).abs() < 1e-8 && (sy - ey).abs() < 1e-8,
            "frame {k}: ({sx}, {sy}) vs ({ex}, {ey})"
        );
        let (a, b) = (k / 4, k % 4);
        let rolled =
            ndarray::Array2::from_shape_fn((16, 16), |(i, j)| f0[k][[(i + a) % 16, (j + b) % 16]]);
        // 120 dB: the noise (σ ≈ 1e-7, drawn at the same positions in both runs) and f32 frames
        let e = max_abs_diff(&f1[k], &rolled);
        worst = worst.max(e);
        assert!(e < 5e-6, "frame {k}: max |depth − rolled plain| = {e}");
        if k == 15 {
            assert!(
                max_abs_diff(&f1[k], &f0[k]) > 0.05,
                "the parallax moved nothing"
            );
        }
    }
    eprintln!("z = p·f/Δ: max |frame − rolled plain frame| = {worst:.2e}");
    let dep = &s1["depth"];
    assert_eq!(dep["layers"], 1);
    assert!((dep["near_m"].as_f64().unwrap() / z1 - 1.0).abs() < 1e-9);
    assert!((dep["reference_m"].as_f64().unwrap() / z1 - 1.0).abs() < 1e-9);
    assert_eq!(dep["parallax_spread_px"].as_f64().unwrap(), 0.0);
    assert_eq!(dep["single_shift_per_frame_valid"], true);
    assert_eq!(s1["warnings"], serde_json::json!([]));

    // 2. at 2 m the parallax is fractional (3.79 px per lens pitch): the frames are
    // the forward model with the design shifts + the analytic parallax
    let depth = save_npy(d, "z2.npy", &ndarray::Array2::from_elem((64, 64), 2.0));
    let (o2, s2, _) = simulate_ok(d, &design, &scene_p, "z2", &["--depth", &depth]);
    let expected: Vec<(f64, f64)> = (0..16).map(|k| expected_shift(k, 2.0)).collect();
    for (k, ((sx, sy), (ex, ey))) in shifts_of(&o2).into_iter().zip(&expected).enumerate() {
        assert!(
            (sx - ex).abs() < 1e-8 && (sy - ey).abs() < 1e-8,
            "frame {k}: ({sx}, {sy}) vs ({ex}, {ey})"
        );
        let l = &s2["depth"]["lenslets"][k];
        let p = l["parallax_reference_px"][0].as_f64().unwrap();
        assert!(
            (p + (k % 4) as f64 * px_per_pitch(2.0)).abs() < 1e-8,
            "frame {k}: {p}"
        );
    }
    let mut worst2 = 0.0f64;
    for (k, (f, e)) in frames_of(&o2)
        .iter()
        .zip(forward(&scene, &expected))
        .enumerate()
    {
        let err = max_abs_diff(f, &e);
        worst2 = worst2.max(err);
        assert!(
            err < 5e-6,
            "frame {k}: max |depth − forward(shifted)| = {err}"
        );
    }
    eprintln!("z = 2 m: max |frame − forward model with the parallax shifts| = {worst2:.2e}");
    assert!(
        (s2["depth"]["parallax_px_per_lens_pitch_at_1_m"]
            .as_f64()
            .unwrap()
            / px_per_pitch(1.0)
            - 1.0)
            .abs()
            < 1e-9
    );
}

#[test]
fn two_plane_depth_records_the_parallax_spread_and_warns() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let design = tombo_design(d, "t", CAMERA);
    let scene = test_scene((64, 64));
    let scene_p = save_npy(d, "scene.npy", &scene);
    // left half at 1 m, right half at 4 m
    let two = |near: f64, far: f64| {
        ndarray::Array2::from_shape_fn((64, 64), |(_, j)| if j < 32 { near } else { far })
    };
    let depth = save_npy(d, "two.npy", &two(1.0, 4.0));
    let (o, s, stderr) = simulate_ok(d, &design, &scene_p, "two", &["--depth", &depth]);
    let dep = &s["depth"];
    let get = |v: &Value| v.as_f64().unwrap();
    assert_eq!(get(&dep["near_m"]), 1.0);
    assert_eq!(get(&dep["far_m"]), 4.0);
    assert_eq!(dep["layers"], 2);
    // z_ref = 1/mean(1/z) = 1/(0.5·1 + 0.5·0.25) = 1.6 m
    assert!((get(&dep["reference_m"]) - 1.6).abs() < 1e-9);
    for k in 0..16 {
        let l = &dep["lenslets"][k];
        let (a, b) = ((k / 4) as f64, (k % 4) as f64);
        for (key, z) in [("parallax_near_px", 1.0), ("parallax_far_px", 4.0)] {
            let (px, py) = (get(&l[key][0]), get(&l[key][1]));
            let q = px_per_pitch(z);
            assert!(
                (px + b * q).abs() < 1e-8 && (py + a * q).abs() < 1e-8,
                "frame {k} {key}: ({px}, {py})"
            );
        }
        let spread = (px_per_pitch(1.0) - px_per_pitch(4.0)) * a.hypot(b);
        assert!((get(&l["spread_px"]) - spread).abs() < 1e-8, "frame {k}");
    }
    // the corner lenslet (3, 3): |d(1 m) − d(4 m)| = 7.576·0.75·3√2 = 24.106 px
    let spread = (px_per_pitch(1.0) - px_per_pitch(4.0)) * 18f64.sqrt();
    assert!(
        (get(&dep["parallax_spread_px"]) - spread).abs() < 1e-8,
        "{}",
        dep["parallax_spread_px"]
    );
    assert!((spread - 24.1059).abs() < 1e-3);
    assert_eq!(dep["parallax_spread_frame"], 15);
    // the reference shift is 0.375·7.576·3√2 px from both planes' shifts
    let worst = 0.375 * px_per_pitch(1.0) * 18f64.sqrt();
    assert!((get(&dep["max_shift_error_px"]) - worst).abs() < 1e-8);
    assert_eq!(dep["single_shift_per_frame_valid"], false);
    let w = s["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].as_str().unwrap().contains("invalid"), "{w:?}");
    assert!(
        stderr.contains("warning:") && stderr.contains("parallax"),
        "{stderr}"
    );
    for (k, (sx, sy)) in shifts_of(&o).into_iter().enumerate() {
        let (ex, ey) = expected_shift(k, 1.6);
        assert!(
            (sx - ex).abs() < 1e-8 && (sy - ey).abs() < 1e-8,
            "frame {k}"
        );
    }
    // the frames are the two layers, each captured with its own parallax, summed
    let mask = |near: bool| {
        ndarray::Array2::from_shape_fn(
            (64, 64),
            |(i, j)| if (j < 32) == near { scene[[i, j]] } else { 0.0 },
        )
    };
    let sh = |z: f64| (0..16).map(|k| expected_shift(k, z)).collect::<Vec<_>>();
    let (fa, fb) = (
        forward(&mask(true), &sh(1.0)),
        forward(&mask(false), &sh(4.0)),
    );
    let mut worst = 0.0f64;
    for (k, f) in frames_of(&o).iter().enumerate() {
        let err = max_abs_diff(f, &(&fa[k] + &fb[k]));
        worst = worst.max(err);
        assert!(err < 5e-6, "frame {k}: {err}");
    }

    eprintln!("two planes: max |frame − sum of the layer captures| = {worst:.2e}");

    // 100 m and 110 m: a spread of 7.576·(1/100 − 1/110)·3√2 = 0.029 px, no warning
    let depth = save_npy(d, "far.npy", &two(100.0, 110.0));
    let (_, s, stderr) = simulate_ok(d, &design, &scene_p, "far", &["--depth", &depth]);
    let spread = (px_per_pitch(100.0) - px_per_pitch(110.0)) * 18f64.sqrt();
    assert!((get(&s["depth"]["parallax_spread_px"]) - spread).abs() < 1e-9);
    assert!(spread < 0.05);
    assert_eq!(s["depth"]["single_shift_per_frame_valid"], true);
    assert_eq!(s["warnings"], serde_json::json!([]));
    assert!(!stderr.contains("warning"), "{stderr}");
}

/// The sky (`inf` in the depth map) has zero parallax: an all-sky map gives
/// the designed shifts and the frames of the capture without depth, with the
/// reference distance written "inf"; a map half at 2 m, half sky has the
/// reference distance 1/mean(1/z) = 1/(0.5/2 + 0) = 4 m. (Once refused, now
/// the one rule of aperture::imaging::depth::DepthMap, shared with edof.)
#[test]
fn a_depth_map_with_the_sky_runs_with_zero_parallax_there() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let design = tombo_design(d, "t", CAMERA);
    let scene_p = save_npy(d, "scene.npy", &test_scene((64, 64)));
    let (plain, _, _) = simulate_ok(d, &design, &scene_p, "plain", &[]);
    let sky = save_npy(
        d,
        "sky.npy",
        &ndarray::Array2::from_elem((64, 64), f64::INFINITY),
    );
    let (o, s, stderr) = simulate_ok(d, &design, &scene_p, "sky", &["--depth", &sky]);
    assert_eq!(s["depth"]["reference_m"], "inf");
    assert_eq!(s["depth"]["far_m"], "inf");
    assert!(!stderr.contains("warning"), "{stderr}");
    for (k, (sx, sy)) in shifts_of(&o).into_iter().enumerate() {
        let (a, b) = ((k / 4) as f64, (k % 4) as f64);
        assert!(
            (sx - b / 4.0).abs() < 1e-12 && (sy - a / 4.0).abs() < 1e-12,
            "frame {k}"
        );
    }
    for (k, (f, g)) in frames_of(&o).iter().zip(frames_of(&plain)).enumerate() {
        assert_eq!(max_abs_diff(f, &g), 0.0, "frame {k}");
    }
    let half =
        ndarray::Array2::from_shape_fn((64, 64), |(_, j)| if j < 32 { 2.0 } else { f64::INFINITY });
    let half_p = save_npy(d, "half.npy", &half);
    let (o, s, _) = simulate_ok(d, &design, &scene_p, "half", &["--depth", &half_p]);
    assert_eq!(s["depth"]["reference_m"].as_f64(), Some(4.0));
    assert_eq!(s["depth"]["near_m"].as_f64(), Some(2.0));
    for (k, (sx, sy)) in shifts_of(&o).into_iter().enumerate() {
        let (ex, ey) = expected_shift(k, 4.0);
        assert!(
            (sx - ex).abs() < 1e-8 && (sy - ey).abs() < 1e-8,
            "frame {k}"
        );
    }
}

#[test]
fn the_depth_map_is_cropped_with_the_scene_and_continuous_maps_are_layered() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let design = tombo_design(d, "t", CAMERA);
    // 66×70 is cropped to 64×68 at offset (1, 1): row 0 and column 69 fall outside
    let scene_p = save_npy(d, "scene.npy", &test_scene((66, 70)));
    let z = ndarray::Array2::from_shape_fn(
        (66, 70),
        |(i, j)| if i == 0 || j == 69 { 1.0 } else { 3.0 },
    );
    let depth = save_npy(d, "z.npy", &z);
    let (o, s, _) = simulate_ok(d, &design, &scene_p, "crop", &["--depth", &depth]);
    assert_eq!(s["scene_crop"]["offset"], serde_json::json!([1, 1]));
    assert_eq!(s["depth"]["near_m"].as_f64().unwrap(), 3.0);
    assert_eq!(s["depth"]["far_m"].as_f64().unwrap(), 3.0);
    // a map of the cropped shape is taken as it is: the same frames
    let zc = ndarray::Array2::from_elem((64, 68), 3.0);
    let depth_c = save_npy(d, "zc.npy", &zc);
    let (oc, _, _) = simulate_ok(d, &design, &scene_p, "cropped", &["--depth", &depth_c]);
    for (a, b) in frames_of(&o).iter().zip(frames_of(&oc)) {
        assert_eq!(max_abs_diff(a, &b), 0.0);
    }
    // a continuous ramp (4352 distinct distances) is put on 64 layers even in 1/z
    let ramp = ndarray::Array2::from_shape_fn((64, 68), |(i, j)| 1.0 + (i * 68 + j) as f64 * 1e-3);
    let depth_r = save_npy(d, "ramp.npy", &ramp);
    let (_, s, _) = simulate_ok(d, &design, &scene_p, "ramp", &["--depth", &depth_r]);
    assert_eq!(s["depth"]["quantised"], true);
    assert_eq!(s["depth"]["layers"], 64);
    let (near, far) = (1.0, 1.0 + 4351e-3);
    let q = 0.5 * (1.0 / near - 1.0 / far) / 63.0 * LENS_PITCH_M * 18f64.sqrt() * LENSLET_FOCAL_M
        / PIXEL_PITCH_M;
    assert!((s["depth"]["max_quantisation_error_px"].as_f64().unwrap() - q).abs() < 1e-8);
}

#[test]
fn fixed_pattern_gain_and_offset_match_the_requested_spread() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let design = repo("examples/tombo.toml"); // 40 dB: the noise is the same in every run (same seed)
    let scene_p = save_npy(d, "scene.npy", &test_scene((128, 128)));
    let (plain, _, _) = simulate_ok(d, &design, &scene_p, "plain", &[]);
    let f0 = frames_of(&plain);
    let std_mean = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt(),
            m,
        )
    };
    // gain only: frame / plain − 1 = g − 1 exactly, over the bright pixels (> 0.2)
    let (o1, s1, _) = simulate_ok(d, &design, &scene_p, "gain", &["--fixed-pattern", "0.03,0"]);
    let mut ratio = Vec::new();
    for (a, b) in frames_of(&o1).iter().zip(&f0) {
        for (x, y) in a.iter().zip(b) {
            if *y > 0.2 {
                ratio.push(x / y - 1.0);
            }
        }
    }
    assert!(ratio.len() > 10_000, "{} bright pixels", ratio.len());
    let (sd, mean) = std_mean(&ratio);
    eprintln!(
        "gain only: std(frame/plain − 1) = {sd:.5} over {} bright pixels (0.03)",
        ratio.len()
    );
    assert!((sd / 0.03 - 1.0).abs() < 0.03, "gain std {sd} vs 0.03");
    assert!(
        mean.abs() < 3.0 * 0.03 / (ratio.len() as f64).sqrt() + 1e-6,
        "gain mean − 1 = {mean}"
    );
    let fp = &s1["fixed_pattern"];
    assert_eq!(fp["gain_std"].as_f64().unwrap(), 0.03);
    assert!((fp["measured_gain_std"].as_f64().unwrap() / 0.03 - 1.0).abs() < 0.03);
    assert_eq!(fp["flat_field"], Value::Null);
    assert!(!o1.join("gain.npy").exists());

    // gain and offset with the flat field: frame = g·plain + o, and (frame − o)/g is the plain frame
    let (o2, s2, _) = simulate_ok(
        d,
        &design,
        &scene_p,
        "both",
        &["--fixed-pattern", "0.02,0.004", "--write-flat-field"],
    );
    let g: ndarray::Array3<f64> = ndarray_npy::read_npy(o2.join("gain.npy")).unwrap();
    let off: ndarray::Array3<f64> = ndarray_npy::read_npy(o2.join("offset.npy")).unwrap();
    assert_eq!(g.dim(), (16, 32, 32));
    assert_eq!(off.dim(), (16, 32, 32));
    let (gs, gm) = std_mean(&g.iter().map(|v| v - 1.0).collect::<Vec<_>>());
    let (os, om) = std_mean(&off.iter().copied().collect::<Vec<_>>());
    eprintln!("flat field: gain std {gs:.5} (0.02), offset std {os:.6} (0.004)");
    assert!(
        (gs / 0.02 - 1.0).abs() < 0.03 && gm.abs() < 1e-3,
        "gain std {gs}, mean − 1 {gm}"
    );
    assert!(
        (os / 0.004 - 1.0).abs() < 0.03 && om.abs() < 2e-4,
        "offset std {os}, mean {om}"
    );
    assert!((s2["fixed_pattern"]["measured_offset_std"].as_f64().unwrap() - os).abs() < 1e-9);
    assert_eq!(s2["fixed_pattern"]["flat_field"]["gain"], "gain.npy");
    for (k, (f, p)) in frames_of(&o2).iter().zip(&f0).enumerate() {
        let gk = g.index_axis(ndarray::Axis(0), k);
        let ok = off.index_axis(ndarray::Axis(0), k);
        let model = &(&gk * p) + &ok;
        assert!(max_abs_diff(f, &model) < 1e-6, "frame {k}: not g·x + o");
        let corrected = (f - &ok) / gk;
        assert!(
            max_abs_diff(&corrected, p) < 2e-6,
            "frame {k}: the flat field does not restore it"
        );
    }
}

#[test]
fn simulate_depth_and_fixed_pattern_bad_input_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let design = tombo_design(d, "t", CAMERA);
    let no_pitch = tombo_design(
        d,
        "np",
        "[camera]\nfocal_length_mm = 20\nf_number = 2.0\nwavelength_nm = 550\n",
    );
    let no_camera = tombo_design(d, "nc", "");
    let scene_p = save_npy(d, "scene.npy", &test_scene((64, 64)));
    let good = save_npy(d, "good.npy", &ndarray::Array2::from_elem((64, 64), 2.0));
    let run = |design: &str, extra: &[&str], frags: &[&str]| {
        let out = d.join("bad-out");
        let mut args = vec![
            "multiaperture",
            "simulate",
            design,
            "--scene",
            &scene_p,
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        let (code, _, stderr) = aperture(d, &args);
        assert_eq!(code, Some(2), "{extra:?}: {stderr}");
        for f in frags {
            assert!(
                stderr.contains(f),
                "{extra:?}: stderr lacks {f:?}: {stderr}"
            );
        }
        assert!(!out.exists(), "{extra:?}: output written");
    };
    let with = |name: &str, at: (usize, usize), v: f64| {
        let mut z = ndarray::Array2::from_elem((64, 64), 2.0);
        z[at] = v;
        save_npy(d, name, &z)
    };
    // another shape
    let p = save_npy(d, "shape.npy", &ndarray::Array2::from_elem((60, 64), 2.0));
    run(&design, &["--depth", &p], &["--depth", "60×64", "64×64"]);
    // negative, zero, NaN and −∞ distances (+∞ is the sky and runs: see
    // `a_depth_map_with_the_sky_runs_with_zero_parallax_there`; the capture
    // and the EDOF study share the one rule of aperture::imaging::depth::DepthMap)
    for (name, v, shown) in [
        ("neg.npy", -1.0, "-1"),
        ("zero.npy", 0.0, "is 0"),
        ("nan.npy", f64::NAN, "NaN"),
        ("minf.npy", f64::NEG_INFINITY, "-inf"),
    ] {
        let p = with(name, (5, 7), v);
        run(
            &design,
            &["--depth", &p],
            &["--depth", "row 5, column 7", shown, "> 0"],
        );
    }
    // a 3D array, an integer array, a missing file
    let p3 = d.join("three.npy");
    ndarray_npy::write_npy(&p3, &ndarray::Array3::<f64>::from_elem((64, 64, 2), 2.0)).unwrap();
    run(
        &design,
        &["--depth", p3.to_str().unwrap()],
        &["--depth", "2D float"],
    );
    let pi = d.join("int.npy");
    ndarray_npy::write_npy(&pi, &ndarray::Array2::<i32>::from_elem((64, 64), 2)).unwrap();
    run(
        &design,
        &["--depth", pi.to_str().unwrap()],
        &["--depth", "2D float"],
    );
    run(
        &design,
        &["--depth", d.join("missing.npy").to_str().unwrap()],
        &["--depth", "missing.npy", "no such file"],
    );
    // the design lacks the lenslet spacing or the physical camera
    run(
        &no_pitch,
        &["--depth", &good],
        &["camera.lens_pitch_mm", "lens_pitch_mm = 2.5"],
    );
    run(
        &no_camera,
        &["--depth", &good],
        &["[camera]", "lens_pitch_mm"],
    );
    // bad fixed-pattern spreads
    run(
        &design,
        &["--fixed-pattern", "-0.01,0.002"],
        &["--fixed-pattern", "GAIN_STD", "≥ 0"],
    );
    run(
        &design,
        &["--fixed-pattern", "0.01,-0.002"],
        &["--fixed-pattern", "OFFSET_STD", "≥ 0"],
    );
    run(
        &design,
        &["--fixed-pattern", "nan,0.002"],
        &["--fixed-pattern", "GAIN_STD"],
    );
    run(
        &design,
        &["--fixed-pattern", "0.01,NaN"],
        &["--fixed-pattern", "OFFSET_STD"],
    );
    run(
        &design,
        &["--fixed-pattern", "0.01"],
        &["--fixed-pattern", "two numbers"],
    );
    run(
        &design,
        &["--fixed-pattern", "x,0"],
        &["--fixed-pattern", "not a number"],
    );
    // the flat field needs a pattern
    run(&design, &["--write-flat-field"], &["--fixed-pattern"]);
}

/// `superres --flat-field` removes a fixed pattern before registration and
/// reconstruction: with 5 % gain and 1 % offset spread the uncorrected
/// reconstruction loses dB, the corrected one matches the capture without
/// the pattern (the same noise draws), with registered shifts too; a gain
/// map of another size or with a non-positive gain exits 2.
#[test]
fn flat_field_correction_recovers_the_clean_reconstruction() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let design = repo("examples/tombo.toml");
    let scene = repo("data/images/camera.png");
    let (clean, _, _) = simulate_ok(d, &design, &scene, "clean", &[]);
    let (fp, _, _) = simulate_ok(
        d,
        &design,
        &scene,
        "fp",
        &["--fixed-pattern", "0.05,0.01", "--write-flat-field"],
    );
    let shifts = clean.join("shifts.csv");
    let shifts = shifts.to_str().unwrap();
    let ff = format!(
        "{},{}",
        fp.join("gain.npy").display(),
        fp.join("offset.npy").display()
    );
    let psnr = |v: &Value| v["psnr_db"].as_f64().unwrap();
    let reference = psnr(&superres(d, &clean, &["--shifts", shifts]));
    let raw = psnr(&superres(d, &fp, &["--shifts", shifts, "--sigma", "0.003"]));
    let fixed = superres(d, &fp, &["--shifts", shifts, "--flat-field", &ff]);
    let registered = superres(
        d,
        &fp,
        &[
            "--flat-field",
            &ff,
            "--register",
            "phase",
            "--lambda-rule",
            "gradient-prior",
        ],
    );
    eprintln!(
        "flat field: clean {reference:.2} dB, pattern uncorrected {raw:.2}, corrected {:.2}, corrected + registered {:.2}",
        psnr(&fixed),
        psnr(&registered)
    );
    assert!(
        raw < reference - 1.0,
        "the pattern should cost over 1 dB: {raw} vs {reference}"
    );
    assert!(
        (psnr(&fixed) - reference).abs() < 0.05,
        "{} vs {reference}",
        psnr(&fixed)
    );
    assert!(psnr(&registered) > reference - 0.5);
    assert_eq!(fixed["flat_field"], Value::String(ff.clone()));
    // bad maps
    let gain = fp.join("gain.npy");
    let small = save_npy(d, "small.npy", &ndarray::Array2::ones((8, 8)));
    let zero = save_npy(d, "zero.npy", &ndarray::Array2::zeros((128, 128)));
    for (bad, what) in [
        (
            format!("{small},{}", fp.join("offset.npy").display()),
            "8×8",
        ),
        (
            format!("{zero},{}", fp.join("offset.npy").display()),
            "positive",
        ),
        (gain.display().to_string(), "two files"),
    ] {
        let out = d.join("bad");
        let (code, _, stderr) = aperture(
            d,
            &[
                "superres",
                fp.to_str().unwrap(),
                "--scale",
                "4",
                "--flat-field",
                &bad,
                "--out",
                out.to_str().unwrap(),
            ],
        );
        assert_eq!(code, Some(2), "{bad}: {stderr}");
        assert!(stderr.contains(what), "{bad}: {stderr}");
        assert!(!out.exists());
    }
}

/// `superres FOLDER` on a folder written by `multiaperture simulate` uses the
/// forward model recorded in its summary.json (optical cutoff, fill factor,
/// scale) unless a flag overrides it, and says so: without flags it gives
/// the same reconstruction as with the recorded values given as flags.
#[test]
fn superres_of_a_simulate_folder_uses_the_recorded_forward_model() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sim = simulate(d, "data/images/camera.png");
    let truth = sim.join("truth.png");
    let shifts = sim.join("shifts.csv");
    let run = |name: &str, extra: &[&str]| {
        let out = d.join(name);
        let mut args = vec![
            "superres",
            sim.to_str().unwrap(),
            "--shifts",
            shifts.to_str().unwrap(),
            "--truth",
            truth.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
        ];
        args.extend(extra);
        let (code, stdout, stderr) = aperture(d, &args);
        assert_eq!(code, Some(0), "{extra:?}: {stderr}");
        (json_of(&stdout), stderr, out)
    };
    let (recorded, stderr, out_r) = run("recorded", &[]);
    let (flags, _, out_f) = run(
        "flags",
        &["--scale", "4", "--cutoff", "1.5", "--fill-factor", "1"],
    );
    assert!(stderr.contains("forward model"), "{stderr}");
    assert!(stderr.contains("summary.json"), "{stderr}");
    let src = &recorded["forward_model_source"];
    for key in ["cutoff", "fill_factor", "scale"] {
        assert_eq!(src[key], "simulate summary.json", "{key}: {src}");
        assert_eq!(flags["forward_model_source"][key], "flag", "{key}");
    }
    assert_eq!(recorded["scale"], 4);
    assert_eq!(
        recorded["optics"]["diffraction_cutoff_cyc_per_lowres_px"],
        1.5
    );
    for key in [
        "psnr_db",
        "ssim",
        "gain_over_bicubic_db",
        "lambda",
        "residual",
    ] {
        assert_eq!(recorded[key], flags[key], "{key}");
    }
    let a = aperture_io::images::read_gray(&out_r.join("superres.tiff")).unwrap();
    let b = aperture_io::images::read_gray(&out_f.join("superres.tiff")).unwrap();
    assert_eq!(a, b);
    // a flag overrides the record
    let (no_optics, _, _) = run("override", &["--cutoff", "4"]);
    assert_eq!(no_optics["forward_model_source"]["cutoff"], "flag");
    assert_eq!(
        no_optics["forward_model_source"]["scale"],
        "simulate summary.json"
    );
}
