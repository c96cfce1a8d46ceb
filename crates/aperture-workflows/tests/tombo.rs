//! `tombo::simulate` against the core: without depth it is the core's
//! capture of the cropped scene with the same design and seed; a depth map
//! all at infinity (the sky, zero parallax under the `DepthMap` rule) gives
//! the same frames and the designed shifts, with the reference distance ∞;
//! the fixed-pattern draws are uncorrelated with the noise draws.

use aperture::imaging::depth::DepthMap;
use aperture_workflows::tombo::{
    design_for, simulate, DepthSpec, FixedPatternSpec, LensletGeometry, SimulateSpec,
};
use ndarray::Array2;

const DESIGN: &str = "[multiaperture]\napertures_per_axis = 4\nmagnification = 0.25\npixel_pitch_lambda_fnum = 1.5\nfill_factor = 1.0\nsnr_db = 40\n[camera]\nfocal_length_mm = 20\nf_number = 2.0\nwavelength_nm = 550\nlens_pitch_mm = 2.5\n";

fn scene(dim: (usize, usize)) -> Array2<f64> {
    Array2::from_shape_fn(dim, |(i, j)| {
        let (y, x) = (i as f64, j as f64);
        0.5 + 0.3 * (0.31 * x + 0.17 * y).sin() * (0.23 * y - 0.07 * x).cos()
    })
}

fn max_abs_diff(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    assert_eq!(a.dim(), b.dim());
    (a - b).fold(0.0f64, |m, v| m.max(v.abs()))
}

#[test]
fn without_depth_it_is_the_core_capture_of_the_cropped_scene() {
    let d = aperture_io::multiaperture::parse(DESIGN, "t").unwrap();
    // 66×70 is cropped to 64×68 at (1, 1)
    let s = scene((66, 70));
    let cap = simulate(&SimulateSpec {
        design: &d,
        scene: s.clone(),
        depth: None,
        fixed_pattern: None,
        seed: 7,
    })
    .unwrap();
    assert_eq!(cap.crop_offset, (1, 1));
    let (design, r) = design_for(&d, (16, 17), 7).unwrap();
    assert_eq!(r, 4);
    let cropped = aperture::imaging::centre_crop(&s, 64, 68).0;
    let core = aperture::superres::simulate(&design, &cropped).unwrap();
    assert_eq!(cap.frames.len(), 16);
    for (k, (a, b)) in cap.frames.iter().zip(&core.frames).enumerate() {
        assert!(max_abs_diff(a, b) <= 1e-12, "frame {k}");
    }
    assert_eq!(cap.shifts, core.shifts);
    let truth = aperture::superres::simulate::truth(&design, &cropped).unwrap();
    assert!(max_abs_diff(&cap.truth, &truth) <= 1e-12);
    assert!(cap.summary.depth.is_none() && cap.warnings.is_empty());
}

#[test]
fn an_all_sky_depth_map_gives_the_frames_without_depth() {
    let d = aperture_io::multiaperture::parse(DESIGN, "t").unwrap();
    let s = scene((64, 64));
    let run = |depth: Option<DepthSpec>| {
        simulate(&SimulateSpec {
            design: &d,
            scene: s.clone(),
            depth,
            fixed_pattern: Some(FixedPatternSpec {
                gain_std: 0.01,
                offset_std: 0.002,
            }),
            seed: 3,
        })
        .unwrap()
    };
    let plain = run(None);
    let sky = run(Some(DepthSpec {
        file: "sky.npy".into(),
        map: DepthMap::new("depth", Array2::from_elem((64, 64), f64::INFINITY)).unwrap(),
        geometry: LensletGeometry::of(&d, "t.toml").unwrap(),
    }));
    for (k, (a, b)) in sky.frames.iter().zip(&plain.frames).enumerate() {
        assert!(max_abs_diff(a, b) <= 1e-12, "frame {k}");
    }
    assert_eq!(sky.shifts, plain.shifts);
    let z = sky.summary.depth.as_ref().unwrap();
    assert!(z.reference_m.is_infinite() && z.far_m.is_infinite());
    assert_eq!(z.parallax_spread_px, 0.0);
    let v = serde_json::to_value(&sky.summary).unwrap();
    assert_eq!(v["depth"]["reference_m"], "inf");
}

#[test]
fn a_depth_pixel_outside_the_rule_is_named() {
    let mut z = Array2::from_elem((4, 4), 2.0);
    z[[1, 2]] = f64::NEG_INFINITY;
    let e = aperture_workflows::tombo::depth_map("--depth z.npy", z).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("row 1, column 2") && msg.contains("-inf"),
        "{msg}"
    );
    let sky = Array2::from_elem((4, 4), f64::INFINITY);
    assert!(aperture_workflows::tombo::depth_map("--depth z.npy", sky).is_ok());
}

/// Sample correlation of two equally long sequences.
fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

#[test]
fn the_fixed_pattern_is_drawn_apart_from_the_noise() {
    // both are N(0,1) draws frame after frame in row-major order: from one
    // stream the gain of every frame would copy its noise (correlation 1).
    // Independent draws have a sample correlation of std 1/√n, so
    // |r| < 4/√n fails with probability 6·10⁻⁵ for a fixed seed.
    let d = aperture_io::multiaperture::parse(DESIGN, "t").unwrap();
    let s = scene((64, 68));
    let seed = 7;
    let run = |fixed_pattern| {
        simulate(&SimulateSpec {
            design: &d,
            scene: s.clone(),
            depth: None,
            fixed_pattern,
            seed,
        })
        .unwrap()
    };
    let noisy = run(None);
    let pattern = run(Some(FixedPatternSpec {
        gain_std: 0.01,
        offset_std: 0.002,
    }))
    .fixed_pattern
    .expect("the pattern drawn");
    let (mut design, _) = design_for(&d, (16, 17), seed).unwrap();
    design.snr_db = None;
    let clean = aperture::superres::simulate(&design, &s).unwrap();
    let noise: Vec<f64> = noisy
        .frames
        .iter()
        .zip(&clean.frames)
        .flat_map(|(a, b)| (a - b).into_iter())
        .collect();
    let gain: Vec<f64> = pattern
        .gain
        .iter()
        .flat_map(|g| g.iter().copied())
        .collect();
    let offset: Vec<f64> = pattern
        .offset
        .iter()
        .flat_map(|o| o.iter().copied())
        .collect();
    let n = noise.len();
    assert_eq!((n, gain.len(), offset.len()), (16 * 16 * 17, n, n));
    // the noise is there: 40 dB below the clean frames' spread
    assert!(noise.iter().any(|v| *v != 0.0));
    let bound = 4.0 / (n as f64).sqrt();
    for (name, draws) in [("gain", &gain), ("offset", &offset)] {
        let r = correlation(&noise, draws);
        eprintln!("correlation(noise, {name}) = {r:.4} (bound {bound:.4})");
        assert!(r.abs() < bound, "{name}: r = {r}");
    }
}
