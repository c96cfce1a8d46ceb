//! User-supplied maps (amplitude masks, phase maps) on the normalised pupil square.

use ndarray::Array2;

/// A 2D map spanning the normalised square `[−1, 1]²`, pixel-centred
/// (`x_j = (j − (n−1)/2)·2/n`), evaluated by bilinear interpolation.
/// Outside the square the map is 0. At its own sample positions (to 1e-9 of
/// a sample) it returns the samples themselves, so that a pupil sampled on
/// the map's grid carries the map exactly (a 0/1 mask stays 0 where it is
/// 0, not a rounding residue of its neighbours).
#[derive(Debug, Clone, PartialEq)]
pub struct SampledMap {
    /// The samples `[row][column] = [y][x]`.
    pub data: Array2<f64>,
}

impl SampledMap {
    /// Bilinear value at normalised `(x, y)`.
    pub fn sample(&self, x: f64, y: f64) -> f64 {
        let (rows, cols) = self.data.dim();
        if rows == 0 || cols == 0 || x.abs() > 1.0 || y.abs() > 1.0 {
            return 0.0;
        }
        // continuous index of (x, y): j = x·n/2 + (n−1)/2
        let snap = |f: f64| {
            let r = f.round();
            if (f - r).abs() < 1e-9 {
                r
            } else {
                f
            }
        };
        let fj =
            snap(x * cols as f64 / 2.0 + (cols as f64 - 1.0) / 2.0).clamp(0.0, (cols - 1) as f64);
        let fi =
            snap(y * rows as f64 / 2.0 + (rows as f64 - 1.0) / 2.0).clamp(0.0, (rows - 1) as f64);
        let (j0, i0) = (fj.floor() as usize, fi.floor() as usize);
        let (j1, i1) = ((j0 + 1).min(cols - 1), (i0 + 1).min(rows - 1));
        let (tx, ty) = (fj - j0 as f64, fi - i0 as f64);
        let d = &self.data;
        let top = d[[i0, j0]] * (1.0 - tx) + d[[i0, j1]] * tx;
        let bottom = d[[i1, j0]] * (1.0 - tx) + d[[i1, j1]] * tx;
        top * (1.0 - ty) + bottom * ty
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_grid_reproduces_samples() {
        let data = Array2::from_shape_fn((4, 4), |(i, j)| (i * 4 + j) as f64);
        let m = SampledMap { data: data.clone() };
        for i in 0..4 {
            for j in 0..4 {
                let x = (j as f64 - 1.5) * 0.5;
                let y = (i as f64 - 1.5) * 0.5;
                assert!((m.sample(x, y) - data[[i, j]]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn a_mask_on_its_own_grid_is_exact() {
        // n = 152: x_j = (2j − 151)/152 is not exact in binary, so plain
        // bilinear weights leave residues of the neighbours
        let n = 152;
        let data = Array2::from_shape_fn((n, n), |(i, j)| f64::from((i + j) % 3 == 0));
        let m = SampledMap { data: data.clone() };
        for i in 0..n {
            for j in 0..n {
                let (x, y) = (
                    crate::pupil::normalised_coordinate(j, n),
                    crate::pupil::normalised_coordinate(i, n),
                );
                assert_eq!(m.sample(x, y), data[[i, j]], "sample ({i}, {j})");
            }
        }
    }
}
