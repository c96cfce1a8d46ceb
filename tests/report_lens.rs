//! The report of a lens design (`[lens]`): its "Real lenses and scale"
//! section carries the numbers of `aperture lens --json` and
//! `aperture lens-scale --json` for the same settings, the MTF per field
//! against the diffraction limit, and the figures; `through-focus` of a lens
//! with several wavelengths is polychromatic unless `--monochromatic`.

use serde_json::Value;

mod common;
use common::{aperture_in, example, read_json, s, singlet_far_from_focus, tmp};

fn json(stdout: &str) -> Value {
    serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("not JSON ({e}): {stdout}"))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn cooke_report_has_the_lens_section_with_the_lens_commands_numbers() {
    let dir = tmp();
    let cooke = example("cooke_triplet.toml");
    let rep = dir.path().join("rep");
    aperture_in(dir.path(), &["report", s(&cooke), "--out", s(&rep)]).expect_code(0);
    let html = std::fs::read_to_string(rep.join("index.html")).unwrap();
    assert!(html.contains("<section id=\"lens-0\">"), "no lens section");
    // the spectral section is for [cassi] designs only
    assert!(
        !html.contains("<section id=\"spectral-"),
        "a lens report has no CASSI section"
    );
    assert!(html.contains("Real lenses and scale: cooke_triplet"));
    assert!(html.contains("Lens layout with traced meridional rays"));
    assert!(html.contains("Crossover N*"));
    let report = read_json(&rep.join("report.json"));
    // the EDOF search studies the traced lens, its wavefront in every design
    let study = &report["edof_study"];
    assert_eq!(study["lens"]["traced"]["prescription"], "cooke_triplet");
    for d in study["designs"].as_array().unwrap() {
        let rms = f(&d["lens_wavefront"]["rms_waves"]);
        assert!(rms > 0.0 && rms < 0.15, "{}: {rms}", d["name"]);
    }
    let entry = &report["lens_0"];
    // the same trace as `aperture lens` with its defaults
    let r = aperture_in(
        dir.path(),
        &[
            "lens",
            s(&cooke),
            "--json",
            "--out",
            s(&dir.path().join("l")),
        ],
    );
    r.expect_code(0);
    let lens = json(&r.stdout);
    for key in ["efl_mm", "bfl_mm", "f_number", "airy_radius_um"] {
        assert_eq!(f(&entry[key]), f(&lens[key]), "{key}");
    }
    assert!((f(&entry["efl_mm"]) - 49.99978).abs() < 1e-3);
    let (a, b) = (
        entry["spots"].as_array().unwrap(),
        lens["spots"].as_array().unwrap(),
    );
    assert_eq!(a.len(), 9, "3 fields × 3 wavelengths");
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        for key in [
            "field_deg",
            "wavelength_nm",
            "rms_um",
            "geo_um",
            "rms_chief_um",
            "rays",
        ] {
            assert_eq!(f(&x[key]), f(&y[key]), "{key} of {x}");
        }
    }
    // the same study as `aperture lens-scale` over the report's grid
    let r = aperture_in(
        dir.path(),
        &[
            "lens-scale",
            s(&cooke),
            "--scales",
            "0.25,1,4,16",
            "--f-numbers",
            "3,4.5,7,10,15,22",
            "--json",
        ],
    );
    r.expect_code(0);
    let scale = json(&r.stdout);
    let rs = &entry["lens_scale"];
    assert_eq!(rs["crossover"], scale["crossover"]);
    assert_eq!(f(&rs["exponent"]), f(&scale["exponent"]));
    assert_eq!(rs["rows"].as_array().unwrap().len(), 24);
    // MTF per field: on axis the lens is round (tangential = sagittal),
    // off axis astigmatic; never above the diffraction limit (|OTF| of an
    // aberrated pupil ≤ the aberration-free one, Goodman §6.4; 0.01 allows
    // for the 128-sample pupil against the analytic circle)
    let mtf = entry["mtf"].as_array().unwrap();
    assert_eq!(mtf.len(), 3);
    for m in mtf {
        let t: Vec<f64> = m["tangential"].as_array().unwrap().iter().map(f).collect();
        let sg: Vec<f64> = m["sagittal"].as_array().unwrap().iter().map(f).collect();
        let dl: Vec<f64> = m["diffraction_limit"]
            .as_array()
            .unwrap()
            .iter()
            .map(f)
            .collect();
        assert!(t.len() > 10 && t.len() == sg.len() && sg.len() == dl.len());
        assert!((t[0] - 1.0).abs() < 1e-9 && (dl[0] - 1.0).abs() < 1e-12);
        for k in 0..t.len() {
            assert!(t[k] <= dl[k] + 0.01 && sg[k] <= dl[k] + 0.01, "{m}");
        }
        let gap = t
            .iter()
            .zip(&sg)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if f(&m["field_deg"]) == 0.0 {
            assert!(gap < 1e-6, "on axis {gap}");
        } else {
            assert!(gap > 0.05, "off axis {gap}");
        }
    }
    let csv = std::fs::read_to_string(rep.join("lens_0_mtf.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 3 * mtf[0]["tangential"].as_array().unwrap().len()
    );
    assert!(rep.join("lens_0_scale.csv").exists());
}

#[test]
fn through_focus_of_a_lens_is_polychromatic_unless_monochromatic() {
    let dir = tmp();
    let cooke = example("cooke_triplet.toml");
    let run = |extra: &[&str]| {
        let out = dir.path().join(format!("tf{}", extra.len()));
        let mut args = vec![
            "through-focus",
            s(&cooke),
            "--dz-um",
            "-200:100:31",
            "--json",
            "--out",
        ];
        args.push(s(&out));
        args.extend_from_slice(extra);
        let r = aperture_in(dir.path(), &args);
        r.expect_code(0);
        json(&r.stdout)
    };
    let poly = run(&[]);
    let mono = run(&["--monochromatic"]);
    assert_eq!(
        poly["design"]["wavelengths_nm"].as_array().unwrap().len(),
        3
    );
    assert_eq!(
        mono["design"]["wavelengths_nm"].as_array().unwrap().len(),
        1
    );
    let best = |v: &Value| f(&v["best_focus_w20_waves"]) * f(&v["dz_per_w20_um"]);
    // the blue and red foci pull the polychromatic best plane away from the
    // green one, and the spectrum's Strehl is below the green's
    assert!((best(&mono) + 60.0).abs() <= 5.0, "{}", best(&mono));
    assert!(best(&poly) != best(&mono), "{}", best(&poly));
    assert!(f(&poly["best_strehl"]) < f(&mono["best_strehl"]));
}

/// A lens too far from focus for any PSF (the singlet's image plane 32.7 mm
/// short): the report, which needs its PSF, is refused naming the file and
/// `aperture lens` (which traces it without a PSF), not an `--opd-samples`
/// flag the report does not have; nothing is written.
#[test]
fn report_of_a_lens_without_a_psf_names_the_file_and_aperture_lens() {
    let dir = tmp();
    let far = singlet_far_from_focus(dir.path());
    let rep = dir.path().join("rep");
    let r = aperture_in(dir.path(), &["report", s(&far), "--out", s(&rep)]);
    r.expect_code(2);
    r.stderr_has(&[
        "invalid lens design",
        "far.toml",
        "more than 2048",
        "`aperture lens ",
    ]);
    assert!(!r.stderr.contains("--opd-samples"), "{}", r.stderr);
    assert!(!rep.exists());
}
