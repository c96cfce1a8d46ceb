//! End-to-end tests of `aperture figures`: `--only` writes the selected
//! figures (SVG, PNG of the maps, CSV/.npy, figures.json, index.html) with
//! every check stated and holding; an unknown id exits 2, lists the known
//! ids and writes nothing.

use serde_json::Value;

mod common;
#[allow(unused_imports)]
use common::{aperture_in, s, tmp};

#[test]
fn only_two_figures_are_written_with_their_checks() {
    let dir = tmp();
    let out = dir.path().join("figs");
    let r = aperture_in(
        dir.path(),
        &["figures", "--only", "10.2,10.4", "--out", s(&out), "--json"],
    );
    r.expect_code(0);
    let v: Value = serde_json::from_str(r.stdout.trim()).expect("figures.json on stdout");
    let on_disk: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("figures.json")).unwrap()).unwrap();
    assert_eq!(v, on_disk);
    let figs = v.as_array().unwrap();
    assert_eq!(figs.len(), 2);
    assert_eq!(figs[0]["id"], "10.2");
    assert_eq!(figs[1]["id"], "10.4");
    for f in figs {
        let checks = f["checks"].as_array().unwrap();
        assert!(!checks.is_empty());
        for c in checks {
            for key in ["name", "value", "expected", "holds"] {
                assert!(c.get(key).is_some(), "{key} missing in {c}");
            }
            assert_eq!(c["holds"], true, "{c}");
        }
        assert!(f["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p["reconstructed"] == true));
    }
    // the depth ratio of 10.2 as stated in the JSON
    let ratio = figs[0]["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "depth ratio Δx = 16 λ / 8 λ")
        .unwrap()["value"]
        .as_f64()
        .unwrap();
    assert!((ratio / 4.0 - 1.0).abs() < 0.02);
    for name in [
        "fig_10_2.svg",
        "fig_10_2.png",
        "fig_10_2_map1.png",
        "fig_10_2_map4.npy",
        "fig_10_4a.svg",
        "fig_10_4b.svg",
        "fig_10_4a.png",
        "fig_10_4b.png",
        "fig_10_4a.csv",
        "index.html",
    ] {
        let p = out.join(name);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{name} missing or empty"
        );
    }
    assert!(
        !out.join("fig_10_29.svg").exists(),
        "a figure not asked for was written"
    );
    let svg = std::fs::read_to_string(out.join("fig_10_4a.svg")).unwrap();
    assert!(
        svg.contains("x (λ)") && svg.contains("u_z·F = +0.0000"),
        "axis or legend missing"
    );
    let map_svg = std::fs::read_to_string(out.join("fig_10_2.svg")).unwrap();
    assert!(map_svg.contains("href=\"fig_10_2_map1.png\"") && map_svg.contains("z (λ)"));
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("reconstructed") && html.contains("Fig. 10.4"));
    let a: ndarray::Array2<f64> = ndarray_npy::ReadNpyExt::read_npy(
        std::fs::File::open(out.join("fig_10_2_map1.npy")).unwrap(),
    )
    .unwrap();
    // one common window for all four maps: 321 x samples by 801 z samples
    assert_eq!(a.dim(), (321, 801));
    // a line chart's PNG is a real image of the chart's size
    let png = std::fs::read(out.join("fig_10_4a.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let width = u32::from_be_bytes(png[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(png[20..24].try_into().unwrap());
    assert_eq!((width, height), (600, 640));
    assert!(
        (a.iter().cloned().fold(0.0, f64::max) - 1.0).abs() < 1e-6,
        "normalised to 1 at focus"
    );
}

#[test]
fn only_10_33_writes_the_comp_i_analogue() {
    let dir = tmp();
    let out = dir.path().join("figs");
    let r = aperture_in(
        dir.path(),
        &["figures", "--only", "10.33", "--out", s(&out), "--json"],
    );
    r.expect_code(0);
    let v: Value = serde_json::from_str(r.stdout.trim()).expect("figures.json on stdout");
    let figs = v.as_array().unwrap();
    assert_eq!(figs.len(), 1);
    assert_eq!(figs[0]["id"], "10.33");
    let checks = figs[0]["checks"].as_array().unwrap();
    assert_eq!(checks.len(), 4);
    // all hold but the text's reduced-model claim, computed and not reproduced
    for c in checks {
        let reproduced = c["name"] != aperture_figures::fig_10_33::NOT_REPRODUCED;
        assert_eq!(c["holds"], reproduced, "{c}");
    }
    for name in [
        "fig_10_33a.svg",
        "fig_10_33a.png",
        "fig_10_33a.csv",
        "fig_10_33b.svg",
        "fig_10_33b.png",
        "fig_10_33c_map1.npy",
        "fig_10_33d.png",
        "index.html",
    ] {
        let p = out.join(name);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{name} missing or empty"
        );
    }
    let v1: ndarray::Array2<f64> = ndarray_npy::ReadNpyExt::read_npy(
        std::fs::File::open(out.join("fig_10_33c_map1.npy")).unwrap(),
    )
    .unwrap();
    assert_eq!(v1.dim(), (50, 50));
    // scaled to a peak |value| of 1
    assert!((v1.iter().fold(0.0_f64, |m, x| m.max(x.abs())) - 1.0).abs() < 1e-12);
}

#[test]
fn unknown_figure_exits_2_listing_the_known_and_writes_nothing() {
    let dir = tmp();
    let out = dir.path().join("figs");
    let r = aperture_in(
        dir.path(),
        &["figures", "--only", "10.2,10.99", "--out", s(&out)],
    );
    r.expect_code(2)
        .stderr_has(&["10.99", "10.2", "10.4", "dowski-cathey", "10.31", "10.33"]);
    assert!(!out.exists(), "nothing may be written on bad input");
}
