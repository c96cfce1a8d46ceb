//! `--precision` of `psf` and `through-focus` and `[sampling] precision`:
//! the f32 outputs against the f64 ones (stated accuracy: 1e-6 of the
//! peak, Strehl 1e-5), and bad values rejected with exit 2 and the key.

use ndarray::{Array2, Array3};
use std::path::Path;

mod common;
use common::{aperture_in, example, read_json, s, tmp};

fn psf_run(dir: &Path, design: &Path, name: &str, extra: &[&str]) -> (Array2<f64>, f64) {
    let out = dir.join(name);
    let mut args = vec!["psf", s(design), "--out", s(&out)];
    args.extend_from_slice(extra);
    aperture_in(dir, &args).expect_code(0);
    let psf: Array2<f64> = ndarray_npy::read_npy(out.join("psf.npy")).expect("psf.npy");
    let strehl = read_json(&out.join("summary.json"))["strehl"]
        .as_f64()
        .expect("strehl");
    (psf, strehl)
}

fn peak_relative<'a>(a: impl Iterator<Item = &'a f64>, b: &[f64]) -> f64 {
    let peak = b.iter().cloned().fold(0.0, f64::max);
    a.zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / peak
}

#[test]
fn psf_precision_f32_flag_and_design_key_agree_with_f64() {
    let dir = tmp();
    let design = example("clear_f2.toml");
    let (p64, s64) = psf_run(dir.path(), &design, "f64", &[]);
    let (p32, s32) = psf_run(dir.path(), &design, "f32", &["--precision", "f32"]);
    let e = peak_relative(p32.iter(), p64.as_slice().unwrap());
    assert!(
        e < 1e-6 && e > 1e-12,
        "--precision f32: max|Δ|/peak = {e:e}"
    );
    assert!((s32 - s64).abs() < 1e-5, "Strehl {s32} vs {s64}");
    // the same through the design file: identical to the flag
    let text = std::fs::read_to_string(&design).unwrap();
    let keyed = dir.path().join("keyed.toml");
    let with_key = if text.contains("[sampling]") {
        text.replace("[sampling]", "[sampling]\nprecision = \"f32\"")
    } else {
        format!("{text}\n[sampling]\nprecision = \"f32\"\n")
    };
    std::fs::write(&keyed, with_key).unwrap();
    let (pk, _) = psf_run(dir.path(), &keyed, "keyed", &[]);
    assert_eq!(
        pk, p32,
        "[sampling] precision = \"f32\" differs from --precision f32"
    );
    // and the flag overrides the file
    let (pf, _) = psf_run(dir.path(), &keyed, "over", &["--precision", "f64"]);
    assert_eq!(pf, p64, "--precision f64 does not override the file");
}

#[test]
fn through_focus_precision_f32_agrees_with_f64() {
    let dir = tmp();
    let design = example("clear_f2.toml");
    let stack = |name: &str, extra: &[&str]| -> Array3<f64> {
        let out = dir.path().join(name);
        let mut args = vec![
            "through-focus",
            s(&design),
            "--w20",
            "-1:1:5",
            "--out",
            s(&out),
        ];
        args.extend_from_slice(extra);
        aperture_in(dir.path(), &args).expect_code(0);
        ndarray_npy::read_npy(out.join("stack.npy")).expect("stack.npy")
    };
    let (a, b) = (stack("f64", &[]), stack("f32", &["--precision", "f32"]));
    for p in 0..a.dim().0 {
        let pa = a.index_axis(ndarray::Axis(0), p).to_owned();
        let pb = b.index_axis(ndarray::Axis(0), p);
        let e = peak_relative(pb.iter(), pa.as_slice().unwrap());
        assert!(e < 1e-6, "plane {p}: max|Δ|/peak = {e:e}");
    }
}

#[test]
fn bad_precision_is_rejected_with_exit_2() {
    let dir = tmp();
    let design = example("clear_f2.toml");
    let out = dir.path().join("out");
    aperture_in(
        dir.path(),
        &["psf", s(&design), "--precision", "f16", "--out", s(&out)],
    )
    .expect_code(2)
    .stderr_has(&["--precision", "f16", "f32"]);
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "[optics]\nwavelength_nm = 550\nfocal_length_mm = 50\nf_number = 2\n\n[pupil]\nshape = \"circle\"\n\n[sampling]\nprecision = \"half\"\n",
    )
    .unwrap();
    aperture_in(dir.path(), &["psf", s(&bad), "--out", s(&out)])
        .expect_code(2)
        .stderr_has(&["sampling.precision", "half", "\"f32\""]);
    assert!(!out.exists(), "output folder created for a bad input");
}
