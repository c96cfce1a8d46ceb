//! `aperture cassi`: simulate → reconstruct on a small cube given as
//! `--cube NAME.npy` with its `NAME.json` sidecar, and bad input (exit 2,
//! the field named, nothing written).

use ndarray::Array3;
use ndarray_npy::{ReadNpyExt, WriteNpyExt};
use std::path::Path;
use std::process::Command;

fn aperture(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aperture"))
        .args(args)
        .output()
        .unwrap()
}

fn design(dir: &Path, extra: &str) -> String {
    let p = dir.join("d.toml");
    std::fs::write(&p, format!("[cassi]\nbands_nm = {{ start = 450, stop = 650, count = 8 }}\ndispersion_px_per_band = 2\n{extra}")).unwrap();
    p.display().to_string()
}

/// A piecewise-constant 48×48×8 cube: four squares with smooth spectra.
fn write_cube(path: &Path, bands: usize, nan: bool) {
    let mut c = Array3::from_shape_fn((48, 48, bands), |(i, j, k)| {
        let q = (i / 24) * 2 + j / 24;
        let t = k as f64 / (bands - 1).max(1) as f64;
        [
            0.2 + 0.6 * t,
            0.8 - 0.5 * t,
            0.5 + 0.3 * (3.0 * t).sin(),
            0.3,
        ][q]
    });
    if nan {
        c[[5, 6, 1]] = f64::NAN;
    }
    c.write_npy(std::fs::File::create(path).unwrap()).unwrap();
    let bands_nm: Vec<f64> = (0..bands)
        .map(|k| 450.0 + 200.0 * k as f64 / (bands - 1) as f64)
        .collect();
    std::fs::write(
        path.with_extension("json"),
        serde_json::json!({ "bands_nm": bands_nm }).to_string(),
    )
    .unwrap();
}

#[test]
fn simulate_then_reconstruct_a_cube_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = design(dir.path(), "");
    let cube = dir.path().join("scene.npy");
    write_cube(&cube, 8, false);
    let sim = dir.path().join("sim");
    let o = aperture(&[
        "cassi",
        "simulate",
        &d,
        "--cube",
        cube.to_str().unwrap(),
        "--out",
        sim.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "measurement.npy",
        "measurement.tiff",
        "mask.npy",
        "truth.npy",
        "truth.json",
        "truth_rgb.png",
        "summary.json",
        "design.toml",
    ] {
        assert!(sim.join(f).exists(), "{f}");
    }
    let y =
        ndarray::Array2::<f64>::read_npy(std::fs::File::open(sim.join("measurement.npy")).unwrap())
            .unwrap();
    // detector rows × (columns + d·(L − 1)) = 48 × (48 + 14)
    assert_eq!(y.dim(), (48, 62));
    let rec = dir.path().join("rec");
    let o = aperture(&[
        "cassi",
        "reconstruct",
        sim.to_str().unwrap(),
        "--truth",
        cube.to_str().unwrap(),
        "--out",
        rec.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(rec.join("summary.json")).unwrap()).unwrap();
    let (psnr, base) = (
        s["psnr_db"].as_f64().unwrap(),
        s["baseline_psnr_db"].as_f64().unwrap(),
    );
    assert!(psnr > base + 4.5, "{psnr} vs baseline {base}");
    assert_eq!(s["psnr_per_band_db"].as_array().unwrap().len(), 8);
    assert!(
        s["ssim"].as_f64().unwrap() > 0.5 && s["sam_deg"].as_f64().unwrap() < 15.0,
        "{s}"
    );
    for f in [
        "cube.npy",
        "cube.json",
        "rgb.png",
        "bands.png",
        "spectra.svg",
    ] {
        assert!(rec.join(f).exists(), "{f}");
    }
}

fn fails_naming(args: &[&str], out: &Path, field: &str) {
    let o = aperture(args);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(field), "expected {field} in: {err}");
    assert!(!out.exists(), "nothing may be written");
}

#[test]
fn bad_input_exits_2_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let cube = dir.path().join("c.npy");
    write_cube(&cube, 6, false);
    let c = cube.to_str().unwrap();
    fails_naming(
        &[
            "cassi",
            "simulate",
            &design(dir.path(), ""),
            "--cube",
            c,
            "--out",
            o,
        ],
        &out,
        "bands_nm",
    );
    let nan = dir.path().join("n.npy");
    write_cube(&nan, 8, true);
    fails_naming(
        &[
            "cassi",
            "simulate",
            &design(dir.path(), ""),
            "--cube",
            nan.to_str().unwrap(),
            "--out",
            o,
        ],
        &out,
        "cube[5, 6, 1]",
    );
    let neg = design(dir.path(), "").replace("d.toml", "neg.toml");
    std::fs::write(
        &neg,
        "[cassi]\nbands_nm = { start = 450, stop = 650, count = 8 }\ndispersion_px_per_band = -2\n",
    )
    .unwrap();
    fails_naming(
        &["cassi", "simulate", &neg, "--chart", "--out", o],
        &out,
        "cassi.dispersion_px_per_band",
    );
    let wide = design(dir.path(), "detector_columns = 300\n").replace("count = 8", "count = 200");
    let _ = wide;
    let wide_p = dir.path().join("wide.toml");
    std::fs::write(
        &wide_p,
        "[cassi]\nbands_nm = { start = 450, stop = 650, count = 200 }\ndetector_columns = 300\n",
    )
    .unwrap();
    fails_naming(
        &[
            "cassi",
            "simulate",
            wide_p.to_str().unwrap(),
            "--chart",
            "--out",
            o,
        ],
        &out,
        "cassi.detector_columns",
    );
    // a user mask of the wrong shape, and an all-zero mask
    let m = dir.path().join("m.npy");
    ndarray::Array2::<f64>::ones((10, 10))
        .write_npy(std::fs::File::create(&m).unwrap())
        .unwrap();
    let with_mask = design(
        dir.path(),
        "[cassi.mask]\nkind = \"file\"\nfile = \"m.npy\"\n",
    );
    write_cube(&cube, 8, false);
    fails_naming(
        &["cassi", "simulate", &with_mask, "--cube", c, "--out", o],
        &out,
        "mask",
    );
    ndarray::Array2::<f64>::zeros((48, 48))
        .write_npy(std::fs::File::create(&m).unwrap())
        .unwrap();
    fails_naming(
        &["cassi", "simulate", &with_mask, "--cube", c, "--out", o],
        &out,
        "all zeros",
    );
}

#[test]
fn compare_maps_the_regimes() {
    let dir = tempfile::tempdir().unwrap();
    let d = design(dir.path(), "").replace("d.toml", "d6.toml");
    std::fs::write(
        &d,
        "[cassi]\nbands_nm = { start = 450, stop = 650, count = 6 }\nrows = 32\ncolumns = 48\n",
    )
    .unwrap();
    let out = dir.path().join("cmp");
    let o = aperture(&[
        "cassi",
        "compare",
        &d,
        "--chart",
        "--light-e",
        "100,1000000",
        "--read-noise-e",
        "0,30",
        "--iterations",
        "30",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let cells = s["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 4);
    let cell = |light: f64, read: f64| {
        cells
            .iter()
            .find(|c| {
                c["light_e"].as_f64() == Some(light) && c["read_noise_e"].as_f64() == Some(read)
            })
            .unwrap()
    };
    // few photons and 30 e⁻ of read noise per read: a push-broom voxel gets 1/48 of
    // the exposure and one read each, the snapshot one read per detector pixel
    let dim = cell(100.0, 30.0);
    assert!(
        dim["snapshot"]["psnr_db"].as_f64() > dim["pushbroom"]["psnr_db"].as_f64(),
        "{dim}"
    );
    // plenty of light, no read noise: direct measurement (filter wheel, 1/6 of the
    // exposure per band) beats the compressive snapshot
    let bright = cell(1e6, 0.0);
    assert_eq!(bright["winner"], "filter-wheel", "{bright}");
    assert!(out.join("regime.csv").exists());
}

#[test]
fn an_rgb_scene_is_taken_in_0_1_and_refused_outside_not_clamped() {
    let dir = tempfile::tempdir().unwrap();
    let d = design(dir.path(), "rows = 16\ncolumns = 16\n");
    // a 16×16 mid-grey sRGB scene as float .npy, then the same ×255
    let grey = dir.path().join("grey.npy");
    Array3::<f64>::from_elem((16, 16, 3), 0.5)
        .write_npy(std::fs::File::create(&grey).unwrap())
        .unwrap();
    let out = dir.path().join("sim");
    let o = aperture(&[
        "cassi",
        "simulate",
        &d,
        "--scene",
        grey.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let truth =
        Array3::<f64>::read_npy(std::fs::File::open(out.join("truth.npy")).unwrap()).unwrap();
    // a flat scene gives one spectrum everywhere, scaled to a maximum of 1
    let max = truth.iter().fold(0.0_f64, |m, v| m.max(*v));
    assert!((max - 1.0).abs() < 1e-12, "{max}");
    let first: Vec<f64> = (0..8).map(|k| truth[[0, 0, k]]).collect();
    assert!((0..8).all(|k| (truth[[9, 13, k]] - first[k]).abs() < 1e-12));

    let byte = dir.path().join("byte.npy");
    Array3::<f64>::from_elem((16, 16, 3), 127.0)
        .write_npy(std::fs::File::create(&byte).unwrap())
        .unwrap();
    let refused = dir.path().join("refused");
    fails_naming(
        &[
            "cassi",
            "simulate",
            &d,
            "--scene",
            byte.to_str().unwrap(),
            "--out",
            refused.to_str().unwrap(),
        ],
        &refused,
        "outside [0, 1]",
    );
}
