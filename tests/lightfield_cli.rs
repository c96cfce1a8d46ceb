//! End-to-end tests of `aperture lightfield refocus | depth | reconstruct`
//! on the frames `aperture multiaperture simulate --depth` writes (the
//! camera image on three planes at 2.2, 3.1 and 4.6 m seen by the 4×4 array
//! of examples/tombo.toml), and bad input (exit 2, the field named, nothing
//! written).

use ndarray::{Array2, Array3};
use ndarray_npy::{read_npy, write_npy};
use std::path::{Path, PathBuf};

mod common;
use common::{aperture_in, read_json, repo, repo_str, s, tmp};

const PLANES_M: [f64; 3] = [2.2, 3.1, 4.6];

/// Simulates the capture into `dir/sim` and returns that folder.
fn simulate(dir: &Path) -> PathBuf {
    let z = Array2::from_shape_fn((512, 512), |(_, j)| PLANES_M[(j * 3 / 512).min(2)]);
    let zp = dir.join("z.npy");
    write_npy(&zp, &z).unwrap();
    let sim = dir.join("sim");
    let design = repo_str("examples/tombo.toml");
    let scene = repo_str("data/images/camera.png");
    aperture_in(
        dir,
        &[
            "multiaperture",
            "simulate",
            &design,
            "--scene",
            &scene,
            "--depth",
            s(&zp),
            "--out",
            s(&sim),
        ],
    )
    .expect_code(0);
    sim
}

#[test]
fn depth_refocus_and_reconstruct_from_simulated_frames() {
    let dir = tmp();
    let d = dir.path();
    let sim = simulate(d);
    let design = repo_str("examples/tombo.toml");
    let lf = d.join("lf");
    let run = aperture_in(
        d,
        &[
            "lightfield",
            "depth",
            s(&sim),
            "--design",
            &design,
            "--out",
            s(&lf),
            "--json",
        ],
    );
    run.expect_code(0);
    let z: Array2<f64> = read_npy(lf.join("depth_m.npy")).unwrap();
    let conf: Array2<f64> = read_npy(lf.join("confidence.npy")).unwrap();
    assert_eq!(z.dim(), (128, 128));
    assert_eq!(conf.dim(), (128, 128));
    assert!(lf.join("depth.png").is_file());
    let summary = read_json(&lf.join("summary.json"));
    let step = summary["candidate_step_per_m"].as_f64().unwrap();
    assert_eq!(summary["near_m"].as_f64().unwrap(), 2.0); // camera.near_object_m
    assert_eq!(summary["far_m"], "inf");
    for (p, &zp) in PLANES_M.iter().enumerate() {
        let (c0, c1) = (p * 128 / 3 + 8, (p + 1) * 128 / 3 - 8);
        let mut v: Vec<f64> = (0..128)
            .flat_map(|i| (c0..c1).map(move |j| (i, j)))
            .map(|ij| z[ij])
            .filter(|z| z.is_finite())
            .collect();
        v.sort_by(f64::total_cmp);
        let med = v[v.len() / 2];
        assert!(
            (med - zp).abs() <= zp * zp * step,
            "plane {zp}: median {med}"
        );
    }

    let rf = d.join("rf");
    aperture_in(
        d,
        &[
            "lightfield",
            "refocus",
            s(&sim),
            "--design",
            &design,
            "--depths-m",
            "2.2:4.6:4",
            "--out",
            s(&rf),
        ],
    )
    .expect_code(0);
    let stack: Array3<f64> = read_npy(rf.join("stack.npy")).unwrap();
    assert_eq!(stack.dim(), (4, 128, 128));
    assert!(rf.join("refocus_03.png").is_file() && rf.join("all_in_focus.png").is_file());
    let depths = read_json(&rf.join("summary.json"))["depths_m"].clone();
    assert!(
        (depths[0].as_f64().unwrap() - 2.2).abs() < 1e-9
            && (depths[3].as_f64().unwrap() - 4.6).abs() < 1e-9
    );

    let rc = d.join("rc");
    aperture_in(
        d,
        &[
            "lightfield",
            "reconstruct",
            s(&sim),
            "--design",
            &design,
            "--depths-m",
            "2.2:4.6:3",
            "--method",
            "cgls",
            "--iterations",
            "5",
            "--out",
            s(&rc),
        ],
    )
    .expect_code(0);
    let vol: Array3<f64> = read_npy(rc.join("volume.npy")).unwrap();
    assert_eq!(vol.dim(), (3, 128, 128));
    let res = read_json(&rc.join("summary.json"))["relative_residual"]
        .as_f64()
        .unwrap();
    assert!(res < 0.2, "{res}");
}

#[test]
fn bad_input_exits_2_names_the_field_and_writes_nothing() {
    let dir = tmp();
    let d = dir.path();
    let design = repo_str("examples/tombo.toml");
    // sixteen small frames, one of another size
    let mut frames: Vec<String> = Vec::new();
    for k in 0..16 {
        let p = d.join(format!("frame_{k:02}.npy"));
        let n = if k == 5 { 12 } else { 16 };
        write_npy(&p, &Array2::<f64>::from_elem((n, n), 0.5)).unwrap();
        frames.push(s(&p).to_string());
    }
    let out = d.join("out");
    let run_with = |extra: &[&str]| {
        let mut args: Vec<&str> = vec!["lightfield"];
        args.extend_from_slice(extra);
        aperture_in(d, &args)
    };
    let mut args = vec!["depth"];
    args.extend(frames.iter().map(String::as_str));
    args.extend(["--design", &design, "--out", s(&out)]);
    run_with(&args)
        .expect_code(2)
        .stderr_has(&["frame_05.npy", "12×12", "one size"]);
    assert!(!out.exists());

    // a design without [camera]
    let text = std::fs::read_to_string(repo("examples/tombo.toml")).unwrap();
    let no_camera = d.join("no_camera.toml");
    std::fs::write(&no_camera, text.split("[camera]").next().unwrap()).unwrap();
    run_with(&[
        "refocus",
        s(d),
        "--design",
        s(&no_camera),
        "--depths-m",
        "2:5:4",
        "--out",
        s(&out),
    ])
    .expect_code(2)
    .stderr_has(&["[camera]", "no_camera.toml"]);
    assert!(!out.exists());

    // depth ranges with 0 or negative values
    for bad in ["0:5:4", "-2:5:4", "2:-5:4"] {
        run_with(&[
            "reconstruct",
            s(d),
            "--design",
            &design,
            "--depths-m",
            bad,
            "--out",
            s(&out),
        ])
        .expect_code(2)
        .stderr_has(&["--depths-m", bad]);
    }
    run_with(&[
        "depth",
        s(d),
        "--design",
        &design,
        "--near-m",
        "0",
        "--out",
        s(&out),
    ])
    .expect_code(2)
    .stderr_has(&["--near-m"]);
    assert!(!out.exists());

    // ranges nearer than the lenslets' focal length (M·F = 5 mm) have no
    // real image: refused in all three commands
    let good = d.join("good");
    std::fs::create_dir(&good).unwrap();
    for k in 0..16 {
        let p = good.join(format!("frame_{k:02}.npy"));
        write_npy(&p, &Array2::<f64>::from_elem((16, 16), 0.5)).unwrap();
    }
    for (cmd, flag, value) in [
        ("refocus", "--depths-m", "0.004:5:4"),
        ("reconstruct", "--depths-m", "2:0.003:4"),
        ("depth", "--near-m", "0.005"),
    ] {
        run_with(&[
            cmd,
            s(&good),
            "--design",
            &design,
            flag,
            value,
            "--out",
            s(&out),
        ])
        .expect_code(2)
        .stderr_has(&[flag, "focal length (5 mm)"]);
        assert!(!out.exists());
    }
}
