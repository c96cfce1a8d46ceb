//! End-to-end tests of `aperture lens` and `aperture lens-scale`: JSON
//! numbers against the published Cooke-triplet and singlet figures
//! (optiland 0.6.3, rayoptics 0.9.10) and the third-order scale law; bad
//! input exits 2 and writes nothing.

use serde_json::Value;

mod common;
use common::{aperture_in, example, s, tmp};

fn json(stdout: &str) -> Value {
    serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("not JSON ({e}): {stdout}"))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn cooke_triplet_json_and_files() {
    let dir = tmp();
    let out = dir.path().join("out");
    let r = aperture_in(
        dir.path(),
        &[
            "lens",
            s(&example("cooke_triplet.toml")),
            "--out",
            s(&out),
            "--json",
        ],
    );
    r.expect_code(0);
    let v = json(&r.stdout);
    assert!((f(&v["efl_mm"]) - 49.99978).abs() < 1e-3);
    assert!((f(&v["f_number"]) - 5.0).abs() < 5e-5);
    let want = [0.00696, -0.00123, -0.00891, 0.02572, -0.00186];
    for (k, w) in want.iter().enumerate() {
        let got = f(&v["seidel"][format!("S{}", k + 1)]);
        assert!((got - w).abs() < 2e-5, "S{}: {got}", k + 1);
    }
    assert_eq!(v["seidel"]["per_surface"].as_array().unwrap().len(), 6);
    let s1 = f(&v["seidel"]["S1"]);
    assert!((f(&v["wavefront_waves"]["W040"]) - s1 / (8.0 * 550e-6)).abs() < 1e-6);
    let spots = v["spots"].as_array().unwrap();
    assert_eq!(spots.len(), 9);
    for sp in spots {
        assert_eq!(sp["rays"], 12_644);
        assert!(f(&sp["rms_um"]) > 0.0 && f(&sp["geo_um"]) >= f(&sp["rms_um"]));
    }
    assert!((f(&v["airy_radius_um"]) - 1.21967 * 0.55 * 5.0).abs() < 1e-3);
    let o = &v["opd"];
    assert_eq!(o["tilt_removed"], false);
    // the FFT PSF's Strehl and the pupil average of exp(i2πW) are one quantity
    assert!((f(&o["strehl"]) - f(&o["psf_strehl"])).abs() < 0.01, "{o}");
    // through focus: the RMS is least at the closed-form best focus (the middle plane)
    let tf = v["through_focus"].as_array().unwrap();
    assert_eq!(tf.len(), 21);
    let rms: Vec<f64> = tf.iter().map(|p| f(&p["rms_um"])).collect();
    let least = rms.iter().cloned().fold(f64::INFINITY, f64::min);
    assert_eq!(rms[10], least);
    assert!(
        (rms[10] - f(&spots[1]["rms_best_um"])).abs() < 1e-6 * rms[10],
        "{rms:?}"
    );
    for name in [
        "summary.json",
        "opd.npy",
        "psf.npy",
        "mtf.csv",
        "spots.svg",
        "ray_fans.svg",
        "layout.svg",
    ] {
        assert!(out.join(name).is_file(), "{name} missing");
    }
    for name in ["spots.svg", "ray_fans.svg", "layout.svg"] {
        let text = std::fs::read_to_string(out.join(name)).unwrap();
        let mut reader = quick_xml::Reader::from_str(&text);
        loop {
            match reader.read_event() {
                Ok(quick_xml::events::Event::Eof) => break,
                Ok(_) => {}
                Err(e) => panic!("{name} is not well-formed XML: {e}"),
            }
        }
    }
}

#[test]
fn cooke_triplet_hexapolar_spots_on_axis() {
    let dir = tmp();
    let r = aperture_in(
        dir.path(),
        &[
            "lens",
            s(&example("cooke_triplet.toml")),
            "--sampling",
            "hexapolar",
            "--rays",
            "12",
            "--out",
            s(&dir.path().join("o")),
            "--json",
        ],
    );
    r.expect_code(0);
    let v = json(&r.stdout);
    let on_axis: Vec<&Value> = v["spots"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["field_deg"] == 0.0)
        .collect();
    for (p, want) in on_axis.iter().zip([3.791, 4.294, 6.196]) {
        assert_eq!(p["rays"], 127);
        let got = f(&p["rms_chief_um"]);
        assert!(
            (got / want - 1.0).abs() < 0.01,
            "{}: {got} vs {want}",
            p["wavelength_nm"]
        );
    }
}

#[test]
fn lens_scale_exponent_of_the_singlet() {
    let dir = tmp();
    let r = aperture_in(
        dir.path(),
        &[
            "lens-scale",
            s(&example("singlet_lac9.toml")),
            "--scales",
            "1,4,16,64",
            "--f-numbers",
            "4,6,8,12,16,24,32",
            "--json",
        ],
    );
    r.expect_code(0);
    let v = json(&r.stdout);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 28);
    let base = rows
        .iter()
        .find(|x| x["scale"] == 1.0 && x["f_number"] == 8.0)
        .unwrap();
    assert!((f(&base["rms_best_um"]) - 2.8947).abs() < 1e-4);
    let four = rows
        .iter()
        .find(|x| x["scale"] == 4.0 && x["f_number"] == 8.0)
        .unwrap();
    assert!((f(&four["rms_best_um"]) / f(&base["rms_best_um"]) - 4.0).abs() < 4e-6);
    assert_eq!(v["crossover"].as_array().unwrap().len(), 4);
    let p = f(&v["exponent"]);
    assert!((p - 0.25).abs() < 0.03, "{p}");
    assert!((f(&v["lohmann_exponent"]) - 1.0 / 3.0).abs() < 1e-12);
}

#[test]
fn bad_lens_input_exits_2_and_writes_nothing() {
    let dir = tmp();
    let cooke = std::fs::read_to_string(example("cooke_triplet.toml")).unwrap();
    let cases = [
        (
            "glass.toml",
            cooke.replace("\"F2\"", "\"F3\""),
            "unknown glass \"F3\"",
        ),
        (
            "stops.toml",
            cooke.replace(
                "thickness_mm = 3.25896",
                "thickness_mm = 3.25896\nstop = true",
            ),
            "2 stop surfaces",
        ),
        (
            "thick.toml",
            cooke.replace("thickness_mm = 0.99997", "thickness_mm = -0.99997"),
            "negative",
        ),
    ];
    for (name, text, msg) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let out = dir.path().join(format!("out-{name}"));
        aperture_in(dir.path(), &["lens", s(&path), "--out", s(&out)])
            .expect_code(2)
            .stderr_has(&[msg]);
        assert!(!out.exists(), "{name}: output written");
        aperture_in(dir.path(), &["validate", s(&path)]).expect_code(2);
    }
    let out = dir.path().join("out-rays");
    aperture_in(
        dir.path(),
        &[
            "lens",
            s(&example("cooke_triplet.toml")),
            "--rays",
            "1",
            "--out",
            s(&out),
        ],
    )
    .expect_code(2)
    .stderr_has(&["--rays"]);
    assert!(!out.exists());
    aperture_in(
        dir.path(),
        &[
            "lens-scale",
            s(&example("singlet_lac9.toml")),
            "--scales",
            "-1",
            "--f-numbers",
            "8",
        ],
    )
    .expect_code(2)
    .stderr_has(&["--scales"]);
}
