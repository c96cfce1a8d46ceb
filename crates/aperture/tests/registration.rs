//! Registration (centre of mass, Brady §10.4; phase correlation refined by an
//! upsampled matrix DFT, Guizar-Sicairos et al., Opt. Lett. 33, 156 (2008)):
//! sign convention, exactness on integer and grid-aligned shifts, accuracy on
//! textured natural-image crops at 40 dB, and the reporting of gross failures.
//!
//! Run: `cargo test --release -p aperture --test registration -- --nocapture`
//! (the accuracy tests print the measured 95th percentiles).

use aperture::superres::registration::{
    centre_of_mass, centroid_px, fourier_shift, phase_correlation, register_all, Background, Issue,
    Method, PhaseCorrelation, PhaseCorrelator, Registration,
};
use ndarray::{s, Array2};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

/// A test image as luminance in [0, 1]: RGB through `image`'s `to_luma8`,
/// which applies the ITU-R BT.709 weights `0.2126 R + 0.7152 G + 0.0722 B`
/// (Recommendation ITU-R BT.709-6, item 3.2; the weights of
/// `aperture_io::images::REC709_WEIGHTS`), not Rec. 601's
/// `0.299, 0.587, 0.114`; `luminance_is_rec709` pins this.
fn load(name: &str) -> Array2<f64> {
    let path = format!(
        "{}/../../data/images/{name}.png",
        env!("CARGO_MANIFEST_DIR")
    );
    luma(image::open(&path).unwrap_or_else(|e| panic!("{path}: {e}")))
}

fn luma(img: image::DynamicImage) -> Array2<f64> {
    let img = img.to_luma8();
    let (w, h) = img.dimensions();
    Array2::from_shape_fn((h as usize, w as usize), |(i, j)| {
        img.get_pixel(j as u32, i as u32)[0] as f64 / 255.0
    })
}

#[test]
fn luminance_is_rec709() {
    // One pixel per triple; BT.709-6 item 3.2 weights, to the 8-bit step.
    let triples: [[u8; 3]; 6] = [
        [255, 0, 0],
        [0, 255, 0],
        [0, 0, 255],
        [51, 102, 204],
        [200, 30, 90],
        [128, 128, 128],
    ];
    let rgb = image::RgbImage::from_fn(triples.len() as u32, 1, |x, _| {
        image::Rgb(triples[x as usize])
    });
    let y = luma(image::DynamicImage::ImageRgb8(rgb));
    let weighted = |w: [f64; 3], [r, g, b]: [u8; 3]| {
        (w[0] * f64::from(r) + w[1] * f64::from(g) + w[2] * f64::from(b)) / 255.0
    };
    for (k, t) in triples.into_iter().enumerate() {
        let want = weighted([0.2126, 0.7152, 0.0722], t);
        assert!(
            (y[[0, k]] - want).abs() <= 1.0 / 255.0,
            "{t:?}: {} vs {want}",
            y[[0, k]]
        );
    }
    // Rec. 601 would give pure red 76/255 and pure green 150/255: far outside.
    let rec601 = weighted([0.299, 0.587, 0.114], triples[0]);
    assert!((y[[0, 0]] - rec601).abs() > 20.0 / 255.0);
}

fn crop(img: &Array2<f64>, r0: usize, c0: usize, n: usize) -> Array2<f64> {
    img.slice(s![r0..r0 + n, c0..c0 + n]).to_owned()
}

fn std_dev(a: &Array2<f64>) -> f64 {
    let m = a.mean().unwrap();
    (a.iter().map(|v| (v - m).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

/// Adds Gaussian noise at 40 dB SNR: σ = 0.01·std of the clean frame.
fn add_noise(a: &Array2<f64>, rng: &mut StdRng) -> Array2<f64> {
    let normal = Normal::new(0.0, 0.01 * std_dev(a)).unwrap();
    a.mapv(|v| v + normal.sample(rng))
}

/// Circular roll: `out[i][j] = a[i − dy][j − dx]` (content moved by +(dx, dy)).
fn roll(a: &Array2<f64>, dx: isize, dy: isize) -> Array2<f64> {
    let (r, c) = a.dim();
    Array2::from_shape_fn((r, c), |(i, j)| {
        let si = (i as isize - dy).rem_euclid(r as isize) as usize;
        let sj = (j as isize - dx).rem_euclid(c as isize) as usize;
        a[[si, sj]]
    })
}

/// Box-integrates `factor × factor` blocks (mean) and decimates.
fn box_decimate(a: &Array2<f64>, factor: usize) -> Array2<f64> {
    let (r, c) = a.dim();
    Array2::from_shape_fn((r / factor, c / factor), |(i, j)| {
        a.slice(s![
            i * factor..(i + 1) * factor,
            j * factor..(j + 1) * factor
        ])
        .mean()
        .unwrap()
    })
}

fn percentile(mut v: Vec<f64>, p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    let k = ((p / 100.0) * (v.len() - 1) as f64).round() as usize;
    v[k]
}

fn radial_error(r: &Registration, sx: f64, sy: f64) -> f64 {
    (r.shift_x_px - sx).hypot(r.shift_y_px - sy)
}

fn gaussian_spot(n: usize, x0: f64, y0: f64, sigma: f64) -> Array2<f64> {
    Array2::from_shape_fn((n, n), |(i, j)| {
        (-((j as f64 - x0).powi(2) + (i as f64 - y0).powi(2)) / (2.0 * sigma * sigma)).exp()
    })
}

const NO_WINDOW: PhaseCorrelation = PhaseCorrelation {
    upsample: 100,
    hann_window: false,
    phase_normalise: true,
    band_limit: 1.0,
    min_peak_to_noise: 12.0,
    max_second_peak_ratio: 0.7,
};

// ------------------------------------------------------------ convention

#[test]
fn sign_convention_content_moved_by_plus_s() {
    // A spot at (x, y) = (20, 30) in the reference, at (23, 28) in the frame:
    // content moved by s = (+3, −2). Both methods must say so.
    let reference = gaussian_spot(64, 20.0, 30.0, 2.0);
    let moved = gaussian_spot(64, 23.0, 28.0, 2.0);
    let com = centre_of_mass(&reference, &moved, Background::None).unwrap();
    assert!((com.shift_x_px - 3.0).abs() < 1e-9, "{com:?}");
    assert!((com.shift_y_px + 2.0).abs() < 1e-9, "{com:?}");
    // Phase correlation on a textured scene: the frame is cut from the scene
    // 3 columns further left and 2 rows further down, so that
    // moved[i][j] = scene[r0 + 2 + i][c0 − 3 + j] = reference[i + 2][j − 3].
    let scene = load("camera");
    let (r0, c0) = (150usize, 200usize);
    let reference = crop(&scene, r0, c0, 128);
    let moved = crop(&scene, r0 + 2, c0 - 3, 128);
    // (New content enters at the edges, so the frames are not an exact shift
    // of each other: within 0.03 px, see
    // `integer_shifts_are_exact_for_rolls_and_within_0_03_px_for_cut_frames`.)
    let pc = phase_correlation(&reference, &moved, PhaseCorrelation::default()).unwrap();
    assert!((pc.shift_x_px - 3.0).abs() < 0.03, "{pc:?}");
    assert!((pc.shift_y_px + 2.0).abs() < 0.03, "{pc:?}");
    assert!(pc.reliable);
    // Without the window, on a circular roll, it is exact.
    let rolled = roll(&reference, 3, -2);
    let pc = phase_correlation(&reference, &rolled, NO_WINDOW).unwrap();
    assert!((pc.shift_x_px - 3.0).abs() < 1e-9, "{pc:?}");
    assert!((pc.shift_y_px + 2.0).abs() < 1e-9, "{pc:?}");
    let reference = gaussian_spot(64, 20.0, 30.0, 2.0);

    // fourier_shift follows the same convention: an integer shift is the roll
    // out[i][j] = in[i − s_y][j − s_x].
    let img = crop(&load("camera"), 100, 150, 64);
    let shifted = fourier_shift(&img, 3.0, -2.0).unwrap();
    let rolled = roll(&img, 3, -2);
    let err = (&shifted - &rolled)
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(err < 1e-12, "fourier_shift vs roll: {err}");
    // and the spot moved by fourier_shift lands where the analytic spot is
    let spot = fourier_shift(&reference, 3.0, -2.0).unwrap();
    let (x, y, _) = centroid_px(&spot, Background::None).unwrap();
    assert!(
        (x - 23.0).abs() < 1e-9 && (y - 28.0).abs() < 1e-9,
        "({x}, {y})"
    );
}

// ------------------------------------------------------------ exactness

#[test]
fn integer_shifts_are_exact_for_rolls_and_within_0_03_px_for_cut_frames() {
    // A circular roll without the window is an exact shift: found to 1e-9,
    // full band and band-limited, with a peak of exactly 1.
    let img = crop(&load("camera"), 128, 64, 128);
    for band_limit in [1.0, 0.6] {
        let corr = PhaseCorrelator::new(
            &img,
            PhaseCorrelation {
                band_limit,
                ..NO_WINDOW
            },
        )
        .unwrap();
        for (dx, dy) in [
            (0, 0),
            (1, 0),
            (0, -1),
            (5, -7),
            (-13, 9),
            (40, 31),
            (-63, 2),
        ] {
            let r = corr.register(&roll(&img, dx, dy)).unwrap();
            assert!(
                (r.shift_x_px - dx as f64).abs() < 1e-9 && (r.shift_y_px - dy as f64).abs() < 1e-9,
                "({dx}, {dy}) -> {r:?}"
            );
            assert!(r.reliable && (r.peak - 1.0).abs() < 1e-9, "{r:?}");
        }
    }
    // With the Hann window (default settings), on frames cut from the scene
    // at shifted places, the frames are no longer exact shifts of each other:
    // up to 9 px of new content enters at two edges while the window stays
    // put. The integer part is exact and the fraction within 0.03 px.
    let scene = load("camera");
    let reference = crop(&scene, 192, 192, 128);
    let corr = PhaseCorrelator::new(&reference, PhaseCorrelation::default()).unwrap();
    for (dx, dy) in [(1isize, 0isize), (0, 1), (3, -2), (-6, 5), (9, 9)] {
        let moved = crop(&scene, (192 - dy) as usize, (192 - dx) as usize, 128);
        let r = corr.register(&moved).unwrap();
        let e = radial_error(&r, dx as f64, dy as f64);
        eprintln!("hann, cut at integer shift ({dx}, {dy}): error {e:.4} px");
        assert!(e <= 0.03, "({dx}, {dy}) -> {r:?}");
        assert_eq!(
            (r.shift_x_px.round(), r.shift_y_px.round()),
            (dx as f64, dy as f64)
        );
        assert!(r.reliable);
    }
}

#[test]
fn grid_aligned_subpixel_shifts_are_exact_without_noise() {
    // A circular Fourier shift by a multiple of 1/upsample is found exactly.
    let img = crop(&load("brick"), 64, 64, 128);
    let corr = PhaseCorrelator::new(&img, NO_WINDOW).unwrap();
    for (sx, sy) in [(0.37, -1.63), (2.5, 0.25), (-0.01, 0.99), (10.73, -20.08)] {
        let r = corr
            .register(&fourier_shift(&img, sx, sy).unwrap())
            .unwrap();
        assert!(
            (r.shift_x_px - sx).abs() < 1e-9 && (r.shift_y_px - sy).abs() < 1e-9,
            "({sx}, {sy}) -> {r:?}"
        );
    }
    // Off the grid the answer is the nearest grid point: within half a step.
    let corr = PhaseCorrelator::new(
        &img,
        PhaseCorrelation {
            upsample: 20,
            ..NO_WINDOW
        },
    )
    .unwrap();
    for (sx, sy) in [(0.512, -0.137), (1.0312, 3.3333)] {
        let r = corr
            .register(&fourier_shift(&img, sx, sy).unwrap())
            .unwrap();
        assert!(
            (r.shift_x_px - sx).abs() <= 0.025 + 1e-9 && (r.shift_y_px - sy).abs() <= 0.025 + 1e-9,
            "({sx}, {sy}) -> {r:?}"
        );
        let on_grid = |v: f64| ((v * 20.0).round() - v * 20.0).abs() < 1e-9;
        assert!(on_grid(r.shift_x_px) && on_grid(r.shift_y_px), "{r:?}");
    }
}

// ------------------------------------------------------------ accuracy at 40 dB

/// Textured 128² crops (row, column of the top-left corner) of each image.
const CROPS: [(&str, [(usize, usize); 4]); 2] = [
    ("camera", [(128, 64), (64, 192), (256, 256), (320, 96)]),
    ("brick", [(0, 0), (128, 320), (256, 128), (384, 384)]),
];

/// Radial errors of phase correlation with `opts` on the 64 Fourier-shifted
/// frames: 8 textured crops, 8 uniform random shifts in [−3, 3)² each, the
/// whole scene shifted (it wraps far from the crop) and then cut, 40 dB
/// noise on every frame including the reference.
fn fourier_shift_errors(opts: PhaseCorrelation) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(42_008);
    let mut errors = Vec::new();
    for (name, crops) in CROPS {
        let scene = load(name);
        for (r0, c0) in crops {
            let reference = add_noise(&crop(&scene, r0, c0, 128), &mut rng);
            let corr = PhaseCorrelator::new(&reference, opts).unwrap();
            let mut truths = Vec::new();
            let mut frames = Vec::new();
            for _ in 0..8 {
                let (sx, sy) = (rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
                let moved = crop(&fourier_shift(&scene, sx, sy).unwrap(), r0, c0, 128);
                frames.push(add_noise(&moved, &mut rng));
                truths.push((sx, sy));
            }
            let regs = corr.register_all(&frames).unwrap();
            let min_pnr = regs
                .iter()
                .map(|r| r.peak_to_noise)
                .fold(f64::INFINITY, f64::min);
            eprintln!("  {name} crop ({r0}, {c0}): min peak-to-noise {min_pnr:.1}");
            for (r, (sx, sy)) in regs.iter().zip(truths) {
                assert!(r.reliable, "{name} ({r0}, {c0}) ({sx}, {sy}): {r:?}");
                errors.push(radial_error(r, sx, sy));
            }
        }
    }
    errors
}

/// Radial errors on 72 box-decimated frames, the physical way: each 512²
/// image is the 4× fine scene, moved by integer fine pixels (a quarter
/// low-res pixel each), box-integrated over 4×4 and decimated to 128²; every
/// quarter-pixel phase in [0, 1)² and 8 random shifts up to ±3 px, per image,
/// 40 dB noise. The circular roll's seam lies under the window's zero edge.
fn box_decimated_errors(opts: PhaseCorrelation) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(104);
    let mut errors = Vec::new();
    for name in ["camera", "brick", "astronaut"] {
        let fine = load(name);
        let reference = add_noise(&box_decimate(&fine, 4), &mut rng);
        let corr = PhaseCorrelator::new(&reference, opts).unwrap();
        let mut truths = Vec::new();
        let mut frames = Vec::new();
        let mut shifts: Vec<(isize, isize)> = (0..16)
            .map(|k| ((k % 4) as isize, (k / 4) as isize))
            .collect();
        for _ in 0..8 {
            shifts.push((
                rng.random_range(-12i64..=12) as isize,
                rng.random_range(-12i64..=12) as isize,
            ));
        }
        for (dx, dy) in shifts {
            let moved = box_decimate(&roll(&fine, dx, dy), 4);
            frames.push(add_noise(&moved, &mut rng));
            truths.push((dx as f64 / 4.0, dy as f64 / 4.0));
        }
        let regs = corr.register_all(&frames).unwrap();
        let min_pnr = regs
            .iter()
            .map(|r| r.peak_to_noise)
            .fold(f64::INFINITY, f64::min);
        eprintln!("  {name} decimated: min peak-to-noise {min_pnr:.1}");
        for (r, (sx, sy)) in regs.iter().zip(truths) {
            assert!(r.reliable, "{name} ({sx}, {sy}): {r:?}");
            errors.push(radial_error(r, sx, sy));
        }
    }
    errors
}

fn summary(label: &str, errors: &[f64]) -> f64 {
    let p95 = percentile(errors.to_vec(), 95.0);
    let max = errors.iter().cloned().fold(0.0, f64::max);
    eprintln!(
        "{label}: {} frames, p95 radial error {p95:.4} px (max {max:.4})",
        errors.len()
    );
    p95
}

const FULL_BAND: PhaseCorrelation = PhaseCorrelation {
    upsample: 100,
    hann_window: true,
    phase_normalise: true,
    band_limit: 1.0,
    min_peak_to_noise: 12.0,
    max_second_peak_ratio: 0.7,
};

#[test]
fn fourier_shifted_crops_at_40db_p95_within_005_px() {
    let p95 = summary(
        "Fourier-shifted 128² crops, 40 dB, Hann + phase normalisation, band 0.6 (default)",
        &fourier_shift_errors(PhaseCorrelation::default()),
    );
    assert!(p95 <= 0.05, "p95 = {p95}");
    // Regression guard (the frames and noise are seeded, so the value is
    // reproducible): measured p95 0.0153 px (max 0.0212), the figure the
    // band_limit documentation quotes; 0.022 leaves room for a change of
    // rounding, not for a lost sub-pixel refinement.
    assert!(p95 <= 0.022, "p95 = {p95} regressed from 0.0153");
    // alias-free frames: the full band is as good or better
    let full = summary(
        "Fourier-shifted 128² crops, 40 dB, Hann + phase normalisation, full band",
        &fourier_shift_errors(FULL_BAND),
    );
    assert!(full <= 0.05, "p95 = {full}");
    // Regression guard: measured 0.0114 px (max 0.0137).
    assert!(full <= 0.022, "p95 = {full} regressed from 0.0114");
}

#[test]
fn box_decimated_shifts_at_40db_p95_within_005_px() {
    let p95 = summary(
        "box-decimated (4×4) 128² frames, 40 dB, Hann + phase normalisation, band 0.6 (default)",
        &box_decimated_errors(PhaseCorrelation::default()),
    );
    assert!(p95 <= 0.05, "p95 = {p95}");
    // Regression guard (seeded frames and noise): measured p95 0.0141 px
    // (max 0.0200), as the band_limit documentation quotes.
    assert!(p95 <= 0.022, "p95 = {p95} regressed from 0.0141");
    // the reason for the default band limit: on aliased frames the full band
    // is pulled towards whole pixels
    let full = summary(
        "box-decimated (4×4) 128² frames, 40 dB, Hann + phase normalisation, full band",
        &box_decimated_errors(FULL_BAND),
    );
    assert!(full > 2.0 * p95, "full band {full} vs band-limited {p95}");
}

// ------------------------------------------------------------ failures reported

#[test]
fn flat_crops_are_reported_not_hidden() {
    let textured = crop(&load("camera"), 128, 64, 128);
    let flat = Array2::from_elem((128, 128), 0.42);
    // a flat frame: reported featureless, shift 0, never "reliable"
    let corr = PhaseCorrelator::new(&textured, PhaseCorrelation::default()).unwrap();
    let r = corr.register(&flat).unwrap();
    assert!(!r.reliable && r.issue == Some(Issue::Featureless), "{r:?}");
    assert_eq!((r.shift_x_px, r.shift_y_px), (0.0, 0.0));
    let r = centre_of_mass(&textured, &flat, Background::None).unwrap();
    assert!(!r.reliable && r.issue == Some(Issue::Featureless), "{r:?}");
    // a flat reference: an error that says why
    let e = PhaseCorrelator::new(&flat, PhaseCorrelation::default())
        .err()
        .unwrap();
    assert!(e.to_string().contains("reference"), "{e}");
    assert!(e.to_string().contains("no feature"), "{e}");
    assert!(centre_of_mass(&flat, &textured, Background::None).is_err());

    // flat crops with independent sensor noise: the peak is a chance maximum
    // of the noise and must be reported as such, for every seed tried
    let mut rng = StdRng::seed_from_u64(7);
    let noise = Normal::new(0.0, 0.004).unwrap();
    let noisy_flat = |rng: &mut StdRng| flat.mapv(|v| v + noise.sample(rng));
    let mut pnrs = Vec::new();
    for _ in 0..10 {
        let a = noisy_flat(&mut rng);
        let b = noisy_flat(&mut rng);
        let r = phase_correlation(&a, &b, PhaseCorrelation::default()).unwrap();
        assert!(!r.reliable && r.issue == Some(Issue::LowPeak), "{r:?}");
        pnrs.push(r.peak_to_noise);
    }
    eprintln!(
        "noisy flat crops: peak-to-noise {:.2}..{:.2} (threshold 12)",
        pnrs.iter().cloned().fold(f64::INFINITY, f64::min),
        pnrs.iter().cloned().fold(0.0, f64::max)
    );
    // ... while the textured crop at the same noise level is reliable
    let a = textured.mapv(|v| v + noise.sample(&mut rng));
    let b = fourier_shift(&textured, 0.3, 0.6)
        .unwrap()
        .mapv(|v| v + noise.sample(&mut rng));
    let r = phase_correlation(&a, &b, PhaseCorrelation::default()).unwrap();
    assert!(r.reliable && r.peak_to_noise > 12.0, "{r:?}");
}

#[test]
fn periodic_texture_is_flagged_ambiguous() {
    // A texture that repeats along x with period p (copies of a 128×p noise
    // tile side by side): shifts s and s + p px are indistinguishable.
    let mut rng = StdRng::seed_from_u64(3);
    let noise = Normal::new(0.0, 1.0).unwrap();
    let mut periodic = |p: usize| {
        let tile = Array2::from_shape_fn((128, p), |_| noise.sample(&mut rng));
        Array2::from_shape_fn((128, 128), |(i, j)| tile[[i, j % p]])
    };
    // period 64, no window: two exactly equal peaks
    let texture = periodic(64);
    let r = phase_correlation(&texture, &roll(&texture, 3, 1), NO_WINDOW).unwrap();
    assert!(!r.reliable && r.issue == Some(Issue::Ambiguous), "{r:?}");
    assert!(
        r.peak_to_noise > 12.0 && r.second_peak_ratio > 0.99,
        "{r:?}"
    );
    // period 16, default settings: the window weights the copies unequally
    // but the neighbouring peaks remain nearly as high
    let texture = periodic(16);
    let r =
        phase_correlation(&texture, &roll(&texture, 3, 1), PhaseCorrelation::default()).unwrap();
    eprintln!("period 16 with the window: {r:?}");
    assert!(!r.reliable && r.issue == Some(Issue::Ambiguous), "{r:?}");
}

// ------------------------------------------------------------ batch and bad input

#[test]
fn register_all_matches_single_calls_and_names_bad_frames() {
    let scene = load("brick");
    let reference = crop(&scene, 100, 100, 96);
    let frames: Vec<Array2<f64>> = (0..6)
        .map(|k| {
            crop(
                &fourier_shift(&scene, 0.3 * k as f64, -0.7 * k as f64).unwrap(),
                100,
                100,
                96,
            )
        })
        .collect();
    let opts = PhaseCorrelation::default();
    let batch = register_all(&reference, &frames, Method::PhaseCorrelation(opts)).unwrap();
    let corr = PhaseCorrelator::new(&reference, opts).unwrap();
    for (f, b) in frames.iter().zip(&batch) {
        assert_eq!(corr.register(f).unwrap(), *b);
    }
    // centre of mass through the same entry point
    let com = register_all(&reference, &frames, Method::CentreOfMass(Background::None)).unwrap();
    assert_eq!(com.len(), frames.len());
    for (f, c) in frames.iter().zip(&com) {
        assert_eq!(*c, centre_of_mass(&reference, f, Background::None).unwrap());
    }

    // a frame of another size, or with a NaN, is an error naming it
    let mut bad = frames.clone();
    bad[3] = Array2::zeros((96, 95));
    let e = register_all(&reference, &bad, Method::default()).unwrap_err();
    assert!(
        e.to_string().contains("frames[3]") && e.to_string().contains("(96, 96)"),
        "{e}"
    );
    let mut bad = frames.clone();
    bad[4][[5, 5]] = f64::NAN;
    let e = register_all(&reference, &bad, Method::default()).unwrap_err();
    assert!(e.to_string().contains("frames[4]"), "{e}");
    let e = register_all(&reference, &bad, Method::CentreOfMass(Background::None)).unwrap_err();
    assert!(e.to_string().contains("moved"), "{e}");
    // bad settings and tiny frames
    let e = PhaseCorrelator::new(
        &reference,
        PhaseCorrelation {
            upsample: 0,
            ..opts
        },
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("upsample"), "{e}");
    let e = PhaseCorrelator::new(&Array2::from_elem((4, 64), 1.0), opts)
        .err()
        .unwrap();
    assert!(e.to_string().contains("8×8"), "{e}");
}

// ------------------------------------------------------------ centre of mass

#[test]
fn centre_of_mass_is_exact_for_a_contained_spot_and_removes_background() {
    // The centroid of a sampled Gaussian (σ = 2.5 px) well inside the frame
    // equals its centre to ~exp(−2π²σ²) (Poisson summation): exact here.
    let reference = gaussian_spot(64, 30.2, 25.7, 2.5);
    for (sx, sy) in [(0.35, -0.8), (3.75, 4.1), (-7.3, 0.05)] {
        let moved = gaussian_spot(64, 30.2 + sx, 25.7 + sy, 2.5);
        let r = centre_of_mass(&reference, &moved, Background::None).unwrap();
        assert!(
            (r.shift_x_px - sx).abs() < 1e-9 && (r.shift_y_px - sy).abs() < 1e-9,
            "{r:?}"
        );
        assert!(r.reliable && (r.peak - 1.0).abs() < 1e-9);
        // a uniform background pulls both centroids towards the frame centre
        // (31.5, 31.5) and shrinks the measured shift; subtracting it restores it
        let bg = 0.05;
        let (rb, mb) = (reference.mapv(|v| v + bg), moved.mapv(|v| v + bg));
        let biased = centre_of_mass(&rb, &mb, Background::None).unwrap();
        assert!(
            (biased.shift_x_px - sx).abs() > 0.1 * sx.abs(),
            "{biased:?}"
        );
        let fixed = centre_of_mass(&rb, &mb, Background::Constant(bg)).unwrap();
        assert!((fixed.shift_x_px - sx).abs() < 1e-9 && (fixed.shift_y_px - sy).abs() < 1e-9);
        // the minimum (bg + a spot tail of < 1e-30) and median (bg: the spot
        // covers far less than half the frame) estimate it as well
        for b in [Background::Minimum, Background::Median] {
            let r = centre_of_mass(&rb, &mb, b).unwrap();
            assert!(
                (r.shift_x_px - sx).abs() < 1e-9 && (r.shift_y_px - sy).abs() < 1e-9,
                "{b:?}"
            );
        }
    }
    // a spot that leaves the field loses light: flagged, not trusted
    let gone = gaussian_spot(64, 63.0, 25.7, 2.5);
    let r = centre_of_mass(&reference, &gone, Background::None).unwrap();
    assert!(!r.reliable && r.issue == Some(Issue::MassMismatch), "{r:?}");
    // light kept: the spot centred on the last column keeps half its sum
    // plus half its centre column, 1/2 + 1/(2·√(2π)·σ) of √(2π)·σ
    let kept = 0.5 + 1.0 / (2.0 * (2.0 * std::f64::consts::PI).sqrt() * 2.5);
    assert!((r.peak - kept).abs() < 1e-6, "{r:?} vs {kept}");
    // no light above the background
    let e = centroid_px(&reference, Background::Constant(2.0)).unwrap_err();
    assert!(e.to_string().contains("no light"), "{e}");
}
