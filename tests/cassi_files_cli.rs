//! `aperture cassi` cube files: `--cube-format npy,tiff,envi` on simulate and
//! reconstruct (written, read back through `--cube` / `--truth` with their
//! band centres), and bad formats (exit 2, nothing written).

use aperture_io::cube::read_cube;
use std::path::Path;
use std::process::Command;

fn aperture(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aperture"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(args: &[&str]) -> serde_json::Value {
    let o = aperture(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn design(dir: &Path) -> String {
    let p = dir.join("d.toml");
    std::fs::write(
        &p,
        "[cassi]\nbands_nm = { start = 450, stop = 650, count = 6 }\nrows = 32\ncolumns = 32\n",
    )
    .unwrap();
    p.display().to_string()
}

/// Largest |a − b| relative to the largest |a| over two cubes of one shape.
fn rel_diff(a: &aperture_cassi::Cube, b: &aperture_cassi::Cube) -> f64 {
    assert_eq!(a.dim(), b.dim());
    let peak = a.data.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let d = a
        .data
        .iter()
        .zip(b.data.iter())
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    d / peak
}

#[test]
fn truth_and_cube_in_every_format_round_trip_with_their_bands() {
    let dir = tempfile::tempdir().unwrap();
    let d = design(dir.path());
    let sim = dir.path().join("sim");
    let s = sim.to_str().unwrap();
    ok(&[
        "cassi",
        "simulate",
        &d,
        "--chart",
        "--out",
        s,
        "--cube-format",
        "npy,tiff,envi",
        "--json",
    ]);
    for f in [
        "truth.npy",
        "truth.json",
        "truth.tiff",
        "truth.hdr",
        "truth.img",
    ] {
        assert!(sim.join(f).exists(), "{f}");
    }
    let npy = read_cube(&sim.join("truth.npy"), None).unwrap();
    let want_nm: Vec<f64> = (0..6).map(|k| 450.0 + 40.0 * k as f64).collect();
    assert_eq!(npy.bands_nm, want_nm);
    for f in ["truth.tiff", "truth.hdr"] {
        // the band centres come from the file itself (page descriptions, `wavelength`)
        let c = read_cube(&sim.join(f), None).unwrap();
        assert_eq!(c.bands_nm, want_nm, "{f}");
        // float32 storage: within half an f32 ulp of the float64 truth
        let e = rel_diff(&npy, &c);
        assert!(e <= 6e-8, "{f}: relative error {e}");
    }
    // the same acquisition scored against the npy and the ENVI truth
    let rec = |truth: &str, out: &str, fmt: &str| {
        ok(&[
            "cassi",
            "reconstruct",
            s,
            "--iterations",
            "20",
            "--truth",
            sim.join(truth).to_str().unwrap(),
            "--out",
            dir.path().join(out).to_str().unwrap(),
            "--cube-format",
            fmt,
            "--json",
        ])
    };
    let a = rec("truth.npy", "ra", "tiff,npy");
    let b = rec("truth.hdr", "rb", "envi");
    let (pa, pb) = (
        a["psnr_db"].as_f64().unwrap(),
        b["psnr_db"].as_f64().unwrap(),
    );
    assert!((pa - pb).abs() < 1e-4, "{pa} vs {pb}");
    let ra = dir.path().join("ra");
    let cube = read_cube(&ra.join("cube.npy"), None).unwrap();
    for (folder, f) in [("ra", "cube.tiff"), ("rb", "cube.hdr")] {
        let c = read_cube(&dir.path().join(folder).join(f), None).unwrap();
        assert_eq!(c.bands_nm, want_nm, "{f}");
        assert!(rel_diff(&cube, &c) <= 6e-8, "{f}");
    }
    assert!(!dir.path().join("rb").join("cube.npy").exists());
    // a TIFF stack is a cube source too, with no sidecar
    let again = dir.path().join("again");
    let v = ok(&[
        "cassi",
        "simulate",
        &d,
        "--cube",
        sim.join("truth.tiff").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["bands_nm"], serde_json::json!(want_nm));
}

#[test]
fn an_unknown_cube_format_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = design(dir.path());
    let out = dir.path().join("out");
    let o = aperture(&[
        "cassi",
        "simulate",
        &d,
        "--chart",
        "--out",
        out.to_str().unwrap(),
        "--cube-format",
        "npy,hdf5",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--cube-format") && err.contains("hdf5"),
        "{err}"
    );
    assert!(!out.exists());
}

fn mat_fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("crates/aperture-io/tests/data")
        .join(name)
        .display()
        .to_string()
}

fn fails_naming(args: &[&str], out: &Path, field: &str) {
    let o = aperture(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(field), "expected {field} in: {err}");
    assert!(!out.exists(), "nothing may be written");
}

#[test]
fn a_mat_cube_is_simulated_with_bands_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("d3.toml");
    std::fs::write(
        &d,
        "[cassi]\nbands_nm = { start = 450, stop = 650, count = 3 }\n",
    )
    .unwrap();
    let d = d.to_str().unwrap();
    let out = dir.path().join("sim");
    let o = out.to_str().unwrap();
    let v7 = mat_fixture("cube_v7.mat");
    let v = ok(&[
        "cassi",
        "simulate",
        d,
        "--cube",
        &v7,
        "--bands-nm",
        "450:650:3",
        "--out",
        o,
        "--json",
    ]);
    assert_eq!(v["cube_shape"], serde_json::json!([4, 5, 3]));
    assert_eq!(v["detector_shape"], serde_json::json!([4, 5 + 2 * 2]));
    let truth = read_cube(&out.join("truth.npy"), None).unwrap();
    assert_eq!(truth.bands_nm, vec![450.0, 550.0, 650.0]);
    // MATLAB's img(i, j, k) = i + 10 j + 100 k + 0.25 (0-based here), column-major in the file
    assert_eq!(truth.data[[3, 1, 2]], 3.0 + 10.0 + 200.0 + 0.25);
    let two = mat_fixture("cube_two.mat");
    let v = ok(&[
        "cassi",
        "simulate",
        d,
        "--cube",
        &two,
        "--mat-var",
        "img32",
        "--bands-nm",
        "450:650:3",
        "--out",
        dir.path().join("sim32").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["cube_shape"], serde_json::json!([4, 5, 3]));
    // bad input: no band centres, two cubes without --mat-var, a v7.3 file
    let bad = dir.path().join("bad");
    let b = bad.to_str().unwrap();
    fails_naming(
        &["cassi", "simulate", d, "--cube", &v7, "--out", b],
        &bad,
        "--bands-nm",
    );
    fails_naming(
        &[
            "cassi",
            "simulate",
            d,
            "--cube",
            &two,
            "--bands-nm",
            "450:650:3",
            "--out",
            b,
        ],
        &bad,
        "--mat-var",
    );
    let h5 = dir.path().join("scene01.mat");
    let mut bytes = b"MATLAB 7.3 MAT-file, Platform: GLNXA64".to_vec();
    bytes.resize(512, b' ');
    bytes.extend_from_slice(b"\x89HDF\r\n\x1a\n");
    std::fs::write(&h5, &bytes).unwrap();
    fails_naming(
        &[
            "cassi",
            "simulate",
            d,
            "--cube",
            h5.to_str().unwrap(),
            "--bands-nm",
            "450:650:3",
            "--out",
            b,
        ],
        &bad,
        "-v7",
    );
}

#[test]
fn an_acquisition_whose_mask_is_too_narrow_exits_2_naming_mask_npy() {
    use ndarray_npy::WriteNpyExt;
    let dir = tempfile::tempdir().unwrap();
    let acq = dir.path().join("acq");
    std::fs::create_dir(&acq).unwrap();
    std::fs::write(
        acq.join("design.toml"),
        "[cassi]\narchitecture = \"dual-disperser\"\nbands_nm = { start = 450, stop = 650, count = 8 }\ndispersion_px_per_band = 2\n",
    )
    .unwrap();
    // a dual-disperser mask is columns + 2·(8 − 1) = columns + 14 wide: 10 is too narrow
    for f in ["mask.npy", "measurement.npy"] {
        ndarray::Array2::<f64>::ones((10, 10))
            .write_npy(std::fs::File::create(acq.join(f)).unwrap())
            .unwrap();
    }
    let out = dir.path().join("rec");
    fails_naming(
        &[
            "cassi",
            "reconstruct",
            acq.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
        "mask.npy",
    );
}

#[test]
fn a_mat_truth_is_read_with_mat_var_in_reconstruct() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("d3.toml");
    std::fs::write(
        &d,
        "[cassi]\nbands_nm = { start = 450, stop = 650, count = 3 }\n",
    )
    .unwrap();
    let d = d.to_str().unwrap();
    let sim = dir.path().join("sim");
    let s = sim.to_str().unwrap();
    let two = mat_fixture("cube_two.mat");
    ok(&[
        "cassi",
        "simulate",
        d,
        "--cube",
        &two,
        "--mat-var",
        "img32",
        "--bands-nm",
        "450:650:3",
        "--out",
        s,
        "--json",
    ]);
    // The fixture is 4 × 5, below SSIM's 7 × 7 window, so scoring refuses it:
    // the .mat variable read through --mat-var reaches that same check as
    // truth.npy (the same cube written by simulate), with the same message.
    let recon_err = |truth: &str, extra: &[&str], out: &Path| {
        let mut args = vec![
            "cassi",
            "reconstruct",
            s,
            "--iterations",
            "5",
            "--truth",
            truth,
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = aperture(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(!out.exists(), "nothing may be written");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let npy = sim.join("truth.npy");
    let a = recon_err(npy.to_str().unwrap(), &[], &dir.path().join("r1"));
    let b = recon_err(&two, &["--mat-var", "img32"], &dir.path().join("r2"));
    assert!(a.contains("SSIM needs bands of at least 7×7"), "{a}");
    assert_eq!(a, b);
    // two 3-D variables and no --mat-var: exit 2 naming the flag, nothing written
    let bad = dir.path().join("bad");
    fails_naming(
        &[
            "cassi",
            "reconstruct",
            s,
            "--truth",
            &two,
            "--out",
            bad.to_str().unwrap(),
        ],
        &bad,
        "--mat-var",
    );
}
