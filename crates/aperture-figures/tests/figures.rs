//! Every figure computed, each check asserted, and the key values compared
//! with their analytic or published expectation here as well (so a check
//! whose expectation drifted would still be caught).

use aperture_figures::{by_id, fig_10_33, known_ids, select, Figure, FigureError, Panel};
use std::sync::OnceLock;

/// Each figure computed once for the whole test binary (several tests read
/// the same figure), concurrently across ids.
fn build(id: &str) -> Result<&'static Figure, FigureError> {
    static CACHE: [OnceLock<Figure>; 16] = [const { OnceLock::new() }; 16];
    let k = known_ids()
        .iter()
        .position(|k| *k == id)
        .ok_or_else(|| by_id(id).unwrap_err())?;
    assert!(k < CACHE.len(), "grow CACHE");
    if let Some(f) = CACHE[k].get() {
        return Ok(f);
    }
    let f = aperture_figures::build(id)?;
    Ok(CACHE[k].get_or_init(|| f))
}

fn show(f: &Figure) {
    for c in &f.checks {
        eprintln!(
            "{:>14} | {:<75} value {:>12.6} expected {:>12.6} {} {}",
            f.id,
            c.name,
            c.value,
            c.expected,
            c.rule,
            if c.holds { "OK" } else { "FAILS" }
        );
    }
    for q in &f.quantities {
        eprintln!("{:>14} | {} = {:.6} {}", f.id, q.name, q.value, q.unit);
    }
}

fn assert_all_hold(f: &Figure) {
    show(f);
    for c in &f.checks {
        assert!(
            c.holds,
            "{}: {} = {} against {} ({})",
            f.id, c.name, c.value, c.expected, c.rule
        );
        assert!(
            c.value.is_finite() && c.expected.is_finite(),
            "{}: {}",
            f.id,
            c.name
        );
    }
    assert!(!f.checks.is_empty());
    // the caption says which parameters were reconstructed
    if f.parameters.iter().any(|p| p.reconstructed) {
        assert!(
            f.caption.contains("Reconstructed") || f.caption.contains("our choice"),
            "{}: the caption does not name the reconstructed parameters",
            f.id
        );
    }
}

fn value(f: &Figure, name: &str) -> f64 {
    f.check(name)
        .unwrap_or_else(|| panic!("{}: no check {name}", f.id))
        .value
}

#[test]
fn fig_10_2_depth_grows_as_dx_squared() {
    let f = build("10.2").unwrap();
    assert_all_hold(f);
    for (a, b) in [(2, 4), (4, 8), (8, 16)] {
        let r = value(f, &format!("depth ratio Δx = {b} λ / {a} λ"));
        assert!((r / 4.0 - 1.0).abs() < 0.02, "ratio {r}");
    }
    // 16·W80·(π/j11)² = 2.766 Δx²/λ, W80 = 0.25724 (sinc² = 0.8)
    let d2 = value(f, "depth of focus at Δx = 2 λ against 2.77 Δx²/λ (λ)");
    assert!((d2 / (4.0 * 2.766) - 1.0).abs() < 0.01, "depth {d2} λ");
    let Panel::Maps(m) = &f.panels[0] else {
        panic!("maps")
    };
    assert_eq!(m.maps.len(), 4);
    assert_eq!(
        m.maps[0].values.dim(),
        (m.maps[0].y.len(), m.maps[0].x.len())
    );
    // a common physical window: z within ±1000 λ, x within ±40 λ for all four
    for map in &m.maps {
        assert!((map.x[0] + 1000.0).abs() < 1e-9 && (map.x[map.x.len() - 1] - 1000.0).abs() < 1e-9);
        assert!((map.y[0] + 40.0).abs() < 1e-9 && (map.y[map.y.len() - 1] - 40.0).abs() < 1e-9);
    }
}

#[test]
fn fig_10_3_gaussian_depth_and_airy_comparison() {
    let f = build("10.3").unwrap();
    assert_all_hold(f);
    // z_R = π w0²/λ: 4π λ for w0 = 2λ
    let d = value(f, "depth of focus at w0 = 2 λ against π w0²/λ (λ)");
    assert!((d / (4.0 * std::f64::consts::PI) - 1.0).abs() < 0.01);
    let r = value(f, "Airy / Gaussian depth of focus at equal 1/e² radius");
    assert!((r / 1.94 - 1.0).abs() < 0.01, "ratio {r}");
    assert!(r > 1.0);
    // at face value (dark-ring Δx = 1/e² w0): 16·W80·(π/j11)²/π = 2.766/π
    let n = value(
        f,
        "Airy / Gaussian depth of focus at nominal sizes (Δx dark ring = w0)",
    );
    assert!(
        (n / (2.766 / std::f64::consts::PI) - 1.0).abs() < 0.01,
        "nominal {n}"
    );
    let Panel::Maps(m) = &f.panels[0] else {
        panic!("maps")
    };
    // one physical window for every map
    for map in &m.maps {
        assert_eq!(map.x.first(), m.maps[0].x.first());
        assert_eq!(map.y.last(), m.maps[0].y.last());
    }
}

#[test]
fn fig_10_4_log_asphere_flattens_the_axis() {
    let f = build("10.4").unwrap();
    assert_all_hold(f);
    assert_eq!(value(f, "clear: u_z F of the best-focus curve"), 0.0);
    let factor = value(f, "clear on-axis max/min over log asphere's");
    assert!(factor > 1.5, "factor {factor}");
    assert_eq!(f.panels.len(), 2);
    for p in &f.panels {
        let Panel::Lines(l) = p else { panic!("lines") };
        assert_eq!(l.series.len(), 13);
        // ordered in u_z, coloured along a sequential map, each named u_z·F
        assert_eq!(l.colouring, aperture_figures::Colouring::Sequential);
        assert_eq!(l.series[0].label, "u_z·F = -0.0125");
        assert_eq!(l.series[12].label, "u_z·F = +0.0175");
    }
}

#[test]
fn fig_10_5_log_asphere_extends_the_focus() {
    let f = build("10.5").unwrap();
    assert_all_hold(f);
    // N = 20: 16·400·W50 λ, W50 = 0.4429 (sinc² = 1/2)
    let d = value(f, "clear lens: factor-2 depth against 16N²λ·W50 (λ)");
    assert!(
        (d / (6400.0 * 0.4429) - 1.0).abs() < 0.01,
        "clear depth {d} λ"
    );
    let factor = value(f, "log asphere depth over clear lens depth (factor 2 rule)");
    assert!(factor > 5.0, "factor {factor}");
}

#[test]
fn dowski_cathey_invariance_and_collapse() {
    let f = build("dowski-cathey").unwrap();
    assert_all_hold(f);
    let dev = value(
        f,
        "cubic: worst | |H(u,ψ)|/mean over ψ − 1 | over ψ ≤ 30, u in [0.25, 1.5]",
    );
    assert!(dev <= 0.2 && dev > 0.0, "deviation {dev}");
    // the references differ: the spread about the mean is the smallest
    let q = |name: &str| f.quantities.iter().find(|q| q.name == name).unwrap().value;
    let in_focus = q("cubic_worst_deviation_from_in_focus");
    let sp = q("cubic_worst_deviation_from_stationary_phase");
    assert!(
        dev <= in_focus && in_focus > 0.0 && sp > 0.0,
        "{dev} {in_focus} {sp}"
    );
    assert!(value(f, "clear: largest |H(u,30)|/H(u,0) on the band (collapse)") < 0.1);
}

#[test]
fn fig_10_29_to_31_reproduce_the_text() {
    let f = build("10.29").unwrap();
    assert_all_hold(f);
    assert!((value(f, "excess noise factor passes 2 at u") / 0.025 - 1.0).abs() <= 0.1);
    let f = build("10.30").unwrap();
    assert_all_hold(f);
    assert!((value(f, "fraction of [0, 1/(2Δ)] with array MSE ≤ 0.1") / 0.96 - 1.0).abs() <= 0.1);
    let f = build("10.31").unwrap();
    assert_all_hold(f);
    assert!((value(f, "aliased MSE curves cross at u") / 0.12 - 1.0).abs() <= 0.1);
}

#[test]
fn fig_10_23_24_spot_scales_and_airy_does_not() {
    let f = build("10.23").unwrap();
    assert_all_hold(f);
    assert_eq!(f.panels.len(), 2);
    let f = build("10.24").unwrap();
    assert_all_hold(f);
    for lens in ["LAC9 singlet", "Cooke triplet"] {
        let p = value(f, &format!("{lens}: exponent of the RMS spot against s"));
        assert!((p - 1.0).abs() < 0.02, "{lens}: exponent {p}");
    }
}

#[test]
fn fig_10_33_nonuniformity_raises_sigma1_and_structures_v1() {
    let f = build("10.33").unwrap();
    show(f);
    // every check holds but the text's reduced-model claim, which this
    // simulation does not reproduce (aperture_figures::compi derives why)
    for c in &f.checks {
        assert!(c.value.is_finite(), "{}", c.name);
        assert_eq!(
            c.holds,
            c.name != fig_10_33::NOT_REPRODUCED,
            "{}: {} against {} ({})",
            c.name,
            c.value,
            c.expected,
            c.rule
        );
    }
    // the derivation predicts the reduced model changes the banding little:
    // the mismatch (1 − Σx)·o lies mostly outside u₁ and reaches the small
    // singular values with or without the leading term
    let ratio = value(f, fig_10_33::NOT_REPRODUCED);
    assert!(
        (0.9..1.1).contains(&ratio),
        "reduced / plain banding {ratio}"
    );
    let q = |name: &str| {
        f.quantities
            .iter()
            .find(|q| q.name == name)
            .unwrap_or_else(|| panic!("no quantity {name}"))
            .value
    };
    // the uniform system: 9 box-averaging sub-imagers of a uniform unit
    // object read 1 in each of the 2025 pixels, so σ₁ ≥ ‖H·1‖/‖1‖ ≈ 45/50
    // less the edge loss; the Zero-boundary array misses 3 of 50 columns
    let s1 = q("sigma1_uniform");
    assert!(s1 > 0.85 && s1 <= 1.0 + 1e-9, "σ₁ = {s1}");
    // the rank-one offset term alone has singular value ‖o‖·√2500 ≈ 5e-4·45·50
    let s1n = q("sigma1_nonuniform");
    assert!(s1n > s1 && s1n < s1 + 1.2, "σ₁ with non-uniformity = {s1n}");
    let r = value(f, "σ₁ with / without non-uniformity");
    assert!((r - s1n / s1).abs() < 1e-12);
    let hf = value(f, "HF energy fraction of v₁, with / without non-uniformity");
    assert!(hf >= 10.0, "HF ratio {hf}");
    assert_eq!(f.panels.len(), 4);
    let Panel::Lines(l) = &f.panels[0] else {
        panic!("spectra")
    };
    assert!(l.log_y && l.series.len() == 2);
    // the dark frame removes what the reduced model does not
    let (b_dark, b_plain) = (
        q("banding_dark_frame_corrected"),
        q("banding_nonuniform_plain_tsvd"),
    );
    assert!(b_dark < 0.1 * b_plain, "banding {b_dark} against {b_plain}");
    for (k, p) in f.panels[1..].iter().enumerate() {
        let Panel::Maps(m) = p else { panic!("maps") };
        // two sets of four vectors, then the scene and four reconstructions
        assert_eq!(m.maps.len(), if k == 2 { 5 } else { 4 });
        assert_eq!(m.maps[0].values.dim(), (50, 50));
        assert!(m
            .maps
            .iter()
            .all(|m| m.values.iter().all(|v| v.is_finite())));
    }
}

#[test]
fn unknown_ids_are_typed_errors_listing_the_known() {
    let e = by_id("10.99").unwrap_err();
    let FigureError::UnknownId { id, known } = &e else {
        panic!("{e:?}")
    };
    assert_eq!(id, "10.99");
    for k in known_ids() {
        assert!(known.contains(k));
    }
    assert!(e.to_string().contains("10.2"));
    assert!(select(Some(&["10.2".into(), "nope".into()])).is_err());
    let s = select(Some(&["10.4".into(), "10.2".into()])).unwrap();
    assert_eq!(s.iter().map(|e| e.id).collect::<Vec<_>>(), ["10.2", "10.4"]);
    // stems are unique across the registry (one file each)
    let mut stems: Vec<String> = Vec::new();
    for id in ["10.29", "10.30", "10.31", "dowski-cathey"] {
        stems.extend(
            build(id)
                .unwrap()
                .panels
                .iter()
                .map(|p| p.stem().to_string()),
        );
    }
    let n = stems.len();
    stems.sort();
    stems.dedup();
    assert_eq!(stems.len(), n);
}
