//! Pupil samplings, in normalised entrance-pupil coordinates (unit circle).

/// How the entrance pupil is sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// `n` samples at `linspace(−1, 1, n)` in each axis, kept where
    /// `x² + y² ≤ 1` (n = 128 keeps 12,644).
    Uniform(usize),
    /// The centre plus rings i = 1..=rings at radius i/rings with 6i equally
    /// spaced points starting on +x (1 + 3·rings·(rings + 1) points).
    Hexapolar(usize),
}

impl Sampling {
    /// The sample points `[x, y]`.
    pub fn points(&self) -> Vec<[f64; 2]> {
        match *self {
            Sampling::Uniform(n) => uniform(n),
            Sampling::Hexapolar(rings) => hexapolar(rings),
        }
    }
}

/// Coordinate of sample `j` of `n` on the pixel-centred grid of the OPD maps
/// and the core's pupil maps, `x_j = (2j − (n−1))/n`.
pub fn pixel_centre(j: usize, n: usize) -> f64 {
    (2.0 * j as f64 - (n as f64 - 1.0)) / n as f64
}

fn uniform(n: usize) -> Vec<[f64; 2]> {
    if n < 2 {
        return vec![[0.0, 0.0]];
    }
    // sample j sits at (2j − (n−1))/(n−1): the circle test in integers is exact
    let m = (n - 1) as i64;
    let mut out = Vec::with_capacity(n * n * 4 / 5);
    for i in 0..n as i64 {
        let b = 2 * i - m;
        for j in 0..n as i64 {
            let a = 2 * j - m;
            if a * a + b * b <= m * m {
                out.push([a as f64 / m as f64, b as f64 / m as f64]);
            }
        }
    }
    out
}

fn hexapolar(rings: usize) -> Vec<[f64; 2]> {
    let mut out = vec![[0.0, 0.0]];
    for i in 1..=rings {
        let r = i as f64 / rings as f64;
        let k = 6 * i;
        for q in 0..k {
            let th = std::f64::consts::TAU * q as f64 / k as f64;
            out.push([r * th.cos(), r * th.sin()]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_128_keeps_12644_points() {
        assert_eq!(Sampling::Uniform(128).points().len(), 12_644);
    }

    #[test]
    fn uniform_keeps_the_points_on_the_rim() {
        // n = 3: the centre and the four points (±1, 0), (0, ±1) on the circle
        assert_eq!(Sampling::Uniform(3).points().len(), 5);
    }

    #[test]
    fn hexapolar_counts_and_radii() {
        let p = Sampling::Hexapolar(6).points();
        assert_eq!(p.len(), 1 + 3 * 6 * 7);
        let rmax = p.iter().map(|q| q[0].hypot(q[1])).fold(0.0, f64::max);
        assert!((rmax - 1.0).abs() < 1e-15);
    }
}
