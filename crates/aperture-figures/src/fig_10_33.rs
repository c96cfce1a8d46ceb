//! Fig. 10.33 (analogue): the singular values and leading object-space
//! singular vectors of a simulated COMP-I point-source characterisation
//! (2025 × 2500, [`crate::compi`]), with and without fixed-pattern
//! non-uniformity, and the reduced model's effect on a reconstruction.
//!
//! The book's figure shows singular vectors of the measured matrix of the
//! COMP-I camera (Brady §10.4.3); we cannot measure that camera, so the
//! matrix is simulated from the library's 3×3 shifted box-sampling array
//! through a detector with a seeded gain and offset pattern
//! ([`aperture::superres::FixedPattern`]), and the SVD is faer's
//! ([`aperture_tsvd::Tsvd`]).
//!
//! Checks: (a) the non-uniformity raises `σ₁` (ratio with/without ≥ 1.2);
//! (b) it puts pixel-scale structure into the leading singular vector: the
//! fraction of `v₁`'s energy above half the object Nyquist frequency grows
//! by at least 10×. (c) The text's third claim, that the reduced model
//! (dropping the leading terms) removes the banding, is computed as a check
//! and **does not hold** here, for the reason derived in [`crate::compi`]
//! (the caption says so; [`NOT_REPRODUCED`] names it). What does remove
//! the banding is checked instead: (d) the offset measured with a dark
//! frame and subtracted from every calibration frame and from the capture
//! brings the banding back to the uniform system's.

use crate::compi::{characterised, high_frequency_fraction, measure, model, test_scene, OBJECT_N};
use crate::error::{core, FigureResult};
use crate::figure::{
    thin, Axis, Check, Colouring, Figure, LinePanel, Map, MapPanel, MapScale, Panel, Parameter,
    Quantity, Series,
};
use aperture::superres::FixedPattern;
use aperture_tsvd::{Truncation, Tsvd};
use ndarray::Array2;

/// Title.
pub const TITLE: &str = "COMP-I analogue: singular vectors with and without non-uniformity";

/// Pixel gain non-uniformity, standard deviation (gain `1 + 0.05·N(0,1)`).
pub const GAIN_STD: f64 = 0.05;
/// Pixel offset non-uniformity, standard deviation, in units of the reading
/// of a uniform unit scene (which reads 1 in every pixel).
pub const OFFSET_STD: f64 = 5e-4;
/// Seed of the pattern.
pub const SEED: u64 = 33;
/// Leading singular vectors drawn.
pub const VECTORS: usize = 4;
/// Truncation of the reconstructions: keep `σ_i ≥ τ·σ₁`.
pub const TAU: f64 = 0.05;
/// Leading terms the reduced model drops.
pub const DROP: usize = 1;
/// The check of the text's reduced-model claim, computed and reported but
/// not reproduced by this simulation (see [`crate::compi`]).
pub const NOT_REPRODUCED: &str =
    "reduced model (drop the leading term): banding / plain TSVD banding";

const ID: &str = "10.33";

/// Singular vector `i` as a 50×50 map, scaled to a peak |value| of 1 with
/// the sign that makes its largest-magnitude element positive (an SVD fixes
/// vectors only up to sign).
fn vector_map(t: &Tsvd, i: usize) -> Array2<f64> {
    let v = t.v();
    let col = v.column(i);
    let big = col
        .iter()
        .cloned()
        .fold(0.0_f64, |m, x| if x.abs() > m.abs() { x } else { m });
    let s = if big != 0.0 { 1.0 / big } else { 0.0 };
    Array2::from_shape_fn((OBJECT_N, OBJECT_N), |(a, b)| col[a * OBJECT_N + b] * s)
}

fn object_map(label: String, values: Array2<f64>) -> Map {
    let px: Vec<f64> = (0..OBJECT_N).map(|k| k as f64).collect();
    Map {
        label,
        x: px.clone(),
        y: px,
        values,
    }
}

fn as_map(x: &[f64]) -> Array2<f64> {
    Array2::from_shape_fn((OBJECT_N, OBJECT_N), |(a, b)| x[a * OBJECT_N + b])
}

/// High-frequency energy of `estimate − truth` over the energy of `truth`.
fn banding(estimate: &Array2<f64>, truth: &Array2<f64>) -> f64 {
    let err = estimate - truth;
    let e: f64 = err.iter().map(|v| v * v).sum();
    let t: f64 = truth.iter().map(|v| v * v).sum();
    high_frequency_fraction(&err) * e / t
}

/// The three characterised systems: the uniform detector, the detector with
/// non-uniformity, and the same detector after dark-frame correction.
struct Systems {
    clean: Tsvd,
    nonuniform: Tsvd,
    dark_corrected: Tsvd,
}

/// The pattern after dark-frame correction: the offsets, measured with the
/// shutter closed, are subtracted from every frame (here exactly: the
/// simulation is noise-free); the gains stay.
fn dark_corrected(pattern: &FixedPattern) -> FixedPattern {
    FixedPattern {
        gain: pattern.gain.clone(),
        offset: pattern
            .offset
            .iter()
            .map(|o| Array2::zeros(o.dim()))
            .collect(),
    }
}

/// The reconstructions: (truth, clean system, plain TSVD, reduced model,
/// dark-frame corrected), and the number of terms kept on the non-uniform
/// system.
struct Reconstructions {
    maps: [Array2<f64>; 5],
    terms: usize,
}

fn reconstruct(sys: &Systems, pattern: &FixedPattern) -> FigureResult<Reconstructions> {
    let m = model().map_err(core(ID))?;
    let truth = test_scene();
    let y0 = measure(&m, None, &truth).map_err(core(ID))?;
    let y1 = measure(&m, Some(pattern), &truth).map_err(core(ID))?;
    let y2 = measure(&m, Some(&dark_corrected(pattern)), &truth).map_err(core(ID))?;
    let rule = Truncation::RelativeThreshold(TAU);
    let c = sys.clean.solve_with(&y0, rule, 0).map_err(core(ID))?;
    let k = sys.nonuniform.choose_k(&y1, rule).map_err(core(ID))?;
    let plain = sys.nonuniform.solve(&y1, k).map_err(core(ID))?;
    let reduced = sys
        .nonuniform
        .solve_reduced(&y1, k, DROP.min(k - 1))
        .map_err(core(ID))?;
    let dark = sys
        .dark_corrected
        .solve_with(&y2, rule, 0)
        .map_err(core(ID))?;
    Ok(Reconstructions {
        maps: [
            truth,
            as_map(&c.x),
            as_map(&plain.x),
            as_map(&reduced.x),
            as_map(&dark.x),
        ],
        terms: k,
    })
}

fn spectra_panel(clean: &Tsvd, nonuniform: &Tsvd) -> Panel {
    let series = |t: &Tsvd, label: &str, dashed: bool| {
        let s = t.singular_values();
        let i: Vec<f64> = (1..=s.len()).map(|k| k as f64).collect();
        Series {
            label: label.into(),
            x: thin(&i, 5),
            y: thin(s, 5),
            dashed,
            points: false,
        }
    };
    Panel::Lines(LinePanel {
        stem: "fig_10_33a".into(),
        title: "(a) singular values of H (2025 × 2500)".into(),
        x: Axis::new("index i", ""),
        y: Axis::new("σ_i", "reading per unit point source"),
        log_y: true,
        colouring: Colouring::Palette,
        series: vec![
            series(nonuniform, "with non-uniformity", false),
            series(clean, "uniform detector", false),
        ],
    })
}

fn vectors_panel(stem: &str, title: &str, t: &Tsvd) -> Panel {
    let maps = (0..VECTORS)
        .map(|i| {
            let m = vector_map(t, i);
            let hf = high_frequency_fraction(&m);
            object_map(format!("v{} (HF {:.1e})", i + 1, hf), m)
        })
        .collect();
    Panel::Maps(MapPanel {
        stem: stem.into(),
        title: title.into(),
        x: Axis::new("x", "object pixels"),
        y: Axis::new("y", "object pixels"),
        colour: Axis::new("v_i / max |v_i|", ""),
        scale: MapScale::Linear { lo: -1.0, hi: 1.0 },
        maps,
    })
}

/// Computes the figure.
///
/// # Errors
/// The core's error (none is expected for these parameters).
pub fn figure() -> FigureResult<Figure> {
    let m = model().map_err(core(ID))?;
    let pattern =
        FixedPattern::random(9, (15, 15), GAIN_STD, 0.0, OFFSET_STD, SEED).map_err(core(ID))?;
    let svd = |p: Option<&FixedPattern>| -> FigureResult<Tsvd> {
        Tsvd::new(&characterised(&m, p).map_err(core(ID))?).map_err(core(ID))
    };
    let sys = Systems {
        clean: svd(None)?,
        nonuniform: svd(Some(&pattern))?,
        dark_corrected: svd(Some(&dark_corrected(&pattern)))?,
    };
    let (s1c, s1n) = (
        sys.clean.singular_values()[0],
        sys.nonuniform.singular_values()[0],
    );
    // the fraction of the offset pattern left outside u₁, ‖A·w‖²/σ₁² (see crate::compi)
    let outside = (s1c / s1n).powi(2);
    let hf = |t: &Tsvd, i: usize| high_frequency_fraction(&vector_map(t, i));
    let (hf0, hf1) = (hf(&sys.clean, 0), hf(&sys.nonuniform, 0));
    let rec = reconstruct(&sys, &pattern)?;
    let [truth, rec_clean, rec_plain, rec_reduced, rec_dark] = &rec.maps;
    let b = |r: &Array2<f64>| banding(r, truth);
    let (b_clean, b_plain, b_reduced, b_dark) =
        (b(rec_clean), b(rec_plain), b(rec_reduced), b(rec_dark));
    let checks = vec![
        Check::at_least("σ₁ with / without non-uniformity", s1n / s1c, 1.2),
        Check::at_least(
            "HF energy fraction of v₁, with / without non-uniformity",
            hf1 / hf0,
            10.0,
        ),
        // the text's claim; false in this simulation (module docs)
        Check::at_most(NOT_REPRODUCED, b_reduced / b_plain, 0.5),
        Check::within(
            "dark-frame corrected: banding / uniform system's banding",
            b_dark / b_clean,
            1.0,
            0.1,
        ),
    ];
    let mut quantities = vec![
        Quantity::new("sigma1_uniform", s1c, ""),
        Quantity::new("sigma1_nonuniform", s1n, ""),
        Quantity::new("sigma2_nonuniform", sys.nonuniform.singular_values()[1], ""),
        Quantity::new(
            "sigma1_dark_corrected",
            sys.dark_corrected.singular_values()[0],
            "",
        ),
    ];
    for i in 0..VECTORS {
        for (t, which) in [(&sys.clean, "uniform"), (&sys.nonuniform, "nonuniform")] {
            let name = format!("hf_fraction_v{}_{which}", i + 1);
            quantities.push(Quantity::new(name, hf(t, i), ""));
        }
    }
    quantities.extend([
        Quantity::new("reconstruction_terms_nonuniform", rec.terms as f64, ""),
        Quantity::new("banding_uniform_system", b_clean, ""),
        Quantity::new("banding_nonuniform_plain_tsvd", b_plain, ""),
        Quantity::new("banding_nonuniform_reduced_model", b_reduced, ""),
        Quantity::new("banding_dark_frame_corrected", b_dark, ""),
        Quantity::new("offset_fraction_outside_u1", outside, ""),
    ]);
    let bands = Banding {
        clean: b_clean,
        plain: b_plain,
        reduced: b_reduced,
        dark: b_dark,
    };
    Ok(Figure {
        id: ID.into(),
        title: TITLE.into(),
        caption: caption(s1n / s1c, hf0, hf1, rec.terms, &bands, outside),
        parameters: parameters(),
        quantities,
        checks,
        panels: panels(&sys.clean, &sys.nonuniform, &rec.maps),
    })
}

/// The banding measure of the four reconstructions.
struct Banding {
    clean: f64,
    plain: f64,
    reduced: f64,
    dark: f64,
}

fn caption(s_ratio: f64, hf0: f64, hf1: f64, terms: usize, b: &Banding, outside: f64) -> String {
    let verdict = if b.reduced < 0.5 * b.plain {
        "Dropping the leading term removes most of the banding, as the text describes.".to_string()
    } else {
        format!("In this simulation the reduced model does not remove the banding ({:.3} against {:.3}), and the text's claim that it does is not reproduced here (the check marked as failing). The calibration's offset term has the uniform object as its object-space vector, so the first singular vector mixes the offset pattern with the image of a uniform scene, and a fraction (‖H₀·1‖²/σ₁², {outside:.2} here) of the pixel-scale offset pattern stays outside it. The capture's mismatch o·(1 − Σx) keeps that fraction when a few leading terms are dropped, and the small singular values turn it into the same banding with and without the reduced model.", b.reduced, b.plain)
    };
    format!(
        "A simulated COMP-I characterisation: a 3×3 array of sub-imagers, each sampling a 50×50-pixel object with 15×15 detector pixels three object pixels wide at its own third-pixel offset (Gaussian blur σ = 0.5 object pixel), is scanned with a unit point source, one column of H per object pixel (2025 × 2500). With fixed-pattern non-uniformity (pixel gains 1 + {GAIN_STD}·N(0,1), pixel offsets {OFFSET_STD:e}·N(0,1) of a uniform unit scene's reading, seed {SEED}) every calibration frame carries the offset pattern, so H gains a rank-one term o·1ᵀ: (a) σ₁ rises {s_ratio:.2}× and (b)–(c) the leading object-space singular vector picks up pixel-scale structure, its energy above half the object Nyquist frequency rising from {hf0:.1e} to {hf1:.1e} ({:.0}×). (d) Reconstructions of a test scene by TSVD (σ ≥ {TAU}·σ₁, {terms} terms): the high-frequency error, relative to the scene's energy, is {:.4} on the uniform system, {:.3} with non-uniformity (plain TSVD), {:.3} with the reduced model dropping the first {DROP} term{} and {:.4} when the offsets, measured with a dark frame, are subtracted from every calibration frame and from the capture. {verdict} The dark frame removes the banding: the gains alone are a consistent part of the measured H. Reconstructed: the whole system (sizes from the issue, blur, the non-uniformity's sizes and seed, the scene and the truncation), since the book's figure is of a measured camera.",
        hf1 / hf0,
        b.clean,
        b.plain,
        b.reduced,
        if DROP == 1 { "" } else { "s" },
        b.dark,
    )
}

/// The four panels: spectra, the two sets of vectors, the reconstructions.
fn panels(clean: &Tsvd, nonuniform: &Tsvd, recon: &[Array2<f64>; 5]) -> Vec<Panel> {
    let recon_labels = [
        "scene",
        "uniform system",
        "non-uniform, TSVD",
        "non-uniform, reduced",
        "dark-frame corrected",
    ];
    let recon_maps = recon
        .iter()
        .zip(recon_labels)
        .map(|(v, l)| object_map(l.into(), v.clone()))
        .collect();
    vec![
        spectra_panel(clean, nonuniform),
        vectors_panel(
            "fig_10_33b",
            "(b) leading singular vectors, uniform detector",
            clean,
        ),
        vectors_panel(
            "fig_10_33c",
            "(c) leading singular vectors, with non-uniformity",
            nonuniform,
        ),
        Panel::Maps(MapPanel {
            stem: "fig_10_33d".into(),
            title: "(d) reconstructions".into(),
            x: Axis::new("x", "object pixels"),
            y: Axis::new("y", "object pixels"),
            colour: Axis::new("object value", ""),
            scale: MapScale::Linear { lo: 0.0, hi: 1.2 },
            maps: recon_maps,
        }),
    ]
}

/// The parameters (all but the sizes reconstructed: the book's figure is of
/// a measured camera).
fn parameters() -> Vec<Parameter> {
    vec![
        Parameter::given(
            "measurements",
            2025.0,
            "",
            "9 sub-apertures × 15×15 detector pixels",
        ),
        Parameter::given("object_pixels", 2500.0, "", "50×50 object pixels"),
        Parameter::chosen(
            "blur_sigma_px",
            crate::compi::BLUR_SIGMA_PX,
            "object px",
            "optics blur of each sub-imager",
        ),
        Parameter::chosen(
            "gain_std",
            GAIN_STD,
            "",
            "pixel gain non-uniformity (1 + gain_std·N(0,1))",
        ),
        Parameter::chosen(
            "offset_std",
            OFFSET_STD,
            "uniform-scene reading",
            "pixel offset non-uniformity, in every calibration frame and once in the capture",
        ),
        Parameter::chosen(
            "seed",
            SEED as f64,
            "",
            "seed of the non-uniformity pattern",
        ),
        Parameter::chosen("tsvd_tau", TAU, "", "reconstructions keep σ_i ≥ τ·σ₁"),
        Parameter::chosen(
            "reduced_model_drop",
            DROP as f64,
            "",
            "leading terms dropped by the reduced model",
        ),
    ]
}
