//! The sky in the TOMBO capture: a range of `+inf` (the `DepthMap` rule:
//! distances > 0, `+inf` for a point at infinity) has no parallax, so a
//! scene half at infinity is captured with the designed shifts there.

use aperture::superres::{
    parallax_shifts_px, simulate, simulate_with_depth, MultiFrameOperator, Parallax, Shift,
    TomboDesign,
};
use ndarray::Array2;

#[test]
fn infinite_range_has_zero_parallax_and_bad_ranges_are_refused() {
    let s = parallax_shifts_px(&[(1e-3, 0.0), (-2e-3, 3e-3)], 2e-3, f64::INFINITY, 5e-6).unwrap();
    assert!(s.iter().all(|p| p.dx_px == 0.0 && p.dy_px == 0.0), "{s:?}");
    for bad in [0.0, -1.0, f64::NAN, f64::NEG_INFINITY] {
        assert!(
            parallax_shifts_px(&[(1e-3, 0.0)], 2e-3, bad, 5e-6).is_err(),
            "{bad}"
        );
    }
}

#[test]
fn sky_pixels_are_captured_with_the_designed_shifts() {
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
    // all sky: exactly the capture without depth
    let sky = Array2::from_elem(fine, f64::INFINITY);
    let a = simulate_with_depth(&d, &scene, &sky, &par).unwrap();
    let b = simulate(&d, &scene).unwrap();
    for (x, y) in a.frames.iter().zip(&b.frames) {
        assert!((x - y).iter().all(|v| v.abs() < 1e-12));
    }
    // left half at 1 m, right half sky: the sum of the two layers, the sky's
    // with the designed shifts alone (direct sum of the two layer captures)
    let depth = Array2::from_shape_fn(
        fine,
        |(_, j)| if j < fine.1 / 2 { 1.0 } else { f64::INFINITY },
    );
    let cap = simulate_with_depth(&d, &scene, &depth, &par).unwrap();
    let near = Array2::from_shape_fn(
        fine,
        |(i, j)| if j < fine.1 / 2 { scene[[i, j]] } else { 0.0 },
    );
    let far = &scene - &near;
    let designed = d.shifts();
    let at_1m: Vec<Shift> = designed
        .iter()
        .zip(parallax_shifts_px(&par.baselines_m, 2e-3, 1.0, 5e-6).unwrap())
        .map(|(s, p)| Shift::new(s.dx_px + p.dx_px, s.dy_px + p.dy_px))
        .collect();
    let frames = |shifts: &[Shift], img: &Array2<f64>| {
        MultiFrameOperator::new(d.lowres, 2, 1.0, shifts, &d.optics())
            .unwrap()
            .frames_of(img)
            .unwrap()
    };
    let (n, f) = (frames(&at_1m, &near), frames(&designed, &far));
    for k in 0..4 {
        let e = &cap.frames[k] - &n[k] - &f[k];
        assert!(e.iter().all(|v| v.abs() < 1e-12), "frame {k}");
    }
    assert!(simulate_with_depth(&d, &scene, &Array2::from_elem(fine, f64::NAN), &par).is_err());
}
