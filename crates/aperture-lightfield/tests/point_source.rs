//! Point sources in a telecentric x–z slice (128 planes × 1 row × 128
//! columns, 9 views even over ±α): the peak lands on the true plane, and
//! the axial elongation of backprojection follows `1/tan α`, shrinking after
//! SIRT, SART and CGLS.

use aperture_lightfield::geometry::{fan_slopes_x, telecentric_table};
use aperture_lightfield::operator::{LightFieldOperator, PlaneOptics};
use aperture_lightfield::{reconstruct, Method};
use ndarray::Array2;

const N: usize = 128;

fn setup(half_angle_deg: f64) -> LightFieldOperator {
    let heights: Vec<f64> = (0..N).map(|p| p as f64 - (N / 2) as f64).collect();
    let table = telecentric_table(&heights, &fan_slopes_x(9, half_angle_deg)).unwrap();
    LightFieldOperator::new((1, N), table, &vec![PlaneOptics::None; N]).unwrap()
}

fn point(z: usize, x: usize) -> Vec<Array2<f64>> {
    let mut v = vec![Array2::zeros((1, N)); N];
    v[z][[0, x]] = 1.0;
    v
}

/// Half width at half maximum through the peak along `axis` (0: depth, 1:
/// x), linear interpolation between samples; and the peak's plane.
fn hwhm(vol: &[Array2<f64>], axis: usize) -> (f64, usize) {
    let (mut pz, mut px, mut peak) = (0, 0, f64::NEG_INFINITY);
    for (z, p) in vol.iter().enumerate() {
        for (x, &v) in p.iter().enumerate() {
            if v > peak {
                (pz, px, peak) = (z, x, v);
            }
        }
    }
    let at = |i: isize| -> f64 {
        if i < 0 || i >= N as isize {
            return 0.0;
        }
        if axis == 0 {
            vol[i as usize][[0, px]]
        } else {
            vol[pz][[0, i as usize]]
        }
    };
    let c = if axis == 0 { pz } else { px } as isize;
    let side = |dir: isize| {
        let mut i = 0isize;
        while at(c + dir * (i + 1)) > peak / 2.0 && i < N as isize {
            i += 1;
        }
        let (a, b) = (at(c + dir * i), at(c + dir * (i + 1)));
        i as f64 + (a - peak / 2.0) / (a - b)
    };
    ((side(1) + side(-1)) / 2.0, pz)
}

#[test]
fn axial_elongation_follows_one_over_tan_alpha() {
    for (alpha, expected) in [
        (10.0f64, 1.0 / 10f64.to_radians().tan()),
        (20.0, 1.0 / 20f64.to_radians().tan()),
    ] {
        let op = setup(alpha);
        let truth = point(70, 60);
        let views = op.forward(&truth).unwrap();
        let bp = reconstruct(&op, &views, Method::Backproject, 0, false).unwrap();
        let (hz, pz) = hwhm(&bp.planes, 0);
        let (hx, _) = hwhm(&bp.planes, 1);
        let sart = reconstruct(&op, &views, Method::Sart { relaxation: 1.0 }, 10, true).unwrap();
        let cgls = reconstruct(&op, &views, Method::Cgls, 30, false).unwrap();
        let sirt = reconstruct(&op, &views, Method::Sirt { relaxation: 1.9 }, 100, true).unwrap();
        let (hz_sart, pz_sart) = hwhm(&sart.planes, 0);
        let (hz_cgls, pz_cgls) = hwhm(&cgls.planes, 0);
        let (hz_sirt, _) = hwhm(&sirt.planes, 0);
        println!(
            "±{alpha}°: backprojection axial HWHM {hz:.2} px (1/tan α = {expected:.2}), lateral {hx:.2}; SART-10 {hz_sart:.2}, SIRT-100 {hz_sirt:.2}, CGLS-30 {hz_cgls:.2}"
        );
        assert!(pz.abs_diff(70) <= 1 && pz_sart.abs_diff(70) <= 1 && pz_cgls.abs_diff(70) <= 1);
        assert!((hz / expected - 1.0).abs() < 0.25, "{hz} vs {expected}");
        assert!(
            hz_sart < 0.8 * hz && hz_sirt < 0.8 * hz && hz_cgls < hz,
            "{hz_sart} {hz_cgls} {hz_sirt} vs {hz}"
        );
    }
}

#[test]
fn iterations_reduce_the_data_residual() {
    let op = setup(15.0);
    let mut truth = point(40, 30);
    truth[90][[0, 100]] = 0.5;
    let views = op.forward(&truth).unwrap();
    let bp = reconstruct(&op, &views, Method::Backproject, 0, false).unwrap();
    let cg5 = reconstruct(&op, &views, Method::Cgls, 5, false).unwrap();
    let cg40 = reconstruct(&op, &views, Method::Cgls, 40, false).unwrap();
    assert!(
        cg40.relative_residual < cg5.relative_residual
            && cg5.relative_residual < bp.relative_residual
    );
    assert!(cg40.relative_residual < 0.05, "{}", cg40.relative_residual);
    assert!(reconstruct(&op, &views, Method::Sart { relaxation: 2.5 }, 1, false).is_err());
    assert!(reconstruct(&op, &views, Method::Cgls, 0, false).is_err());
}
