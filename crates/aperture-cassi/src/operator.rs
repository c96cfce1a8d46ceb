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
//! `Φ_s Φ_tᵀ` is diagonal, but the stack is not; the data steps use the mean
//! `(1/S)·Σ_s Φ_sᵀ R_s⁻¹ Φ_s` of the per-shot projections, which is exact
//! for `S = 1` and has norm ≤ 1 for any `S`.

use crate::{Error, Planes, Result};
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
        Ok(op)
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

    /// `out = Φx` (shapes as the operator's; unchecked beyond debug asserts).
    pub fn forward_into(&self, x: &Planes, out: &mut Planes) {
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

    /// `out += Σ_s w_s ⊙ Φ_sᵀ r_s` with `r` a measurement and `w` an optional
    /// per-shot weight image applied to `r` first (`None`: 1).
    pub fn adjoint_add_weighted(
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

    /// The baseline `x₀ = (1/S)·Σ_s Φ_sᵀ(y_s/R_s)` (zeros of `R_s` guarded).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a measurement of another shape.
    pub fn baseline(&self, y: &Planes) -> Result<Planes> {
        self.check_measurement(y)?;
        let mut x = Planes::zeros(self.bands, self.rows, self.cols);
        self.adjoint_add_weighted(
            y,
            Some(&self.inv_phi_sum),
            1.0 / self.shots() as f64,
            &mut x,
        );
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
mod tests {
    use super::*;
    use crate::mask::bernoulli;

    fn pseudo(n: usize, seed: u64) -> Vec<f64> {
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
}
