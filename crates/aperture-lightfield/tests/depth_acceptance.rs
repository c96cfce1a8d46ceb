//! Depth from a simulated 4×4 camera array (the acceptance design) of two
//! different textured scenes with real depth maps between 2 and 5 m, and a
//! three-plane scene.

mod common;
use aperture_lightfield::{estimate_depth, DepthSearch};
use common::*;
use ndarray::Array2;

fn run(scene: &Array2<f64>, z: &Array2<f64>, seed: u64) -> (f64, f64, f64) {
    let (frames, zq) = capture(scene, z, seed);
    let truth = lowres_depth(&zq);
    let tex = texture(scene);
    let a = array();
    let mut search = DepthSearch::between(1.8, 6.0);
    let refined = estimate_depth(&a, &frames, &search).unwrap();
    let (err, flagged) = median_error_textured_half(&refined.depth_m, &truth, &tex);
    search.refine = false;
    let plain = estimate_depth(&a, &frames, &search).unwrap();
    let (err_plain, _) = median_error_textured_half(&plain.depth_m, &truth, &tex);
    (err, flagged, err_plain)
}

#[test]
fn camera_image_on_a_smooth_depth_map() {
    let scene = aperture_io::images::embedded_camera().unwrap();
    let (h, w) = scene.dim();
    // a slanted, bent surface from 2 m (top left) to 5 m
    let z = Array2::from_shape_fn((h, w), |(i, j)| {
        let (u, v) = (i as f64 / h as f64, j as f64 / w as f64);
        2.0 + 3.0 * (0.55 * u + 0.45 * (0.5 - 0.5 * (std::f64::consts::PI * v).cos()))
    });
    let (err, flagged, plain) = run(&scene, &z, 3);
    println!("camera: median relative error {err:.4} (plain plane sweep {plain:.4}), flagged {flagged:.3}");
    assert!(err <= 0.02, "median relative depth error {err}");
    assert!(err < plain, "refined {err} vs plain {plain}");
}

#[test]
fn random_texture_on_a_depth_ramp_with_bumps() {
    let scene = cosine_texture((384, 384), 11);
    let z = Array2::from_shape_fn((384, 384), |(i, j)| {
        let (u, v) = (i as f64 / 384.0 - 0.5, j as f64 / 384.0 - 0.5);
        let bump = (-(u * u + v * v) / 0.03).exp();
        5.0 - 2.0 * (0.5 + v) - 1.0 * bump
    })
    .mapv(|z: f64| z.clamp(2.0, 5.0));
    let (err, flagged, plain) = run(&scene, &z, 5);
    println!("texture: median relative error {err:.4} (plain plane sweep {plain:.4}), flagged {flagged:.3}");
    assert!(err <= 0.02, "median relative depth error {err}");
    assert!(err < plain, "refined {err} vs plain {plain}");
}

/// Three fronto-parallel planes (columns thirds at 2.2, 3.1 and 4.6 m) of
/// the camera image: each plane's median depth within its disparity step
/// `z²·Δw` of the truth.
#[test]
fn three_planes_each_within_its_disparity_step() {
    let scene = aperture_io::images::embedded_camera().unwrap();
    let planes_m = [2.2, 3.1, 4.6];
    let z = Array2::from_shape_fn(scene.dim(), |(_, j)| {
        planes_m[(j * 3 / scene.ncols()).min(2)]
    });
    let (frames, _) = capture(&scene, &z, 9);
    let est = estimate_depth(&array(), &frames, &DepthSearch::between(1.8, 6.0)).unwrap();
    let step = est.step_per_m();
    let w = est.depth_m.ncols();
    for (p, &zp) in planes_m.iter().enumerate() {
        // the columns of the plane away from its edges (window and disparity)
        let (c0, c1) = (p * w / 3 + 8, (p + 1) * w / 3 - 8);
        let mut v: Vec<f64> = est
            .depth_m
            .columns()
            .into_iter()
            .skip(c0)
            .take(c1 - c0)
            .flat_map(|c| c.to_vec())
            .filter(|z| z.is_finite())
            .collect();
        v.sort_by(f64::total_cmp);
        let med = v[v.len() / 2];
        let tol = zp * zp * step;
        println!("plane {zp} m: median {med:.4} m, step {tol:.4} m");
        assert!((med - zp).abs() <= tol, "plane {zp}: {med} (step {tol})");
    }
}

/// A flat (textureless) region is flagged unknown, not guessed.
#[test]
fn textureless_pixels_are_flagged() {
    let mut scene = cosine_texture((256, 256), 2);
    scene.slice_mut(ndarray::s![64..192, 64..192]).fill(0.5);
    let z = Array2::from_elem((256, 256), 3.0);
    let (frames, _) = capture(&scene, &z, 1);
    let est = estimate_depth(&array(), &frames, &DepthSearch::between(1.8, 6.0)).unwrap();
    let inner = est.depth_m.slice(ndarray::s![24..40, 24..40]);
    let flagged = inner.iter().filter(|z| z.is_infinite()).count() as f64 / inner.len() as f64;
    let outer = est.depth_m.slice(ndarray::s![2..12, 2..60]);
    let good = outer
        .iter()
        .filter(|z| ((**z - 3.0) / 3.0).abs() < 0.03)
        .count() as f64
        / outer.len() as f64;
    println!("flat region flagged {flagged:.3}, textured border right {good:.3}");
    assert!(flagged > 0.95, "{flagged}");
    assert!(good > 0.9, "{good}");
}
