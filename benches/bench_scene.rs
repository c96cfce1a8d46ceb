//! The synthetic scene shared by the restoration and superresolution
//! benches, defined identically in `bench/peers_restore.py` and
//! `bench/peers_superres.py`: `0.5 + 0.2·sin(2πi/97)·cos(2πj/61) +
//! 0.1·sin(2π(i + 2j)/37)`, plus 0.15 on the dark squares of a checkerboard of
//! 128-pixel blocks (values in [0.2, 0.95]).

use ndarray::Array2;
use std::f64::consts::PI;

/// The scene on an `n × n` grid.
pub fn scene(n: usize) -> Array2<f64> {
    Array2::from_shape_fn((n, n), |(i, j)| {
        let (y, x) = (i as f64, j as f64);
        let block = if ((i / 128) + (j / 128)) % 2 == 0 {
            0.15
        } else {
            0.0
        };
        0.5 + 0.2 * (2.0 * PI * y / 97.0).sin() * (2.0 * PI * x / 61.0).cos()
            + 0.1 * (2.0 * PI * (y + 2.0 * x) / 37.0).sin()
            + block
    })
}
