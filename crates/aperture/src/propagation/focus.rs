//! Focusing by FFT: pupil field → image-plane intensity, and PSF → |OTF|.
//!
//! The `n×n` pupil field sits at offset `(M−n)/2` of an `M×M` zero array
//! (padding factor `Q = M/n`); the image-plane sample is `λ·N/Q`
//! (see [`crate::pupil::sampling`]). Outputs are centred, DC at `[M/2, M/2]`.
//! `M` is even. The first pass runs along y on the `n` non-zero pupil columns
//! only (pruned), the second along x, so the result lands in `[y][x]` order
//! with no final transpose; multiplying the input by `(−1)^(i+j)` centres the
//! output (the fftshift for free). A real pupil field (no phase) goes through
//! real-input transforms, using the point symmetry of its spectrum. A plan owns the FFT plans; a [`FocusWork`] owns the
//! scratch buffers, one per thread.

use crate::error::{Error, Result};
use crate::fft::complex2::{
    fft_rows, fill_packed_pairs, fill_transposed_modulated, map_rows, mirror_lower_rows,
    pack_row_pairs, transpose_into, transpose_map_mirror, transpose_unpack_pairs,
};
use num_complex::Complex64;
use rustfft::Fft;
use std::sync::Arc;

/// FFT plans for focusing an `n×n` pupil into an `M×M` image.
#[derive(Clone)]
pub struct FocusPlan {
    n: usize,
    m: usize,
    fft: Arc<dyn Fft<f64>>,
}

/// Scratch buffers for one thread using a [`FocusPlan`].
pub struct FocusWork {
    /// The pupil field, `n×n` (filled by the caller).
    pub field: Vec<Complex64>,
    rows_c: Vec<Complex64>,
    spec: Vec<Complex64>,
}

impl std::fmt::Debug for FocusPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "FocusPlan {{ n: {}, m: {} }}", self.n, self.m)
    }
}

impl FocusPlan {
    /// Plans for `n` pupil samples padded to `m ≥ n`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when `n == 0` or `m < n`.
    pub fn new(n: usize, m: usize) -> Result<Self> {
        if n == 0 {
            return Err(Error::invalid(
                "sampling.pupil_samples",
                n,
                "must be at least 1",
            ));
        }
        if m < n {
            return Err(Error::invalid(
                "sampling.padding",
                m as f64 / n as f64,
                "must be at least 1",
            ));
        }
        let fft = crate::fft::plan(m, false);
        Ok(FocusPlan { n, m, fft })
    }

    /// Pupil samples across.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Padded size M.
    pub fn m(&self) -> usize {
        self.m
    }

    /// Fresh scratch buffers.
    pub fn workspace(&self) -> FocusWork {
        let (n, m) = (self.n, self.m);
        let h = m / 2 + 1;
        FocusWork {
            field: vec![Complex64::default(); n * n],
            rows_c: vec![Complex64::default(); (n * m).max(m * h)],
            spec: vec![Complex64::default(); m * m],
        }
    }

    /// Bytes of one [`FocusWork`].
    pub fn workspace_bytes(&self) -> usize {
        let (n, m) = (self.n, self.m);
        16 * n * n + 16 * (n * m).max(m * (m / 2 + 1)) + 16 * m * m
    }

    /// `out = scale·|FFT(pad(field))|²`, centred. `field` is `n×n`, `out` is `M×M`.
    /// With `scale = 1/(M²·Σ|field|²)` the result has unit sum (Parseval).
    pub fn intensity(
        &self,
        field: &[Complex64],
        scale: f64,
        work: &mut FocusWork,
        out: &mut [f64],
        parallel: bool,
    ) {
        let (n, m) = (self.n, self.m);
        let o = (m - n) / 2;
        // rows of `cols` are pupil columns j, along y
        let cols = &mut work.rows_c[..n * m];
        fill_transposed_modulated(field, n, cols, m, o, parallel);
        fft_rows(cols, m, &self.fft, parallel);
        transpose_into(cols, n, m, &mut work.spec, m, o, parallel);
        fft_rows(&mut work.spec, m, &self.fft, parallel);
        map_rows(&work.spec, out, m, |c| scale * c.norm_sqr(), parallel);
    }

    /// As [`FocusPlan::intensity`] for a real field (no phase): half the work.
    pub fn intensity_real(
        &self,
        field: &[f64],
        scale: f64,
        work: &mut FocusWork,
        out: &mut [f64],
        parallel: bool,
    ) {
        let (n, m) = (self.n, self.m);
        let o = (m - n) / 2;
        let h = m / 2 + 1;
        // pairs of real columns packed into complex rows: one FFT serves two
        let np = n.div_ceil(2);
        let packed = &mut work.rows_c[..np * m];
        fill_packed_pairs(field, n, packed, m, o, parallel);
        fft_rows(packed, m, &self.fft, parallel);
        let spec = &mut work.spec[..h * m];
        transpose_unpack_pairs(packed, n, spec, m, o, parallel);
        fft_rows(spec, m, &self.fft, parallel);
        map_rows(
            spec,
            &mut out[..h * m],
            m,
            |c| scale * c.norm_sqr(),
            parallel,
        );
        mirror_lower_rows(out, h, m);
    }

    /// `out = |FFT(image)|`, centred, for a real `M×M` image (e.g. a PSF → MTF
    /// numerator). The position of the image in its window does not matter.
    pub fn abs_spectrum_real(
        &self,
        image: &[f64],
        work: &mut FocusWork,
        out: &mut [f64],
        parallel: bool,
    ) {
        let m = self.m;
        let h = m / 2 + 1;
        // rows packed in pairs, modulated by (−1)^(y+x) to centre the output
        let packed = &mut work.rows_c[..(m / 2) * m];
        pack_row_pairs(image, m, packed, parallel);
        fft_rows(packed, m, &self.fft, parallel);
        let spec = &mut work.spec[..h * m];
        transpose_unpack_pairs(packed, m, spec, m, 0, parallel);
        fft_rows(spec, m, &self.fft, parallel);
        // sqrt(|c|²) rather than hypot: several times faster, and exact enough for an MTF
        transpose_map_mirror(spec, h, m, out, |c| c.norm_sqr().sqrt(), parallel);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Naive centred DFT intensity of a padded field, the oracle.
    fn naive(field: &[Complex64], n: usize, m: usize) -> Vec<f64> {
        let o = (m - n) / 2;
        let mut out = vec![0.0; m * m];
        for y in 0..m {
            for x in 0..m {
                let (ky, kx) = ((y + m - m / 2) % m, (x + m - m / 2) % m);
                let mut acc = Complex64::default();
                for i in 0..n {
                    for j in 0..n {
                        let ph =
                            -2.0 * std::f64::consts::PI * (((i + o) * ky + (j + o) * kx) as f64)
                                / m as f64;
                        acc += field[i * n + j] * Complex64::from_polar(1.0, ph);
                    }
                }
                out[y * m + x] = acc.norm_sqr();
            }
        }
        out
    }

    #[test]
    fn fft_intensity_matches_naive_dft() {
        let (n, m) = (5, 12);
        // (odd n, even m)
        let field: Vec<Complex64> = (0..n * n)
            .map(|k| Complex64::new((k as f64 * 0.37).sin(), (k as f64 * 0.11).cos()))
            .collect();
        let plan = FocusPlan::new(n, m).unwrap();
        let mut w = plan.workspace();
        let mut out = vec![0.0; m * m];
        plan.intensity(&field, 1.0, &mut w, &mut out, false);
        let reference = naive(&field, n, m);
        for (a, b) in out.iter().zip(&reference) {
            assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()));
        }
        let mut par = vec![0.0; m * m];
        plan.intensity(&field, 1.0, &mut w, &mut par, true);
        assert_eq!(out, par);
    }

    #[test]
    fn real_path_matches_complex_path() {
        for (n, m) in [(6, 14), (8, 16), (7, 20)] {
            let re: Vec<f64> = (0..n * n).map(|k| ((k * 7 % 11) as f64) / 11.0).collect();
            let c: Vec<Complex64> = re.iter().map(|v| Complex64::new(*v, 0.0)).collect();
            let plan = FocusPlan::new(n, m).unwrap();
            let mut w = plan.workspace();
            let (mut a, mut b) = (vec![0.0; m * m], vec![0.0; m * m]);
            plan.intensity(&c, 1.0, &mut w, &mut a, false);
            plan.intensity_real(&re, 1.0, &mut w, &mut b, true);
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() < 1e-10 * (1.0 + x.abs()), "n={n} m={m}");
            }
        }
    }
}
