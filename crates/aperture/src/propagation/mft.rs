//! Matrix Fourier transform (MFT): the pupil → image Fraunhofer transform at
//! any output sampling and window, as two matrix products `E = A_y·P·A_xᵀ`
//! (Soummer et al., Opt. Express 15, 15935 (2007)).
//!
//! Kernel: `A[l][j] = exp(−i2π·(l − m/2 + s)·(j − (n−1)/2)/(n·Q))`, with `Q = λN/dξ`
//! the output samples per `λN` (not necessarily an integer), `m` output
//! samples, and `s` a shift of the window centre in output samples. The pupil
//! is pixel-centred; the output is centred at `m/2` like the FFT path, whose
//! intensity it equals when `m = n·Q` is an integer.
//!
//! [`Mft::forward`] evaluates each of the two products row by row as a
//! chirp-z transform (Bluestein's identity `l·j = (l² + j² − (l − j)²)/2`
//! turns the kernel into a convolution with the chirp `exp(iπα·k²)`,
//! `α = 1/(n·Q)`, done by FFTs of a 5-smooth length `L ≥ n + m − 1`;
//! Rabiner, Schafer & Rader, IEEE Trans. Audio Electroacoust. 17, 86 (1969)):
//! `O(n·L·log L)` per axis instead of the `O(n²·m)` of the products, the same
//! values to rounding. [`Mft::forward_direct`] keeps the products, as the
//! reference.

use crate::fft::real2::smooth_len;
use num_complex::Complex64;
use rayon::prelude::*;
use rustfft::Fft;
use std::sync::Arc;

/// An MFT from an `n×n` pupil to an `m×m` output window.
#[derive(Clone)]
pub struct Mft {
    n: usize,
    m: usize,
    q: [f64; 2],
    shift: [f64; 2],
    /// The matrices `A_x`, `A_y` (m × n each), made on first use by the
    /// adjoint or the direct products.
    kernels: std::sync::OnceLock<[Vec<Complex64>; 2]>,
    cx: Chirp,
    cy: Chirp,
}

impl std::fmt::Debug for Mft {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mft")
            .field("n", &self.n)
            .field("m", &self.m)
            .field("fft_len", &self.cx.len)
            .finish()
    }
}

/// One axis of the kernel as a chirp-z transform of rows of `n` samples
/// into `m` (see the module docs): `T[l] = post[l]·Σ_j pre[j]·p[j]·h[l − j]`.
#[derive(Clone)]
struct Chirp {
    n: usize,
    m: usize,
    /// FFT length, ≥ n + m − 1.
    len: usize,
    /// `exp(−i2πα·u₀·j)·exp(−iπα·j²)`, `u₀ = s − m/2`.
    pre: Vec<Complex64>,
    /// The spectrum of the chirp `h[k] = exp(iπα·k²)`, `k = −(n−1)..m−1`
    /// wrapped into `len`, divided by `len` (the inverse FFT's scale).
    spectrum: Vec<Complex64>,
    /// `exp(−iπα·l²)·exp(i2πα·c·(l + u₀))`, `c = (n − 1)/2`.
    post: Vec<Complex64>,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
}

impl Chirp {
    fn new(n: usize, m: usize, q: f64, shift: f64) -> Self {
        let alpha = 1.0 / (n as f64 * q);
        let u0 = shift - (m / 2) as f64;
        let c = (n as f64 - 1.0) / 2.0;
        let pi = std::f64::consts::PI;
        let len = smooth_len(n + m - 1);
        let forward = crate::fft::plan(len, false);
        let inverse = crate::fft::plan(len, true);
        let chirp = |k: f64| Complex64::from_polar(1.0, pi * alpha * k * k);
        let pre = (0..n)
            .map(|j| {
                let j = j as f64;
                Complex64::from_polar(1.0, -2.0 * pi * alpha * u0 * j) * chirp(j).conj()
            })
            .collect();
        let post = (0..m)
            .map(|l| {
                let l = l as f64;
                chirp(l).conj() * Complex64::from_polar(1.0, 2.0 * pi * alpha * c * (l + u0))
            })
            .collect();
        let mut spectrum = vec![Complex64::default(); len];
        for (k, h) in spectrum.iter_mut().enumerate().take(m) {
            *h = chirp(k as f64);
        }
        for k in 1..n {
            spectrum[len - k] = chirp(k as f64);
        }
        forward.process(&mut spectrum);
        let scale = 1.0 / len as f64;
        spectrum.iter_mut().for_each(|v| *v *= scale);
        Chirp {
            n,
            m,
            len,
            pre,
            spectrum,
            post,
            forward,
            inverse,
        }
    }

    /// Transforms each row of `rows` (`n` samples each) into the matching
    /// row of `out` (`m` each), in parallel.
    fn rows(&self, rows: &[Complex64], out: &mut [Complex64]) {
        let (n, m, len) = (self.n, self.m, self.len);
        let scratch_len = self
            .forward
            .get_inplace_scratch_len()
            .max(self.inverse.get_inplace_scratch_len());
        out.par_chunks_mut(m)
            .zip(rows.par_chunks(n))
            .with_min_len(8)
            .for_each_init(
                || {
                    (
                        vec![Complex64::default(); len],
                        vec![Complex64::default(); scratch_len],
                    )
                },
                |(buf, scratch), (o, r)| {
                    for ((b, x), w) in buf.iter_mut().zip(r).zip(&self.pre) {
                        *b = x * w;
                    }
                    buf[n..].iter_mut().for_each(|b| *b = Complex64::default());
                    self.forward.process_with_scratch(buf, scratch);
                    for (b, h) in buf.iter_mut().zip(&self.spectrum) {
                        *b *= h;
                    }
                    self.inverse.process_with_scratch(buf, scratch);
                    for ((v, b), w) in o.iter_mut().zip(buf.iter()).zip(&self.post) {
                        *v = b * w;
                    }
                },
            );
    }
}

fn kernel(n: usize, m: usize, q: f64, shift: f64) -> Vec<Complex64> {
    let c = (n as f64 - 1.0) / 2.0;
    let mut a = Vec::with_capacity(m * n);
    for l in 0..m {
        let u = l as f64 - (m / 2) as f64 + shift;
        for j in 0..n {
            let ph = -2.0 * std::f64::consts::PI * u * (j as f64 - c) / (n as f64 * q);
            a.push(Complex64::from_polar(1.0, ph));
        }
    }
    a
}

/// The transpose of a `rows × cols` row-major array.
fn transpose(a: &[Complex64], rows: usize, cols: usize) -> Vec<Complex64> {
    let mut t = vec![Complex64::default(); rows * cols];
    t.par_chunks_mut(rows).enumerate().for_each(|(j, trow)| {
        for (i, v) in trow.iter_mut().enumerate() {
            *v = a[i * cols + j];
        }
    });
    t
}

impl Mft {
    /// An MFT with `q` output samples per λN and the window centre shifted by
    /// `(shift_x, shift_y)` output samples.
    pub fn new(n: usize, m: usize, q: f64, shift_x: f64, shift_y: f64) -> Self {
        Mft::anisotropic(n, m, [q, q], [shift_x, shift_y])
    }

    /// As [`Mft::new`] with its own samples per λN along x and along y,
    /// `q = [q_x, q_y]`: an image laid out `q_x/q` wider along x than at a
    /// common `q` (an off-axis lens PSF on its tilted image plane).
    pub fn anisotropic(n: usize, m: usize, q: [f64; 2], shift: [f64; 2]) -> Self {
        Mft {
            n,
            m,
            q,
            shift,
            kernels: std::sync::OnceLock::new(),
            cx: Chirp::new(n, m, q[0], shift[0]),
            cy: Chirp::new(n, m, q[1], shift[1]),
        }
    }

    /// `[A_x, A_y]`.
    fn kernels(&self) -> &[Vec<Complex64>; 2] {
        self.kernels.get_or_init(|| {
            [
                kernel(self.n, self.m, self.q[0], self.shift[0]),
                kernel(self.n, self.m, self.q[1], self.shift[1]),
            ]
        })
    }

    /// Output samples across.
    pub fn m(&self) -> usize {
        self.m
    }

    /// Forward transform of an `n×n` field into `m×m` (row-major), by
    /// chirp-z transforms along x, then along y (see the module docs).
    pub fn forward(&self, field: &[Complex64]) -> Vec<Complex64> {
        let (n, m) = (self.n, self.m);
        // T = P·A_xᵀ (n × m), then its transpose (m × n), whose rows are the columns
        let mut t = vec![Complex64::default(); n * m];
        self.cx.rows(field, &mut t);
        let tt = transpose(&t, n, m);
        // Eᵀ = (A_y·T)ᵀ, row l = column l of E
        let mut et = vec![Complex64::default(); m * m];
        self.cy.rows(&tt, &mut et);
        transpose(&et, m, m)
    }

    /// [`Mft::forward`] as the two matrix products themselves,
    /// `O(n²·m + n·m²)`: the reference the chirp-z path is tested against.
    pub fn forward_direct(&self, field: &[Complex64]) -> Vec<Complex64> {
        let (n, m) = (self.n, self.m);
        let [ax, ay] = self.kernels();
        // T = P·A_xᵀ  (n × m)
        let mut t = vec![Complex64::default(); n * m];
        t.par_chunks_mut(m).enumerate().for_each(|(i, trow)| {
            let prow = &field[i * n..(i + 1) * n];
            for (l, v) in trow.iter_mut().enumerate() {
                let arow = &ax[l * n..(l + 1) * n];
                *v = prow.iter().zip(arow).map(|(p, a)| p * a).sum();
            }
        });
        // E = A_y·T  (m × m)
        let mut e = vec![Complex64::default(); m * m];
        e.par_chunks_mut(m).enumerate().for_each(|(k, erow)| {
            let arow = &ay[k * n..(k + 1) * n];
            for (i, a) in arow.iter().enumerate() {
                let trow = &t[i * m..(i + 1) * m];
                for (ev, tv) in erow.iter_mut().zip(trow) {
                    *ev += a * tv;
                }
            }
        });
        e
    }

    /// Adjoint transform `P = A_yᴴ·E·conj(A_x)` of an `m×m` field into `n×n`.
    pub fn adjoint(&self, image: &[Complex64]) -> Vec<Complex64> {
        let (n, m) = (self.n, self.m);
        let [ax, ay] = self.kernels();
        // T = A_yᴴ·E  (n × m)
        let mut t = vec![Complex64::default(); n * m];
        t.par_chunks_mut(m).enumerate().for_each(|(i, trow)| {
            for k in 0..m {
                let a = ay[k * n + i].conj();
                let erow = &image[k * m..(k + 1) * m];
                for (tv, ev) in trow.iter_mut().zip(erow) {
                    *tv += a * ev;
                }
            }
        });
        // P = T·conj(A_x)  (n × n)
        let mut p = vec![Complex64::default(); n * n];
        p.par_chunks_mut(n).enumerate().for_each(|(i, prow)| {
            let trow = &t[i * m..(i + 1) * m];
            for (l, tv) in trow.iter().enumerate() {
                let arow = &ax[l * n..(l + 1) * n];
                for (pv, a) in prow.iter_mut().zip(arow) {
                    *pv += tv * a.conj();
                }
            }
        });
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chirp_z_equals_the_matrix_products() {
        for (n, m, q, sx, sy) in [
            (7, 9, 1.7, 0.3, -1.2),
            (16, 40, 2.5, 0.0, 0.0),
            (33, 20, 0.9, 2.5, -0.5),
            (64, 128, 2.0 * 1.206, 0.0, 0.0),
        ] {
            let mft = Mft::anisotropic(n, m, [q, q * 1.07], [sx, sy]);
            let x: Vec<Complex64> = (0..n * n)
                .map(|k| Complex64::new((k as f64 * 0.37).sin(), (k as f64 * 0.11).cos()))
                .collect();
            let fast = mft.forward(&x);
            let direct = mft.forward_direct(&x);
            let peak = direct.iter().map(|v| v.norm()).fold(0.0, f64::max);
            let worst = fast
                .iter()
                .zip(&direct)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            assert!(worst <= 1e-12 * peak, "n {n} m {m}: {worst} of {peak}");
        }
    }

    #[test]
    fn adjoint_dot_product() {
        let (n, m) = (7, 9);
        let mft = Mft::new(n, m, 1.7, 0.3, -1.2);
        let x: Vec<Complex64> = (0..n * n)
            .map(|k| Complex64::new((k as f64).sin(), (k as f64 * 0.3).cos()))
            .collect();
        let y: Vec<Complex64> = (0..m * m)
            .map(|k| Complex64::new((k as f64 * 0.7).cos(), (k as f64 * 0.2).sin()))
            .collect();
        let ax = mft.forward(&x);
        let aty = mft.adjoint(&y);
        let lhs: Complex64 = ax.iter().zip(&y).map(|(a, b)| a * b.conj()).sum();
        let rhs: Complex64 = x.iter().zip(&aty).map(|(a, b)| a * b.conj()).sum();
        assert!((lhs - rhs).norm() < 1e-10 * lhs.norm());
    }
}
