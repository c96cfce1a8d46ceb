//! The acceptance figures of the CASSI study: 256² × 28 bands on 450–650 nm,
//! Bernoulli(0.5) masks, SD-CASSI with d = 2 unless stated; the thresholds
//! are those of the numpy/scikit-image reference (which reaches 24.15 /
//! 20.29 dB noise-free and 23.82 / 20.19 dB at 30 dB SNR with accelerated
//! GAP-TV, 100 iterations, weights 0.3 → 0.01, 5 Chambolle passes).

mod common;
use aperture_cassi::metrics::{psnr_db, score};
use aperture_cassi::noise::add_snr_noise;
use aperture_cassi::operator::{Architecture, CassiOperator};
use aperture_cassi::recon::{reconstruct, Method, Settings};
use aperture_cassi::synthetic::spectral_rank;
use aperture_cassi::Planes;
use common::*;
use ndarray::Array2;

fn gap(op: &CassiOperator, y: &Planes, truth: &Planes) -> (Planes, Vec<f64>) {
    let (r, rep) = reconstruct(op, y, &Settings::new(Method::GapTv), Some(truth)).unwrap();
    assert_eq!(rep.iterations, 100);
    (r, rep.psnr_trace_db)
}

#[test]
fn spectral_ranks_of_the_synthetic_cubes() {
    assert_eq!(spectral_rank(&chart(), 0.01), 7);
    assert_eq!(spectral_rank(&astronaut(), 0.01), 4);
}

#[test]
fn operator_sizes_adjoint_and_diagonal() {
    let cube = chart();
    for (d, cols) in [(2, 310), (1, 283)] {
        let op = sd_operator(d, 0.5, 11);
        assert_eq!(op.detector(), (256, cols));
        let (x, y) = measure(&op, &cube);
        // ⟨Φx, g⟩ = ⟨x, Φᵀg⟩ with g an independent image (the measurement of another cube)
        let g = Planes {
            data: y
                .data
                .iter()
                .enumerate()
                .map(|(i, v)| v * ((i % 7) as f64 - 3.0))
                .collect(),
            ..y.clone()
        };
        let lhs: f64 = y.data.iter().zip(&g.data).map(|(a, b)| a * b).sum();
        let atg = op.adjoint(&g).unwrap();
        let rhs: f64 = x.data.iter().zip(&atg.data).map(|(a, b)| a * b).sum();
        assert!(
            (lhs - rhs).abs() <= 1e-12 * lhs.abs(),
            "d = {d}: {lhs} vs {rhs}"
        );
        // diag(ΦΦᵀ) = Σ_k T[i, j − d·k]², counted independently
        let t = op.mask(0);
        let r = op.phi_sum(0);
        let mut zeros = 0;
        for i in 0..256 {
            for j in 0..cols {
                let want: f64 = (0..L)
                    .filter(|k| j >= d * k && j - d * k < 256)
                    .map(|k| t[[i, j - d * k]].powi(2))
                    .sum();
                assert_eq!(r[i * cols + j], want);
                zeros += usize::from(want == 0.0);
            }
        }
        assert_eq!(op.zero_count(0), zeros);
        if d == 2 {
            // expected 256·2·(1/2 + 1/4 + …) ≈ 1024 zeros on the two edges (σ ≈ 30)
            assert!((900..=1150).contains(&zeros), "{zeros}");
        }
        let base = op.baseline(&y).unwrap();
        assert!(base.data.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn chart_gap_tv_meets_the_figures_noise_free_and_at_30_db() {
    let cube = chart();
    let op = sd_operator(2, 0.5, 1);
    let (x, y) = measure(&op, &cube);
    let (r, trace) = gap(&op, &y, &x);
    let s = score(&r, &x).unwrap();
    println!(
        "chart noise-free: {:.3} dB, SSIM {:.4}, SAM {:.2}°",
        s.psnr_db, s.ssim, s.sam_deg
    );
    assert!(s.psnr_db >= 23.6, "{}", s.psnr_db);
    assert!(s.ssim >= 0.77, "{}", s.ssim);
    assert!(s.sam_deg <= 10.5, "{}", s.sam_deg);
    // PSNR rises strictly over the first 20 iterations
    assert!(
        trace[..20].windows(2).all(|w| w[1] > w[0]),
        "{:?}",
        &trace[..20]
    );
    // GAP beats the baseline by ≥ 4.5 dB
    let base = psnr_db(&op.baseline(&y).unwrap(), &x).unwrap();
    assert!(s.psnr_db >= base + 4.5, "{} vs baseline {base}", s.psnr_db);
    let mut yn = y.clone();
    add_snr_noise(&mut yn, 30.0, 5).unwrap();
    let (rn, _) = gap(&op, &yn, &x);
    let pn = psnr_db(&rn, &x).unwrap();
    println!("chart 30 dB: {pn:.3} dB");
    assert!(pn >= 23.3, "{pn}");
    assert!(s.psnr_db - pn <= 0.5, "{} vs {pn}", s.psnr_db);
}

#[test]
fn astronaut_gap_tv_meets_the_figures_noise_free_and_at_30_db() {
    let cube = astronaut();
    let op = sd_operator(2, 0.5, 2);
    let (x, y) = measure(&op, &cube);
    let (r, _) = gap(&op, &y, &x);
    let s = score(&r, &x).unwrap();
    println!(
        "astronaut noise-free: {:.3} dB, SSIM {:.4}, SAM {:.2}°",
        s.psnr_db, s.ssim, s.sam_deg
    );
    assert!(s.psnr_db >= 19.8, "{}", s.psnr_db);
    assert!(s.ssim >= 0.52, "{}", s.ssim);
    assert!(s.sam_deg <= 21.0, "{}", s.sam_deg);
    let base = psnr_db(&op.baseline(&y).unwrap(), &x).unwrap();
    assert!(s.psnr_db >= base + 4.5, "{} vs baseline {base}", s.psnr_db);
    let mut yn = y.clone();
    add_snr_noise(&mut yn, 30.0, 6).unwrap();
    let (rn, _) = gap(&op, &yn, &x);
    let pn = psnr_db(&rn, &x).unwrap();
    println!("astronaut 30 dB: {pn:.3} dB");
    assert!(pn >= 19.7, "{pn}");
    assert!(s.psnr_db - pn <= 0.5);
}

#[test]
fn coding_dispersion_and_solver_relations() {
    let cube = chart();
    let x = cube.to_planes();
    let run = |op: &CassiOperator, s: &Settings| {
        let y = op.forward(&x).unwrap();
        psnr_db(&reconstruct(op, &y, s, None).unwrap().0, &x).unwrap()
    };
    let gap_s = Settings::new(Method::GapTv);
    let op2 = sd_operator(2, 0.5, 4);
    let coded = run(&op2, &gap_s);
    // an uncoded (all-ones) aperture loses at least 4 dB
    let ones = CassiOperator::new(
        Architecture::SingleDisperser,
        2,
        vec![Array2::ones((N, N))],
        N,
        N,
        L,
    )
    .unwrap();
    let uncoded = run(&ones, &gap_s);
    println!("coded {coded:.3}, uncoded {uncoded:.3}");
    assert!(coded >= uncoded + 4.0, "{coded} vs {uncoded}");
    // d = 1 within 1 dB of d = 2
    let d1 = run(&sd_operator(1, 0.5, 4), &gap_s);
    println!("d = 1: {d1:.3}");
    // with the default Chambolle passes of d = 1 (10, `default_tv_steps`)
    assert!((d1 - coded).abs() <= 1.0, "{d1} vs {coded}");
    // ADMM-TV within 0.05 dB of accelerated GAP-TV; accelerated GAP beats plain GAP
    let admm = run(&op2, &Settings::new(Method::AdmmTv));
    let mut plain_s = gap_s.clone();
    plain_s.accelerated = false;
    let plain = run(&op2, &plain_s);
    println!("admm {admm:.3}, plain gap {plain:.3}");
    assert!((admm - coded).abs() <= 0.05, "{admm} vs {coded}");
    assert!(coded > plain, "{coded} vs {plain}");
}

#[test]
fn twist_is_within_half_a_db_of_gap_tv_on_both_cubes() {
    let op = sd_operator(2, 0.5, 4);
    for (name, cube) in [("chart", chart()), ("astronaut", astronaut())] {
        let (x, y) = measure(&op, &cube);
        let (g, _) = gap(&op, &y, &x);
        let s = Settings::new(Method::Twist);
        let (t, rep) = reconstruct(&op, &y, &s, None).unwrap();
        let (pg, pt) = (psnr_db(&g, &x).unwrap(), psnr_db(&t, &x).unwrap());
        println!("{name}: gap-tv {pg:.3} dB, twist {pt:.3} dB");
        assert!(pt >= pg - 0.5, "{name}: twist {pt} vs gap-tv {pg}");
        assert_eq!(rep.objective.len(), rep.iterations);
        assert!(rep.objective.iter().all(|f| f.is_finite()));
    }
}
