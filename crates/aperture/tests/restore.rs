//! Restoration: metrics against hand values, and the Wiener, Richardson–Lucy
//! and TV restorers on synthetic scenes blurred by the crate's own PSFs.

use aperture::noise::NoiseModel;
use aperture::psf::system_psf;
use aperture::pupil::{PhaseTerm, Pupil};
use aperture::restore::{
    convolve_periodic, psnr, rmse, ssim, Boundary, Deconvolver, NoiseLevel, RadialSpectrum,
    RichardsonLucy, SignalPrior, TotalVariation, Wiener,
};
use aperture::system::System;
use ndarray::{s, Array2};
use num_complex::Complex64;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rustfft::FftPlanner;

/// 128×128 unit-sum PSF of a circular pupil with `w20` waves of defocus.
fn psf(w20: f64) -> Array2<f64> {
    let pupil = Pupil::circle().with(PhaseTerm::Defocus { w20_waves: w20 });
    let sys = System::new(550e-9, 0.05, 2.0, pupil, 64, 2.0);
    system_psf(&sys, 0.0).unwrap().data
}

/// A periodic random-phase pattern on `n × n` pixels whose amplitude
/// spectrum is `amp(f)` (f in cycles per pixel), scaled to `[lo, hi]`.
fn random_phase(n: usize, seed: u64, amp: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Array2<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    let freq = |k: usize| {
        let k = if 2 * k <= n {
            k as f64
        } else {
            k as f64 - n as f64
        };
        k / n as f64
    };
    let mut z: Vec<Complex64> = (0..n * n)
        .map(|k| {
            let (fy, fx) = (freq(k / n), freq(k % n));
            let f = (fx * fx + fy * fy).sqrt();
            let a = if f == 0.0 { 0.0 } else { amp(f) };
            Complex64::from_polar(a, rng.random::<f64>() * std::f64::consts::TAU)
        })
        .collect();
    let fft = FftPlanner::new().plan_fft_inverse(n);
    for row in z.chunks_mut(n) {
        fft.process(row);
    }
    let mut col = vec![Complex64::default(); n];
    for j in 0..n {
        for i in 0..n {
            col[i] = z[i * n + j];
        }
        fft.process(&mut col);
        for i in 0..n {
            z[i * n + j] = col[i];
        }
    }
    let re = Array2::from_shape_fn((n, n), |(i, j)| z[i * n + j].re);
    let (min, max) = re
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    re.mapv(|v| lo + (hi - lo) * (v - min) / (max - min))
}

/// A natural-like scene: amplitude `1/f` (power `1/f²`), in `[0.1, 0.9]`.
fn natural(n: usize, seed: u64) -> Array2<f64> {
    random_phase(n, seed, |f| 1.0 / f, 0.1, 0.9)
}

/// A piecewise-constant scene of rectangles and discs on `n × n` pixels.
fn blocks(n: usize) -> Array2<f64> {
    let nf = n as f64;
    Array2::from_shape_fn((n, n), |(i, j)| {
        let (y, x) = (i as f64 / nf, j as f64 / nf);
        let mut v = 0.2;
        if (0.1..0.45).contains(&x) && (0.15..0.6).contains(&y) {
            v = 0.7;
        }
        if (0.55..0.9).contains(&x) && (0.1..0.35).contains(&y) {
            v = 0.45;
        }
        if (x - 0.68).powi(2) + (y - 0.68).powi(2) < 0.18f64.powi(2) {
            v = 0.85;
        }
        if (x - 0.3).powi(2) + (y - 0.78).powi(2) < 0.1f64.powi(2) {
            v = 0.05;
        }
        v
    })
}

fn noise(seed: u64) -> NoiseModel {
    // a 20 000 e⁻ well, 5 e⁻ read noise, 12-bit ADC: σ ≈ 0.005 at mid grey
    NoiseModel::new(20_000.0, 5.0, 12, seed).unwrap()
}

#[test]
fn metrics_on_identical_and_offset_images() {
    let a = natural(64, 1);
    assert!((ssim(&a, &a, 1.0).unwrap() - 1.0).abs() < 1e-12);
    assert_eq!(psnr(&a, &a, 1.0).unwrap(), f64::INFINITY);
    assert_eq!(rmse(&a, &a).unwrap(), 0.0);
    // constant images 0.5 and 0.6, L = 1: the variances vanish, so
    // SSIM = (2·0.5·0.6 + C1)/(0.5² + 0.6² + C1) with C1 = 1e-4
    let x = Array2::from_elem((32, 40), 0.5);
    let y = Array2::from_elem((32, 40), 0.6);
    let expected = (0.6 + 1e-4) / (0.61 + 1e-4);
    let got = ssim(&x, &y, 1.0).unwrap();
    assert!((got - expected).abs() < 1e-12, "{got} vs {expected}");
    assert!((got - 0.983_609_244_3).abs() < 1e-9);
    // with L = 255 on the same values C1 = 6.5025: the luminance term nears 1
    let expected_255 = (0.6 + 6.5025) / (0.61 + 6.5025);
    assert!((ssim(&x, &y, 255.0).unwrap() - expected_255).abs() < 1e-12);
    // PSNR of a uniform error of 0.1 in range 1 is 20 dB; SSIM is symmetric
    assert!((psnr(&x, &y, 1.0).unwrap() - 20.0).abs() < 1e-9);
    let b = natural(64, 2);
    let (ab, ba) = (ssim(&a, &b, 1.0).unwrap(), ssim(&b, &a, 1.0).unwrap());
    assert!((ab - ba).abs() < 1e-12 && ab < 0.5, "{ab} {ba}");
    // scale invariance: both images and the range times 255
    let a255 = a.mapv(|v| v * 255.0);
    let b255 = b.mapv(|v| v * 255.0);
    assert!((ssim(&a255, &b255, 255.0).unwrap() - ab).abs() < 1e-9);
}

#[test]
fn wiener_inverts_a_noiseless_defocus_blur() {
    let truth = random_phase(256, 3, |f| (-(f / 0.06).powi(2)).exp(), 0.1, 0.9);
    let h = psf(1.0);
    let blurred = convolve_periodic(&truth, &h).unwrap();
    let prior = SignalPrior::Spectrum(RadialSpectrum::measure(&truth).unwrap());
    let w = Wiener::new(prior, NoiseLevel::Variance(1e-12));
    let (out, rep) = w.restore(&blurred, &h).unwrap();
    let (e_blur, e_out) = (rmse(&blurred, &truth).unwrap(), rmse(&out, &truth).unwrap());
    eprintln!(
        "noiseless Wiener: RMS error blurred {e_blur:.3e}, restored {e_out:.3e}; residual {:.2e}, {:.3} s",
        rep.residual, rep.seconds
    );
    assert!(e_out < 2e-3, "{e_out}");
    assert!(e_out < e_blur / 20.0);
    assert!(rep.residual < 1e-3);
    assert_eq!(rep.iterations, 1);
    assert_eq!(w.name(), "wiener");
}

#[test]
fn wiener_with_a_spectrum_prior_improves_a_noisy_defocused_image() {
    let truth = natural(256, 4);
    let h = psf(1.0);
    let model = noise(11);
    let measured = model
        .apply(&convolve_periodic(&truth, &h).unwrap())
        .unwrap();
    let p_in = psnr(&measured, &truth, 1.0).unwrap();
    // prior from another scene of the same class
    let exemplar = RadialSpectrum::measure(&natural(256, 5)).unwrap();
    let noise_level = NoiseLevel::Model(model);
    let (measured_prior, _) = Wiener::new(SignalPrior::Spectrum(exemplar.clone()), noise_level)
        .restore(&measured, &h)
        .unwrap();
    let (fitted, _) = Wiener::new(SignalPrior::FitPowerLaw, noise_level)
        .restore(&measured, &h)
        .unwrap();
    let law = exemplar.fit_power_law(0.01, 0.4).unwrap();
    let (power_law, _) = Wiener::new(SignalPrior::PowerLaw(law), noise_level)
        .restore(&measured, &h)
        .unwrap();
    let p_spec = psnr(&measured_prior, &truth, 1.0).unwrap();
    let p_fit = psnr(&fitted, &truth, 1.0).unwrap();
    let p_law = psnr(&power_law, &truth, 1.0).unwrap();
    let s_in = ssim(&measured, &truth, 1.0).unwrap();
    let s_spec = ssim(&measured_prior, &truth, 1.0).unwrap();
    eprintln!(
        "defocus 1 wave, noisy: PSNR input {p_in:.2} dB, Wiener spectrum {p_spec:.2}, fitted power law {p_fit:.2}, \
         exemplar power law (β = {:.2}) {p_law:.2}; SSIM {s_in:.3} -> {s_spec:.3}",
        law.beta
    );
    assert!(p_spec > p_in + 2.0, "{p_in} -> {p_spec}");
    assert!(p_fit > p_in + 2.0, "{p_in} -> {p_fit}");
    assert!(p_law > p_in + 2.0, "{p_in} -> {p_law}");
    assert!(s_spec > s_in + 0.05);
    assert!((law.beta - 2.0).abs() < 0.3, "{}", law.beta);
}

#[test]
fn in_focus_noisy_image_is_not_made_worse_by_the_prior_but_is_by_flat_k() {
    let truth = natural(256, 6);
    let h = psf(0.0);
    let model = noise(12);
    let measured = model
        .apply(&convolve_periodic(&truth, &h).unwrap())
        .unwrap();
    let p_in = psnr(&measured, &truth, 1.0).unwrap();
    let exemplar = RadialSpectrum::measure(&natural(256, 7)).unwrap();
    let level = NoiseLevel::Model(model);
    let (spec, _) = Wiener::new(SignalPrior::Spectrum(exemplar), level)
        .restore(&measured, &h)
        .unwrap();
    let (fit, _) = Wiener::new(SignalPrior::FitPowerLaw, level)
        .restore(&measured, &h)
        .unwrap();
    let flat = Wiener::flat(1e-6);
    let (flat_out, _) = flat.restore(&measured, &h).unwrap();
    let p_spec = psnr(&spec, &truth, 1.0).unwrap();
    let p_fit = psnr(&fit, &truth, 1.0).unwrap();
    let p_flat = psnr(&flat_out, &truth, 1.0).unwrap();
    eprintln!(
        "in focus, noisy: PSNR input {p_in:.2} dB, spectrum prior {p_spec:.2}, fitted {p_fit:.2}, flat K = 1e-6 {p_flat:.2}"
    );
    assert!(p_spec > p_in - 0.1, "{p_in} -> {p_spec}");
    assert!(p_fit > p_in - 0.1, "{p_in} -> {p_fit}");
    assert!(p_flat < p_in - 3.0, "{p_in} -> {p_flat}");
    assert_eq!(flat.name(), "wiener-flat-k");
}

#[test]
fn mirror_and_taper_boundaries_beat_periodic_on_a_cropped_scene() {
    // blur a larger periodic scene and cut out a non-periodic window
    let big = natural(384, 8);
    let h = psf(1.0);
    let blurred_big = convolve_periodic(&big, &h).unwrap();
    let model = noise(13);
    let measured = model
        .apply(&blurred_big.slice(s![64..320, 64..320]).to_owned())
        .unwrap();
    let truth = big.slice(s![64..320, 64..320]).to_owned();
    let prior = SignalPrior::Spectrum(RadialSpectrum::measure(&natural(256, 9)).unwrap());
    let w = Wiener::new(prior, NoiseLevel::Model(model));
    let score = |b: Boundary| {
        let (out, _) = w.clone().boundary(b).restore(&measured, &h).unwrap();
        psnr(&out, &truth, 1.0).unwrap()
    };
    let (p_per, p_mir, p_tap) = (
        score(Boundary::Periodic),
        score(Boundary::Mirror),
        score(Boundary::Taper { width_px: 16 }),
    );
    let p_in = psnr(&measured, &truth, 1.0).unwrap();
    eprintln!(
        "cropped scene: PSNR input {p_in:.2} dB, periodic {p_per:.2}, mirror {p_mir:.2}, taper {p_tap:.2}"
    );
    assert!(p_mir > p_per + 1.0, "{p_per} {p_mir}");
    assert!(p_tap > p_per + 1.0, "{p_per} {p_tap}");
    assert!(p_mir > p_in + 2.0);
}

#[test]
fn richardson_lucy_conserves_flux_stays_non_negative_and_sharpens() {
    let truth = blocks(256);
    let h = psf(1.0);
    let measured = noise(14)
        .apply(&convolve_periodic(&truth, &h).unwrap())
        .unwrap();
    let flux = measured.sum();
    let p_in = psnr(&measured, &truth, 1.0).unwrap();
    let mut last = p_in;
    let mut line = format!("RL: PSNR input {p_in:.2} dB");
    for n in [1, 2, 4, 8, 16] {
        let rl = RichardsonLucy::new(n).objective_every(1);
        let (out, rep) = rl.restore(&measured, &h).unwrap();
        let rel = (out.sum() - flux).abs() / flux;
        assert!(rel < 1e-9, "{n}: flux {rel:e}");
        assert!(out.iter().all(|v| *v >= 0.0), "{n}: negative value");
        assert_eq!(rep.iterations, n);
        assert_eq!(rep.objective.len(), n + 1);
        assert_eq!(rep.objective_at, (0..=n).collect::<Vec<_>>());
        // a strided record holds the same values at its iterates and the last
        let (strided_out, strided) = RichardsonLucy::new(n)
            .objective_every(3)
            .restore(&measured, &h)
            .unwrap();
        assert_eq!(strided_out, out, "{n}: recording changed the estimate");
        let mut at: Vec<usize> = (0..n).step_by(3).collect();
        at.push(n);
        assert_eq!(strided.objective_at, at);
        for (k, v) in strided.objective_at.iter().zip(&strided.objective) {
            let full = rep.objective[*k];
            assert!(
                (v - full).abs() <= 1e-12 * full.abs(),
                "{n}: {k}: {v} vs {full}"
            );
        }
        // the I-divergence falls at every iteration
        assert!(
            rep.objective.windows(2).all(|w| w[1] <= w[0]),
            "{:?}",
            rep.objective
        );
        let p = psnr(&out, &truth, 1.0).unwrap();
        line += &format!(", {n} it {p:.2} (flux {rel:.1e}, {:.3} s)", rep.seconds);
        if n > 1 {
            assert!(p > last, "{n}: {last} -> {p}");
        }
        last = p;
    }
    eprintln!("{line}");
    assert!(last > p_in + 1.0);
    // early stop
    let (_, rep) = RichardsonLucy::new(500)
        .tolerance(2e-3)
        .restore(&measured, &h)
        .unwrap();
    eprintln!(
        "RL with tolerance 2e-3 stopped after {} iterations",
        rep.iterations
    );
    assert!(rep.iterations < 500 && rep.iterations > 1);
}

#[test]
fn tv_lowers_its_objective_and_beats_the_blurred_input_on_blocks() {
    let truth = blocks(256);
    let h = psf(1.0);
    let measured = noise(15)
        .apply(&convolve_periodic(&truth, &h).unwrap())
        .unwrap();
    let p_in = psnr(&measured, &truth, 1.0).unwrap();
    let tv = TotalVariation::new(0.004, 200);
    let (out, rep) = tv.restore(&measured, &h).unwrap();
    let p_tv = psnr(&out, &truth, 1.0).unwrap();
    let obj = &rep.objective;
    assert_eq!(obj.len(), 201);
    // means over blocks of 20 iterations fall monotonically
    let means: Vec<f64> = obj[1..]
        .chunks(20)
        .map(|c| c.iter().sum::<f64>() / c.len() as f64)
        .collect();
    eprintln!(
        "TV: PSNR input {p_in:.2} dB, TV {p_tv:.2} dB; objective {:.4} -> {:.4}, block means {:?}; {:.3} s",
        obj[0],
        obj[200],
        means.iter().map(|m| format!("{m:.4}")).collect::<Vec<_>>(),
        rep.seconds
    );
    assert!(means.windows(2).all(|w| w[1] < w[0]), "{means:?}");
    assert!(obj[200] < 0.5 * obj[0]);
    assert!(p_tv > p_in + 6.0, "{p_in} -> {p_tv}");
    let (wiener, _) = Wiener::new(SignalPrior::FitPowerLaw, NoiseLevel::Model(noise(15)))
        .restore(&measured, &h)
        .unwrap();
    let p_w = psnr(&wiener, &truth, 1.0).unwrap();
    eprintln!("blocks: Wiener (fitted prior) {p_w:.2} dB");
    // edges survive TV, not the linear filter
    assert!(p_tv > p_w + 3.0, "TV {p_tv} vs Wiener {p_w}");
    assert_eq!(tv.name(), "tv-chambolle-pock");
}

/// A filter prepared once gives what the one-shot filter gives, for every
/// prior, noise level and boundary, on several measurements (the digital
/// EDOF use: one filter, many depths); a measurement of another shape is
/// refused.
#[test]
fn prepared_wiener_matches_the_one_shot_filter() {
    let truth = blocks(160);
    let h = psf(1.0);
    let spectrum = RadialSpectrum::measure(&truth).unwrap();
    let filters = [
        Wiener::new(
            SignalPrior::Spectrum(spectrum.clone()),
            NoiseLevel::Model(noise(1)),
        ),
        Wiener::new(
            SignalPrior::PowerLaw(spectrum.fit_power_law(0.02, 0.4).unwrap()),
            NoiseLevel::Variance(1e-5),
        ),
        Wiener::flat(1e-3),
        Wiener::new(SignalPrior::FitPowerLaw, NoiseLevel::Model(noise(1))),
        Wiener::new(SignalPrior::Spectrum(spectrum), NoiseLevel::Variance(1e-5))
            .boundary(Boundary::Mirror),
        Wiener::flat(1e-3).boundary(Boundary::Taper { width_px: 8 }),
    ];
    let blurred = convolve_periodic(&truth, &h).unwrap();
    for (i, w) in filters.iter().enumerate() {
        let prepared = w.prepare(&h, truth.dim()).unwrap();
        for seed in [3u64, 4] {
            let measured = noise(seed).apply(&blurred).unwrap();
            let (a, ra) = w.restore(&measured, &h).unwrap();
            let (b, rb) = prepared.restore(&measured).unwrap();
            let diff = (&a - &b).iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(
                diff < 1e-12,
                "filter {i}, seed {seed}: max difference {diff:e}"
            );
            assert!(
                (ra.residual - rb.residual).abs() < 1e-12,
                "filter {i}: residual"
            );
        }
    }
    let prepared = filters[0].prepare(&h, truth.dim()).unwrap();
    assert!(prepared.restore(&Array2::zeros((160, 144))).is_err());
}
