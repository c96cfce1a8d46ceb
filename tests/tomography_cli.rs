//! End-to-end tests of `aperture tomography radon | reconstruct`: the
//! scikit-image fixture of the tomography crate through the command line,
//! the outputs, and bad input (exit 2, the field named, nothing written).

use ndarray::Array2;
use ndarray_npy::{read_npy, write_npy};
use serde_json::Value;

mod common;
use common::{aperture_in, read_json, repo, s, tmp};

fn fixture(name: &str) -> std::path::PathBuf {
    repo(&format!("crates/aperture-tomography/tests/fixtures/{name}"))
}

#[test]
fn radon_then_sart_reproduces_scikit_image() {
    let dir = tmp();
    let sino_dir = dir.path().join("sino");
    let phantom = fixture("phantom160.npy");
    let run = aperture_in(
        dir.path(),
        &[
            "tomography",
            "radon",
            s(&phantom),
            "--angles-deg",
            "0:180:160",
            "--out",
            s(&sino_dir),
        ],
    );
    run.expect_code(0);
    let ours: Array2<f64> = read_npy(sino_dir.join("sinogram.npy")).unwrap();
    let theirs: Array2<f64> = read_npy(fixture("sinogram160.npy")).unwrap();
    let diff = ours
        .iter()
        .zip(&theirs)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff < 1e-9, "sinogram differs from skimage's by {diff}");
    assert!(sino_dir.join("sinogram.png").is_file());
    assert_eq!(read_json(&sino_dir.join("summary.json"))["detectors"], 160);

    let rec_dir = dir.path().join("rec");
    let run = aperture_in(
        dir.path(),
        &[
            "tomography",
            "reconstruct",
            s(&sino_dir.join("sinogram.npy")),
            "--angles-deg",
            "0:180:160",
            "--method",
            "sart",
            "--iterations",
            "2",
            "--truth",
            s(&phantom),
            "--out",
            s(&rec_dir),
            "--json",
        ],
    );
    run.expect_code(0);
    let v: Value = serde_json::from_str(&run.stdout).unwrap();
    // scikit-image 0.26: SART, two iterations, RMS 0.02138 (33.40 dB)
    let rms = v["rms_error"].as_f64().unwrap();
    assert!((rms - 0.02138).abs() < 5e-6, "{rms}");
    assert!((v["psnr_db"].as_f64().unwrap() - 33.40).abs() < 0.01);
    assert_eq!(v["iterations"], 2);
    assert_eq!(v["method"], "sart");
    assert!(v["ssim"].as_f64().unwrap() > 0.5 && v["seconds"].as_f64().unwrap() >= 0.0);
    for f in [
        "reconstruction.npy",
        "reconstruction.png",
        "reconstruction.tiff",
        "summary.json",
    ] {
        assert!(rec_dir.join(f).is_file(), "{f}");
    }
    assert_eq!(read_json(&rec_dir.join("summary.json")), v);
}

#[test]
fn fbp_filters_are_chosen_on_the_command_line() {
    let dir = tmp();
    let out = dir.path().join("fbp");
    let run = aperture_in(
        dir.path(),
        &[
            "tomography",
            "reconstruct",
            s(&fixture("sinogram160.npy")),
            "--angles-deg",
            "0:180:160",
            "--filter",
            "shepp-logan",
            "--truth",
            s(&fixture("phantom160.npy")),
            "--out",
            s(&out),
            "--json",
        ],
    );
    run.expect_code(0);
    let v: Value = serde_json::from_str(&run.stdout).unwrap();
    // scikit-image 0.26 on the same sinogram: 29.682 dB
    assert!(
        (v["psnr_db"].as_f64().unwrap() - 29.682).abs() < 0.01,
        "{v}"
    );
    assert_eq!(v["filter"], "shepp-logan");
}

#[test]
fn bad_input_exits_2_names_the_field_and_writes_nothing() {
    let dir = tmp();
    let sino = fixture("sinogram160.npy");
    let mut nan = Array2::<f64>::zeros((16, 4));
    nan[[3, 2]] = f64::NAN;
    let nan_path = dir.path().join("nan.npy");
    write_npy(&nan_path, &nan).unwrap();
    let cases: Vec<(Vec<&str>, &[&str])> = vec![
        (
            vec!["reconstruct", s(&sino), "--angles-deg", "0:180:90"],
            &["angles-deg = 90 angles", "160 columns", "give 160 angles"],
        ),
        (
            vec!["reconstruct", s(&sino), "--angles-deg", "0:180:0"],
            &["--angles-deg", "COUNT"],
        ),
        (
            vec!["reconstruct", s(&sino), "--angles-deg", "180:0:160"],
            &["--angles-deg", "START < STOP"],
        ),
        (
            vec!["reconstruct", s(&nan_path), "--angles-deg", "0:180:4"],
            &["sinogram", "NaN", "row 3, column 2"],
        ),
        (
            vec![
                "reconstruct",
                s(&sino),
                "--angles-deg",
                "0:180:160",
                "--truth",
                s(&nan_path),
            ],
            &["truth", "160×160"],
        ),
        (
            vec![
                "reconstruct",
                s(&sino),
                "--angles-deg",
                "0:180:160",
                "--method",
                "cgls",
                "--iterations",
                "0",
            ],
            &["iterations"],
        ),
        (
            vec!["radon", s(&nan_path), "--angles-deg", "0:180:4"],
            &["image", "NaN"],
        ),
    ];
    for (i, (args, fragments)) in cases.into_iter().enumerate() {
        let out = dir.path().join(format!("out{i}"));
        let mut full = vec!["tomography"];
        full.extend(args);
        full.extend(["--out", s(&out)]);
        aperture_in(dir.path(), &full)
            .expect_code(2)
            .stderr_has(fragments);
        assert!(!out.exists(), "case {i} wrote {}", out.display());
    }
}

#[test]
fn negative_angles_are_values_not_flags() {
    // -90:90:160 holds 0:90 as its second half: those columns are the
    // first half of the 0:180:160 sinogram
    let dir = tmp();
    let phantom = fixture("phantom160.npy");
    let sino = |angles: &str, out: &str| -> Array2<f64> {
        let o = dir.path().join(out);
        aperture_in(
            dir.path(),
            &[
                "tomography",
                "radon",
                s(&phantom),
                "--angles-deg",
                angles,
                "--out",
                s(&o),
            ],
        )
        .expect_code(0);
        read_npy(o.join("sinogram.npy")).unwrap()
    };
    let centred = sino("-90:90:160", "c");
    let ours = sino("0:180:160", "o");
    let diff = (0..80)
        .flat_map(|k| (0..160).map(move |d| (d, k)))
        .map(|(d, k)| (centred[[d, 80 + k]] - ours[[d, k]]).abs())
        .fold(0.0, f64::max);
    assert!(diff < 1e-9, "{diff}");
}
