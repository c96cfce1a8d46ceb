//! Sub-pixel refinement of the correlation peak by a matrix-multiply DFT
//! (Guizar-Sicairos, Thurman & Fienup, Opt. Lett. 33, 156 (2008)), and the
//! statistics of the integer correlation surface (peak-to-noise, second
//! peak) that decide whether a registration is reliable.

use super::phase::PhaseCorrelator;
use num_complex::Complex64;
use std::f64::consts::PI;

impl PhaseCorrelator {
    /// Evaluates `|c|` on the `(2h+1)²` grid `centre + (k − h)/factor` and
    /// returns the position and height of its maximum.
    pub(super) fn refine(
        &self,
        p_t: &[Complex64],
        cy: f64,
        cx: f64,
        factor: f64,
        half: usize,
    ) -> (f64, f64, f64) {
        let (rows, cols) = (self.rows, self.cols);
        let m = 2 * half + 1;
        let offsets: Vec<f64> = (0..m).map(|k| (k as f64 - half as f64) / factor).collect();
        // E_y[k][v] = exp(+i2π f_v·y_k/rows), E_x[l][u] = exp(+i2π f_u·x_l/cols).
        let kernel = |freqs: &[f64], centre: f64, len: usize| -> Vec<Complex64> {
            let mut e = Vec::with_capacity(m * len);
            for off in &offsets {
                let t = 2.0 * PI * (centre + off) / len as f64;
                e.extend(freqs.iter().map(|f| Complex64::from_polar(1.0, t * f)));
            }
            e
        };
        let ey = kernel(&self.freq_y, cy, rows);
        let ex = kernel(&self.freq_x, cx, cols);
        // T[u][k] = Σ_v P[u][v]·E_y[k][v]  (cols × m), contiguous over v.
        let mut t = vec![Complex64::default(); cols * m];
        // P is zero outside the band limit: sum only the spans that can hold kept bins
        for ((prow, trow), &(a, b)) in p_t
            .chunks_exact(rows)
            .zip(t.chunks_exact_mut(m))
            .zip(&self.kept_span_t)
        {
            if a == 0 && b == rows {
                continue;
            }
            for (tk, erow) in trow.iter_mut().zip(ey.chunks_exact(rows)) {
                *tk = dot(&prow[..a], &erow[..a]) + dot(&prow[b..], &erow[b..]);
            }
        }
        // c[k][l] = Σ_u E_x[l][u]·T[u][k]; transpose T to make it contiguous.
        let mut tt = vec![Complex64::default(); m * cols];
        for u in 0..cols {
            for k in 0..m {
                tt[k * cols + u] = t[u * m + k];
            }
        }
        let (mut best, mut bk, mut bl) = (-1.0, half, half);
        for k in 0..m {
            let trow = &tt[k * cols..(k + 1) * cols];
            for l in 0..m {
                let v = dot(trow, &ex[l * cols..(l + 1) * cols]).norm_sqr();
                if v > best {
                    (best, bk, bl) = (v, k, l);
                }
            }
        }
        (cy + offsets[bk], cx + offsets[bl], best.sqrt())
    }
}

/// `Σ a_i·b_i` over complex slices, accumulated in four lanes.
fn dot(a: &[Complex64], b: &[Complex64]) -> Complex64 {
    let (mut re, mut im) = ([0.0f64; 4], [0.0f64; 4]);
    let mut ac = a.chunks_exact(4);
    let mut bc = b.chunks_exact(4);
    for (x, y) in (&mut ac).zip(&mut bc) {
        for q in 0..4 {
            re[q] += x[q].re * y[q].re - x[q].im * y[q].im;
            im[q] += x[q].re * y[q].im + x[q].im * y[q].re;
        }
    }
    let mut s = Complex64::new(re.iter().sum(), im.iter().sum());
    for (x, y) in ac.remainder().iter().zip(bc.remainder()) {
        s += x * y;
    }
    s
}

/// Peak-to-noise ratio and second-peak ratio of the correlation surface,
/// given as its squared magnitude `power` (`rows × cols`), around its
/// maximum magnitude `m0` at `(r0, c0)`; the
/// neighbourhood within `exclusion` px (circularly) is left out.
pub(super) fn peak_statistics(
    power: &[f64],
    rows: usize,
    cols: usize,
    r0: usize,
    c0: usize,
    m0: f64,
    exclusion: usize,
) -> (f64, f64) {
    let near = |a: usize, b: usize, len: usize| {
        let d = a.abs_diff(b);
        d.min(len - d) <= exclusion
    };
    let (mut sum2, mut count, mut second) = (0.0, 0usize, 0.0f64);
    for r in 0..rows {
        let rn = near(r, r0, rows);
        for c in 0..cols {
            if rn && near(c, c0, cols) {
                continue;
            }
            let v = power[r * cols + c];
            sum2 += v;
            count += 1;
            second = second.max(v);
        }
    }
    let second = second.sqrt();
    if m0 <= 0.0 {
        return (0.0, 1.0);
    }
    if count == 0 || sum2 <= 0.0 {
        // Nothing outside the peak's neighbourhood (a tiny frame or a
        // perfect delta surface): the peak stands alone.
        return (f64::MAX, 0.0);
    }
    let rms = (sum2 / count as f64).sqrt();
    (m0 / rms, second / m0)
}
