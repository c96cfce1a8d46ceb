//! Scenes of the acceptance tests: a fine-grid scene with a depth map,
//! captured by the TOMBO simulator of the core (the frames
//! `aperture multiaperture simulate --depth` writes) with the 4×4 array of
//! the acceptance design (lens pitch 2.5 mm, F = 20 mm, M = 0.25, so
//! f = 5 mm; Δ = 1.5·λ·N = 1.65 µm at 550 nm, f/2; 40 dB).
#![allow(dead_code)]

use aperture::imaging::formation::{assign_layers, LayerSpec};
use aperture::superres::{simulate_with_depth, Parallax, TomboDesign};
use aperture_lightfield::LensletArray;
use ndarray::Array2;

pub const PITCH_M: f64 = 2.5e-3;
pub const FOCAL_M: f64 = 0.25 * 20e-3;
pub const DELTA_M: f64 = 1.5 * 550e-9 * 2.0;

pub fn array() -> LensletArray {
    LensletArray::new(4, PITCH_M, FOCAL_M, DELTA_M, true).unwrap()
}

/// Frames of a fine scene (`4·m × 4·n`) at the ranges `z_m` (quantised to
/// 64 layers even in 1/z, as the simulate workflow does), and the ranges
/// actually simulated.
pub fn capture(
    scene: &Array2<f64>,
    z_m: &Array2<f64>,
    seed: u64,
) -> (Vec<Array2<f64>>, Array2<f64>) {
    let layers = assign_layers(z_m, &LayerSpec::EvenDiopters { count: 64 }).unwrap();
    let z = layers.index.mapv(|k| layers.distances_m[k]);
    let (h, w) = scene.dim();
    let design = TomboDesign::acceptance((h / 4, w / 4), seed);
    let par = Parallax::grid(4, PITCH_M, FOCAL_M, DELTA_M);
    let cap = simulate_with_depth(&design, scene, &z, &par).unwrap();
    (cap.frames, z)
}

/// The range of each sub-image pixel: `1/mean(1/z)` over its 4×4 block.
pub fn lowres_depth(z: &Array2<f64>) -> Array2<f64> {
    let (h, w) = z.dim();
    Array2::from_shape_fn((h / 4, w / 4), |(i, j)| {
        let mut s = 0.0;
        for a in 0..4 {
            for b in 0..4 {
                s += 1.0 / z[[4 * i + a, 4 * j + b]];
            }
        }
        16.0 / s
    })
}

/// Local standard deviation of the sub-image-grid scene over 5×5 windows:
/// the texture that matching needs.
pub fn texture(scene: &Array2<f64>) -> Array2<f64> {
    let lo = aperture::superres::simulate::box_downsample(scene, 4).unwrap();
    let (h, w) = lo.dim();
    Array2::from_shape_fn((h, w), |(i, j)| {
        let (mut s, mut s2, mut n) = (0.0, 0.0, 0.0);
        for a in i.saturating_sub(2)..(i + 3).min(h) {
            for b in j.saturating_sub(2)..(j + 3).min(w) {
                s += lo[[a, b]];
                s2 += lo[[a, b]] * lo[[a, b]];
                n += 1.0;
            }
        }
        f64::max(s2 / n - (s / n) * (s / n), 0.0).sqrt()
    })
}

/// Median relative depth error over the textured half of the pixels (the
/// half of highest [`texture`]); unknown pixels count as failures
/// (infinite error). Also returns the fraction of that half flagged.
pub fn median_error_textured_half(
    est: &Array2<f64>,
    truth: &Array2<f64>,
    tex: &Array2<f64>,
) -> (f64, f64) {
    let mut t: Vec<f64> = tex.iter().copied().collect();
    t.sort_by(f64::total_cmp);
    let cut = t[t.len() / 2];
    let mut errs: Vec<f64> = est
        .iter()
        .zip(truth)
        .zip(tex)
        .filter(|(_, &x)| x >= cut)
        .map(|((e, z), _)| {
            if e.is_finite() {
                (e - z).abs() / z
            } else {
                f64::INFINITY
            }
        })
        .collect();
    let flagged = errs.iter().filter(|e| e.is_infinite()).count() as f64 / errs.len() as f64;
    errs.sort_by(f64::total_cmp);
    (errs[errs.len() / 2], flagged)
}

/// A band-limited random texture in [0, 1] (sum of random cosines), a
/// scene unlike the camera image.
pub fn cosine_texture(dim: (usize, usize), seed: u64) -> Array2<f64> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let waves: Vec<(f64, f64, f64)> = (0..40)
        .map(|_| {
            let f = rng.random_range(0.01..0.08);
            let a = rng.random_range(0.0..std::f64::consts::TAU);
            (
                f * a.cos(),
                f * a.sin(),
                rng.random_range(0.0..std::f64::consts::TAU),
            )
        })
        .collect();
    let raw = Array2::from_shape_fn(dim, |(i, j)| {
        waves
            .iter()
            .map(|(fx, fy, ph)| {
                (std::f64::consts::TAU * (fx * j as f64 + fy * i as f64) + ph).cos()
            })
            .sum::<f64>()
    });
    let (lo, hi) = raw
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    raw.mapv(|v| (v - lo) / (hi - lo))
}
