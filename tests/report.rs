//! The architect's report from the embedded default designs: the page, its
//! figures, its side files and its JSON agree with each other.

use std::ffi::OsStr;
use std::path::Path;
use std::process::Command;

mod common;

fn run_report(out: &Path) -> std::process::Output {
    common::output(
        None,
        &[OsStr::new("report"), OsStr::new("--out"), out.as_os_str()],
    )
}

/// Every `attr="…"` value in `html`.
fn attribute_values(html: &str, attr: &str) -> Vec<String> {
    let key = format!("{attr}=\"");
    html.match_indices(&key)
        .map(|(i, _)| {
            html[i + key.len()..]
                .split('"')
                .next()
                .unwrap_or("")
                .to_string()
        })
        .collect()
}

fn well_formed_xml(doc: &str) -> Result<usize, String> {
    let mut reader = quick_xml::Reader::from_str(doc);
    let mut depth: i64 = 0;
    let mut elements = 0;
    loop {
        match reader.read_event() {
            Ok(quick_xml::events::Event::Start(_)) => {
                depth += 1;
                elements += 1;
            }
            Ok(quick_xml::events::Event::Empty(_)) => elements += 1,
            Ok(quick_xml::events::Event::End(_)) => depth -= 1,
            Ok(quick_xml::events::Event::Eof) => break,
            Ok(_) => {}
            Err(e) => return Err(e.to_string()),
        }
    }
    if depth == 0 {
        Ok(elements)
    } else {
        Err(format!("unbalanced tags (depth {depth})"))
    }
}

#[test]
fn default_report_is_complete_and_consistent() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    let o = run_report(&out);
    assert_eq!(
        o.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    for id in [
        "systems",
        "dof",
        "psf",
        "mtf",
        "through-focus",
        "verdict",
        "multiaperture",
    ] {
        assert!(
            html.contains(&format!("<section id=\"{id}\">")),
            "section {id} missing"
        );
    }
    // no network: nothing refers outside the folder
    // (XML namespace names are identifiers, not fetched)
    let no_ns = html.replace("http://www.w3.org/", "");
    assert!(!no_ns.contains("http://") && !no_ns.contains("https://") && !html.contains("<script"));
    // every referenced file exists beside the page
    let mut refs = attribute_values(&html, "src");
    refs.extend(
        attribute_values(&html, "href")
            .into_iter()
            .filter(|h| !h.starts_with('#') && !h.starts_with("http://www.w3.org")),
    );
    assert!(
        refs.len() >= 10,
        "expected images and data links, found {refs:?}"
    );
    for r in &refs {
        assert!(out.join(r).is_file(), "{r} is referenced but missing");
    }
    // every inline SVG is well-formed XML with content
    let mut svgs = 0;
    for (start, _) in html.match_indices("<svg") {
        let end = html[start..].find("</svg>").unwrap() + start + "</svg>".len();
        let n = well_formed_xml(&html[start..end])
            .unwrap_or_else(|e| panic!("SVG {svgs} is not well-formed: {e}"));
        assert!(n > 20, "SVG {svgs} is nearly empty");
        svgs += 1;
    }
    assert_eq!(
        svgs,
        3 + 1 + 3 + 1 + 3 + 1 + 3 + 1,
        "3 MTF, 1 Strehl, 3 through-focus, 1 on-axis, 3 multiaperture, 1 EDOF chart, 3 EDOF-search charts and 1 scaling chart"
    );
    // the numbers the page shows are the ones in report.json
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let verdict = json["verdict"].as_array().unwrap();
    assert_eq!(verdict.len(), 3);
    for v in verdict {
        let strehl = v["strehl_at_focus"].as_f64().unwrap();
        assert!(
            html.contains(&format!("<td>{strehl:.4}</td>")),
            "Strehl {strehl:.4} of {} not shown",
            v["name"]
        );
        let worst = v["worst_mtf_within_1_wave"].as_f64().unwrap();
        assert!(html.contains(&format!("<td>{worst:.4}</td>")));
        // the verdict carries each design's worst restored PSNR over the EDOF range
        let p = v["worst_restored_psnr_db"].as_f64().unwrap();
        assert!(
            html.contains(&format!("<td>{p:.2}</td>")),
            "verdict PSNR {p:.2} not shown"
        );
        assert!(v["depth_of_field_near_m"].as_f64().unwrap() > 0.0);
    }
    // physics the report states: the clear lens is diffraction limited at focus,
    // and both coded pupils hold more contrast through ±1 wave than it does
    assert!((verdict[0]["strehl_at_focus"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    let w = |k: usize| verdict[k]["worst_mtf_within_1_wave"].as_f64().unwrap();
    assert!(
        w(1) > 2.0 * w(0) && w(2) > 2.0 * w(0),
        "coded pupils {} {} vs clear {}",
        w(1),
        w(2),
        w(0)
    );
    let dof = json["depth_of_field"].as_array().unwrap();
    // f/2, 550 nm: Strehl ≥ 0.8 for |W20| ≤ 0.2575 wave, 17.6 µm per wave
    let d0 = dof[0]["strehl_0_8_depth_of_focus_um"].as_f64().unwrap();
    assert!((d0 / (2.0 * 0.2575 * 17.6) - 1.0).abs() < 0.01, "{d0}");
    // the embedded 4×4 TOMBO case (a): excess noise factor passes 2 near u = 0.025 of the band
    let ma = &json["multiaperture"][0];
    let u2 = ma["excess_noise_factor_passes_2"]["of_cutoff"]
        .as_f64()
        .unwrap();
    assert!((u2 / 0.025 - 1.0).abs() < 0.1, "{u2}");
    assert!(html.contains(&format!("<td>{u2:.4}</td>")));
    // EDOF study: the numbers shown are report.json's, and with one fixed
    // filter the cubic mask's worst case over the range beats the clear lens's
    let edof = json["edof"].as_array().unwrap();
    assert_eq!(edof.len(), 4, "three designs and the stopped-down lens");
    for e in edof {
        let w = e["worst_psnr_db"].as_f64().unwrap();
        assert!(
            html.contains(&format!("<td>{w:.2}</td>")),
            "worst PSNR {w:.2} of {} not shown",
            e["design"]
        );
    }
    let wp = |k: usize| edof[k]["worst_psnr_db"].as_f64().unwrap();
    assert!(wp(1) > wp(0) + 1.0, "cubic {} vs clear {}", wp(1), wp(0));
    assert!(out.join("edof.csv").is_file());
    // the EDOF search section: every design's worst case shown, the searched
    // cubic beats the clear lens, and the regime map covers the whole sweep
    let study = &json["edof_study"];
    let designs = study["designs"].as_array().unwrap();
    let names: Vec<&str> = designs
        .iter()
        .map(|d| d["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "clear",
            "stopped",
            "stopped_optimal",
            "cubic",
            "log_asphere"
        ]
    );
    for d in designs {
        let w = d["worst_psnr_db"].as_f64().unwrap();
        assert!(
            html.contains(&format!("<td>{w:.2}</td>")),
            "{} {w:.2} not shown",
            d["name"]
        );
    }
    assert!(study["gain_db"]["cubic_over_clear"].as_f64().unwrap() > 1.5);
    assert_eq!(study["regime_map"].as_array().unwrap().len(), 16);
    for f in [
        "edof_regimes.csv",
        "edof_optimisation.csv",
        "edof_search.csv",
        "edof_scene.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // PSF images are PNGs
    for name in [
        "psf_clear_f2.png",
        "psf_cubic_f2.png",
        "psf_log_asphere_f2.png",
    ] {
        let b = std::fs::read(out.join(name)).unwrap();
        assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
    }
}

#[test]
fn report_with_a_bad_design_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[optics]\nwavelength_nm = 550\nfocal_length_mm = 50\nf_number = 2\nbogus_key = 1\n[pupil]\nshape = \"circle\"\n").unwrap();
    let out = dir.path().join("rep");
    let o = Command::new(env!("CARGO_BIN_EXE_aperture"))
        .arg("report")
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bogus_key") && err.contains("line 5"), "{err}");
    assert!(!out.exists());
}
