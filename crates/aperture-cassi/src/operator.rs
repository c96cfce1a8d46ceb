//! The CASSI forward operators Φ, their adjoints Φᵀ and the exact diagonal
//! of ΦΦᵀ.
//!
//! ## Single disperser (SD-CASSI; Wagadarikar et al., Appl. Opt. 47, B44
//! (2008); Brady §10.6)
//! The mask `T` (`rows × cols`) codes the scene in the image plane, then a
//! prism shears band `k` by `d·k` columns onto the detector
//! (`rows × (cols + d·(L − 1))`):
//! `g[i, j] = Σ_k T[i, j − d·k]·f[i, j − d·k, k]` (terms with
//! `j − d·k ∉ [0, cols)` vanish). Adjoint: `(Φᵀg)[i, c, k] = T[i, c]·g[i, c + d·k]`.
//!
//! ## Dual disperser (DD-CASSI; Gehm et al., Opt. Express 15, 14013 (2007))
//! The first disperser shears the spectrum onto the mask and the second
//! undoes the shear, so the detector is spatially registered (`rows × cols`)
//! and every band sees the mask shifted by `d·k`:
//! `g[i, j] = Σ_k T[i, j − d·k]·f[i, j, k]`. The mask is indexed from
//! `−d·(L − 1)`: it is stored `rows × (cols + d·(L − 1))` wide with the
//! column `j − d·k` at storage column `j − d·k + d·(L − 1)`.
//! Adjoint: `(Φᵀg)[i, j, k] = T[i, j − d·k]·g[i, j]`.
//!
//! ## ΦΦᵀ
//! For one shot both operators are sums over `k` of a shift `S_k` times a
//! diagonal mask, and `S_k D S_kᵀ` is diagonal, so
//! `ΦΦᵀ = diag(R)` with `R[i, j] = Σ_k T[i, j − d·k]²` (SD, and DD with its
//! indexing). `R` is zero where no open mask pixel reaches the detector
//! pixel; [`CassiOperator::inverse_phi_sum`] sets `1/R` to 0 there (the
//! residual there is 0 for noise-free data, and `Φᵀ` ignores those pixels).
//!
//! ## Several shots
//! `S` masks give `S` stacked measurements, `Φ = [Φ_1; …; Φ_S]`. Each block
//! `Φ_s Φ_tᵀ` is diagonal (the rows of shots `s` and `t` at one detector
//! pixel share the voxels of that pixel and no others), so `ΦΦᵀ` is
//! block-diagonal with one `S × S` block per detector pixel `p`:
//! `G_p[s, t] = Σ_k T_s[i, j − d·k]·T_t[i, j − d·k]` (SD; DD with its mask
//! indexing). [`CassiOperator::gram_solve`] solves `(G_p + γI) z_p = r_p`
//! pixel by pixel ([`crate::gram`]: LDLᵀ with zero pivots dropped, a
//! generalised inverse for singular blocks, e.g. two shots with the same
//! mask columns there), so the data steps `x + Φᵀ(ΦΦᵀ)⁻¹(y − Φx)` are the
//! exact projections for any `S`.
//!
//! ## Objective blur
//! With a [`BandBlur`] `B` (see [`crate::blur`]) the operator is `Φ·B`:
//! forward blurs each band then codes, adjoint is `Bᵀ·Φᵀ`. `ΦBBᵀΦᵀ` is no
//! longer (block-)diagonal; [`CassiOperator::gram_solve`] keeps using the
//! unblurred `ΦΦᵀ`, so the data step `x + BᵀΦᵀ(ΦΦᵀ)⁻¹(y − ΦBx)` is a
//! preconditioned Landweber step rather than an exact projection. It is
//! stable: `ΦᵀΦΦᵀ⁻¹Φ` is an orthogonal projector and `‖B‖₂ ≤ 1` (unit-sum
//! non-negative kernels, zero edges), so the step's operator
//! `BᵀΦᵀ(ΦΦᵀ)⁻¹ΦB` has norm ≤ 1.

use crate::blur::BandBlur;
use crate::{gram, Error, Planes, Result};
use ndarray::Array2;
use rayon::prelude::*;

/// The disperser layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Architecture {
    /// One disperser after the mask (SD-CASSI): a sheared, wider detector image.
    SingleDisperser,
    /// Two opposed dispersers around the mask (DD-CASSI): a registered detector image.
    DualDisperser,
}

/// A CASSI measurement operator: geometry, masks and `diag(ΦΦᵀ)` per shot.
#[derive(Debug, Clone)]
pub struct CassiOperator {
    architecture: Architecture,
    dispersion_px: usize,
    rows: usize,
    cols: usize,
    bands: usize,
    mask_cols: usize,
    det_cols: usize,
    masks: Vec<Vec<f64>>,
    phi_sum: Vec<Vec<f64>>,
    inv_phi_sum: Vec<Vec<f64>>,
    /// `S × S` blocks of `ΦΦᵀ` per detector pixel (empty for one shot).
    blocks: Vec<f64>,
    blur: Option<BandBlur>,
}

impl CassiOperator {
    /// The mask shape `(rows, columns)` the architecture needs.
    pub fn mask_shape(
        architecture: Architecture,
        rows: usize,
        cols: usize,
        bands: usize,
        dispersion_px: usize,
    ) -> (usize, usize) {
        match architecture {
            Architecture::SingleDisperser => (rows, cols),
            Architecture::DualDisperser => (rows, cols + dispersion_px * bands.saturating_sub(1)),
        }
    }

    /// The detector shape `(rows, columns)` of one shot.
    pub fn detector_shape(
        architecture: Architecture,
        rows: usize,
        cols: usize,
        bands: usize,
        dispersion_px: usize,
    ) -> (usize, usize) {
        match architecture {
            Architecture::SingleDisperser => (rows, cols + dispersion_px * bands.saturating_sub(1)),
            Architecture::DualDisperser => (rows, cols),
        }
    }

    /// An operator for a `rows × cols × bands` cube, one mask per shot.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `dispersion_px_per_band` (0), `mask`
    /// (no shot, wrong shape, a value outside `[0, 1]` or not finite, all
    /// zeros) or `cube` (empty).
    pub fn new(
        architecture: Architecture,
        dispersion_px: usize,
        masks: Vec<Array2<f64>>,
        rows: usize,
        cols: usize,
        bands: usize,
    ) -> Result<Self> {
        if rows == 0 || cols == 0 || bands == 0 {
            return Err(Error::invalid(
                "cube",
                format!("{rows}×{cols}×{bands}"),
                "the cube must not be empty",
            ));
        }
        if dispersion_px == 0 {
            return Err(Error::invalid(
                "dispersion_px_per_band",
                0,
                "must be a whole number of pixels >= 1 (1 as in Brady's text, 2 as in the TSA benchmark)",
            ));
        }
        if masks.is_empty() {
            return Err(Error::invalid("shots", 0, "give at least one mask"));
        }
        let (mr, mc) = Self::mask_shape(architecture, rows, cols, bands, dispersion_px);
        let (_, det_cols) = Self::detector_shape(architecture, rows, cols, bands, dispersion_px);
        let mut flat = Vec::with_capacity(masks.len());
        for (s, m) in masks.iter().enumerate() {
            if m.dim() != (mr, mc) {
                return Err(Error::invalid(
                    format!("mask[{s}]"),
                    format!("{:?}", m.dim()),
                    format!("the mask must be {mr}×{mc} for this cube and architecture"),
                ));
            }
            if let Some(v) = m
                .iter()
                .find(|v| !(v.is_finite() && (0.0..=1.0).contains(*v)))
            {
                return Err(Error::invalid(
                    format!("mask[{s}]"),
                    v,
                    "transmissions must lie in [0, 1]",
                ));
            }
            if m.iter().all(|v| *v == 0.0) {
                return Err(Error::invalid(
                    format!("mask[{s}]"),
                    "all zeros",
                    "the mask blocks every pixel (ΦΦᵀ would be 0 everywhere): open some pixels",
                ));
            }
            flat.push(m.iter().cloned().collect::<Vec<f64>>());
        }
        let mut op = CassiOperator {
            architecture,
            dispersion_px,
            rows,
            cols,
            bands,
            mask_cols: mc,
            det_cols,
            masks: flat,
            phi_sum: Vec::new(),
            inv_phi_sum: Vec::new(),
            blocks: Vec::new(),
            blur: None,
        };
        op.phi_sum = (0..op.shots()).map(|s| op.compute_phi_sum(s)).collect();
        op.inv_phi_sum = op
            .phi_sum
            .iter()
            .map(|r| {
                r.iter()
                    .map(|v| if *v > 0.0 { 1.0 / v } else { 0.0 })
                    .collect()
            })
            .collect();
        if op.shots() > 1 {
            op.blocks = op.compute_blocks();
        }
        Ok(op)
    }

    /// The same operator with the objective blur `B` before the coding
    /// (`Φ·B`, see the module doc).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `psf` when the kernel count differs
    /// from the band count.
    pub fn with_blur(mut self, blur: BandBlur) -> Result<Self> {
        if blur.bands() != self.bands {
            return Err(Error::invalid(
                "psf",
                format!("{} kernels", blur.bands()),
                format!("give one PSF per band ({} bands)", self.bands),
            ));
        }
        self.blur = Some(blur);
        Ok(self)
    }

    /// The objective blur, when there is one.
    pub fn blur(&self) -> Option<&BandBlur> {
        self.blur.as_ref()
    }

    /// The same operator without the blur.
    pub fn without_blur(&self) -> Self {
        let mut op = self.clone();
        op.blur = None;
        op
    }

    /// The `S × S` block of `ΦΦᵀ` at every detector pixel, pixel-major
    /// (`blocks[p·S² + s·S + t]`).
    fn compute_blocks(&self) -> Vec<f64> {
        let ns = self.shots();
        let np = self.rows * self.det_cols;
        let mut b = vec![0.0; np * ns * ns];
        for s in 0..ns {
            for t in s..ns {
                for i in 0..self.rows {
                    for k in 0..self.bands {
                        let d0 = i * self.det_cols + self.det_offset(k);
                        let (ms, mt) = (self.mask_row(s, i, k), self.mask_row(t, i, k));
                        for (c, (a, q)) in ms.iter().zip(mt).enumerate() {
                            let p = d0 + c;
                            b[p * ns * ns + s * ns + t] += a * q;
                        }
                    }
                }
                if t != s {
                    for p in 0..np {
                        b[p * ns * ns + t * ns + s] = b[p * ns * ns + s * ns + t];
                    }
                }
            }
        }
        b
    }

    /// The `S × S` block of `ΦΦᵀ` (without blur) at detector pixel `(i, j)`,
    /// row-major.
    pub fn gram_block(&self, i: usize, j: usize) -> Vec<f64> {
        let p = i * self.det_cols + j;
        if self.shots() == 1 {
            return vec![self.phi_sum[0][p]];
        }
        let n2 = self.shots() * self.shots();
        self.blocks[p * n2..(p + 1) * n2].to_vec()
    }

    /// `z = (ΦΦᵀ + γI)⁻¹ r` with the unblurred `ΦΦᵀ`, pixel by pixel (a
    /// generalised inverse where a block is singular; see the module doc).
    pub fn gram_solve(&self, r: &Planes, gamma: f64) -> Planes {
        let ns = self.shots();
        let np = self.rows * self.det_cols;
        let mut z = r.clone();
        if ns == 1 {
            for (o, v) in z.data.iter_mut().zip(&self.phi_sum[0]) {
                *o = if v + gamma > 0.0 {
                    *o / (v + gamma)
                } else {
                    0.0
                };
            }
            return z;
        }
        gram::solve_blocks(&self.blocks, ns, np, gamma, &mut z.data);
        z
    }

    /// `rᵀ(ΦΦᵀ)⁻¹r` with the unblurred `ΦΦᵀ` (one shot: `Σ r²/R`, the zeros
    /// of `R` guarded as in [`CassiOperator::inverse_phi_sum`]; several: the
    /// per-pixel block solve): the squared residual norm in the metric whose
    /// gradient step is GAP's data step.
    pub fn weighted_norm_sq(&self, r: &Planes) -> f64 {
        if self.shots() == 1 {
            return r
                .data
                .iter()
                .zip(&self.inv_phi_sum[0])
                .map(|(a, w)| a * a * w)
                .sum();
        }
        let z = self.gram_solve(r, 0.0);
        r.data.iter().zip(&z.data).map(|(a, b)| a * b).sum()
    }

    /// `out += Φᵀ(ΦΦᵀ + γI)⁻¹ r` (with blur `Bᵀ` in front): the data step of
    /// GAP (`γ = 0`) and ADMM.
    pub fn project_add(&self, r: &Planes, gamma: f64, out: &mut Planes) {
        if self.shots() == 1 {
            // one shot: the diagonal weights, as `baseline` has always used them
            let w = if gamma == 0.0 {
                self.inv_phi_sum.clone()
            } else {
                self.regularised_inverse(gamma)
            };
            self.adjoint_add_weighted(r, Some(&w), 1.0, out);
            return;
        }
        let z = self.gram_solve(r, gamma);
        self.adjoint_add(&z, out);
    }

    /// The architecture.
    pub fn architecture(&self) -> Architecture {
        self.architecture
    }
    /// Dispersion in pixels per band.
    pub fn dispersion_px(&self) -> usize {
        self.dispersion_px
    }
    /// Number of shots (masks).
    pub fn shots(&self) -> usize {
        self.masks.len()
    }
    /// Cube shape `(rows, cols, bands)`.
    pub fn cube_shape(&self) -> (usize, usize, usize) {
        (self.rows, self.cols, self.bands)
    }
    /// Detector shape of one shot.
    pub fn detector(&self) -> (usize, usize) {
        (self.rows, self.det_cols)
    }

    /// Offset of band `k`'s window in the stored mask.
    fn mask_offset(&self, k: usize) -> usize {
        match self.architecture {
            Architecture::SingleDisperser => 0,
            Architecture::DualDisperser => self.dispersion_px * (self.bands - 1 - k),
        }
    }

    /// Detector column of cube column 0 in band `k`.
    fn det_offset(&self, k: usize) -> usize {
        match self.architecture {
            Architecture::SingleDisperser => self.dispersion_px * k,
            Architecture::DualDisperser => 0,
        }
    }

    fn mask_row(&self, s: usize, i: usize, k: usize) -> &[f64] {
        let o = i * self.mask_cols + self.mask_offset(k);
        &self.masks[s][o..o + self.cols]
    }

    fn compute_phi_sum(&self, s: usize) -> Vec<f64> {
        let mut r = vec![0.0; self.rows * self.det_cols];
        for i in 0..self.rows {
            for k in 0..self.bands {
                let d0 = i * self.det_cols + self.det_offset(k);
                for (o, t) in r[d0..d0 + self.cols].iter_mut().zip(self.mask_row(s, i, k)) {
                    *o += t * t;
                }
            }
        }
        r
    }

    /// `diag(ΦΦᵀ)` of shot `s`, `rows × detector columns`, row-major.
    pub fn phi_sum(&self, s: usize) -> &[f64] {
        &self.phi_sum[s]
    }

    /// `1/diag(ΦΦᵀ)` of shot `s`, 0 where the diagonal is 0.
    pub fn inverse_phi_sum(&self, s: usize) -> &[f64] {
        &self.inv_phi_sum[s]
    }

    /// Detector pixels of shot `s` that no open mask pixel reaches.
    pub fn zero_count(&self, s: usize) -> usize {
        self.phi_sum[s].iter().filter(|v| **v == 0.0).count()
    }

    /// The mask of shot `s` as stored.
    pub fn mask(&self, s: usize) -> Array2<f64> {
        Array2::from_shape_vec((self.rows, self.mask_cols), self.masks[s].clone())
            .expect("mask length matches its shape")
    }

    fn check_cube(&self, x: &Planes) -> Result<()> {
        if (x.planes, x.rows, x.cols) != (self.bands, self.rows, self.cols) {
            return Err(Error::invalid(
                "cube",
                format!("{}×{}×{}", x.rows, x.cols, x.planes),
                format!(
                    "the operator takes {}×{}×{} cubes",
                    self.rows, self.cols, self.bands
                ),
            ));
        }
        Ok(())
    }

    fn check_measurement(&self, g: &Planes) -> Result<()> {
        if (g.planes, g.rows, g.cols) != (self.shots(), self.rows, self.det_cols) {
            return Err(Error::invalid(
                "measurement",
                format!("{} shots of {}×{}", g.planes, g.rows, g.cols),
                format!(
                    "the operator gives {} shots of {}×{}",
                    self.shots(),
                    self.rows,
                    self.det_cols
                ),
            ));
        }
        Ok(())
    }

    /// `Φx`: one detector image per shot.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a cube of another shape.
    pub fn forward(&self, x: &Planes) -> Result<Planes> {
        self.check_cube(x)?;
        let mut g = Planes::zeros(self.shots(), self.rows, self.det_cols);
        self.forward_into(x, &mut g);
        Ok(g)
    }

    /// `Φᵀg`: a cube.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a measurement of another shape.
    pub fn adjoint(&self, g: &Planes) -> Result<Planes> {
        self.check_measurement(g)?;
        let mut x = Planes::zeros(self.bands, self.rows, self.cols);
        self.adjoint_add(g, &mut x);
        Ok(x)
    }

    /// `out = Φx` (with blur `ΦBx`; shapes as the operator's; unchecked
    /// beyond debug asserts).
    pub fn forward_into(&self, x: &Planes, out: &mut Planes) {
        match &self.blur {
            Some(b) => {
                let mut bx = Planes::zeros(x.planes, x.rows, x.cols);
                b.apply(x, &mut bx);
                self.code_into(&bx, out);
            }
            None => self.code_into(x, out),
        }
    }

    /// `out = Φx` without the blur.
    fn code_into(&self, x: &Planes, out: &mut Planes) {
        debug_assert_eq!(out.data.len(), self.shots() * self.rows * self.det_cols);
        let n = self.rows * self.cols;
        let dc = self.det_cols;
        out.data
            .par_chunks_mut(dc)
            .enumerate()
            .for_each(|(row_index, grow)| {
                let (s, i) = (row_index / self.rows, row_index % self.rows);
                grow.iter_mut().for_each(|v| *v = 0.0);
                for k in 0..self.bands {
                    let f = &x.data[k * n + i * self.cols..k * n + (i + 1) * self.cols];
                    let t = self.mask_row(s, i, k);
                    let d0 = self.det_offset(k);
                    for ((o, a), b) in grow[d0..d0 + self.cols].iter_mut().zip(t).zip(f) {
                        *o += a * b;
                    }
                }
            });
    }

    /// `out += scale·Σ_s Φ_sᵀ(w_s ⊙ r_s)` (with blur `Bᵀ` in front) with `r`
    /// a measurement and `w` an optional per-shot weight image applied to `r`
    /// first (`None`: 1).
    pub fn adjoint_add_weighted(
        &self,
        r: &Planes,
        weight: Option<&[Vec<f64>]>,
        scale: f64,
        out: &mut Planes,
    ) {
        match &self.blur {
            Some(b) => {
                let mut tmp = Planes::zeros(out.planes, out.rows, out.cols);
                self.code_adjoint_add(r, weight, scale, &mut tmp);
                let mut bt = Planes::zeros(out.planes, out.rows, out.cols);
                b.apply_adjoint(&tmp, &mut bt);
                out.data.iter_mut().zip(&bt.data).for_each(|(o, v)| *o += v);
            }
            None => self.code_adjoint_add(r, weight, scale, out),
        }
    }

    fn code_adjoint_add(
        &self,
        r: &Planes,
        weight: Option<&[Vec<f64>]>,
        scale: f64,
        out: &mut Planes,
    ) {
        let c = self.cols;
        let dc = self.det_cols;
        out.data
            .par_chunks_mut(c)
            .enumerate()
            .for_each(|(row_index, xrow)| {
                let (k, i) = (row_index / self.rows, row_index % self.rows);
                let d0 = self.det_offset(k);
                for s in 0..self.shots() {
                    let base = s * self.rows * dc + i * dc + d0;
                    let g = &r.data[base..base + c];
                    let t = self.mask_row(s, i, k);
                    match weight {
                        Some(w) => {
                            let wr = &w[s][i * dc + d0..i * dc + d0 + c];
                            for (((o, a), b), q) in xrow.iter_mut().zip(t).zip(g).zip(wr) {
                                *o += scale * a * b * q;
                            }
                        }
                        None => {
                            for ((o, a), b) in xrow.iter_mut().zip(t).zip(g) {
                                *o += scale * a * b;
                            }
                        }
                    }
                }
            });
    }

    /// `out += Φᵀg`.
    pub fn adjoint_add(&self, g: &Planes, out: &mut Planes) {
        self.adjoint_add_weighted(g, None, 1.0, out);
    }

    /// The per-shot inverse diagonals, for [`CassiOperator::adjoint_add_weighted`].
    pub fn inverse_phi_sums(&self) -> &[Vec<f64>] {
        &self.inv_phi_sum
    }

    /// `1/(R_s + γ)` per shot (0 where `R_s + γ = 0`).
    pub fn regularised_inverse(&self, gamma: f64) -> Vec<Vec<f64>> {
        self.phi_sum
            .iter()
            .map(|r| {
                r.iter()
                    .map(|v| {
                        if v + gamma > 0.0 {
                            1.0 / (v + gamma)
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// The baseline `x₀ = Φᵀ(ΦΦᵀ)⁻¹y` (one shot: `Φᵀ(y/R)`, zeros of `R`
    /// guarded; several: the per-pixel block solve; with blur `Bᵀ` in front),
    /// the minimum-norm solution of `Φx = y` without blur.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a measurement of another shape.
    pub fn baseline(&self, y: &Planes) -> Result<Planes> {
        self.check_measurement(y)?;
        let mut x = Planes::zeros(self.bands, self.rows, self.cols);
        self.project_add(y, 0.0, &mut x);
        Ok(x)
    }

    /// Checks a measurement's shape and finiteness.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `measurement`.
    pub fn validate_measurement(&self, y: &Planes) -> Result<()> {
        self.check_measurement(y)?;
        if let Some(p) = y.data.iter().position(|v| !v.is_finite()) {
            let n = y.plane_len();
            return Err(Error::invalid(
                format!(
                    "measurement[{}, {}, {}]",
                    p / n,
                    (p % n) / y.cols,
                    p % y.cols
                ),
                y.data[p],
                "every detector pixel must be finite",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::mask::bernoulli;

    /// A seeded uniform sequence on [−0.5, 0.5) (an LCG) for the tests.
    pub(crate) fn pseudo(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((s >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
            })
            .collect()
    }

    #[test]
    fn adjoint_identity_both_architectures_and_shots() {
        for arch in [Architecture::SingleDisperser, Architecture::DualDisperser] {
            for (d, shots) in [(1, 1), (2, 1), (3, 2)] {
                let (r, c, l) = (9, 11, 5);
                let (mr, mc) = CassiOperator::mask_shape(arch, r, c, l, d);
                let masks = (0..shots)
                    .map(|s| bernoulli(mr, mc, 0.5, 3 + s as u64).unwrap())
                    .collect();
                let op = CassiOperator::new(arch, d, masks, r, c, l).unwrap();
                let (_, dc) = op.detector();
                let x = Planes {
                    planes: l,
                    rows: r,
                    cols: c,
                    data: pseudo(l * r * c, 1),
                };
                let g = Planes {
                    planes: shots,
                    rows: r,
                    cols: dc,
                    data: pseudo(shots * r * dc, 2),
                };
                let ax = op.forward(&x).unwrap();
                let atg = op.adjoint(&g).unwrap();
                let lhs: f64 = ax.data.iter().zip(&g.data).map(|(a, b)| a * b).sum();
                let rhs: f64 = x.data.iter().zip(&atg.data).map(|(a, b)| a * b).sum();
                assert!(
                    (lhs - rhs).abs() <= 1e-13 * lhs.abs().max(1.0),
                    "{arch:?} {d}: {lhs} {rhs}"
                );
            }
        }
    }

    #[test]
    fn forward_matches_the_formula_pixel_by_pixel() {
        let (r, c, l, d) = (3, 4, 3, 2);
        let t = bernoulli(r, c, 0.6, 9).unwrap();
        let op =
            CassiOperator::new(Architecture::SingleDisperser, d, vec![t.clone()], r, c, l).unwrap();
        let x = Planes {
            planes: l,
            rows: r,
            cols: c,
            data: pseudo(l * r * c, 5),
        };
        let g = op.forward(&x).unwrap();
        for i in 0..r {
            for j in 0..c + d * (l - 1) {
                let mut want = 0.0;
                for k in 0..l {
                    if j >= d * k && j - d * k < c {
                        want += t[[i, j - d * k]] * x.data[k * r * c + i * c + j - d * k];
                    }
                }
                assert!((g.data[i * g.cols + j] - want).abs() < 1e-15);
            }
        }
    }

    /// Dense `Φ` of a tiny operator, column by column (`Φ e_v` for every voxel).
    fn dense(op: &CassiOperator) -> (Vec<Vec<f64>>, usize) {
        let (r, c, l) = op.cube_shape();
        let m = op.shots() * r * op.detector().1;
        let mut cols = Vec::new();
        for v in 0..r * c * l {
            let mut x = Planes::zeros(l, r, c);
            x.data[v] = 1.0;
            cols.push(op.forward(&x).unwrap().data);
        }
        (cols, m)
    }

    #[test]
    fn multi_shot_blocks_and_solve_match_a_dense_phi_phi_t() {
        for arch in [Architecture::SingleDisperser, Architecture::DualDisperser] {
            let (r, c, l, d, shots) = (4, 5, 3, 1, 3);
            let (mr, mc) = CassiOperator::mask_shape(arch, r, c, l, d);
            let mut masks: Vec<Array2<f64>> = (0..shots)
                .map(|s| bernoulli(mr, mc, 0.6, 20 + s as u64).unwrap())
                .collect();
            // a grey mask and a repeated one make blocks with general and singular entries
            masks[2] = masks[0].mapv(|v| 0.25 + 0.5 * v);
            masks.push(masks[1].clone());
            let op = CassiOperator::new(arch, d, masks, r, c, l).unwrap();
            let (phi, m) = dense(&op);
            let gram = |a: usize, b: usize| -> f64 { phi.iter().map(|col| col[a] * col[b]).sum() };
            let (_, dc) = op.detector();
            let np = r * dc;
            let ns = op.shots();
            for a in 0..m {
                for b in 0..m {
                    let (sa, pa, sb, pb) = (a / np, a % np, b / np, b % np);
                    let want = gram(a, b);
                    let got = if pa == pb {
                        op.gram_block(pa / dc, pa % dc)[sa * ns + sb]
                    } else {
                        0.0
                    };
                    assert!(
                        (want - got).abs() < 1e-10,
                        "{arch:?} ({a}, {b}): {want} {got}"
                    );
                }
            }
            // ΦΦᵀ z = r for r in range(Φ) (r = Φx): the solve inverts the blocks
            let x = Planes {
                planes: l,
                rows: r,
                cols: c,
                data: pseudo(l * r * c, 8),
            };
            let y = op.forward(&x).unwrap();
            let z = op.gram_solve(&y, 0.0);
            for a in 0..m {
                let back: f64 = (0..m).map(|b| gram(a, b) * z.data[b]).sum();
                assert!(
                    (back - y.data[a]).abs() < 1e-10,
                    "{arch:?} row {a}: {back} {}",
                    y.data[a]
                );
            }
            // and the projection of 0 on {Φx = y} is the dense minimum-norm solution's image:
            // Φ(Φᵀz) = y
            let x0 = op.baseline(&y).unwrap();
            let y0 = op.forward(&x0).unwrap();
            for (a, b) in y0.data.iter().zip(&y.data) {
                assert!((a - b).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn blurred_operator_adjoint_identity() {
        use crate::blur::{BandBlur, OpticsSpec};
        let (r, c, l, d) = (10, 12, 4, 2);
        let blur = BandBlur::from_optics(
            &OpticsSpec {
                defocus_waves: 1.0,
                ..OpticsSpec::diffraction_limited(6.0, 4.0)
            },
            &[450.0, 500.0, 550.0, 650.0],
        )
        .unwrap();
        let masks = vec![
            bernoulli(r, c, 0.5, 1).unwrap(),
            bernoulli(r, c, 0.5, 2).unwrap(),
        ];
        let op = CassiOperator::new(Architecture::SingleDisperser, d, masks, r, c, l)
            .unwrap()
            .with_blur(blur)
            .unwrap();
        let (_, dc) = op.detector();
        let x = Planes {
            planes: l,
            rows: r,
            cols: c,
            data: pseudo(l * r * c, 3),
        };
        let g = Planes {
            planes: 2,
            rows: r,
            cols: dc,
            data: pseudo(2 * r * dc, 4),
        };
        let lhs: f64 = op
            .forward(&x)
            .unwrap()
            .data
            .iter()
            .zip(&g.data)
            .map(|(a, b)| a * b)
            .sum();
        let rhs: f64 = op
            .adjoint(&g)
            .unwrap()
            .data
            .iter()
            .zip(&x.data)
            .map(|(a, b)| a * b)
            .sum();
        assert!(
            (lhs - rhs).abs() <= 1e-10 * lhs.abs().max(1.0),
            "{lhs} {rhs}"
        );
        // the blur changes the measurement
        let y0 = op.without_blur().forward(&x).unwrap();
        let y1 = op.forward(&x).unwrap();
        assert!(y0
            .data
            .iter()
            .zip(&y1.data)
            .any(|(a, b)| (a - b).abs() > 1e-3));
    }
}
