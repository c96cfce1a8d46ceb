//! Small image filters of the depth estimators: the box mean over a
//! `(2r+1)²` window (summed-area table, the window clipped at the border so
//! it averages only the pixels inside) and the 5-point Laplacian.

use ndarray::Array2;

/// Mean of `a` over the `(2r+1) × (2r+1)` window centred on each pixel, the
/// window clipped to the image (Crow 1984, summed-area tables).
pub fn box_mean(a: &Array2<f64>, r: usize) -> Array2<f64> {
    let (h, w) = a.dim();
    let mut sat = Array2::<f64>::zeros((h + 1, w + 1));
    for i in 0..h {
        let mut row = 0.0;
        for j in 0..w {
            row += a[[i, j]];
            sat[[i + 1, j + 1]] = sat[[i, j + 1]] + row;
        }
    }
    Array2::from_shape_fn((h, w), |(i, j)| {
        let (i0, i1) = (i.saturating_sub(r), (i + r + 1).min(h));
        let (j0, j1) = (j.saturating_sub(r), (j + r + 1).min(w));
        let s = sat[[i1, j1]] - sat[[i0, j1]] - sat[[i1, j0]] + sat[[i0, j0]];
        s / ((i1 - i0) * (j1 - j0)) as f64
    })
}

/// The 5-point Laplacian `4u − (left + right + up + down)` with the border
/// replicated.
pub fn laplacian(a: &Array2<f64>) -> Array2<f64> {
    let (h, w) = a.dim();
    Array2::from_shape_fn((h, w), |(i, j)| {
        let u = a[[i, j]];
        4.0 * u
            - a[[i.saturating_sub(1), j]]
            - a[[(i + 1).min(h - 1), j]]
            - a[[i, j.saturating_sub(1)]]
            - a[[i, (j + 1).min(w - 1)]]
    })
}

/// Offset `δ ∈ [−½, ½]` of the vertex of the parabola through
/// `(−1, c0), (0, c1), (1, c2)`: `δ = (c0 − c2) / (2·(c0 − 2c1 + c2))`
/// (0 when the three are not convex).
pub fn parabola_vertex(c0: f64, c1: f64, c2: f64) -> f64 {
    let curv = c0 - 2.0 * c1 + c2;
    if curv > 0.0 {
        ((c0 - c2) / (2.0 * curv)).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_mean_of_a_ramp_and_the_parabola_vertex() {
        let a = Array2::from_shape_fn((5, 6), |(i, j)| (i * 6 + j) as f64);
        let m = box_mean(&a, 1);
        assert!((m[[2, 2]] - a[[2, 2]]).abs() < 1e-12); // a linear ramp is its own mean
        assert!((m[[0, 0]] - (0.0 + 1.0 + 6.0 + 7.0) / 4.0).abs() < 1e-12);
        // (x − 0.3)² sampled at −1, 0, 1
        let f = |x: f64| (x - 0.3) * (x - 0.3);
        assert!((parabola_vertex(f(-1.0), f(0.0), f(1.0)) - 0.3).abs() < 1e-12);
        assert!(laplacian(&a)
            .iter()
            .skip(7)
            .take(4)
            .all(|v| v.abs() < 1e-12));
    }
}
