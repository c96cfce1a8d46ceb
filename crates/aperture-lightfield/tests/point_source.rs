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

/// CGLS minimises the residual over the Krylov space `K_k(AᵀA, Aᵀy)`, which
/// also holds the k-th SIRT (Landweber) iterate from zero: CGLS-k is never
/// worse, and on this limited-angle slice it is far better.
#[test]
fn cgls_beats_sirt_at_equal_iterations() {
    let op = setup(15.0);
    let mut truth = point(40, 30);
    truth[90][[0, 100]] = 0.5;
    truth[64][[0, 64]] = 0.7;
    let views = op.forward(&truth).unwrap();
    for k in [3, 10] {
        let cg = reconstruct(&op, &views, Method::Cgls, k, false)
            .unwrap()
            .relative_residual;
        let sirt = reconstruct(&op, &views, Method::Sirt { relaxation: 1.9 }, k, false)
            .unwrap()
            .relative_residual;
        println!("{k} iterations: CGLS {cg:.4}, SIRT {sirt:.4}");
        assert!(cg <= sirt + 1e-12, "{cg} vs {sirt}");
    }
}

fn dotv(a: &[Array2<f64>], b: &[Array2<f64>]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x * y).sum()).sum()
}

/// CGLS-k equals the Krylov optimum computed independently: the basis
/// `g, (AᵀA)g, (AᵀA)²g` (`g = Aᵀy`) and the 3×3 normal equations of
/// `min_c ‖A·V·c − y‖` solved by Cramer's rule.
#[test]
fn cgls_reaches_the_krylov_optimum() {
    let op = setup(15.0);
    let mut truth = point(40, 30);
    truth[90][[0, 100]] = 0.5;
    let y = op.forward(&truth).unwrap();
    let mut basis = vec![op.adjoint(&y).unwrap()];
    for _ in 1..3 {
        let next = op
            .adjoint(&op.forward(basis.last().unwrap()).unwrap())
            .unwrap();
        basis.push(next);
    }
    let av: Vec<Vec<Array2<f64>>> = basis.iter().map(|v| op.forward(v).unwrap()).collect();
    let m: Vec<Vec<f64>> = (0..3)
        .map(|i| (0..3).map(|j| dotv(&av[i], &av[j])).collect())
        .collect();
    let b: Vec<f64> = (0..3).map(|i| dotv(&av[i], &y)).collect();
    let det = |m: &Vec<Vec<f64>>| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    let c: Vec<f64> = (0..3)
        .map(|col| {
            let mut mc = m.clone();
            for r in 0..3 {
                mc[r][col] = b[r];
            }
            det(&mc) / d
        })
        .collect();
    let mut r: Vec<Array2<f64>> = y.clone();
    for (ci, avi) in c.iter().zip(&av) {
        for (r, a) in r.iter_mut().zip(avi) {
            r.scaled_add(-ci, a);
        }
    }
    let optimum = dotv(&r, &r).sqrt() / dotv(&y, &y).sqrt();
    let cg = reconstruct(&op, &y, Method::Cgls, 3, false)
        .unwrap()
        .relative_residual;
    println!("CGLS-3 residual {cg:.6}, Krylov optimum {optimum:.6}");
    assert!(
        (cg - optimum).abs() < 1e-6 * optimum.max(1e-3),
        "{cg} vs {optimum}"
    );
}
