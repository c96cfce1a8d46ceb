//! Image formation over depth (`aperture::imaging::formation`).

use aperture::dof;
use aperture::imaging::formation::{
    assign_layers, form_from_depth_map, form_from_planes, integrate_pixels, DepthPlane, Edges,
    FocusedLens, FormationOptions, LayerSpec,
};
use aperture::noise::NoiseModel;
use aperture::psf::system_psf;
use aperture::pupil::{PhaseTerm, Pupil};
use aperture::restore::convolve_periodic;
use aperture::system::System;
use aperture::{ErrorKind, Result};
use ndarray::Array2;
use std::cell::RefCell;

/// Scene spacing matching the PSFs below: λ·N/Q = 550 nm · 2 / 2.
const DX_M: f64 = 0.55e-6;
const FOCUS_M: f64 = 2.0;

/// f = 50 mm, N = 2 focused at 2 m: one wave of W20 is 7.04e-3 m⁻¹ of 1/z.
fn lens() -> FocusedLens {
    FocusedLens::new(0.05, 2.0, FOCUS_M, 550e-9)
}

/// Object distance with defocus `w` waves for [`lens`].
fn z_for(w: f64) -> f64 {
    let l = lens();
    let d = l.focal_length_m / l.f_number;
    1.0 / (8.0 * w * l.wavelength_m / (d * d) + 1.0 / FOCUS_M)
}

/// 64² defocused PSF, unit sum, centred at (32, 32).
fn psf(w: f64) -> Result<Array2<f64>> {
    let pupil = Pupil::circle().with(PhaseTerm::Defocus { w20_waves: w });
    Ok(system_psf(&System::new(550e-9, 0.05, 2.0, pupil, 32, 2.0), 0.0)?.data)
}

/// A textured radiance in [0.1, 0.9].
fn texture(n: usize) -> Array2<f64> {
    Array2::from_shape_fn((n, n), |(i, j)| {
        let (y, x) = (i as f64, j as f64);
        let checker = if (i / 8 + j / 8) % 2 == 0 {
            0.15
        } else {
            -0.15
        };
        0.5 + 0.2 * (0.31 * x + 0.17 * y).sin() + checker
    })
}

fn max_abs_diff(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    assert_eq!(a.dim(), b.dim());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn opts(occlusion: bool, edges: Edges) -> FormationOptions {
    FormationOptions {
        occlusion,
        edges,
        ..FormationOptions::default()
    }
}

/// `Σ_{p,q} h[p][q]·image[i − (p − c)][j − (q − c)]` by direct summation,
/// `c` the kernel centre `(rows/2, cols/2)`; outside the image the samples
/// wrap around (`periodic`) or are zero.
fn direct_convolution(image: &Array2<f64>, h: &Array2<f64>, periodic: bool) -> Array2<f64> {
    let (n, m) = (image.nrows() as isize, image.ncols() as isize);
    let (c_r, c_c) = ((h.nrows() / 2) as isize, (h.ncols() / 2) as isize);
    Array2::from_shape_fn(image.dim(), |(i, j)| {
        let mut s = 0.0;
        for ((p, q), w) in h.indexed_iter() {
            let (y, x) = (
                i as isize - (p as isize - c_r),
                j as isize - (q as isize - c_c),
            );
            if periodic {
                s += w * image[[y.rem_euclid(n) as usize, x.rem_euclid(m) as usize]];
            } else if (0..n).contains(&y) && (0..m).contains(&x) {
                s += w * image[[y as usize, x as usize]];
            }
        }
        s
    })
}

#[test]
fn single_layer_equals_plain_convolution() -> Result<()> {
    // the references are direct sums, independent of the FFT convolutions
    let n = 64;
    let image = texture(n);
    let depth = Array2::from_elem((n, n), z_for(1.5));
    let w = lens().w20_waves(depth[[0, 0]]);
    assert!((w - 1.5).abs() < 1e-9, "w20 {w}");
    let h = psf(w)?;
    let periodic = direct_convolution(&image, &h, true);
    let zero = direct_convolution(&image, &h, false);
    for occlusion in [true, false] {
        for (edges, reference) in [(Edges::Periodic, &periodic), (Edges::Zero, &zero)] {
            let out = form_from_depth_map(
                &image,
                &depth,
                DX_M,
                &lens(),
                &LayerSpec::EvenDiopters { count: 4 },
                &opts(occlusion, edges),
                &psf,
            )?;
            assert_eq!(out.layers.len(), 1);
            let d = max_abs_diff(&out.blurred, reference);
            println!("single layer, occlusion {occlusion}, {edges:?}: max |diff| = {d:.3e}");
            assert!(d <= 1e-12, "{d}");
            assert_eq!(out.clean, out.blurred);
            assert_eq!(out.measured, out.clean);
            assert_eq!(out.seed, None);
        }
    }
    Ok(())
}

#[test]
fn flux_is_conserved_without_occlusion() -> Result<()> {
    let n = 128;
    // depth ramps across the columns over ±2 waves: five layers
    let depth = Array2::from_shape_fn((n, n), |(_, j)| {
        z_for(-2.0 + 4.0 * j as f64 / (n - 1) as f64)
    });
    let spec = LayerSpec::EvenDiopters { count: 5 };
    let full = texture(n);
    // periodic edges: exact for any scene
    let out = form_from_depth_map(
        &full,
        &depth,
        DX_M,
        &lens(),
        &spec,
        &opts(false, Edges::Periodic),
        &psf,
    )?;
    assert_eq!(out.layers.len(), 5);
    let rel = (out.blurred.sum() - full.sum()).abs() / full.sum();
    println!("flux, periodic: relative error {rel:.3e}");
    assert!(rel <= 1e-9, "{rel}");

    // zero edges: conserved when the scene is black within half a PSF (32) of the borders
    let inner = Array2::from_shape_fn((n, n), |(i, j)| {
        if (40..88).contains(&i) && (40..88).contains(&j) {
            full[[i, j]]
        } else {
            0.0
        }
    });
    let out = form_from_depth_map(
        &inner,
        &depth,
        DX_M,
        &lens(),
        &spec,
        &opts(false, Edges::Zero),
        &psf,
    )?;
    let rel = (out.blurred.sum() - inner.sum()).abs() / inner.sum();
    println!("flux, zero edges, black border: relative error {rel:.3e}");
    assert!(rel <= 1e-9, "{rel}");

    // ... and loses the light blurred past the frame otherwise
    let out = form_from_depth_map(
        &full,
        &depth,
        DX_M,
        &lens(),
        &spec,
        &opts(false, Edges::Zero),
        &psf,
    )?;
    let loss = 1.0 - out.blurred.sum() / full.sum();
    println!("flux, zero edges, full scene: relative loss {loss:.3e}");
    assert!(loss > 1e-3, "{loss}");
    Ok(())
}

#[test]
fn occlusion_blocks_the_far_layer_behind_an_opaque_square() -> Result<()> {
    let n = 128;
    let (w_far, w_near) = (-2.0, 2.0);
    let far = DepthPlane {
        distance_m: z_for(w_far),
        radiance: texture(n).mapv(|v| 0.2 + 0.6 * v),
        alpha: Array2::ones((n, n)),
    };
    let inside = |i: usize, j: usize| (16..112).contains(&i) && (16..112).contains(&j);
    let alpha = Array2::from_shape_fn((n, n), |(i, j)| if inside(i, j) { 1.0 } else { 0.0 });
    let near = DepthPlane {
        distance_m: z_for(w_near),
        radiance: Array2::from_elem((n, n), 0.9),
        alpha: alpha.clone(),
    };
    // near plane's own blurred light
    let near_alone = convolve_periodic(&alpha.mapv(|a| 0.9 * a), &psf(w_near)?)?;
    // given near first: the module sorts far to near
    let planes = [near, far];
    let with = form_from_planes(&planes, DX_M, &lens(), &opts(true, Edges::Periodic), &psf)?;
    let without = form_from_planes(&planes, DX_M, &lens(), &opts(false, Edges::Periodic), &psf)?;
    assert!(with.layers[0].w20_waves < 0.0 && with.layers[1].w20_waves > 0.0);
    assert!((with.layers[1].w20_waves - w_near).abs() < 1e-9);

    // more than half a PSF (32 samples) inside the square's edge: rows/cols 49..79
    let (mut leak_with, mut min_leak_without, mut centre_dev) = (0.0_f64, f64::INFINITY, 0.0_f64);
    for i in 49..79 {
        for j in 49..79 {
            leak_with = leak_with.max((with.blurred[[i, j]] - near_alone[[i, j]]).abs());
            min_leak_without = min_leak_without.min(without.blurred[[i, j]] - near_alone[[i, j]]);
            centre_dev = centre_dev.max((near_alone[[i, j]] - 0.9).abs());
        }
    }
    println!(
        "occlusion: |with − near| ≤ {leak_with:.3e}; without − near ≥ {min_leak_without:.4}; \
         |near blurred − 0.9| ≤ {centre_dev:.3e}"
    );
    assert!(leak_with <= 1e-6, "{leak_with}");
    assert!(centre_dev <= 1e-9, "{centre_dev}");
    // the far layer's radiance is ≥ 0.2 + 0.6·0.1 = 0.26 everywhere
    assert!(min_leak_without > 0.2, "{min_leak_without}");
    // outside the square and its blur the background is untouched by occlusion
    let far_alone = convolve_periodic(&planes[1].radiance, &psf(w_far)?)?;
    let d = (with.blurred[[2, 2]] - far_alone[[2, 2]]).abs();
    let near_at_corner = near_alone[[2, 2]];
    println!("corner: |with − far| = {d:.3e}, near light there {near_at_corner:.3e}");
    assert!(d < 0.05, "{d}");
    Ok(())
}

#[test]
fn pixel_integration_of_a_constant() -> Result<()> {
    let c = 0.37;
    let img = Array2::from_elem((128, 128), c);
    let out = integrate_pixels(&img, 4)?;
    assert_eq!(out.dim(), (32, 32));
    let d = out.iter().map(|v| (v - c).abs()).fold(0.0, f64::max);
    println!("integrate_pixels(4) of {c}: max |diff| = {d:.3e}");
    assert!(d <= 1e-15, "{d}");
    // block means of a ramp
    let ramp = Array2::from_shape_fn((8, 8), |(i, j)| (i * 8 + j) as f64);
    let r = integrate_pixels(&ramp, 4)?;
    assert!((r[[0, 0]] - 13.5).abs() < 1e-12 && (r[[1, 1]] - 49.5).abs() < 1e-12);
    assert_eq!(
        integrate_pixels(&img, 3).map_err(|e| e.kind()),
        Err(ErrorKind::BadInput)
    );
    assert_eq!(
        integrate_pixels(&img, 0).map_err(|e| e.kind()),
        Err(ErrorKind::BadInput)
    );

    // through the whole chain: a constant scene stays constant at pitch 4·dx
    let depth = Array2::from_shape_fn((128, 128), |(i, _)| z_for(if i < 64 { 1.0 } else { -1.0 }));
    let o = FormationOptions {
        occlusion: false,
        pixel_factor: 4,
        ..FormationOptions::default()
    };
    let f = form_from_depth_map(
        &img,
        &depth,
        DX_M,
        &lens(),
        &LayerSpec::EvenDiopters { count: 2 },
        &o,
        &psf,
    )?;
    let d = f.clean.iter().map(|v| (v - c).abs()).fold(0.0, f64::max);
    println!("formation with pixel_factor 4 of {c}: max |diff| = {d:.3e}");
    assert_eq!(f.clean.dim(), (32, 32));
    assert!(d <= 1e-12, "{d}");
    assert!((f.pixel_pitch_m - 4.0 * DX_M).abs() < 1e-20);
    Ok(())
}

#[test]
fn noise_is_applied_with_the_seed() -> Result<()> {
    let n = 128;
    let image = texture(n);
    let depth = Array2::from_shape_fn((n, n), |(i, j)| z_for(if i + j < n { 0.5 } else { -1.0 }));
    let spec = LayerSpec::EvenDiopters { count: 3 };
    let noise = NoiseModel::new(1e4, 5.0, 12, 42)?;
    let run = |seed: u64| {
        let o = FormationOptions {
            pixel_factor: 2,
            noise: Some(noise.with_seed(seed)),
            ..FormationOptions::default()
        };
        form_from_depth_map(&image, &depth, DX_M, &lens(), &spec, &o, &psf)
    };
    let (a, b, c) = (run(42)?, run(42)?, run(43)?);
    assert_eq!(a.seed, Some(42));
    assert_eq!(a.measured, b.measured);
    assert_ne!(a.measured, c.measured);
    assert_eq!(a.clean, c.clean);
    // exactly the crate's noise chain on the clean frame
    assert_eq!(a.measured, noise.apply(&a.clean.mapv(|v| v.max(0.0)))?);
    // and of the predicted size
    let (mut err2, mut var) = (0.0, 0.0);
    for (m, s) in a.measured.iter().zip(&a.clean) {
        err2 += (m - s).powi(2);
        var += noise.noise_variance_normalised(*s);
    }
    let ratio = (err2 / var).sqrt();
    println!("noise: rms / predicted = {ratio:.4}");
    assert!((ratio - 1.0).abs() < 0.1, "{ratio}");
    Ok(())
}

#[test]
fn layer_assignment_and_w20() -> Result<()> {
    let l = lens();
    let layers = [z_for(1.0), FOCUS_M, z_for(-1.0)];
    // a map with depths scattered inside each layer's bin (±0.3 wave)
    let offsets = [-0.3, -0.1, 0.0, 0.2, 0.3];
    let waves = [1.0, 0.0, -1.0];
    let depth = Array2::from_shape_fn((15, 5), |(i, j)| z_for(waves[i / 5] + offsets[j]));
    let a = assign_layers(&depth, &LayerSpec::Distances(layers.to_vec()))?;
    // far to near
    assert_eq!(a.distances_m, vec![z_for(-1.0), FOCUS_M, z_for(1.0)]);
    assert_eq!(a.pixels, vec![25, 25, 25]);
    for ((i, _), &k) in a.index.indexed_iter() {
        assert_eq!(k, 2 - i / 5, "row {i}");
    }
    // the W20 each pixel gets is its layer's
    let calls = RefCell::new(Vec::new());
    let recording = |w: f64| {
        calls.borrow_mut().push(w);
        psf(w)
    };
    let image = Array2::from_elem((64, 64), 0.5);
    let big_depth = Array2::from_shape_fn((64, 64), |(i, j)| depth[[i % 15, j % 5]]);
    let out = form_from_depth_map(
        &image,
        &big_depth,
        DX_M,
        &l,
        &LayerSpec::Distances(layers.to_vec()),
        &FormationOptions::default(),
        &recording,
    )?;
    let w: Vec<f64> = out.layers.iter().map(|x| x.w20_waves).collect();
    println!("layer W20s (far → near): {w:?}");
    assert_eq!(*calls.borrow(), w);
    assert_eq!(w[1], 0.0); // exactly in focus
    for (info, &z) in out.layers.iter().zip(&a.distances_m) {
        assert_eq!(info.distance_m, z);
        assert_eq!(
            info.w20_waves,
            dof::w20_waves(0.05, 2.0, FOCUS_M, z, 550e-9)
        );
    }
    assert!(w[0] < 0.0 && w[2] > 0.0); // far negative, near positive
    assert!((w[0] + 1.0).abs() < 1e-9 && (w[2] - 1.0).abs() < 1e-9);
    let idx = out.layer_index.as_ref().map(|m| m[[7, 3]]);
    assert_eq!(idx, Some(1)); // row 7 % 15 = 7 is in the focus bin

    // even spacing in 1/z with both ends included; a depth on a bin edge goes far
    let edge = 1.0 / (0.5 * (1.0 / z_for(-1.0) + 1.0 / FOCUS_M));
    let d2 = Array2::from_shape_vec((1, 4), vec![z_for(-1.0), edge, FOCUS_M, z_for(1.0)])
        .map_err(|e| aperture::Error::invalid("test", e, "shape"))?;
    let e = assign_layers(&d2, &LayerSpec::EvenDiopters { count: 3 })?;
    assert_eq!(e.distances_m[0], z_for(-1.0));
    assert_eq!(e.distances_m[2], z_for(1.0));
    let q: Vec<f64> = e.distances_m.iter().map(|z| 1.0 / z).collect();
    assert!(((q[1] - q[0]) - (q[2] - q[1])).abs() < 1e-12);
    assert!((e.distances_m[1] - FOCUS_M).abs() < 1e-9);
    assert_eq!(e.index.row(0).to_vec(), vec![0, 0, 1, 2]);
    Ok(())
}

#[test]
fn bad_inputs_are_errors() {
    let img = Array2::from_elem((32, 32), 0.5);
    let depth = Array2::from_elem((32, 32), FOCUS_M);
    let spec = LayerSpec::EvenDiopters { count: 2 };
    let o = FormationOptions::default();
    let kind = |r: Result<_>| {
        r.map(|_: aperture::imaging::formation::FormedImage| ())
            .map_err(|e| e.kind())
    };
    let bad = Err(ErrorKind::BadInput);
    // PSF (64²) larger than the scene (32²)
    assert_eq!(
        kind(form_from_depth_map(
            &img,
            &depth,
            DX_M,
            &lens(),
            &spec,
            &o,
            &psf
        )),
        bad
    );
    let small = |_: f64| Ok(Array2::from_elem((5, 5), 0.04));
    assert!(form_from_depth_map(&img, &depth, DX_M, &lens(), &spec, &o, &small).is_ok());
    let negative = |_: f64| Ok(Array2::from_elem((5, 5), -0.04));
    assert_eq!(
        kind(form_from_depth_map(
            &img,
            &depth,
            DX_M,
            &lens(),
            &spec,
            &o,
            &negative
        )),
        bad
    );
    let mut d = depth.clone();
    d[[3, 3]] = -1.0;
    assert_eq!(
        kind(form_from_depth_map(
            &img,
            &d,
            DX_M,
            &lens(),
            &spec,
            &o,
            &small
        )),
        bad
    );
    d[[3, 3]] = f64::NAN;
    assert_eq!(
        kind(form_from_depth_map(
            &img,
            &d,
            DX_M,
            &lens(),
            &spec,
            &o,
            &small
        )),
        bad
    );
    let mut i2 = img.clone();
    i2[[0, 0]] = 1.5;
    assert_eq!(
        kind(form_from_depth_map(
            &i2,
            &depth,
            DX_M,
            &lens(),
            &spec,
            &o,
            &small
        )),
        bad
    );
    assert_eq!(
        kind(form_from_depth_map(
            &img,
            &Array2::from_elem((32, 31), 1.0),
            DX_M,
            &lens(),
            &spec,
            &o,
            &small
        )),
        bad
    );
    assert_eq!(
        kind(form_from_depth_map(
            &img,
            &depth,
            0.0,
            &lens(),
            &spec,
            &o,
            &small
        )),
        bad
    );
    let zero = LayerSpec::EvenDiopters { count: 0 };
    assert_eq!(
        kind(form_from_depth_map(
            &img,
            &depth,
            DX_M,
            &lens(),
            &zero,
            &o,
            &small
        )),
        bad
    );
    let dup = LayerSpec::Distances(vec![1.0, 1.0]);
    assert_eq!(
        kind(form_from_depth_map(
            &img,
            &depth,
            DX_M,
            &lens(),
            &dup,
            &o,
            &small
        )),
        bad
    );
    let bad_lens = FocusedLens::new(0.05, 0.0, FOCUS_M, 550e-9);
    assert_eq!(
        kind(form_from_depth_map(
            &img, &depth, DX_M, &bad_lens, &spec, &o, &small
        )),
        bad
    );
    assert_eq!(kind(form_from_planes(&[], DX_M, &lens(), &o, &small)), bad);
    // infinity is a valid depth and focus
    let inf_lens = FocusedLens::new(0.05, 2.0, f64::INFINITY, 550e-9);
    let inf = Array2::from_elem((32, 32), f64::INFINITY);
    let out = form_from_depth_map(&img, &inf, DX_M, &inf_lens, &spec, &o, &small);
    assert_eq!(out.map(|f| f.layers[0].w20_waves), Ok(0.0));
}
