//! Matrix Fourier transform (MFT): the pupil → image Fraunhofer transform at
//! any output sampling and window, as two matrix products `E = A_y·P·A_xᵀ`
//! (Soummer et al., Opt. Express 15, 15935 (2007)).
//!
//! Kernel: `A[l][j] = exp(−i2π·(l − m/2 + s)·(j − (n−1)/2)/(n·Q))`, with `Q = λN/dξ`
//! the output samples per `λN` (not necessarily an integer), `m` output
//! samples, and `s` a shift of the window centre in output samples. The pupil
//! is pixel-centred; the output is centred at `m/2` like the FFT path, whose
//! intensity it equals when `m = n·Q` is an integer.

use num_complex::Complex64;
use rayon::prelude::*;

/// An MFT from an `n×n` pupil to an `m×m` output window.
#[derive(Debug, Clone)]
pub struct Mft {
    n: usize,
    m: usize,
    ax: Vec<Complex64>, // m × n
    ay: Vec<Complex64>, // m × n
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
            ax: kernel(n, m, q[0], shift[0]),
            ay: kernel(n, m, q[1], shift[1]),
        }
    }

    /// Output samples across.
    pub fn m(&self) -> usize {
        self.m
    }

    /// Forward transform of an `n×n` field into `m×m` (row-major).
    pub fn forward(&self, field: &[Complex64]) -> Vec<Complex64> {
        let (n, m) = (self.n, self.m);
        // T = P·A_xᵀ  (n × m)
        let mut t = vec![Complex64::default(); n * m];
        t.par_chunks_mut(m).enumerate().for_each(|(i, trow)| {
            let prow = &field[i * n..(i + 1) * n];
            for (l, v) in trow.iter_mut().enumerate() {
                let arow = &self.ax[l * n..(l + 1) * n];
                *v = prow.iter().zip(arow).map(|(p, a)| p * a).sum();
            }
        });
        // E = A_y·T  (m × m)
        let mut e = vec![Complex64::default(); m * m];
        e.par_chunks_mut(m).enumerate().for_each(|(k, erow)| {
            let arow = &self.ay[k * n..(k + 1) * n];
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
        // T = A_yᴴ·E  (n × m)
        let mut t = vec![Complex64::default(); n * m];
        t.par_chunks_mut(m).enumerate().for_each(|(i, trow)| {
            for k in 0..m {
                let a = self.ay[k * n + i].conj();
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
                let arow = &self.ax[l * n..(l + 1) * n];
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
