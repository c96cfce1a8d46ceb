//! The rays of one SART projection: their samples and bilinear taps, the
//! ray sums `Σ w·x`, `Σ w²`, the corrections `δ`, and the spread of the
//! tapered corrections into the estimate (the geometry is in the module
//! doc of [`crate::sart`]).
//!
//! ## Summation order
//! A ray's sums are kept in sixteen partial sums, one per tap of the
//! bilinear stencil and per lane `k mod 4` of the sample index `k`, added
//! at the end in a fixed order (tap, then lane). This breaks the chain of
//! dependent additions of a single running sum, and lets four samples be
//! processed at once with AVX2 (run-time detected) while the scalar path
//! produces the same bits (tested). The order differs from the reference's
//! single running sum only by rounding (about 1e-16 relative).

use rayon::prelude::*;

/// β of the equiripple Hamming taper of the update.
const HAMMING_BETA: f64 = 0.46164;

/// Rays of one projection handed out in this many groups for the
/// parallel sum phase (the spread that follows runs in ray order, so the
/// result does not depend on the grouping or the thread count).
const RAY_GROUPS: usize = 8;

/// Four consecutive interior samples of a ray: their upper-left pixels
/// (the neighbours are `p`, `p + 1`, `p + n`, `p + n + 1`) and the
/// weights times the taper, `wt[tap][lane]`.
pub(crate) struct Block {
    p: [u32; 4],
    wt: [[f64; 4]; 4],
}

/// The taps of the rays of one group, and each ray's correction.
#[derive(Default)]
pub(crate) struct GroupTaps {
    blocks: Vec<Block>,
    /// Taps of the other samples (disc edge, ray ends), one pixel each.
    singles: Vec<(usize, f64)>,
    /// Per ray with a correction: `δ` and the ends of its blocks and singles.
    rays: Vec<(f64, usize, usize)>,
}

/// The sixteen partial sums of a ray (see the module doc).
#[derive(Default)]
struct Sums {
    wx: [[f64; 4]; 4],
    ww: [[f64; 4]; 4],
}

impl Sums {
    fn total(&self) -> (f64, f64) {
        let add = |a: &[[f64; 4]; 4]| a.iter().flatten().fold(0.0, |s, v| s + v);
        (add(&self.wx), add(&self.ww))
    }
}

/// The geometry of one ray: half length `s₀`, sample count `N_s` and the
/// Hamming taper `h_k`, `k = 0…N_s`.
pub(crate) struct Ray {
    s0: f64,
    samples: usize,
    taper: Vec<f64>,
}

/// The position of sample `k` of a ray: upper-left neighbour `(i, j)`
/// (possibly −1) and the bilinear weights times `Δs`.
#[inline(always)]
fn sample(
    k: usize,
    start: (f64, f64),
    step: (f64, f64),
    m: f64,
    ds: f64,
) -> (isize, isize, [f64; 4]) {
    let (ri, ci) = (
        start.0 + k as f64 * step.0 + m,
        start.1 + k as f64 * step.1 + m,
    );
    // the samples lie in the disc of radius N/2 − 1 about N/2, so both
    // coordinates are ≥ 0 (up to rounding, hence the offset of 1) and
    // truncation is the floor
    let (ti, tj) = ((ri + 1.0) as isize, (ci + 1.0) as isize);
    let (di, dj) = (ri + 1.0 - ti as f64, ci + 1.0 - tj as f64);
    let w = [
        (1.0 - di) * (1.0 - dj) * ds,
        (1.0 - di) * dj * ds,
        di * (1.0 - dj) * ds,
        di * dj * ds,
    ];
    (ti - 1, tj - 1, w)
}

impl Ray {
    pub(crate) fn new(n: usize, d: usize) -> Self {
        let rho = (n / 2) as f64 - 1.0;
        let t = d as f64 - (n / 2) as f64;
        let s0 = if rho * rho >= t * t {
            (rho * rho - t * t).sqrt()
        } else {
            0.0
        };
        let samples = 2 * (2.0 * s0).ceil() as usize;
        let taper = if samples >= 2 {
            let arg = 2.0 * std::f64::consts::PI / (samples - 1) as f64;
            (0..=samples)
                .map(|k| (1.0 - HAMMING_BETA) - HAMMING_BETA * (arg * k as f64).cos())
                .collect()
        } else {
            Vec::new()
        };
        Ray { s0, samples, taper }
    }

    /// The entry point, the step per sample and `Δs` at detector `d`.
    fn geometry(&self, n: usize, d: usize, (c, s): (f64, f64)) -> ((f64, f64), (f64, f64), f64) {
        let t = d as f64 - (n / 2) as f64;
        let ds = 2.0 * self.s0 / self.samples as f64;
        (
            (self.s0 * c - t * s, self.s0 * s + t * c),
            (-ds * c, -ds * s),
            ds,
        )
    }

    /// Sample `k` one tap at a time into `sums` (lane `k mod 4`) and `group`.
    fn scalar_sample(
        &self,
        n: usize,
        k: usize,
        geo: ((f64, f64), (f64, f64), f64),
        x: &[f64],
        sums: &mut Sums,
        group: &mut GroupTaps,
    ) {
        let (i, j, w) = sample(k, geo.0, geo.1, (n / 2) as f64, geo.2);
        let (last, h, lane) = (n as isize - 1, self.taper[k], k % 4);
        let taps = [
            (i > 0 && j > 0, 0, 0),
            (i > 0 && j < last, 0, 1),
            (i < last && j > 0, 1, 0),
            (i < last && j < last, 1, 1),
        ];
        for (t, (ok, di, dj)) in taps.into_iter().enumerate() {
            if ok {
                let q = (i + di) as usize * n + (j + dj) as usize;
                sums.wx[t][lane] += w[t] * x[q];
                sums.ww[t][lane] += w[t] * w[t];
                group.singles.push((q, w[t] * h));
            }
        }
    }

    /// Appends the ray's tapered taps to `group` with its correction
    /// `δ = (measured − Σ w·x) / Σ w²` (nothing when `Σ w² = 0`).
    pub(crate) fn correct(
        &self,
        n: usize,
        d: usize,
        cs: (f64, f64),
        measured: f64,
        x: &[f64],
        group: &mut GroupTaps,
    ) {
        #[cfg(target_arch = "x86_64")]
        let vector = std::arch::is_x86_feature_detected!("avx2") && n * n < i32::MAX as usize;
        #[cfg(not(target_arch = "x86_64"))]
        let vector = false;
        self.correct_with(n, d, cs, measured, x, group, vector);
    }

    /// [`Ray::correct`] on the AVX2 path (`vector`, the caller has checked
    /// that the processor has AVX2) or the scalar one.
    #[allow(clippy::too_many_arguments)]
    fn correct_with(
        &self,
        n: usize,
        d: usize,
        cs: (f64, f64),
        measured: f64,
        x: &[f64],
        group: &mut GroupTaps,
        vector: bool,
    ) {
        if self.samples < 2 {
            return;
        }
        let (b0, s0) = (group.blocks.len(), group.singles.len());
        let geo = self.geometry(n, d, cs);
        let mut sums = Sums::default();
        let mut k = 0;
        #[cfg(target_arch = "x86_64")]
        if vector {
            // SAFETY: the caller checked AVX2 and n² < 2³¹; the block
            // function gathers only from blocks whose four samples it has
            // checked to be interior
            k = unsafe { avx2::blocks(self, n, geo, x, &mut sums, group) };
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = vector;
        while k + 4 <= self.samples + 1 {
            if !self.block_scalar(n, k, geo, x, &mut sums, group) {
                for kk in k..k + 4 {
                    self.scalar_sample(n, kk, geo, x, &mut sums, group);
                }
            }
            k += 4;
        }
        for kk in k..=self.samples {
            self.scalar_sample(n, kk, geo, x, &mut sums, group);
        }
        let (wx, ww) = sums.total();
        if ww <= 0.0 {
            group.blocks.truncate(b0);
            group.singles.truncate(s0);
            return;
        }
        group.rays.push((
            (measured - wx) / ww,
            group.blocks.len(),
            group.singles.len(),
        ));
    }

    /// Samples `k … k + 3` as one block when all four are interior
    /// (`false`, nothing done, otherwise); the scalar twin of the AVX2 block.
    fn block_scalar(
        &self,
        n: usize,
        k: usize,
        geo: ((f64, f64), (f64, f64), f64),
        x: &[f64],
        sums: &mut Sums,
        group: &mut GroupTaps,
    ) -> bool {
        let m = (n / 2) as f64;
        let last = n as isize - 1;
        let s: [(isize, isize, [f64; 4]); 4] =
            std::array::from_fn(|l| sample(k + l, geo.0, geo.1, m, geo.2));
        if !s
            .iter()
            .all(|&(i, j, _)| i > 0 && j > 0 && i < last && j < last)
        {
            return false;
        }
        let mut block = Block {
            p: [0; 4],
            wt: [[0.0; 4]; 4],
        };
        for (l, &(i, j, w)) in s.iter().enumerate() {
            let p = i as usize * n + j as usize;
            block.p[l] = p as u32;
            for (t, q) in [p, p + 1, p + n, p + n + 1].into_iter().enumerate() {
                sums.wx[t][l] += w[t] * x[q];
                sums.ww[t][l] += w[t] * w[t];
                block.wt[t][l] = w[t] * self.taper[k + l];
            }
        }
        group.blocks.push(block);
        true
    }
}

/// The corrections of the rays of one projection `p` (one value per
/// detector) against the estimate `x`, in [`RAY_GROUPS`] parallel groups.
pub(crate) fn correct_all(
    rays: &[Ray],
    n: usize,
    cs: (f64, f64),
    p: &[f64],
    x: &[f64],
    groups: &mut [GroupTaps],
) {
    let per = n.div_ceil(groups.len());
    groups.par_iter_mut().enumerate().for_each(|(g, taps)| {
        taps.blocks.clear();
        taps.singles.clear();
        taps.rays.clear();
        for d in g * per..((g + 1) * per).min(n) {
            rays[d].correct(n, d, cs, p[d], x, taps);
        }
    });
}

/// Fresh groups for [`correct_all`].
pub(crate) fn new_groups() -> Vec<GroupTaps> {
    (0..RAY_GROUPS).map(|_| GroupTaps::default()).collect()
}

/// `x += (λ·δ)·w·h` over the taps of the rays of the groups, in ray
/// order; within a ray lane by lane (samples 2 px apart), so that
/// consecutive updates touch different pixels and do not wait for each
/// other. The top and bottom halves of the image are updated by two
/// threads, each applying the taps that fall in its rows: every pixel
/// still receives its additions in the same order, so the result does not
/// depend on the split.
pub(crate) fn spread(groups: &[GroupTaps], n: usize, lambda: f64, x: &mut [f64]) {
    let h = n / 2;
    let (top, bottom) = x.split_at_mut(h * n);
    rayon::join(
        || spread_rows(groups, n, lambda, top, 0),
        || spread_rows(groups, n, lambda, bottom, h * n),
    );
}

/// [`spread`] restricted to the rows held in `part`, which starts at the
/// pixel index `first` of the image.
fn spread_rows(groups: &[GroupTaps], n: usize, lambda: f64, part: &mut [f64], first: usize) {
    let end = first + part.len();
    let mine = |q: usize| q >= first && q < end;
    for g in groups {
        let (mut b0, mut s0) = (0, 0);
        for &(dev, b1, s1) in &g.rays {
            let c = lambda * dev;
            for l in 0..4 {
                for block in &g.blocks[b0..b1] {
                    let p = block.p[l] as usize;
                    if mine(p) {
                        let top = &mut part[p - first..p - first + 2];
                        top[0] += c * block.wt[0][l];
                        top[1] += c * block.wt[1][l];
                    }
                    if mine(p + n) {
                        let bottom = &mut part[p + n - first..p + n - first + 2];
                        bottom[0] += c * block.wt[2][l];
                        bottom[1] += c * block.wt[3][l];
                    }
                }
            }
            for &(q, wt) in &g.singles[s0..s1] {
                if mine(q) {
                    part[q - first] += c * wt;
                }
            }
            (b0, s0) = (b1, s1);
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    //! Four samples at a time, operation for operation as `sample` and
    //! `block_scalar`.
    use super::{Block, GroupTaps, Ray, Sums};
    use std::arch::x86_64::*;

    /// The four lanes of each of four partial-sum rows.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn load4(a: &[[f64; 4]; 4]) -> [__m256d; 4] {
        // SAFETY: each row holds four f64
        a.map(|row| unsafe { _mm256_loadu_pd(row.as_ptr()) })
    }

    /// Stores four vectors into four partial-sum rows.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn store4(v: &[__m256d; 4], a: &mut [[f64; 4]; 4]) {
        for (row, vt) in a.iter_mut().zip(v) {
            // SAFETY: each row holds four f64
            unsafe { _mm256_storeu_pd(row.as_mut_ptr(), *vt) };
        }
    }

    /// Processes every full block of four samples (interior blocks four
    /// lanes at a time, the others sample by sample); returns the index of
    /// the first sample of the tail.
    ///
    /// # Safety
    /// AVX2 present; `x.len() = n²` with `n² < 2³¹`.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn blocks(
        ray: &Ray,
        n: usize,
        geo: ((f64, f64), (f64, f64), f64),
        x: &[f64],
        sums: &mut Sums,
        group: &mut GroupTaps,
    ) -> usize {
        let ((x0, y0), (dx, dy), ds) = geo;
        let m = _mm256_set1_pd((n / 2) as f64);
        let one = _mm256_set1_pd(1.0);
        let (two, last) = (_mm256_set1_pd(2.0), _mm256_set1_pd((n - 1) as f64));
        let lanes = _mm256_setr_pd(0.0, 1.0, 2.0, 3.0);
        let (vx0, vy0, vdx, vdy, vds) = (
            _mm256_set1_pd(x0),
            _mm256_set1_pd(y0),
            _mm256_set1_pd(dx),
            _mm256_set1_pd(dy),
            _mm256_set1_pd(ds),
        );
        let nf = _mm256_set1_pd(n as f64);
        let (mut wx, mut ww) = (load4(&sums.wx), load4(&sums.ww));
        let mut k = 0;
        while k + 4 <= ray.samples + 1 {
            let kv = _mm256_add_pd(_mm256_set1_pd(k as f64), lanes);
            let ri = _mm256_add_pd(_mm256_add_pd(vx0, _mm256_mul_pd(kv, vdx)), m);
            let ci = _mm256_add_pd(_mm256_add_pd(vy0, _mm256_mul_pd(kv, vdy)), m);
            let (ri1, ci1) = (_mm256_add_pd(ri, one), _mm256_add_pd(ci, one));
            let ti = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(ri1);
            let tj = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(ci1);
            // interior: i = ti − 1 and j = tj − 1 in 1..=n−2, i.e. ti, tj in 2..=n−1
            let inside = _mm256_and_pd(
                _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_GE_OQ>(ti, two),
                    _mm256_cmp_pd::<_CMP_LE_OQ>(ti, last),
                ),
                _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_GE_OQ>(tj, two),
                    _mm256_cmp_pd::<_CMP_LE_OQ>(tj, last),
                ),
            );
            if _mm256_movemask_pd(inside) != 0b1111 {
                // a block at the disc's edge: sample by sample, on the same partial sums
                store4(&wx, &mut sums.wx);
                store4(&ww, &mut sums.ww);
                for kk in k..k + 4 {
                    ray.scalar_sample(n, kk, geo, x, sums, group);
                }
                (wx, ww) = (load4(&sums.wx), load4(&sums.ww));
                k += 4;
                continue;
            }
            let (di, dj) = (_mm256_sub_pd(ri1, ti), _mm256_sub_pd(ci1, tj));
            let (gi, gj) = (_mm256_sub_pd(one, di), _mm256_sub_pd(one, dj));
            let w = [
                _mm256_mul_pd(_mm256_mul_pd(gi, gj), vds),
                _mm256_mul_pd(_mm256_mul_pd(gi, dj), vds),
                _mm256_mul_pd(_mm256_mul_pd(di, gj), vds),
                _mm256_mul_pd(_mm256_mul_pd(di, dj), vds),
            ];
            // p = (ti − 1)·n + (tj − 1): an integer below n² < 2³¹, exact in f64
            let pf = _mm256_add_pd(
                _mm256_mul_pd(_mm256_sub_pd(ti, one), nf),
                _mm256_sub_pd(tj, one),
            );
            let idx = _mm256_cvttpd_epi32(pf);
            let base = x.as_ptr();
            // SAFETY: all four samples are interior (checked above), so
            // p + n + 1 ≤ n² − 1 for every lane
            let xs = unsafe {
                [
                    _mm256_i32gather_pd::<8>(base, idx),
                    _mm256_i32gather_pd::<8>(base.add(1), idx),
                    _mm256_i32gather_pd::<8>(base.add(n), idx),
                    _mm256_i32gather_pd::<8>(base.add(n + 1), idx),
                ]
            };
            // SAFETY: k + 3 ≤ N_s, within the taper's N_s + 1 values
            let h = unsafe { _mm256_loadu_pd(ray.taper.as_ptr().add(k)) };
            let mut block = Block {
                p: [0; 4],
                wt: [[0.0; 4]; 4],
            };
            for t in 0..4 {
                wx[t] = _mm256_add_pd(wx[t], _mm256_mul_pd(w[t], xs[t]));
                ww[t] = _mm256_add_pd(ww[t], _mm256_mul_pd(w[t], w[t]));
                // SAFETY: four f64
                unsafe { _mm256_storeu_pd(block.wt[t].as_mut_ptr(), _mm256_mul_pd(w[t], h)) };
            }
            // SAFETY: four i32 into four u32 (the indices are non-negative)
            unsafe { _mm_storeu_si128(block.p.as_mut_ptr().cast(), idx) };
            group.blocks.push(block);
            k += 4;
        }
        store4(&wx, &mut sums.wx);
        store4(&ww, &mut sums.ww);
        k
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vector_and_scalar_paths_agree_bit_for_bit() {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            for n in [48, 49] {
                let x: Vec<f64> = (0..n * n)
                    .map(|q| ((q * 7919) % 1000) as f64 / 1000.0 - 0.3)
                    .collect();
                let mut vector_blocks = 0;
                for d in [0, 1, 3, 10, 24, 31, 46, n - 1] {
                    let ray = Ray::new(n, d);
                    for deg in [0.0f64, 17.0, 45.0, 90.0, 133.7, 179.0, 271.0] {
                        let cs = (deg.to_radians().cos(), deg.to_radians().sin());
                        let (mut g1, mut g2) = (GroupTaps::default(), GroupTaps::default());
                        ray.correct_with(n, d, cs, 0.7, &x, &mut g1, false);
                        ray.correct_with(n, d, cs, 0.7, &x, &mut g2, true);
                        let bits = |g: &GroupTaps| {
                            g.rays
                                .iter()
                                .map(|r| (r.0.to_bits(), r.1, r.2))
                                .collect::<Vec<_>>()
                        };
                        assert_eq!(bits(&g1), bits(&g2), "n = {n}, d = {d}, {deg}°");
                        assert_eq!(g1.singles, g2.singles);
                        assert_eq!(g1.blocks.len(), g2.blocks.len());
                        for (a, b) in g1.blocks.iter().zip(&g2.blocks) {
                            assert_eq!((a.p, a.wt), (b.p, b.wt));
                        }
                        vector_blocks += g2.blocks.len();
                    }
                }
                assert!(
                    vector_blocks > 100,
                    "the vector path ran: {vector_blocks} blocks"
                );
            }
        }
    }

    #[test]
    fn ray_weights_sum_to_the_chord_length() {
        // Σ_k Σ_taps w = Δs·(N_s + 1) = 2·s₀·(1 + 1/N_s): the bilinear
        // weights of a sample sum to Δs when all four neighbours take part
        let n = 64;
        let x = vec![1.0; n * n];
        for d in [20, 32, 40] {
            let ray = Ray::new(n, d);
            let mut g = GroupTaps::default();
            ray.correct(n, d, (0.6f64.cos(), 0.6f64.sin()), 0.0, &x, &mut g);
            let total: f64 = g
                .blocks
                .iter()
                .flat_map(|b| b.wt.iter().flatten())
                .sum::<f64>()
                + g.singles.iter().map(|s| s.1).sum::<f64>();
            // the taps carry the taper h_k, so compare Σ w·h with Σ_k Δs·h_k
            let ds = 2.0 * ray.s0 / ray.samples as f64;
            let expect: f64 = ray.taper.iter().map(|h| h * ds).sum();
            assert!(
                (total - expect).abs() < 1e-9 * expect,
                "d = {d}: {total} vs {expect}"
            );
            // δ for a zero measurement of a unit image: −Σ w / Σ w²
            assert!(g.rays[0].0 < 0.0);
        }
    }
}
