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
use crate::fft::{plan_in, Precision, Real};
use num_complex::{Complex, Complex64};
use rustfft::Fft;
use std::sync::Arc;

/// The planned length-`M` transform in the plan's precision.
#[derive(Clone)]
pub(crate) enum Transform {
    F64(Arc<dyn Fft<f64>>),
    F32(Arc<dyn Fft<f32>>),
}

/// FFT plans for focusing an `n×n` pupil into an `M×M` image.
#[derive(Clone)]
pub struct FocusPlan {
    n: usize,
    m: usize,
    pub(crate) fft: Transform,
}

/// The two transform buffers of one precision: pupil columns (or packed
/// rows) and the spectrum.
#[derive(Default)]
pub(crate) struct Buffers<T> {
    pub(crate) rows_c: Vec<Complex<T>>,
    pub(crate) spec: Vec<Complex<T>>,
    /// One block of rows and the FFT scratch of the fused path (grown on first use).
    pub(crate) tile: Vec<Complex<T>>,
    pub(crate) scratch: Vec<Complex<T>>,
    /// One block of pupil rows of the field, in `f64` (fused path).
    pub(crate) field_tile: Vec<Complex64>,
    /// One block of MTF values before their transposed store (fused path).
    pub(crate) mag: Vec<f64>,
}

impl<T: Real> Buffers<T> {
    /// At least `rows` and `spec` elements (no-op once grown).
    pub(crate) fn ensure(&mut self, rows: usize, spec: usize) {
        let zero = Complex::new(T::zero(), T::zero());
        if self.rows_c.len() < rows {
            self.rows_c.resize(rows, zero);
        }
        if self.spec.len() < spec {
            self.spec.resize(spec, zero);
        }
    }
}

/// Scratch buffers for one thread using a [`FocusPlan`].
pub struct FocusWork {
    /// The pupil field, `n×n` (filled by the caller).
    pub field: Vec<Complex64>,
    pub(crate) b64: Buffers<f64>,
    pub(crate) b32: Buffers<f32>,
    /// An `M×M` image for callers that reduce a PSF at once
    /// ([`crate::psf::PsfEngine::with_psf`]; grown on first use).
    pub(crate) image: Vec<f64>,
}

impl FocusWork {
    /// Bytes its buffers hold (they only grow, see [`FocusPlan::workspace`]).
    pub fn bytes(&self) -> usize {
        fn of<T>(v: &[T]) -> usize {
            std::mem::size_of_val(v)
        }
        let b64 = &self.b64;
        let b32 = &self.b32;
        of(&self.field)
            + of(&self.image)
            + [&b64.rows_c, &b64.spec, &b64.tile, &b64.scratch]
                .iter()
                .map(|v| of(v))
                .sum::<usize>()
            + [&b32.rows_c, &b32.spec, &b32.tile, &b32.scratch]
                .iter()
                .map(|v| of(v))
                .sum::<usize>()
            + of(&b64.field_tile)
            + of(&b32.field_tile)
            + of(&b64.mag)
            + of(&b32.mag)
    }
}

impl std::fmt::Debug for FocusPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "FocusPlan {{ n: {}, m: {}, precision: {} }}",
            self.n,
            self.m,
            self.precision()
        )
    }
}

impl FocusPlan {
    /// Plans for `n` pupil samples padded to `m ≥ n`, in `f64`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when `n == 0` or `m < n`.
    pub fn new(n: usize, m: usize) -> Result<Self> {
        Self::with_precision(n, m, Precision::F64)
    }

    /// As [`FocusPlan::new`], with the transforms in `precision`.
    ///
    /// # Errors
    /// As [`FocusPlan::new`].
    pub fn with_precision(n: usize, m: usize, precision: Precision) -> Result<Self> {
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
        let fft = match precision {
            Precision::F64 => Transform::F64(plan_in(m, false)),
            Precision::F32 => Transform::F32(plan_in(m, false)),
        };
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

    /// Precision of the transforms.
    pub fn precision(&self) -> Precision {
        match self.fft {
            Transform::F64(_) => Precision::F64,
            Transform::F32(_) => Precision::F32,
        }
    }

    /// Lengths of the two transform buffers.
    pub(crate) fn buffer_lens(&self) -> (usize, usize) {
        let (n, m) = (self.n, self.m);
        ((n * m).max(m * (m / 2 + 1)), m * m)
    }

    /// Fresh scratch buffers (in the plan's precision): the `n×n` field; the
    /// transform buffers are grown by each path to what it uses, on first
    /// use (a PSF alone needs the `n×M` pupil columns, not the `M×M`
    /// spectrum of the MTF).
    pub fn workspace(&self) -> FocusWork {
        FocusWork {
            field: vec![Complex64::default(); self.n * self.n],
            b64: Buffers::default(),
            b32: Buffers::default(),
            image: Vec::new(),
        }
    }

    /// Bytes of one [`FocusWork`] once every path has grown it.
    pub fn workspace_bytes(&self) -> usize {
        let (rows, spec) = self.buffer_lens();
        let complex = match self.fft {
            Transform::F64(_) => 16,
            Transform::F32(_) => 8,
        };
        // the fused path's block of rows and block of pupil rows (FFT scratch aside)
        let blocks =
            complex * super::focus_fused::BLOCK * self.m + 16 * super::focus_fused::BLOCK * self.n;
        16 * self.n * self.n + complex * (rows + spec) + blocks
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
        let (rows, spec) = self.buffer_lens();
        let (n, m) = (self.n, self.m);
        match &self.fft {
            Transform::F64(f) => {
                work.b64.ensure(rows, spec);
                intensity_in(f, n, m, field, scale, &mut work.b64, out, parallel)
            }
            Transform::F32(f) => {
                work.b32.ensure(rows, spec);
                intensity_in(f, n, m, field, scale, &mut work.b32, out, parallel)
            }
        }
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
        let (rows, spec) = self.buffer_lens();
        let (n, m) = (self.n, self.m);
        match &self.fft {
            Transform::F64(f) => {
                work.b64.ensure(rows, spec);
                intensity_real_in(f, n, m, field, scale, &mut work.b64, out, parallel)
            }
            Transform::F32(f) => {
                work.b32.ensure(rows, spec);
                intensity_real_in(f, n, m, field, scale, &mut work.b32, out, parallel)
            }
        }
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
        self.abs_spectrum_scaled(image, work, out, false, parallel);
    }

    /// The MTF of a real `M×M` image: [`FocusPlan::abs_spectrum_real`]
    /// divided by its DC value (when positive), in the same pass; equal, to
    /// the bit, to it followed by [`crate::otf::normalise_dc`].
    pub fn mtf_real(&self, image: &[f64], work: &mut FocusWork, out: &mut [f64], parallel: bool) {
        self.abs_spectrum_scaled(image, work, out, true, parallel);
    }

    fn abs_spectrum_scaled(
        &self,
        image: &[f64],
        work: &mut FocusWork,
        out: &mut [f64],
        by_dc: bool,
        parallel: bool,
    ) {
        let (rows, spec) = self.buffer_lens();
        let m = self.m;
        match &self.fft {
            Transform::F64(f) => {
                work.b64.ensure(rows, spec);
                abs_spectrum_real_in(f, m, image, &mut work.b64, out, by_dc, parallel)
            }
            Transform::F32(f) => {
                work.b32.ensure(rows, spec);
                abs_spectrum_real_in(f, m, image, &mut work.b32, out, by_dc, parallel)
            }
        }
    }
}

/// [`FocusPlan::intensity`] in precision `T`.
#[allow(clippy::too_many_arguments)]
fn intensity_in<T: Real>(
    fft: &Arc<dyn Fft<T>>,
    n: usize,
    m: usize,
    field: &[Complex64],
    scale: f64,
    b: &mut Buffers<T>,
    out: &mut [f64],
    parallel: bool,
) {
    let o = (m - n) / 2;
    // rows of `cols` are pupil columns j, along y
    let cols = &mut b.rows_c[..n * m];
    fill_transposed_modulated(field, n, cols, m, o, parallel);
    fft_rows(cols, m, fft, parallel);
    let spec = &mut b.spec[..m * m];
    transpose_into(cols, n, m, spec, m, o, parallel);
    fft_rows(spec, m, fft, parallel);
    map_rows(spec, out, m, |c| scale * c.norm_sqr().widen(), parallel);
}

/// [`FocusPlan::intensity_real`] in precision `T`.
#[allow(clippy::too_many_arguments)]
fn intensity_real_in<T: Real>(
    fft: &Arc<dyn Fft<T>>,
    n: usize,
    m: usize,
    field: &[f64],
    scale: f64,
    b: &mut Buffers<T>,
    out: &mut [f64],
    parallel: bool,
) {
    let o = (m - n) / 2;
    let h = m / 2 + 1;
    // pairs of real columns packed into complex rows: one FFT serves two
    let np = n.div_ceil(2);
    let packed = &mut b.rows_c[..np * m];
    fill_packed_pairs(field, n, packed, m, o, parallel);
    fft_rows(packed, m, fft, parallel);
    let spec = &mut b.spec[..h * m];
    transpose_unpack_pairs(packed, n, spec, m, o, parallel);
    fft_rows(spec, m, fft, parallel);
    map_rows(
        spec,
        &mut out[..h * m],
        m,
        |c| scale * c.norm_sqr().widen(),
        parallel,
    );
    mirror_lower_rows(out, h, m);
}

/// [`FocusPlan::abs_spectrum_real`] in precision `T`, divided by the DC
/// value when `by_dc` (and it is positive).
fn abs_spectrum_real_in<T: Real>(
    fft: &Arc<dyn Fft<T>>,
    m: usize,
    image: &[f64],
    b: &mut Buffers<T>,
    out: &mut [f64],
    by_dc: bool,
    parallel: bool,
) {
    let h = m / 2 + 1;
    // rows packed in pairs, modulated by (−1)^(y+x) to centre the output
    let packed = &mut b.rows_c[..(m / 2) * m];
    pack_row_pairs(image, m, packed, parallel);
    fft_rows(packed, m, fft, parallel);
    let spec = &mut b.spec[..h * m];
    transpose_unpack_pairs(packed, m, spec, m, 0, parallel);
    fft_rows(spec, m, fft, parallel);
    // the centred DC out[m/2][m/2] comes from spec[m/2][m/2] (m/2 < h)
    let dc = spec[(m / 2) * m + m / 2].norm_sqr().widen().sqrt();
    let inv = if by_dc && dc > 0.0 { 1.0 / dc } else { 1.0 };
    // sqrt(|c|²) rather than hypot: several times faster, and exact enough for an MTF;
    // `· 1.0` is exact, so the unnormalised spectrum is unchanged
    transpose_map_mirror(
        spec,
        h,
        m,
        out,
        |c| c.norm_sqr().widen().sqrt() * inv,
        parallel,
    );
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
    fn mtf_real_is_abs_spectrum_then_normalise_dc_to_the_bit() {
        let m = 16;
        let img: Vec<f64> = (0..m * m).map(|k| ((k * 5 % 13) as f64) / 13.0).collect();
        for p in [Precision::F64, Precision::F32] {
            let plan = FocusPlan::with_precision(m, m, p).unwrap();
            let mut w = plan.workspace();
            let (mut a, mut b) = (vec![0.0; m * m], vec![0.0; m * m]);
            plan.abs_spectrum_real(&img, &mut w, &mut a, false);
            crate::otf::normalise_dc(&mut a, m);
            plan.mtf_real(&img, &mut w, &mut b, true);
            assert_eq!(a, b, "{p}");
            // dc·(1/dc) is 1 up to one rounding, as before the fusion
            assert!((b[(m / 2) * m + m / 2] - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn f32_intensity_matches_naive_dft_to_single_precision() {
        let (n, m) = (5, 12);
        let field: Vec<Complex64> = (0..n * n)
            .map(|k| Complex64::new((k as f64 * 0.37).sin(), (k as f64 * 0.11).cos()))
            .collect();
        let plan = FocusPlan::with_precision(n, m, Precision::F32).unwrap();
        let mut w = plan.workspace();
        let mut out = vec![0.0; m * m];
        plan.intensity(&field, 1.0, &mut w, &mut out, false);
        let reference = naive(&field, n, m);
        let peak = reference.iter().cloned().fold(0.0, f64::max);
        let worst = out
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // f32 rounding (ε = 6e-8) of a 12-point transform: a few ε of the peak, not more
        assert!(worst < 1e-6 * peak, "worst {worst:e} of peak {peak:e}");
        assert!(worst > 1e-13 * peak, "f32 path not taken: {worst:e}");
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
