//! The parallel-beam Radon transform `R` of scikit-image's `radon(…,
//! circle=True)` and its exact adjoint `Rᵀ`.
//!
//! ## Forward
//! For the angle `θ` (`c = cos θ`, `s = sin θ`), an `N×N` image `f` and
//! the centre `m = N/2` (integer division), the projection at detector
//! `d` (offset `t = d − m`) is the sum over the rows `r` (offset
//! `u = r − m`) of the image rotated by `θ` about `m`:
//!
//! `p_θ(d) = Σ_r f̃(row = m − s·t + c·u, col = m + c·t + s·u)`,
//!
//! where `f̃` is the bilinear interpolant of `f`, zero outside the array
//! (each of the four neighbours outside the array counts as 0). This is
//! scikit-image's `warp` of the image by the rotation matrix followed by a
//! sum over axis 0 (Kak & Slaney ch. 3, eq. 2 sampled on the rotated grid).
//!
//! ## Adjoint
//! `R` is a sparse matrix with at most four entries (the bilinear weights)
//! per sample of the rotated grid; `Rᵀ` scatters each projection value back
//! into the same four pixels with the same weights, so `⟨R f, g⟩ = ⟨f, Rᵀ g⟩`
//! holds to rounding (the dot-product test below checks it to 1e-12
//! relative). Angles run in parallel (rayon); the adjoint sums a fixed
//! number of partial images in a fixed order, so results do not depend on
//! the thread count.

use crate::geometry::{central_square, check_sinogram, Angles};
use crate::kernels::{self, LineCoef};
use aperture::Result;
use ndarray::{Array2, ArrayView2};
use rayon::prelude::*;

/// Partial images summed by the adjoint (fixed, for reproducible sums).
const ADJOINT_CHUNKS: usize = 8;

/// The range of `j` (clipped to `0..n`) for which `a + b·j` lies in
/// `(−1, n)`, widened by one sample on each side (the taps check bounds).
fn clip_range(a: f64, b: f64, n: usize) -> (usize, usize) {
    let nf = n as f64;
    if b.abs() < 1e-12 {
        return if a > -1.0 && a < nf { (0, n) } else { (0, 0) };
    }
    let (x0, x1) = ((-1.0 - a) / b, (nf - a) / b);
    let (lo, hi) = if x0 < x1 { (x0, x1) } else { (x1, x0) };
    let lo = lo.floor().max(0.0) as usize;
    let hi = (hi.ceil() + 1.0).clamp(0.0, nf) as usize;
    (lo.min(n), hi)
}

/// One sample of the rotated grid: its upper-left neighbour `(r0, c0)` and
/// the bilinear weights of `(r0, c0)`, `(r0, c0+1)`, `(r0+1, c0)`, `(r0+1, c0+1)`.
struct Sample {
    r0: isize,
    c0: isize,
    w: [f64; 4],
}

impl Sample {
    #[inline(always)]
    fn at(row: f64, col: f64) -> Self {
        // floor by truncation of a positive number (row, col > −2 on the
        // clipped range; `f64::floor` is a library call on baseline x86-64)
        let (rt, ct) = ((row + 2.0) as isize, (col + 2.0) as isize);
        let (fr, fc) = (row + 2.0 - rt as f64, col + 2.0 - ct as f64);
        Sample {
            r0: rt - 2,
            c0: ct - 2,
            w: [
                (1.0 - fr) * (1.0 - fc),
                (1.0 - fr) * fc,
                fr * (1.0 - fc),
                fr * fc,
            ],
        }
    }

    /// The interior case (all four neighbours in the `n×n` array): the
    /// index of the upper-left one.
    #[inline(always)]
    fn interior(&self, n: usize) -> Option<usize> {
        let last = n as isize - 1;
        (self.r0 >= 0 && self.c0 >= 0 && self.r0 < last && self.c0 < last)
            .then(|| self.r0 as usize * n + self.c0 as usize)
    }

    /// Calls `f(pixel, weight)` for the neighbours inside the array.
    #[inline(always)]
    fn edge_taps(&self, n: usize, mut f: impl FnMut(usize, f64)) {
        let last = n as isize - 1;
        for (k, (dr, dc)) in [(0, 0), (0, 1), (1, 0), (1, 1)].into_iter().enumerate() {
            let (ri, ci) = (self.r0 + dr, self.c0 + dc);
            if ri >= 0 && ci >= 0 && ri <= last && ci <= last {
                f(ri as usize * n + ci as usize, self.w[k]);
            }
        }
    }

    /// The interpolated value of `image` at the sample.
    #[inline(always)]
    fn value(&self, image: &[f64], n: usize) -> f64 {
        let w = &self.w;
        match self.interior(n) {
            Some(p) => {
                let (top, bottom) = (&image[p..p + 2], &image[p + n..p + n + 2]);
                (w[0] * top[0] + w[1] * top[1]) + (w[2] * bottom[0] + w[3] * bottom[1])
            }
            None => {
                let mut v = 0.0;
                self.edge_taps(n, |q, wq| v += wq * image[q]);
                v
            }
        }
    }

    /// Adds `g` times the weights to the four neighbours in `image`.
    #[inline(always)]
    fn spread(&self, image: &mut [f64], n: usize, g: f64) {
        let w = &self.w;
        match self.interior(n) {
            Some(p) => {
                let top = &mut image[p..p + 2];
                top[0] += w[0] * g;
                top[1] += w[1] * g;
                let bottom = &mut image[p + n..p + n + 2];
                bottom[0] += w[2] * g;
                bottom[1] += w[3] * g;
            }
            None => self.edge_taps(n, |q, wq| image[q] += wq * g),
        }
    }
}

/// One line of samples of the rotated grid: sample `j` of the line sits at
/// `(row, col) = (a_r + b_r·j, a_c + b_c·j)`; `dest` is the detector of
/// every sample (a line along a ray) or `None` when sample `j` belongs to
/// detector `j` (a line across the rays).
struct Line {
    coef: LineCoef,
    dest: Option<usize>,
    /// Samples with at least one neighbour inside the image.
    all: (usize, usize),
    /// Samples with all four neighbours inside (`row, col ∈ [0, n − 1)`).
    interior: (usize, usize),
}

impl Line {
    #[inline(always)]
    fn sample(&self, j: usize) -> Sample {
        let (row, col) = self.coef.at(j);
        Sample::at(row, col)
    }

    /// The edge samples (some neighbour outside the image), in order.
    fn edges(&self) -> impl Iterator<Item = usize> {
        (self.all.0..self.interior.0).chain(self.interior.1.max(self.interior.0)..self.all.1)
    }
}

/// The exact span `lo'..hi'` of `j ∈ lo..hi` where `a + b·j ∈ [0, limit)`
/// (an interval, the coordinate being linear in `j`): estimated in closed
/// form, then moved sample by sample to the exact ends.
fn exact_span(a: f64, b: f64, limit: usize, (lo, hi): (usize, usize)) -> (usize, usize) {
    let inside = |j: usize| {
        let v = a + b * j as f64;
        v >= 0.0 && v < limit as f64
    };
    // a superset of the span (up to the clamp of its end at `limit`)
    let (s0, e0) = clip_range(a, b, limit);
    let mut s = s0.clamp(lo, hi);
    let mut e = e0.clamp(s, hi);
    while s < e && !inside(s) {
        s += 1;
    }
    while s > lo && inside(s - 1) {
        s -= 1;
    }
    while e > s && !inside(e - 1) {
        e -= 1;
    }
    while e < hi && inside(e) {
        e += 1;
    }
    (s, e)
}

/// Calls `f(line)` for every line of samples of the rotated grid of one
/// angle `(cos θ, sin θ)` on an `n×n` image: `row_in = m − s·t + c·u`,
/// `col_in = m + c·t + s·u` (`t = d − m`, `u = r − m`). The lines run
/// along the image rows (cache friendly): across the detectors when
/// `|cos θ| ≥ |sin θ|`, along the ray otherwise. With `radius =
/// Some(ρ)`, samples farther than `ρ` from the centre `(m, m)` are left
/// out (the forward projection of an image that is zero beyond `ρ − √2`).
fn for_each_line(n: usize, (c, s): (f64, f64), radius: Option<f64>, mut f: impl FnMut(&Line)) {
    let m = (n / 2) as f64;
    let nf = n as f64;
    // the samples within `radius` of the centre: |j − m| ≤ √(ρ² − other²)
    let disc = |other: f64| -> (usize, usize) {
        match radius {
            None => (0, n),
            Some(rho) if rho * rho < other * other => (0, 0),
            Some(rho) => {
                let h = (rho * rho - other * other).sqrt();
                let lo = (m - h).ceil().max(0.0) as usize;
                let hi = ((m + h).floor() + 1.0).clamp(0.0, nf) as usize;
                (lo.min(hi), hi)
            }
        }
    };
    for outer in 0..n {
        let o = outer as f64 - m;
        let (a_r, b_r, a_c, b_c, dest) = if c.abs() >= s.abs() {
            // outer = r (u = o), j = d: row_in = a_r − s·d, col_in = a_c + c·d
            (m + s * m + c * o, -s, m - c * m + s * o, c, None)
        } else {
            // outer = d (t = o), j = r: row_in = a_r + c·r, col_in = a_c + s·r
            (m - s * o - c * m, c, m + c * o - s * m, s, Some(outer))
        };
        let (lo_d, hi_d) = disc(o);
        let (lo_r, hi_r) = clip_range(a_r, b_r, n);
        let (lo_c, hi_c) = clip_range(a_c, b_c, n);
        let lo = lo_r.max(lo_c).max(lo_d);
        let hi = hi_r.min(hi_c).min(hi_d).max(lo);
        let (ir0, ir1) = exact_span(a_r, b_r, n - 1, (lo, hi));
        let (ic0, ic1) = exact_span(a_c, b_c, n - 1, (lo, hi));
        let i0 = ir0.max(ic0);
        let interior = (i0, ir1.min(ic1).max(i0));
        f(&Line {
            coef: LineCoef { a_r, b_r, a_c, b_c },
            dest,
            all: (lo, hi),
            interior,
        });
    }
}

/// The largest distance from the centre `(n/2, n/2)` of a non-zero pixel
/// of the row-major `n×n` image (`None` for an all-zero image).
fn support_radius(image: &[f64], n: usize) -> Option<f64> {
    let m = (n / 2) as f64;
    let mut r2_max: Option<f64> = None;
    for (i, row) in image.chunks(n).enumerate() {
        let (first, last) = match (
            row.iter().position(|&v| v != 0.0),
            row.iter().rposition(|&v| v != 0.0),
        ) {
            (Some(a), Some(b)) => (a, b),
            _ => continue,
        };
        let y = i as f64 - m;
        let x = (first as f64 - m).abs().max((last as f64 - m).abs());
        let r2 = x * x + y * y;
        r2_max = Some(r2_max.map_or(r2, |v| v.max(r2)));
    }
    r2_max.map(f64::sqrt)
}

/// The projection of one angle, accumulated into `p` (`n` detectors).
fn project_angle(image: &[f64], n: usize, cs: (f64, f64), radius: f64, p: &mut [f64]) {
    for_each_line(n, cs, Some(radius), |line| match line.dest {
        None => {
            kernels::add_values(image, n, &line.coef, line.interior, p);
            for j in line.edges() {
                p[j] += line.sample(j).value(image, n);
            }
        }
        Some(d) => {
            let (i0, i1) = line.interior;
            let mut acc = 0.0;
            for j in line.all.0..i0 {
                acc += line.sample(j).value(image, n);
            }
            acc = kernels::sum_values(image, n, &line.coef, line.interior, acc);
            for j in i1.max(i0)..line.all.1 {
                acc += line.sample(j).value(image, n);
            }
            p[d] += acc;
        }
    });
}

/// The backprojection of one angle's projection `p`, added to `img`.
fn backproject_angle(p: &[f64], n: usize, cs: (f64, f64), img: &mut [f64]) {
    for_each_line(n, cs, None, |line| match line.dest {
        None => {
            kernels::spread_values(img, n, &line.coef, line.interior, |j| p[j]);
            for j in line.edges() {
                line.sample(j).spread(img, n, p[j]);
            }
        }
        Some(d) => {
            let g = p[d];
            kernels::spread_values(img, n, &line.coef, line.interior, |_| g);
            for j in line.edges() {
                line.sample(j).spread(img, n, g);
            }
        }
    });
}

/// The Radon transform of one `n×n` row-major image for all angles, as
/// projections in angle-major order (`out[a·n + d]`). Samples farther than
/// `√2` beyond the image's non-zero pixels are skipped: their four
/// neighbours are all zero, so the sums are unchanged.
pub fn project(image: &[f64], n: usize, cos_sin: &[(f64, f64)]) -> Vec<f64> {
    assert_eq!(image.len(), n * n, "image length");
    let mut out = vec![0.0; n * cos_sin.len()];
    let Some(support) = support_radius(image, n) else {
        return out;
    };
    let radius = support + std::f64::consts::SQRT_2 + 1e-9;
    out.par_chunks_mut(n)
        .zip(cos_sin.par_iter())
        .for_each(|(p, &cs)| project_angle(image, n, cs, radius, p));
    out
}

/// The adjoint of [`project`]: projections in angle-major order back to an
/// `n×n` row-major image.
pub fn backproject(projections: &[f64], n: usize, cos_sin: &[(f64, f64)]) -> Vec<f64> {
    assert_eq!(projections.len(), n * cos_sin.len(), "projections length");
    let per = cos_sin.len().div_ceil(ADJOINT_CHUNKS).max(1);
    let parts: Vec<Vec<f64>> = cos_sin
        .par_chunks(per)
        .enumerate()
        .map(|(k, chunk)| {
            let mut img = vec![0.0; n * n];
            for (i, &cs) in chunk.iter().enumerate() {
                let p = &projections[(k * per + i) * n..(k * per + i + 1) * n];
                backproject_angle(p, n, cs, &mut img);
            }
            img
        })
        .collect();
    let mut out = vec![0.0; n * n];
    for part in parts {
        out.iter_mut().zip(part).for_each(|(o, v)| *o += v);
    }
    out
}

/// The sinogram `(detectors, angles)` of `image` (scikit-image's
/// `radon(image, theta, circle=True)`; a non-square image is cropped to
/// its central square).
///
/// # Errors
/// [`aperture::Error::InvalidInput`] for an empty, too large or non-finite
/// image.
pub fn forward(image: &Array2<f64>, angles: &Angles) -> Result<Array2<f64>> {
    let sq = central_square("image", image)?;
    let n = sq.nrows();
    let flat: Vec<f64> = sq.iter().copied().collect();
    let proj = project(&flat, n, &angles.cos_sin());
    Ok(to_sinogram(&proj, n, angles.len()))
}

/// The adjoint `Rᵀ` of [`forward`] (unfiltered backprojection without any
/// scale factor): an `N×N` image for an `(N, angles)` sinogram.
///
/// # Errors
/// [`aperture::Error::InvalidInput`] when the sinogram's width does not
/// match the angles, or for non-finite values.
pub fn adjoint(sinogram: &Array2<f64>, angles: &Angles) -> Result<Array2<f64>> {
    check_sinogram(sinogram, angles)?;
    let n = sinogram.nrows();
    let img = backproject(&from_sinogram(sinogram.view()), n, &angles.cos_sin());
    Ok(Array2::from_shape_vec((n, n), img).expect("n×n image"))
}

/// Angle-major projections (`p[a·n + d]`) as a `(detectors, angles)` sinogram.
pub fn to_sinogram(projections: &[f64], n: usize, angles: usize) -> Array2<f64> {
    Array2::from_shape_fn((n, angles), |(d, a)| projections[a * n + d])
}

/// A `(detectors, angles)` sinogram as angle-major projections.
pub fn from_sinogram(sinogram: ArrayView2<f64>) -> Vec<f64> {
    sinogram.t().iter().copied().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic values in `[−0.5, 0.5)`.
    fn pseudo_random(len: usize, seed: u64) -> Vec<f64> {
        crate::kernels::tests::pseudo_random(len, seed)
            .into_iter()
            .map(|v| v - 0.5)
            .collect()
    }

    #[test]
    fn adjoint_passes_the_dot_product_test() {
        for (n, k) in [(17, 13), (32, 40), (33, 7)] {
            let angles =
                Angles::list(pseudo_random(k, 3).iter().map(|v| v * 400.0).collect()).unwrap();
            let cs = angles.cos_sin();
            let f = pseudo_random(n * n, 1);
            let g = pseudo_random(n * k, 2);
            let rf = project(&f, n, &cs);
            let rtg = backproject(&g, n, &cs);
            let lhs: f64 = rf.iter().zip(&g).map(|(a, b)| a * b).sum();
            let rhs: f64 = f.iter().zip(&rtg).map(|(a, b)| a * b).sum();
            let scale = rf.iter().map(|v| v * v).sum::<f64>().sqrt()
                * g.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((lhs - rhs).abs() <= 1e-12 * scale, "n={n}: {lhs} vs {rhs}");
        }
    }

    #[test]
    fn skipping_samples_beyond_the_support_changes_nothing() {
        // one non-zero pixel anywhere (centre, edge, corner): the projection
        // with the support skip equals the projection over every sample
        let n = 24;
        let angles =
            Angles::list(pseudo_random(37, 5).iter().map(|v| v * 360.0).collect()).unwrap();
        let cs = angles.cos_sin();
        for (i, j) in [(12, 12), (0, 0), (23, 0), (5, 23), (12, 1), (20, 19)] {
            let mut f = vec![0.0; n * n];
            f[i * n + j] = 1.0;
            let skipped = project(&f, n, &cs);
            for (a, &c) in cs.iter().enumerate() {
                let mut full = vec![0.0; n];
                project_angle(&f, n, c, f64::INFINITY, &mut full);
                assert_eq!(
                    &skipped[a * n..(a + 1) * n],
                    &full[..],
                    "pixel ({i}, {j}), angle {a}"
                );
            }
        }
    }

    #[test]
    fn zero_angle_is_the_column_sum_and_ninety_the_reversed_row_sum() {
        let n = 9;
        let f = Array2::from_shape_fn((n, n), |(i, j)| {
            if (2..7).contains(&i) && (2..7).contains(&j) {
                (i + 2 * j) as f64
            } else {
                0.0
            }
        });
        let angles = Angles::list(vec![0.0, 90.0]).unwrap();
        let s = forward(&f, &angles).unwrap();
        for d in 0..n {
            let col: f64 = (0..n).map(|i| f[[i, d]]).sum();
            assert!((s[[d, 0]] - col).abs() < 1e-12, "θ=0, d={d}");
            // θ = 90°: row_in = m − t, so detector d sees image row n−1−d (m = 4)
            let row: f64 = (0..n).map(|j| f[[n - 1 - d, j]]).sum();
            assert!((s[[d, 1]] - row).abs() < 1e-9, "θ=90, d={d}");
        }
    }

    #[test]
    fn projections_conserve_the_mass_of_a_centred_object() {
        // odd side: every row is seen at 90° (for an even side the rotation
        // about pixel N/2 maps row 0 beyond the last detector)
        let n = 41;
        let f = Array2::from_shape_fn((n, n), |(i, j)| {
            let r2 = (i as f64 - 20.0).powi(2) + (j as f64 - 20.0).powi(2);
            (-r2 / 30.0).exp()
        });
        let mass = f.sum();
        let angles = Angles::grid(0.0, 180.0, 12).unwrap();
        let s = forward(&f, &angles).unwrap();
        // bilinear interpolation on a rotated grid conserves the mass of a
        // smooth object only to its sampling error (up to 1.5·10⁻⁴ for this σ ≈ 3.9 px
        // Gaussian, at 45°); axis-aligned angles conserve it exactly
        for a in 0..12 {
            let total: f64 = s.column(a).sum();
            let tol = if a % 6 == 0 { 1e-12 } else { 3e-4 };
            assert!(
                (total - mass).abs() < tol * mass,
                "angle {a}: {total} vs {mass}"
            );
        }
    }
}
