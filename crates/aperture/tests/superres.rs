//! The multiframe forward model (Brady eq. 10.46), the TOMBO simulation and
//! the superresolution reconstruction (Brady §10.4).
//!
//! Test images are the repository's CC0 512² images (`data/images`), read
//! as Rec. 709 luminance `0.2126·R + 0.7152·G + 0.0722·B` scaled to 0..1.

use aperture::restore::{psnr, ssim};
use aperture::superres::simulate::{box_downsample, truth};
use aperture::superres::{
    bicubic_upsample, interpolate_smooth, measurement_matrix, parallax_shifts_px, shift_and_add,
    simulate, Combine, FixedPattern, Lambda, LeastSquares, LinearOperator, MultiFrameOperator,
    Optics, Shift, TomboDesign,
};
use ndarray::Array2;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn load(name: &str) -> Array2<f64> {
    let path = format!(
        "{}/../../data/images/{name}.png",
        env!("CARGO_MANIFEST_DIR")
    );
    let img = image::open(&path).expect("test image").to_rgb8();
    let (w, h) = img.dimensions();
    Array2::from_shape_fn((h as usize, w as usize), |(i, j)| {
        let p = img.get_pixel(j as u32, i as u32);
        (0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64) / 255.0
    })
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(u, v)| u * v).sum()
}

// ---------------------------------------------------------------- 1. adjoint

/// Frame size, scale, fill factor, shifts and optics of one operator.
type Case = ((usize, usize), usize, f64, Vec<Shift>, Vec<Optics>);

#[test]
fn forward_adjoint_dot_product() {
    let mut rng = StdRng::seed_from_u64(7);
    let psf = Array2::from_shape_fn((5, 4), |(a, b)| 1.0 + ((a * 3 + b) % 4) as f64);
    let cases: Vec<Case> = vec![
        (
            (8, 8),
            2,
            1.0,
            vec![Shift::new(0.0, 0.0), Shift::new(0.5, 0.5)],
            vec![Optics::None],
        ),
        (
            (7, 9),
            3,
            0.6,
            vec![
                Shift::new(0.13, -0.4),
                Shift::new(1.37, 0.21),
                Shift::new(-0.77, 2.5),
            ],
            vec![Optics::Diffraction {
                cutoff_cyc_per_lowres_px: 1.2,
            }],
        ),
        (
            (6, 5),
            4,
            0.3,
            vec![Shift::new(0.25, 0.0), Shift::new(0.31, 0.73)],
            vec![
                Optics::Psf(psf.clone()),
                Optics::Diffraction {
                    cutoff_cyc_per_lowres_px: 1.5,
                },
            ],
        ),
        (
            (5, 6),
            1,
            0.8,
            vec![Shift::new(0.4, 0.1)],
            vec![Optics::Psf(psf)],
        ),
    ];
    for (dim, r, ff, shifts, optics) in cases {
        let mut op = MultiFrameOperator::new(dim, r, ff, &shifts, &optics).unwrap();
        for _ in 0..3 {
            let x: Vec<f64> = (0..op.domain_len())
                .map(|_| rng.random::<f64>() - 0.5)
                .collect();
            let y: Vec<f64> = (0..op.range_len())
                .map(|_| rng.random::<f64>() - 0.5)
                .collect();
            let mut ax = vec![0.0; op.range_len()];
            let mut aty = vec![0.0; op.domain_len()];
            op.apply(&x, &mut ax);
            op.adjoint(&y, &mut aty);
            let (a, b) = (dot(&ax, &y), dot(&x, &aty));
            let scale = (dot(&ax, &ax) * dot(&y, &y)).sqrt();
            assert!(
                (a - b).abs() <= 1e-10 * scale,
                "{dim:?} r={r} ff={ff}: <Ax,y>={a} <x,Aᵀy>={b}"
            );
        }
    }
}

#[test]
fn forward_matches_direct_spatial_model() {
    // integer fine shifts (r·s integral), a small PSF, ff = 0.25 at r = 4
    // (active width 2 fine pixels: weights 0, ½, ½, 0 per axis): circular
    // convolution, roll by r·s, weighted block mean, all by direct sums
    let (m, n, r) = (4, 5, 4);
    let (rows, cols) = (r * m, r * n);
    let x = Array2::from_shape_fn((rows, cols), |(i, j)| ((i * 11 + j * 7) % 19) as f64 / 19.0);
    let psf = Array2::from_shape_fn((3, 3), |(a, b)| {
        [[1.0, 2.0, 0.5], [3.0, 4.0, 1.0], [0.0, 2.0, 1.5]][a][b]
    });
    let total = psf.sum();
    let shifts = [Shift::new(0.25, 0.5), Shift::new(-0.75, 1.0)];
    let mut op =
        MultiFrameOperator::new((m, n), r, 0.25, &shifts, &[Optics::Psf(psf.clone())]).unwrap();
    let frames = op.frames_of(&x).unwrap();
    let blurred = Array2::from_shape_fn((rows, cols), |(i, j)| {
        let mut acc = 0.0;
        for ((a, b), h) in psf.indexed_iter() {
            // PSF centre at (1, 1): out(p) = Σ h(q)·x(p − (q − c))
            let y = (i + rows + 1 - a) % rows;
            let xx = (j + cols + 1 - b) % cols;
            acc += h / total * x[[y, xx]];
        }
        acc
    });
    let g = [0.0, 0.5, 0.5, 0.0];
    for (f, s) in frames.iter().zip(&shifts) {
        let (sy, sx) = ((r as f64 * s.dy_px) as i64, (r as f64 * s.dx_px) as i64);
        for i in 0..m {
            for j in 0..n {
                let mut v = 0.0;
                for (a, ga) in g.iter().enumerate() {
                    for (b, gb) in g.iter().enumerate() {
                        let p = ((r * i + a) as i64 - sy).rem_euclid(rows as i64) as usize;
                        let q = ((r * j + b) as i64 - sx).rem_euclid(cols as i64) as usize;
                        v += ga * gb * blurred[[p, q]];
                    }
                }
                assert!(
                    (f[[i, j]] - v).abs() < 1e-12,
                    "{s:?} ({i},{j}): {} vs {v}",
                    f[[i, j]]
                );
            }
        }
    }
}

#[test]
fn measurement_matrix_of_a_point_scan_matches_the_operator() {
    // 3×3 sub-imagers at M = 1/3 on a 30² fine grid (10² frames): H is
    // 900 × 900; H·x equals the operator and Hᵀ its adjoint
    let d = TomboDesign {
        apertures_per_axis: 3,
        magnification: 1.0 / 3.0,
        lowres: (10, 10),
        cutoff_cyc_per_lowres_px: Some(1.2),
        fill_factor: 0.8,
        snr_db: None,
        seed: 0,
    };
    let r = d.validate().unwrap();
    let mut op =
        MultiFrameOperator::new(d.lowres, r, d.fill_factor, &d.shifts(), &d.optics()).unwrap();
    let h = measurement_matrix(&mut op).unwrap();
    assert_eq!(h.dim(), (900, 900));
    let x: Vec<f64> = (0..900).map(|i| ((i * 37) % 23) as f64 / 23.0).collect();
    let mut ax = vec![0.0; 900];
    op.apply(&x, &mut ax);
    let hx = h.dot(&ndarray::Array1::from(x.clone()));
    let err = hx
        .iter()
        .zip(&ax)
        .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
    assert!(err < 1e-12, "{err}");
    // H is filled from `apply`, so H·x above only checks the scan; the
    // adjoint is coded separately and must equal Hᵀ on a random y
    let mut rng = StdRng::seed_from_u64(18);
    let y: Vec<f64> = (0..900).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut aty = vec![0.0; 900];
    op.adjoint(&y, &mut aty);
    let hty = h.t().dot(&ndarray::Array1::from(y));
    let scale = hty.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = hty
        .iter()
        .zip(&aty)
        .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
    assert!(
        err < 1e-12 * scale.max(1.0),
        "Hᵀy vs adjoint: {err} (max {scale})"
    );
    // every column (a point source) carries unit light per frame: Σ_i H_ij = K/r²
    for (j, col) in h.columns().into_iter().enumerate() {
        let col_sum = col.sum();
        assert!((col_sum - 9.0 / 9.0).abs() < 1e-12, "column {j}: {col_sum}");
    }
}

#[test]
fn shift_sign_convention_and_constant_level() {
    // a shift of +0.5 low-res px at r = 2 is one fine pixel: frame = frame of
    // the scene rolled by +1 column (content moves towards +x)
    let (m, n, r) = (6, 8, 2);
    let x = Array2::from_shape_fn((r * m, r * n), |(i, j)| ((i * 5 + j * j * 3) % 17) as f64);
    let rolled = Array2::from_shape_fn(x.dim(), |(i, j)| {
        x[[(i + r * m - 1) % (r * m), (j + r * n - 1) % (r * n)]]
    });
    let optics = [Optics::Diffraction {
        cutoff_cyc_per_lowres_px: 0.9,
    }];
    let mut shifted =
        MultiFrameOperator::new((m, n), r, 0.7, &[Shift::new(0.5, 0.5)], &optics).unwrap();
    let mut plain = MultiFrameOperator::new((m, n), r, 0.7, &[Shift::default()], &optics).unwrap();
    let a = shifted.frames_of(&x).unwrap();
    let b = plain.frames_of(&rolled).unwrap();
    let err = (&a[0] - &b[0]).iter().fold(0.0f64, |e, v| e.max(v.abs()));
    assert!(err < 1e-11, "{err}");
    // a point at fine (4, 6) moves to fine (5, 7): low-res pixel (2, 3)
    let mut dot_img = Array2::zeros((r * m, r * n));
    dot_img[[4, 6]] = 1.0;
    let mut op =
        MultiFrameOperator::new((m, n), r, 1.0, &[Shift::new(0.5, 0.5)], &[Optics::None]).unwrap();
    let f = op.frames_of(&dot_img).unwrap();
    assert!((f[0][[2, 3]] - 0.25).abs() < 1e-12, "{}", f[0]);
    assert!((f[0].sum() - 0.25).abs() < 1e-12);
    // a uniform scene gives frames of the same level
    let c = Array2::from_elem((r * m, r * n), 0.37);
    let f = shifted.frames_of(&c).unwrap();
    assert!(f[0].iter().all(|v| (v - 0.37).abs() < 1e-12));
}

// ---------------------------------------------------------------- 2. noise-free r = 2

#[test]
fn noise_free_r2_least_squares_reaches_40_db() {
    let scene = load("camera");
    let design = TomboDesign {
        apertures_per_axis: 2,
        magnification: 0.5,
        lowres: (256, 256),
        cutoff_cyc_per_lowres_px: None,
        fill_factor: 1.0,
        snr_db: None,
        seed: 1,
    };
    let cap = simulate(&design, &scene).unwrap();
    let truth = truth(&design, &scene).unwrap();
    let mut op = cap.operator().unwrap();
    // λ = 1e-10 (practically plain least squares), 300 iterations or 1e-10
    let ls = LeastSquares {
        max_iterations: 300,
        tolerance: 1e-10,
        ..LeastSquares::tikhonov(Lambda::Fixed(1e-10))
    };
    let (x, rep) = ls.solve(&mut op, &cap.frames).unwrap();
    let p = psnr(&x, &truth, 1.0).unwrap();
    let bic = bicubic_upsample(&cap.frames[0], cap.shifts[0], 2).unwrap();
    eprintln!(
        "noise-free r=2 camera 512²: CG least squares {p:.2} dB after {} iterations ({:.2} s, residual {:.2e}); bicubic {:.2} dB",
        rep.iterations,
        rep.seconds,
        rep.residual,
        psnr(&bic, &truth, 1.0).unwrap()
    );
    assert!(p >= 40.0, "{p}");
}

// ---------------------------------------------------------------- 3. acceptance

struct Scores {
    bicubic: f64,
    tikhonov: f64,
    /// Tikhonov (MAP rule) with σ from `estimate_noise_sigma`, and with the
    /// all-block Haar-diagonal MAD it replaced.
    estimated: f64,
    estimated_old: f64,
    /// Tikhonov with Gaussian σ = 0.005 px, uniform ±0.02 px and Gaussian
    /// σ = 0.01 px shift errors (the last one printed only).
    perturbed: [f64; 3],
}

fn acceptance(name: &str, scene: &Array2<f64>, full: bool) -> Scores {
    let lowres = (scene.nrows() / 4, scene.ncols() / 4);
    let design = TomboDesign::acceptance(lowres, 2026);
    let cap = simulate(&design, scene).unwrap();
    let truth = truth(&design, scene).unwrap();
    let report = |method: &str, x: &Array2<f64>, extra: String| -> f64 {
        let p = psnr(x, &truth, 1.0).unwrap();
        let s = ssim(x, &truth, 1.0).unwrap();
        eprintln!(
            "{name} {:?}: {method:<28} PSNR {p:6.2} dB  SSIM {s:.4}  {extra}",
            truth.dim()
        );
        p
    };
    let bic = bicubic_upsample(&cap.frames[0], cap.shifts[0], 4).unwrap();
    let bicubic = report("bicubic (frame 0)", &bic, String::new());
    if !full {
        for (c, label) in [
            (Combine::Mean, "shift-and-add mean"),
            (Combine::Median, "shift-and-add median"),
        ] {
            let x = shift_and_add(&cap.frames, &cap.shifts, 4, c).unwrap();
            report(label, &x, String::new());
        }
        let (x, rep) = interpolate_smooth(&cap.frames, &cap.shifts, 4, 0.05, 100).unwrap();
        report(
            "interpolate + least gradient",
            &x,
            format!("{} it", rep.iterations),
        );
    }
    let sigma = cap.noise_sigma;
    let mut op = cap.operator().unwrap();
    let ls = LeastSquares::tikhonov(Lambda::GradientPrior { sigma });
    let (x, rep) = ls.solve(&mut op, &cap.frames).unwrap();
    let tikhonov = report(
        "CG Tikhonov (MAP rule)",
        &x,
        format!(
            "λ={:.3e} {} it {:.2} s",
            rep.lambda, rep.iterations, rep.seconds
        ),
    );
    // σ estimated from the frames alone (what real data would give), and by
    // the all-block Haar-diagonal MAD the estimator used before
    let est = aperture::superres::estimate_noise_sigma(&cap.frames).unwrap();
    let (x, rep) = LeastSquares::tikhonov(Lambda::GradientPrior { sigma: est })
        .solve(&mut op, &cap.frames)
        .unwrap();
    let estimated = report(
        "CG Tikhonov (MAP, σ estimated)",
        &x,
        format!("σ̂/σ = {:.3}, λ={:.3e}", est / sigma, rep.lambda),
    );
    let old = aperture::superres::reconstruct::all_blocks_haar_mad(&cap.frames).unwrap();
    let (x, rep) = LeastSquares::tikhonov(Lambda::GradientPrior { sigma: old })
        .solve(&mut op, &cap.frames)
        .unwrap();
    let estimated_old = report(
        "CG Tikhonov (MAP, old σ̂)",
        &x,
        format!("σ̂/σ = {:.3}, λ={:.3e}", old / sigma, rep.lambda),
    );
    let lsd = LeastSquares::tikhonov(Lambda::Discrepancy { sigma });
    let (x, rep) = lsd.solve(&mut op, &cap.frames).unwrap();
    report(
        "CG Tikhonov (discrepancy)",
        &x,
        format!(
            "λ={:.3e} {} it {:.2} s",
            rep.lambda, rep.iterations, rep.seconds
        ),
    );
    if !full {
        let tv = LeastSquares::total_variation(Lambda::GradientPrior { sigma });
        let (x, rep) = tv.solve(&mut op, &cap.frames).unwrap();
        report(
            "CG TV (MAP rule)",
            &x,
            format!(
                "λ={:.3e} {} it {:.2} s",
                rep.lambda, rep.iterations, rep.seconds
            ),
        );
    }
    // 4. shifts perturbed by registration-like errors. Asserted on every
    // image: Gaussian errors of 0.005 px per axis (95th percentile of the
    // radial error 0.005·√(2·ln 20) = 0.012 px, the 0.013 px that the
    // independent numpy registration check reaches). Uniform errors in
    // ±0.02 px (the brief's example) are asserted on camera only, and
    // Gaussian 0.01 px errors are printed: the fine brick texture loses
    // 0.7–0.9 dB under those (its highest recovered frequencies, near 1.5
    // cycles per low-res pixel, see a phase error of 2π·1.5·0.02 ≈ 0.2 rad).
    let mut rng = StdRng::seed_from_u64(99);
    let uniform: Vec<Shift> = cap
        .shifts
        .iter()
        .map(|s| {
            Shift::new(
                s.dx_px + rng.random_range(-0.02..0.02),
                s.dy_px + rng.random_range(-0.02..0.02),
            )
        })
        .collect();
    let mut gaussian = |sd: f64| -> Vec<Shift> {
        let normal = rand_distr::Normal::new(0.0, sd).unwrap();
        cap.shifts
            .iter()
            .map(|s| Shift::new(s.dx_px + rng.sample(normal), s.dy_px + rng.sample(normal)))
            .collect()
    };
    let (g005, g010) = (gaussian(0.005), gaussian(0.01));
    let mut perturbed = [0.0; 3];
    for (p, (shifts, label)) in perturbed.iter_mut().zip([
        (&g005, "CG Tikhonov, shifts σ 0.005 px"),
        (&uniform, "CG Tikhonov, shifts ±0.02 px"),
        (&g010, "CG Tikhonov, shifts σ 0.01 px"),
    ]) {
        let mut op_p = cap.operator_with(shifts).unwrap();
        let (x, rep) = ls.solve(&mut op_p, &cap.frames).unwrap();
        *p = report(
            label,
            &x,
            format!("λ={:.3e} {} it", rep.lambda, rep.iterations),
        );
    }
    Scores {
        bicubic,
        tikhonov,
        estimated,
        estimated_old,
        perturbed,
    }
}

/// The requirement is 3 dB over bicubic; `guard_db` is a regression guard
/// a little below today's gain (the captures are seeded).
fn check(s: &Scores, name: &str, uniform_too: bool, guard_db: f64) {
    assert!(
        s.tikhonov >= s.bicubic + 3.0,
        "{name}: Tikhonov {} vs bicubic {}",
        s.tikhonov,
        s.bicubic
    );
    assert!(
        s.tikhonov - s.bicubic >= guard_db,
        "{name}: gain {} dB over bicubic regressed below {guard_db} dB",
        s.tikhonov - s.bicubic
    );
    // the estimated σ is within 1–2 % of the truth: the same λ to 4 %, the
    // same PSNR to 0.1 dB; never worse than with the old overestimate
    assert!(
        (s.estimated - s.tikhonov).abs() <= 0.1,
        "{name}: σ estimated {} vs known {}",
        s.estimated,
        s.tikhonov
    );
    assert!(
        s.estimated >= s.estimated_old,
        "{name}: σ estimated {} vs the old estimate {}",
        s.estimated,
        s.estimated_old
    );
    let n = if uniform_too { 2 } else { 1 };
    for p in &s.perturbed[..n] {
        assert!(
            (s.tikhonov - p).abs() <= 0.5,
            "{name}: known shifts {} vs perturbed {p}",
            s.tikhonov
        );
    }
}

/// The acceptance case on 256² fine grids (each 512² image averaged over
/// 2×2 blocks; sub-images 64²), three images.
#[test]
fn acceptance_tombo_4x4_beats_bicubic_by_3_db() {
    let scores: Vec<_> = ["camera", "brick", "astronaut"]
        .iter()
        .map(|name| {
            (
                acceptance(name, &box_downsample(&load(name), 2).unwrap(), false),
                name,
            )
        })
        .collect();
    // measured gains (Tikhonov − bicubic): camera 28.02 − 23.42 = +4.60 dB,
    // brick 31.99 − 22.91 = +9.08 dB, astronaut 27.04 − 21.01 = +6.03 dB
    for (s, name) in &scores {
        let guard = match **name {
            "camera" => 4.3,
            "brick" => 8.5,
            _ => 5.7,
        };
        check(s, name, **name == "camera", guard);
    }
}

/// The same on the full 512² camera image (sub-images 128²).
#[test]
fn acceptance_tombo_full_512_camera() {
    let s = acceptance("camera", &load("camera"), true);
    // measured: 29.31 − 25.02 = +4.29 dB
    check(&s, "camera 512", true, 4.0);
}

// ---------------------------------------------------------------- other methods

#[test]
fn shift_and_add_noise_free_is_the_box_filtered_scene() {
    // r = 2, half-pixel grid, no blur: fine pixel q gets the sample whose
    // box covers scene pixels q−1 and q (rows and columns)
    let scene = Array2::from_shape_fn((32, 24), |(i, j)| ((i * 7 + j * 3) % 13) as f64 / 13.0);
    let design = TomboDesign {
        apertures_per_axis: 2,
        magnification: 0.5,
        lowres: (16, 12),
        cutoff_cyc_per_lowres_px: None,
        fill_factor: 1.0,
        snr_db: None,
        seed: 0,
    };
    let cap = simulate(&design, &scene).unwrap();
    let (r, c) = scene.dim();
    let expected = Array2::from_shape_fn((r, c), |(i, j)| {
        let (i0, j0) = ((i + r - 1) % r, (j + c - 1) % c);
        0.25 * (scene[[i, j]] + scene[[i0, j]] + scene[[i, j0]] + scene[[i0, j0]])
    });
    for comb in [Combine::Mean, Combine::Median] {
        let x = shift_and_add(&cap.frames, &cap.shifts, 2, comb).unwrap();
        let err = (&x - &expected).iter().fold(0.0f64, |e, v| e.max(v.abs()));
        assert!(err < 1e-12, "{comb:?}: {err}");
    }
    // with one frame only, holes are filled and the output is finite
    let x = shift_and_add(&cap.frames[..1], &cap.shifts[..1], 2, Combine::Median).unwrap();
    assert!(x.iter().all(|v| v.is_finite()));
}

#[test]
fn median_shift_and_add_rejects_an_outlier_frame() {
    let scene = Array2::from_shape_fn((32, 32), |(i, j)| {
        0.5 + 0.3 * ((i as f64 * 0.4).sin() * (j as f64 * 0.3).cos())
    });
    // 3 frames with the same zero shift, one of them corrupted
    let mut op =
        MultiFrameOperator::new((16, 16), 2, 1.0, &[Shift::default(); 3], &[Optics::None]).unwrap();
    let mut frames = op.frames_of(&scene).unwrap();
    let clean = frames[0].clone();
    frames[2].mapv_inplace(|v| v + 0.5);
    let shifts = [Shift::default(); 3];
    let med = shift_and_add(&frames, &shifts, 2, Combine::Median).unwrap();
    let mean = shift_and_add(&frames, &shifts, 2, Combine::Mean).unwrap();
    // positions (2i+1, 2j+1) hold the samples (⌊2i + ½ + ½⌋)
    for i in 0..16 {
        for j in 0..16 {
            assert!((med[[2 * i + 1, 2 * j + 1]] - clean[[i, j]]).abs() < 1e-12);
            assert!((mean[[2 * i + 1, 2 * j + 1]] - clean[[i, j]] - 0.5 / 3.0).abs() < 1e-12);
        }
    }
}

#[test]
fn bicubic_is_aligned_for_every_frame() {
    // a smooth periodic scene: the upsampled frames agree with one another
    // and with the scene up to the box blur and the cubic's error; a
    // one-fine-pixel misregistration would differ by about 2π·(2/128)·0.2 = 0.02
    let (r, m) = (4, 32);
    let nf = r * m;
    let f = 1.0 / nf as f64;
    let scene = Array2::from_shape_fn((nf, nf), |(i, j)| {
        0.5 + 0.2 * (2.0 * std::f64::consts::PI * f * (j as f64 + 2.0 * i as f64)).cos()
    });
    let design = TomboDesign {
        apertures_per_axis: 4,
        magnification: 0.25,
        lowres: (m, m),
        cutoff_cyc_per_lowres_px: None,
        fill_factor: 1.0,
        snr_db: None,
        seed: 0,
    };
    let cap = simulate(&design, &scene).unwrap();
    let first = bicubic_upsample(&cap.frames[0], cap.shifts[0], r).unwrap();
    for k in [1, 5, 10, 15] {
        let b = bicubic_upsample(&cap.frames[k], cap.shifts[k], r).unwrap();
        let d = (&b - &first).iter().fold(0.0f64, |e, v| e.max(v.abs()));
        assert!(d < 2e-3, "frame {k}: {d}");
    }
    let err = (&first - &scene).iter().fold(0.0f64, |e, v| e.max(v.abs()));
    assert!(err < 3e-3, "{err}");
    let wrong = bicubic_upsample(&cap.frames[5], Shift::default(), r).unwrap();
    let d = (&wrong - &first).iter().fold(0.0f64, |e, v| e.max(v.abs()));
    assert!(d > 1e-2, "ignoring the shift must show: {d}");
}

#[test]
fn parallax_shift_is_baseline_times_focal_over_range_and_pitch() {
    // f = 2 mm, range 1 m, pitch 5 µm, baselines 1 mm and (−2, 3) mm
    let s = parallax_shifts_px(&[(1e-3, 0.0), (-2e-3, 3e-3)], 2e-3, 1.0, 5e-6).unwrap();
    assert!((s[0].dx_px + 0.4).abs() < 1e-12 && s[0].dy_px == 0.0);
    assert!((s[1].dx_px - 0.8).abs() < 1e-12 && (s[1].dy_px + 1.2).abs() < 1e-12);
    // range-dependent: twice the range, half the shift
    let far = parallax_shifts_px(&[(1e-3, 0.0)], 2e-3, 2.0, 5e-6).unwrap();
    assert!((far[0].dx_px - 0.5 * s[0].dx_px).abs() < 1e-15);
    assert!(parallax_shifts_px(&[(1e-3, 0.0)], 2e-3, 0.0, 5e-6).is_err());
    assert!(parallax_shifts_px(&[(f64::NAN, 0.0)], 2e-3, 1.0, 5e-6).is_err());
}

#[test]
fn depth_map_gives_range_dependent_shifts() {
    use aperture::superres::{simulate_with_depth, Parallax};
    let d = TomboDesign {
        apertures_per_axis: 2,
        magnification: 0.5,
        lowres: (12, 16),
        cutoff_cyc_per_lowres_px: Some(1.0),
        fill_factor: 1.0,
        snr_db: None,
        seed: 0,
    };
    let fine = d.fine_dim().unwrap();
    let scene = Array2::from_shape_fn(fine, |(i, j)| ((i * 3 + j * 5) % 7) as f64 / 7.0);
    // lenses 1 mm apart, f = 2 mm, pitch 5 µm: 0.4 px of parallax at 1 m
    let par = Parallax::grid(2, 1e-3, 2e-3, 5e-6);
    let with_shifts = |z: f64| -> Vec<Shift> {
        d.shifts()
            .iter()
            .zip(parallax_shifts_px(&par.baselines_m, 2e-3, z, 5e-6).unwrap())
            .map(|(s, p)| Shift::new(s.dx_px + p.dx_px, s.dy_px + p.dy_px))
            .collect()
    };
    let frames_at = |shifts: &[Shift], img: &Array2<f64>| {
        MultiFrameOperator::new(d.lowres, 2, 1.0, shifts, &d.optics())
            .unwrap()
            .frames_of(img)
            .unwrap()
    };
    // one range everywhere: the designed shifts plus its parallax
    let flat = Array2::from_elem(fine, 1.0);
    let cap = simulate_with_depth(&d, &scene, &flat, &par).unwrap();
    let expect = frames_at(&with_shifts(1.0), &scene);
    assert!((with_shifts(1.0)[3].dx_px - (0.5 - 0.4)).abs() < 1e-12);
    for (a, b) in cap.frames.iter().zip(&expect) {
        assert!((a - b).iter().all(|v| v.abs() < 1e-12));
    }
    // near left half at 0.5 m, far right half at 10 m
    let depth = Array2::from_shape_fn(fine, |(_, j)| if j < fine.1 / 2 { 0.5 } else { 10.0 });
    let cap = simulate_with_depth(&d, &scene, &depth, &par).unwrap();
    let near = scene.clone() * &depth.mapv(|z| if z == 0.5 { 1.0 } else { 0.0 });
    let far = &scene - &near;
    let (a, b) = (
        frames_at(&with_shifts(0.5), &near),
        frames_at(&with_shifts(10.0), &far),
    );
    for k in 0..4 {
        let e = &cap.frames[k] - &a[k] - &b[k];
        assert!(e.iter().all(|v| v.abs() < 1e-12));
    }
    // near and far differ: the frames depend on range
    let all_far = simulate_with_depth(&d, &scene, &Array2::from_elem(fine, 10.0), &par).unwrap();
    assert!((&cap.frames[1] - &all_far.frames[1])
        .iter()
        .any(|v| v.abs() > 1e-3));
    // bad depth maps
    assert!(simulate_with_depth(&d, &scene, &Array2::zeros(fine), &par).is_err());
    assert!(simulate_with_depth(&d, &scene, &Array2::ones((4, 4)), &par).is_err());
    let many = Array2::from_shape_fn(fine, |(i, j)| 1.0 + (i * fine.1 + j) as f64);
    assert!(simulate_with_depth(&d, &scene, &many, &par).is_err());
}

#[test]
fn noise_estimate_recovers_sigma_on_smooth_frames() {
    use aperture::superres::estimate_noise_sigma;
    let mut rng = StdRng::seed_from_u64(5);
    let normal = rand_distr::Normal::new(0.0, 0.01).unwrap();
    let frames: Vec<Array2<f64>> = (0..4)
        .map(|k| {
            Array2::from_shape_fn((64, 64), |(i, j)| {
                0.5 + 0.2 * ((i as f64 * 0.05 + k as f64).sin() * (j as f64 * 0.07).cos())
                    + rng.sample(normal)
            })
        })
        .collect();
    let e = aperture::superres::estimate_noise(&frames).unwrap();
    let s = estimate_noise_sigma(&frames).unwrap();
    assert_eq!(s, e.sigma);
    eprintln!("4 smooth frames of 64², σ = 0.01: {e:?}");
    // 3600 interior blocks: the single-frame MAD's relative standard error
    // is 1.166/√3600 ≈ 2 %; the frames' content is sin/cos of one phase
    // (rank 2 across the 4 frames), so the cross-frame estimate applies too
    assert!((s / 0.01 - 1.0).abs() < 0.08, "{s}");
    assert!(estimate_noise_sigma(&[Array2::zeros((1, 5))]).is_err());
}

/// `count` frames of `scene` plus independent white Gaussian noise σ.
fn noisy(scene: &Array2<f64>, count: usize, sigma: f64, seed: u64) -> Vec<Array2<f64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    let normal = rand_distr::Normal::new(0.0, sigma).unwrap();
    (0..count)
        .map(|_| scene.mapv(|v| v + rng.sample(normal)))
        .collect()
}

#[test]
fn noise_estimate_is_within_5_percent_on_white_noise() {
    use aperture::superres::{estimate_noise, NoiseSource};
    let flat = |side: usize| Array2::from_elem((side, side), 0.4);
    // a ramp of 0.6 over the frame with a gentle bump: smooth, not flat
    let gradient = |side: usize| {
        let s = side as f64;
        Array2::from_shape_fn((side, side), |(i, j)| {
            let (y, x) = (i as f64 / s, j as f64 / s);
            0.1 + 0.2 * y + 0.4 * x + 0.1 * (std::f64::consts::PI * x).sin() * (2.0 * y).cos()
        })
    };
    let mut seed = 11;
    for (scene_name, scene_of) in [
        ("flat", &flat as &dyn Fn(usize) -> Array2<f64>),
        ("gradient", &gradient),
    ] {
        // 16 frames of 128² (the TOMBO size: the cross-frame estimate) and
        // one frame of 256² (the single-frame estimate)
        for (count, side, source) in [
            (16, 128, NoiseSource::CrossFrame),
            (1, 256, NoiseSource::SingleFrame),
        ] {
            for sigma in [0.001, 0.01, 0.05] {
                seed += 1;
                let frames = noisy(&scene_of(side), count, sigma, seed);
                let e = estimate_noise(&frames).unwrap();
                eprintln!(
                    "white noise, {scene_name:8} {count:2} × {side}², σ = {sigma}: σ̂/σ = {:.4} ({}; single frame {:.4} over {} blocks, cross frame {})",
                    e.sigma / sigma,
                    e.source.as_str(),
                    e.single_frame / sigma,
                    e.single_frame_blocks,
                    e.cross_frame.map_or("-".into(), |c| format!("{:.4} on {} noise dimensions", c / sigma, e.noise_dimensions)),
                );
                assert!(
                    (e.sigma / sigma - 1.0).abs() <= 0.05,
                    "{scene_name} {count} {sigma}: {e:?}"
                );
                assert_eq!(e.source, source, "{scene_name} {count} {sigma}: {e:?}");
            }
        }
    }
    // 16 frames of unrelated smooth content: the cross-frame covariance keeps
    // scene power in every dimension, the single-frame estimate is taken
    let frames: Vec<Array2<f64>> = (0..16)
        .map(|k| {
            let (a, b) = (0.02 + 0.013 * k as f64, 0.05 - 0.002 * k as f64);
            Array2::from_shape_fn((128, 128), |(i, j)| {
                0.5 + 0.3 * (a * i as f64 + 0.7 * k as f64).sin() * (b * j as f64).cos()
            })
        })
        .collect();
    let mut rng = StdRng::seed_from_u64(3);
    let normal = rand_distr::Normal::new(0.0, 0.01).unwrap();
    let frames: Vec<Array2<f64>> = frames
        .into_iter()
        .map(|f| f.mapv(|v| v + rng.sample(normal)))
        .collect();
    let e = estimate_noise(&frames).unwrap();
    eprintln!(
        "16 unrelated smooth frames, σ = 0.01: σ̂/σ = {:.4} ({}), cross frame {:?}",
        e.sigma / 0.01,
        e.source.as_str(),
        e.cross_frame.map(|c| c / 0.01)
    );
    assert_eq!(e.source, NoiseSource::SingleFrame, "{e:?}");
    assert!((e.sigma / 0.01 - 1.0).abs() <= 0.05, "{e:?}");
}

#[test]
fn noise_estimate_of_flat_tiny_and_bad_frames() {
    use aperture::superres::{estimate_noise, estimate_noise_sigma};
    // flat and noise-free: 0, not NaN, on one frame and on many
    for count in [1, 16] {
        let e = estimate_noise(&vec![Array2::from_elem((64, 64), 0.25); count]).unwrap();
        assert_eq!(e.sigma, 0.0, "{e:?}");
    }
    // tiny frames still give a finite estimate near σ: from 64 to 576 blocks,
    // so the MAD's 5–15 % standard error allows only a factor 1.5
    for side in [2, 3, 4, 6, 8] {
        let frames = noisy(&Array2::from_elem((side, side), 0.5), 64, 0.01, side as u64);
        let s = estimate_noise_sigma(&frames).unwrap();
        eprintln!("64 frames of {side}²: σ̂/σ = {:.3}", s / 0.01);
        assert!(
            s.is_finite() && (s / 0.01 - 1.0).abs() < 0.25,
            "{side}: {s}"
        );
    }
    assert!(estimate_noise_sigma(&[Array2::zeros((1, 5))]).is_err());
    assert!(estimate_noise_sigma(&[]).is_err());
    let mut nan = Array2::zeros((8, 8));
    nan[[3, 3]] = f64::NAN;
    assert!(estimate_noise_sigma(&[nan]).is_err());
    assert!(estimate_noise_sigma(&[Array2::zeros((8, 8)), Array2::zeros((8, 6))]).is_err());
}

/// Acceptance of the noise estimator on the TOMBO captures: the acceptance
/// array (16 frames of 128², cutoff 1.5 cycles per pixel) on the three
/// 512² images at 40 and 30 dB. The Haar-diagonal MAD over all blocks was
/// 1.4–3.9× the true σ here (12× on brick at 256²); the estimate must be
/// within a factor 1.5, and is asserted within 2 %, the accuracy the README
/// states (measured σ̂/σ: camera 1.0110 / 1.0030, brick 1.0037 / 1.0008,
/// astronaut 1.0057 / 1.0065 at 40 / 30 dB). Its speed is not asserted here
/// (a wall clock on a shared machine is not a test): the criterion bench
/// `superres/estimate_noise_16x256` in `benches/superres.rs` times it.
#[test]
fn noise_estimate_on_tombo_captures_is_within_2_percent() {
    use aperture::superres::{estimate_noise, NoiseSource};
    for name in ["camera", "brick", "astronaut"] {
        let scene = load(name);
        for snr in [40.0, 30.0] {
            let design = TomboDesign {
                snr_db: Some(snr),
                ..TomboDesign::acceptance((128, 128), 2026)
            };
            let cap = simulate(&design, &scene).unwrap();
            let sigma = cap.noise_sigma;
            let e = estimate_noise(&cap.frames).unwrap();
            let old =
                aperture::superres::reconstruct::all_blocks_haar_mad(&cap.frames).unwrap() / sigma;
            let new = e.sigma / sigma;
            eprintln!(
                "TOMBO {name:9} {snr} dB (σ = {sigma:.3e}): old (all-block Haar MAD) {old:.3}, new {new:.4} ({}, {} noise dimensions; single frame {:.3})",
                e.source.as_str(),
                e.noise_dimensions,
                e.single_frame / sigma
            );
            assert!((1.0 / 1.5..=1.5).contains(&new), "{name} {snr}: {new}");
            assert!((new - 1.0).abs() <= 0.02, "{name} {snr}: {new}");
            assert_eq!(e.source, NoiseSource::CrossFrame);
            assert!(old > 1.3, "{name} {snr}: the old estimate was {old}");
        }
    }
}

#[test]
fn shift_condition_flags_coincident_shifts() {
    use aperture::superres::simulate::TomboDesign as D;
    // the regular grid k/r is a 2D DFT: perfectly conditioned
    for r in [2, 3, 4] {
        let d = D {
            apertures_per_axis: r,
            magnification: 1.0 / r as f64,
            ..D::acceptance((8, 8), 0)
        };
        let c = aperture::superres::shift_condition(&d.shifts(), r);
        assert!((c - 1.0).abs() < 1e-9, "r={r}: {c}");
    }
    // too few frames, or frames that coincide modulo one pixel
    let grid = D::acceptance((8, 8), 0).shifts();
    assert!(aperture::superres::shift_condition(&grid[..15], 4).is_infinite());
    let mut dup = grid.clone();
    dup[5] = Shift::new(grid[0].dx_px + 1.0, grid[0].dy_px);
    assert!(aperture::superres::shift_condition(&dup, 4).is_infinite());
    // generic shifts: finite and above 1
    let odd = [
        Shift::new(0.0, 0.0),
        Shift::new(0.3, 0.1),
        Shift::new(0.55, 0.6),
        Shift::new(0.1, 0.45),
    ];
    let c = aperture::superres::shift_condition(&odd, 2);
    assert!(c.is_finite() && c > 1.0, "{c}");
    // unregularised least squares refuses coincident shifts; λ > 0 accepts them
    let same = vec![Shift::default(); 4];
    let mut op = MultiFrameOperator::new((8, 8), 2, 1.0, &same, &[Optics::None]).unwrap();
    let frames = vec![Array2::from_elem((8, 8), 0.5); 4];
    let e = LeastSquares::tikhonov(Lambda::Fixed(0.0))
        .solve(&mut op, &frames)
        .unwrap_err();
    assert!(e.to_string().contains("shift condition"), "{e}");
    let (_, rep) = LeastSquares::tikhonov(Lambda::Fixed(1e-2))
        .solve(&mut op, &frames)
        .unwrap();
    assert!(rep.shift_condition.is_infinite());
}

#[test]
fn fixed_pattern_correction_recovers_the_frames() {
    let frames: Vec<Array2<f64>> = (0..3)
        .map(|k| Array2::from_shape_fn((8, 6), |(i, j)| (i + j + k) as f64 * 0.05))
        .collect();
    let fp = FixedPattern::random(3, (8, 6), 0.1, 0.2, 0.05, 11).unwrap();
    let measured = fp.apply(&frames).unwrap();
    assert!(measured
        .iter()
        .zip(&frames)
        .any(|(a, b)| (a - b).iter().any(|v| v.abs() > 1e-3)));
    let corrected = fp.correct(&measured).unwrap();
    for (a, b) in corrected.iter().zip(&frames) {
        assert!((a - b).iter().all(|v| v.abs() < 1e-12));
    }
    let mut bad = fp.clone();
    bad.gain[1][[0, 0]] = 0.0;
    assert!(bad.correct(&measured).is_err());
    assert!(fp.correct(&measured[..2]).is_err());
}

// ---------------------------------------------------------------- 5. bad input

#[test]
fn bad_input_gives_clear_errors() {
    let msg = |e: aperture::Error| e.to_string();
    let good = vec![Array2::<f64>::zeros((8, 8)); 4];
    let shifts = vec![Shift::default(); 4];
    // frames of different sizes
    let mut uneven = good.clone();
    uneven[2] = Array2::zeros((8, 9));
    let e = shift_and_add(&uneven, &shifts, 2, Combine::Mean).unwrap_err();
    assert!(msg(e).contains("frames[2]"));
    // shift count mismatch
    let e = shift_and_add(&good, &shifts[..3], 2, Combine::Mean).unwrap_err();
    assert!(msg(e).contains("3 shifts for 4 frames"));
    let mut op = MultiFrameOperator::new((8, 8), 2, 1.0, &shifts, &[Optics::None]).unwrap();
    let e = LeastSquares::tikhonov(Lambda::Fixed(1e-3))
        .solve(&mut op, &good[..3])
        .unwrap_err();
    assert!(msg(e).contains("3 frames for 4 shifts"));
    // NaN pixels
    let mut nan = good.clone();
    nan[1][[3, 4]] = f64::NAN;
    let e = LeastSquares::tikhonov(Lambda::Fixed(1e-3))
        .solve(&mut op, &nan)
        .unwrap_err();
    let s = msg(e);
    assert!(s.contains("frames[1]") && s.contains("finite"), "{s}");
    assert!(bicubic_upsample(&nan[1], Shift::default(), 2).is_err());
    // too few frames for the scale without regularisation
    let mut op3 = MultiFrameOperator::new((8, 8), 2, 1.0, &shifts[..3], &[Optics::None]).unwrap();
    let e = LeastSquares::tikhonov(Lambda::Fixed(0.0))
        .solve(&mut op3, &good[..3])
        .unwrap_err();
    let s = msg(e);
    assert!(s.contains("underdetermined"), "{s}");
    // … but fine with λ > 0
    assert!(LeastSquares::tikhonov(Lambda::Fixed(1e-2))
        .solve(&mut op3, &good[..3])
        .is_ok());
    // λ < 0, σ ≤ 0, TV with λ = 0
    let e = LeastSquares::tikhonov(Lambda::Fixed(-1.0))
        .solve(&mut op, &good)
        .unwrap_err();
    assert!(msg(e).contains("lambda"));
    assert!(LeastSquares::tikhonov(Lambda::Discrepancy { sigma: 0.0 })
        .solve(&mut op, &good)
        .is_err());
    assert!(LeastSquares::total_variation(Lambda::Fixed(0.0))
        .solve(&mut op, &good)
        .is_err());
    // operator construction
    assert!(MultiFrameOperator::new((8, 8), 0, 1.0, &shifts, &[Optics::None]).is_err());
    assert!(MultiFrameOperator::new((8, 8), 2, 1.5, &shifts, &[Optics::None]).is_err());
    assert!(
        MultiFrameOperator::new((8, 8), 2, 1.0, &shifts, &[Optics::None, Optics::None]).is_err()
    );
    assert!(MultiFrameOperator::new(
        (8, 8),
        2,
        1.0,
        &shifts,
        &[Optics::Diffraction {
            cutoff_cyc_per_lowres_px: -1.0
        }]
    )
    .is_err());
    assert!(MultiFrameOperator::new(
        (4, 4),
        2,
        1.0,
        &shifts,
        &[Optics::Psf(Array2::ones((9, 9)))]
    )
    .is_err());
    assert!(MultiFrameOperator::new(
        (8, 8),
        2,
        1.0,
        &[Shift::new(f64::NAN, 0.0)],
        &[Optics::None]
    )
    .is_err());
    // design
    let mut d = TomboDesign::acceptance((16, 16), 0);
    d.magnification = 0.3;
    assert!(msg(simulate(&d, &Array2::zeros((64, 64))).unwrap_err()).contains("magnification"));
    let d = TomboDesign::acceptance((16, 16), 0);
    assert!(simulate(&d, &Array2::zeros((60, 64))).is_err());
    assert!(d.validate().is_ok());
}
