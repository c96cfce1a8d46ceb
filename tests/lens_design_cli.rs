//! A lens design (`[lens]`) in the commands of any design: `psf` (the
//! polychromatic PSF of a field), `through-focus` and `report`; bad input
//! exits 2 and writes nothing.

use serde_json::Value;

mod common;
use common::{aperture_in, example, s, singlet_far_from_focus, tmp};

fn json(stdout: &str) -> Value {
    serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("not JSON ({e}): {stdout}"))
}

#[test]
fn psf_of_a_lens_design_is_polychromatic_per_field() {
    let dir = tmp();
    let out = dir.path().join("psf");
    let lens = example("cooke_triplet.toml");
    let r = aperture_in(
        dir.path(),
        &[
            "psf",
            s(&lens),
            "--out",
            s(&out),
            "--json",
            "--field-deg",
            "14",
        ],
    );
    r.expect_code(0);
    let v = json(&r.stdout);
    let wl: Vec<f64> = v["design"]["wavelengths_nm"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(wl.len(), 3);
    assert!((wl[0] - 480.0).abs() < 1e-9 && (wl[2] - 650.0).abs() < 1e-9);
    assert!((v["design"]["reference_wavelength_nm"].as_f64().unwrap() - 550.0).abs() < 1e-9);
    assert!((v["design"]["f_number"].as_f64().unwrap() - 5.0).abs() < 1e-4);
    let strehl = v["strehl"].as_f64().unwrap();
    assert!(strehl > 0.0 && strehl < 1.0, "{strehl}");
    for f in ["psf.npy", "psf.png", "mtf.csv", "summary.json"] {
        assert!(out.join(f).exists(), "{f}");
    }
    // another field is another PSF
    let r0 = aperture_in(
        dir.path(),
        &[
            "psf",
            s(&lens),
            "--out",
            s(&dir.path().join("p0")),
            "--json",
        ],
    );
    r0.expect_code(0);
    let s0 = json(&r0.stdout)["strehl"].as_f64().unwrap();
    assert!((s0 - strehl).abs() > 1e-3, "{s0} vs {strehl}");
}

#[test]
fn through_focus_and_report_take_a_lens_design() {
    let dir = tmp();
    let lens = example("cooke_triplet.toml");
    let out = dir.path().join("tf");
    let r = aperture_in(
        dir.path(),
        &[
            "through-focus",
            s(&lens),
            "--dz-um",
            "-200:100:31",
            "--out",
            s(&out),
            "--json",
            "--monochromatic",
        ],
    );
    r.expect_code(0);
    let v = json(&r.stdout);
    // at the primary wavelength alone (`--monochromatic`; the default is
    // polychromatic, tests/report_lens.rs), the lens's best image lies 60 µm behind the prescription's image plane
    // (the OPD's own scan of the reference sphere agrees:
    // crates/aperture-workflows/tests), brought onto the detector by the
    // plane Δz = −60 µm (Δz > 0: an image behind the detector)
    let best_dz =
        v["best_focus_w20_waves"].as_f64().unwrap() * v["dz_per_w20_um"].as_f64().unwrap();
    assert!((best_dz + 60.0).abs() <= 10.0, "{best_dz}");
    assert!(out.join("stack.npy").exists());
    let rep = dir.path().join("rep");
    let r = aperture_in(dir.path(), &["report", s(&lens), "--out", s(&rep)]);
    r.expect_code(0);
    let html = std::fs::read_to_string(rep.join("index.html")).unwrap();
    assert!(html.contains("cooke_triplet"));
}

#[test]
fn an_unresolved_lens_wavefront_exits_2_and_writes_nothing() {
    let dir = tmp();
    let out = dir.path().join("psf");
    // 20° off axis the Cooke triplet's OPD is far too steep for 8 samples
    let r = aperture_in(
        dir.path(),
        &[
            "psf",
            s(&example("cooke_triplet.toml")),
            "--out",
            s(&out),
            "--field-deg",
            "20",
            "--opd-samples",
            "8",
        ],
    );
    r.expect_code(2);
    assert!(r.stderr.contains("--opd-samples"), "{}", r.stderr);
    assert!(!out.exists());
    let r = aperture_in(
        dir.path(),
        &[
            "psf",
            s(&example("cooke_triplet.toml")),
            "--out",
            s(&out),
            "--field-deg",
            "95",
        ],
    );
    r.expect_code(2);
    assert!(r.stderr.contains("--field-deg"), "{}", r.stderr);
    assert!(!out.exists());
}

#[test]
fn lens_scale_csv_grows_or_flags_an_undersampled_opd() {
    let dir = tmp();
    let out = dir.path().join("ls");
    let r = aperture_in(
        dir.path(),
        &[
            "lens-scale",
            s(&example("singlet_lac9.toml")),
            "--scales",
            "1,64",
            "--f-numbers",
            "4,8",
            "--out",
            s(&out),
            "--json",
        ],
    );
    r.expect_code(0);
    let v = json(&r.stdout);
    let csv = std::fs::read_to_string(out.join("lens_scale.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "scale,f_number,rms_best_um,airy_radius_um,strehl,opd_samples,max_step_waves"
    );
    assert_eq!(lines.len(), 5);
    let cells = |k: usize| lines[k + 1].split(',').collect::<Vec<_>>();
    let rows = v["rows"].as_array().unwrap();
    for (k, row) in rows.iter().enumerate() {
        let c = cells(k);
        let csv_rms: f64 = c[2].parse().unwrap();
        assert!((csv_rms / row["rms_best_um"].as_f64().unwrap() - 1.0).abs() < 1e-9);
        assert_eq!(c[5], row["opd_samples"].to_string());
        let step: f64 = c[6].parse().unwrap();
        match row["strehl"].as_f64() {
            Some(st) => {
                assert!(step <= 0.5, "{k}: {step}");
                assert!((c[4].parse::<f64>().unwrap() / st - 1.0).abs() < 1e-9);
            }
            None => {
                assert!(step > 0.5 && c[4].is_empty(), "{k}: {}", lines[k + 1]);
            }
        }
    }
    // s = 1, f/8: resolved on the 64 samples asked for
    assert_eq!(rows[1]["opd_samples"], 64);
    // s = 64, f/8: 64 samples alias (steps > π), 256 resolve it
    assert_eq!(rows[3]["opd_samples"], 256);
    assert!(rows[3]["strehl"].as_f64().is_some());
    // s = 64, f/4: still unresolved at 512, flagged with a warning
    assert!(rows[2]["strehl"].is_null());
    assert_eq!(rows[2]["opd_samples"], 512);
    assert!(r.stderr.contains("scale 64 at f/4"), "{}", r.stderr);
}

/// The Cooke triplet with a small `[edof]` study appended.
fn cooke_with_edof(dir: &std::path::Path, designs: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(example("cooke_triplet.toml")).expect("example")
        + &format!(
            "\n[edof]\ndistances = 5\nscene_size = 64\ndesigns = {designs}\noptimise_steps = 3\nregimes_full_well_e = [20000]\nregimes_read_noise_e = [3]\n"
        );
    let path = dir.join("cooke_edof.toml");
    std::fs::write(&path, text).expect("write");
    path
}

#[test]
fn edof_of_a_lens_design_studies_the_traced_lens() {
    let dir = tmp();
    let out = dir.path().join("edof");
    let design = cooke_with_edof(dir.path(), r#"["clear", "stopped", "cubic"]"#);
    let r = aperture_in(
        dir.path(),
        &["edof", s(&design), "--out", s(&out), "--json"],
    );
    r.expect_code(0);
    let v = json(&r.stdout);
    assert_eq!(v["lens"]["traced"]["prescription"], "cooke_triplet");
    assert!((v["lens"]["f_number"].as_f64().unwrap() - 5.0).abs() < 1e-4);
    assert!((v["lens"]["focal_length_mm"].as_f64().unwrap() - 50.0).abs() < 1e-2);
    let designs = v["designs"].as_array().unwrap();
    let rms = |i: usize| designs[i]["lens_wavefront"]["rms_waves"].as_f64().unwrap();
    // the open lens at its best focus beats its prescription plane (0.182 waves, `aperture lens`)
    assert!(rms(0) > 0.01 && rms(0) < 0.15, "{}", rms(0));
    assert!(
        rms(1) < rms(0) / 10.0,
        "stopped {} vs open {}",
        rms(1),
        rms(0)
    );
    assert_eq!(rms(2), rms(0), "the mask sits in the open lens");
    assert_eq!(designs[2]["parameters"]["aperture"], "circle");
    assert!(out.join("summary.json").exists());
    // the lens has no pupil of its own beside itself
    let bad = cooke_with_edof(dir.path(), r#"["clear", "design"]"#);
    let out2 = dir.path().join("edof2");
    aperture_in(dir.path(), &["edof", s(&bad), "--out", s(&out2)])
        .expect_code(2)
        .stderr_has(&["edof.designs", "design"]);
    assert!(!out2.exists());
}

#[test]
fn a_steep_lens_wavefront_is_resolved_without_the_flag_and_refused_with_too_few() {
    let dir = tmp();
    let singlet = example("singlet_lac9.toml");
    // at its paraxial image plane the singlet's OPD steps 0.52 wave per
    // sample at 128: the sampling is raised when none is given
    let r = aperture_in(
        dir.path(),
        &[
            "lens",
            s(&singlet),
            "--out",
            s(&dir.path().join("l")),
            "--json",
        ],
    );
    r.expect_code(0);
    let n = json(&r.stdout)["opd"]["samples"].as_u64().unwrap();
    assert!(n > 128 && n.is_multiple_of(8), "{n}");
    let r = aperture_in(
        dir.path(),
        &[
            "psf",
            s(&singlet),
            "--out",
            s(&dir.path().join("p")),
            "--json",
        ],
    );
    r.expect_code(0);
    assert_eq!(json(&r.stdout)["design"]["pupil_samples"].as_u64(), Some(n));
    let out = dir.path().join("refused");
    let r = aperture_in(
        dir.path(),
        &["psf", s(&singlet), "--out", s(&out), "--opd-samples", "128"],
    );
    r.expect_code(2);
    assert!(r.stderr.contains("use --opd-samples >= "), "{}", r.stderr);
    assert!(!out.exists());
}

/// The singlet's image plane moved 32.74 mm towards the lens: ~205 waves
/// RMS of defocus need ~6 000 OPD samples, beyond 2048. `aperture lens`
/// still writes the rays' results and says why there is no PSF; moving the
/// image plane moves the RMS best focus by exactly the same 32.74 mm (the
/// rays are the same); an earlier run's psf.npy is removed; a PSF asked for
/// with a given sampling is refused.
#[test]
fn a_lens_far_from_focus_keeps_its_rays_without_a_psf() {
    let dir = tmp();
    let nominal = example("singlet_lac9.toml");
    let far = singlet_far_from_focus(dir.path());
    let out = dir.path().join("far");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("psf.npy"), b"an earlier run").unwrap();
    let args = |d: &std::path::Path, o: &std::path::Path| {
        vec![
            "lens".to_string(),
            s(d).into(),
            "--out".into(),
            s(o).into(),
            "--json".into(),
        ]
    };
    let r = aperture_in(dir.path(), &args(&far, &out));
    r.expect_code(0);
    r.stderr_has(&[
        "no PSF or MTF",
        "more than 2048",
        "near focus",
        "OPD map at 128 samples",
    ]);
    let v = json(&r.stdout);
    assert!(v["opd"]["psf_strehl"].is_null(), "{}", v["opd"]);
    assert_eq!(v["opd"]["samples"].as_u64(), Some(128));
    assert!(
        v["opd"]["rms_waves"].as_f64().unwrap() > 100.0,
        "{}",
        v["opd"]
    );
    assert!(v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("no PSF")));
    for f in [
        "summary.json",
        "opd.npy",
        "spots.svg",
        "ray_fans.svg",
        "layout.svg",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    for f in ["psf.npy", "mtf.csv"] {
        assert!(!out.join(f).exists(), "{f}");
    }
    let r0 = aperture_in(dir.path(), &args(&nominal, &dir.path().join("nominal")));
    r0.expect_code(0);
    let v0 = json(&r0.stdout);
    let best = |v: &Value| v["spots"][0]["best_focus_shift_mm"].as_f64().unwrap();
    let moved = best(&v) - best(&v0);
    assert!((moved - 32.7383463).abs() < 1e-5, "{moved}");
    let rms = |v: &Value| v["spots"][0]["rms_best_um"].as_f64().unwrap();
    assert!(
        (rms(&v) - rms(&v0)).abs() < 1e-6 * rms(&v0),
        "{} {}",
        rms(&v),
        rms(&v0)
    );
    r.stderr_has(&[&format!("{:+.4} mm", best(&v))]);
    let mut given = args(&far, &dir.path().join("given"));
    given.extend(["--opd-samples".into(), "1024".into()]);
    let r = aperture_in(dir.path(), &given);
    r.expect_code(2);
    r.stderr_has(&["use --opd-samples >= "]);
    assert!(!dir.path().join("given").exists());
}
