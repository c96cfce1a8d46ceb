//! The multiframe forward operator of Brady eq. 10.46 on the fine grid.
//!
//! Frame `k` of a capture is
//! `y_k = D_r · P · S_k · H_k · x`:
//! the fine-grid scene `x` (`r·m × r·n`) is blurred by the frame's optics
//! `H_k` (an OTF), shifted by `S_k` (the frame's sub-pixel shift, `r·s_k`
//! fine pixels), integrated over the active area of each low-resolution
//! pixel by `P` (a square of side `r·√ff` fine pixels centred in the pixel,
//! fine pixels partly covered weighted by the covered fraction, normalised
//! to a mean) and decimated by `D_r` (pixel `(i, j)` reads the integrated
//! value of the block starting at fine pixel `(r·i, r·j)`). All of it is
//! circular on the fine grid.
//!
//! ## How it is computed
//! `H_k`, `S_k` and `P` are diagonal in Fourier space: their product is the
//! frame's transfer function `T_k(f) = Ĥ_k(f)·Tx_k(fx)·Ty_k(fy)` with
//! `Tx_k(fx) = e^{−i2π·fx·r·dx_k}·Σ_q g_q·e^{+i2π·fx·q}` (the shift by the
//! Fourier shift theorem, exact for integer `r·dx_k` and band-limited
//! otherwise; `g_q` the pixel weights of fine column `q` of the block) and
//! `Ty_k` likewise. At the Nyquist frequency of an even fine grid the 1D
//! factors take their real part, so that every `T_k` is Hermitian and the
//! operator maps real images to real frames. Decimation folds the fine
//! spectrum onto the coarse one, `Y(u) = r⁻²·Σ_{a,b} Z(u + (a·n, b·m))`,
//! so one application costs one fine real FFT plus one `m × n` inverse FFT
//! per frame; the adjoint replicates each frame's spectrum over the aliases,
//! multiplies by `conj(T_k)`, sums and makes one fine inverse FFT.
//!
//! Optics per frame ([`Optics`]): none, the diffraction-limited MTF of a
//! circular pupil with its cutoff in cycles per low-resolution pixel
//! ([`crate::analytic::circular_mtf`]), or any PSF sampled on the fine grid.

use super::{check_frames, check_scale, LinearOperator, Shift};
use crate::analytic::circular_mtf;
use crate::error::{check_array, require_positive, Error, Result};
use crate::restore::Fft2;
use ndarray::Array2;
use num_complex::Complex64;
use rayon::prelude::*;
use std::f64::consts::PI;

/// The optics of one frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Optics {
    /// No optical blur (a perfect lens).
    None,
    /// Diffraction-limited incoherent imaging through a clear circular
    /// pupil: `MTF(ν) = circular_mtf(ν/ν_c)` with `ν` the radial frequency
    /// and `ν_c` the cutoff `1/(λN)`, both in cycles per low-resolution pixel.
    Diffraction {
        /// Optical cutoff `ν_c = 1/(λN)` in cycles per low-resolution pixel.
        cutoff_cyc_per_lowres_px: f64,
    },
    /// A PSF sampled on the fine grid, centred at index `(rows/2, cols/2)`
    /// of its own array (any size up to the fine grid), scaled to unit sum.
    Psf(Array2<f64>),
}

/// Scratch of one frame: coarse FFT plan and its half spectrum.
struct FrameScratch {
    fft: Fft2,
    spec: Vec<Complex64>,
}

/// The multiframe forward operator `A = [A_1; …; A_K]`, `A_k = D_r·P·S_k·H_k`.
///
/// Input vectors are fine images (`r·m × r·n`, row-major); output vectors
/// are the `K` frames (`m × n` each, row-major) one after the other.
pub struct MultiFrameOperator {
    scale: usize,
    lowres: (usize, usize),
    fine: (usize, usize),
    fill_factor: f64,
    shifts: Vec<Shift>,
    /// 1D transfer along x per frame, `C/2 + 1` values.
    tx: Vec<Vec<Complex64>>,
    /// Distinct optical transfer functions (fine half spectra).
    otfs: Vec<Vec<Complex64>>,
    /// Groups of frames sharing optics and `dy` (so their y factor and the
    /// y fold can be shared).
    groups: Vec<Group>,
    /// Group of each frame.
    group_of: Vec<usize>,
    fine_fft: Fft2,
    fine_spec: Vec<Complex64>,
    /// `Ĥ·X` per distinct OTF (fine half spectra).
    blurred: Vec<Vec<Complex64>>,
    frames: Vec<FrameScratch>,
}

/// Frames with one optics and one `dy`.
struct Group {
    /// Index into `otfs` (`None`: no blur).
    otf: Option<usize>,
    /// 1D transfer along y, `R` values.
    ty: Vec<Complex64>,
    /// The frames of the group.
    members: Vec<usize>,
    /// The fine spectrum folded along y, `(C/2 + 1)·m` values, `[kx·m + ky']`.
    folded: Vec<Complex64>,
}

/// A fine half spectrum, `R·(C/2 + 1)` values.
type HalfSpectrum = Vec<Complex64>;

/// Checks the operator's inputs: a non-empty frame, a scale in range, a
/// fill factor in (0, 1], finite shifts, one optics or one per frame.
fn check_inputs(
    lowres: (usize, usize),
    scale: usize,
    fill_factor: f64,
    shifts: &[Shift],
    optics: &[Optics],
) -> Result<()> {
    let (m, n) = lowres;
    if m == 0 || n == 0 {
        return Err(Error::invalid(
            "lowres",
            format!("{m}×{n}"),
            "frames must have at least one row and one column",
        ));
    }
    check_scale(scale)?;
    if !(fill_factor > 0.0 && fill_factor <= 1.0) {
        return Err(Error::invalid(
            "fill_factor",
            fill_factor,
            "must be in (0, 1] (area fraction of the pixel that collects light)",
        ));
    }
    if shifts.is_empty() {
        return Err(Error::invalid("shifts", 0, "give at least one frame shift"));
    }
    for (k, s) in shifts.iter().enumerate() {
        crate::error::require_finite(&format!("shifts[{k}].dx_px"), s.dx_px)?;
        crate::error::require_finite(&format!("shifts[{k}].dy_px"), s.dy_px)?;
    }
    let k_frames = shifts.len();
    if optics.len() != 1 && optics.len() != k_frames {
        return Err(Error::invalid(
            "optics",
            format!("{} entries for {k_frames} frames", optics.len()),
            "give one optics shared by all frames or one per frame",
        ));
    }
    Ok(())
}

/// The distinct optical transfer functions of `optics` (one shared entry or
/// one per frame) on the fine grid, and the index of each frame's OTF
/// (`None`: no blur); equal optics are transformed once.
fn distinct_otfs(
    optics: &[Optics],
    k_frames: usize,
    scale: usize,
    fine_fft: &mut Fft2,
) -> Result<(Vec<HalfSpectrum>, Vec<Option<usize>>)> {
    let mut distinct: Vec<&Optics> = Vec::new();
    let mut otfs = Vec::new();
    let mut otf_of = Vec::with_capacity(k_frames);
    for k in 0..k_frames {
        let o = if optics.len() == 1 {
            &optics[0]
        } else {
            &optics[k]
        };
        if matches!(o, Optics::None) {
            otf_of.push(None);
            continue;
        }
        if let Some(i) = distinct.iter().position(|d| *d == o) {
            otf_of.push(Some(i));
            continue;
        }
        let field = if optics.len() == 1 {
            "optics".to_string()
        } else {
            format!("optics[{k}]")
        };
        otfs.push(otf_of_optics(o, &field, scale, fine_fft)?);
        distinct.push(o);
        otf_of.push(Some(otfs.len() - 1));
    }
    Ok((otfs, otf_of))
}

/// Groups the frames by (optics, dy), so that frames sharing both share the
/// y transfer factor and the y fold; returns the groups and each frame's group.
fn group_frames(
    shifts: &[Shift],
    otf_of: &[Option<usize>],
    rows: usize,
    folded_len: usize,
    scale: usize,
    g: &[f64],
) -> (Vec<Group>, Vec<usize>) {
    let mut groups: Vec<Group> = Vec::new();
    let mut group_of = Vec::with_capacity(shifts.len());
    for (k, s) in shifts.iter().enumerate() {
        let found = groups.iter().position(|gr| {
            gr.otf == otf_of[k] && shifts[gr.members[0]].dy_px.to_bits() == s.dy_px.to_bits()
        });
        let gi = match found {
            Some(i) => i,
            None => {
                groups.push(Group {
                    otf: otf_of[k],
                    ty: transfer_1d(rows, rows, scale as f64 * s.dy_px, g),
                    members: Vec::new(),
                    folded: vec![Complex64::default(); folded_len],
                });
                groups.len() - 1
            }
        };
        groups[gi].members.push(k);
        group_of.push(gi);
    }
    (groups, group_of)
}

/// Weights `g_q`, `q = 0..r`, of the fine pixels of one low-resolution pixel
/// for an active width of `w = r·√ff` fine pixels centred in the pixel:
/// the covered fraction of each fine pixel over `w`.
fn pixel_weights(scale: usize, fill_factor: f64) -> Vec<f64> {
    let r = scale as f64;
    let w = r * fill_factor.sqrt();
    let (lo, hi) = (0.5 * (r - w), 0.5 * (r + w));
    (0..scale)
        .map(|q| {
            let (a, b) = (q as f64, q as f64 + 1.0);
            (b.min(hi) - a.max(lo)).max(0.0) / w
        })
        .collect()
}

/// 1D transfer `e^{−i2π f·s}·Σ_q g_q e^{+i2π f q}` over the DFT indices
/// `0..len` of a grid of `n` samples (frequencies `k/n`, signed above `n/2`),
/// real part at the Nyquist index of an even `n`.
fn transfer_1d(len: usize, n: usize, shift_fine_px: f64, g: &[f64]) -> Vec<Complex64> {
    (0..len)
        .map(|k| {
            let f = if 2 * k <= n {
                k as f64 / n as f64
            } else {
                (k as f64 - n as f64) / n as f64
            };
            let mut t = Complex64::from_polar(1.0, -2.0 * PI * f * shift_fine_px);
            let p: Complex64 = g
                .iter()
                .enumerate()
                .map(|(q, w)| Complex64::from_polar(*w, 2.0 * PI * f * q as f64))
                .sum();
            t *= p;
            if 2 * k == n {
                t = Complex64::new(t.re, 0.0);
            }
            t
        })
        .collect()
}

impl MultiFrameOperator {
    /// Builds the operator for frames of `lowres = (m, n)` pixels, integer
    /// `scale` r, area `fill_factor` in (0, 1], one shift per frame and
    /// either one [`Optics`] shared by all frames or one per frame.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an empty size, a scale outside 1..=16, a
    /// fill factor outside (0, 1], no shifts, non-finite shifts, an optics
    /// list of the wrong length, a non-positive cutoff, or a PSF that is
    /// non-finite, larger than the fine grid or of non-positive sum.
    pub fn new(
        lowres: (usize, usize),
        scale: usize,
        fill_factor: f64,
        shifts: &[Shift],
        optics: &[Optics],
    ) -> Result<Self> {
        check_inputs(lowres, scale, fill_factor, shifts, optics)?;
        let (m, n) = lowres;
        let k_frames = shifts.len();
        let (rows, cols) = (scale * m, scale * n);
        let mut fine_fft = Fft2::new(rows, cols);
        let g = pixel_weights(scale, fill_factor);
        let half = cols / 2 + 1;
        let tx = shifts
            .iter()
            .map(|s| transfer_1d(half, cols, scale as f64 * s.dx_px, &g))
            .collect();
        let (otfs, otf_of) = distinct_otfs(optics, k_frames, scale, &mut fine_fft)?;
        let (groups, group_of) = group_frames(shifts, &otf_of, rows, half * m, scale, &g);
        let blurred = otfs
            .iter()
            .map(|_| fine_fft.spectrum().into_vec())
            .collect();
        let frames = (0..k_frames)
            .map(|_| {
                let fft = Fft2::new(m, n);
                let spec = fft.spectrum().into_vec();
                FrameScratch { fft, spec }
            })
            .collect();
        let fine_spec = fine_fft.spectrum().into_vec();
        Ok(MultiFrameOperator {
            scale,
            lowres,
            fine: (rows, cols),
            fill_factor,
            shifts: shifts.to_vec(),
            tx,
            otfs,
            groups,
            group_of,
            fine_fft,
            fine_spec,
            blurred,
            frames,
        })
    }

    /// The integer scale factor r.
    pub fn scale(&self) -> usize {
        self.scale
    }

    /// Size `(m, n)` of a low-resolution frame.
    pub fn lowres_dim(&self) -> (usize, usize) {
        self.lowres
    }

    /// Size `(r·m, r·n)` of the fine (reconstruction) grid.
    pub fn fine_dim(&self) -> (usize, usize) {
        self.fine
    }

    /// Number of frames K.
    pub fn frame_count(&self) -> usize {
        self.shifts.len()
    }

    /// The area fill factor of the pixels.
    pub fn fill_factor(&self) -> f64 {
        self.fill_factor
    }

    /// The frame shifts.
    pub fn shifts(&self) -> &[Shift] {
        &self.shifts
    }

    /// The frames `A·x` of a fine image `x` (`r·m × r·n`).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an image of the wrong size or with
    /// non-finite samples.
    pub fn frames_of(&mut self, x: &Array2<f64>) -> Result<Vec<Array2<f64>>> {
        check_array("scene", x)?;
        if x.dim() != self.fine {
            return Err(Error::invalid(
                "scene",
                format!("{:?}", x.dim()),
                format!(
                    "the scene must be on the fine grid {:?} (scale × frame size)",
                    self.fine
                ),
            ));
        }
        let flat: Vec<f64> = x.iter().copied().collect();
        let mut y = vec![0.0; self.range_len()];
        self.apply(&flat, &mut y);
        let (m, n) = self.lowres;
        Ok(y.chunks(m * n)
            .map(|c| Array2::from_shape_vec((m, n), c.to_vec()).expect("frame size"))
            .collect())
    }

    /// `Aᵀ` of a set of frames, as a fine image.
    ///
    /// # Errors
    /// As [`check_frames`] against this operator's frame count and size.
    pub fn adjoint_of(&mut self, frames: &[Array2<f64>]) -> Result<Array2<f64>> {
        let y = self.stack(frames)?;
        let mut x = vec![0.0; self.domain_len()];
        self.adjoint(&y, &mut x);
        Ok(Array2::from_shape_vec(self.fine, x).expect("fine size"))
    }

    /// Checks `frames` against this operator and stacks them into one vector.
    ///
    /// # Errors
    /// As [`check_frames`], plus a frame count or size that differs from the
    /// operator's.
    pub fn stack(&self, frames: &[Array2<f64>]) -> Result<Vec<f64>> {
        if frames.len() != self.shifts.len() {
            return Err(Error::invalid(
                "frames",
                format!("{} frames for {} shifts", frames.len(), self.shifts.len()),
                "give exactly one shift per frame",
            ));
        }
        let dim = check_frames(frames, &self.shifts)?;
        if dim != self.lowres {
            return Err(Error::invalid(
                "frames",
                format!("{dim:?}"),
                format!("the operator was built for frames of {:?}", self.lowres),
            ));
        }
        Ok(frames.iter().flat_map(|f| f.iter().copied()).collect())
    }
}

/// The fine-grid half-spectrum OTF of one optics description.
fn otf_of_optics(o: &Optics, field: &str, scale: usize, fft: &mut Fft2) -> Result<Vec<Complex64>> {
    let (rows, cols) = (fft.rows(), fft.cols());
    let mut otf = fft.spectrum().into_vec();
    match o {
        Optics::None => otf.iter_mut().for_each(|v| *v = Complex64::new(1.0, 0.0)),
        Optics::Diffraction {
            cutoff_cyc_per_lowres_px,
        } => {
            let nu_c = require_positive(
                &format!("{field}.cutoff_cyc_per_lowres_px"),
                *cutoff_cyc_per_lowres_px,
            )?;
            for kx in 0..fft.half() {
                for ky in 0..rows {
                    let (fx, fy) = fft.freq(kx, ky);
                    let nu = (fx * fx + fy * fy).sqrt() * scale as f64;
                    otf[kx * rows + ky] = Complex64::new(circular_mtf(nu / nu_c), 0.0);
                }
            }
        }
        Optics::Psf(psf) => {
            check_array(field, psf)?;
            let (pr, pc) = psf.dim();
            if pr > rows || pc > cols {
                return Err(Error::invalid(
                    field,
                    format!("{pr}×{pc} for a {rows}×{cols} fine grid"),
                    "the PSF may not be larger than the fine grid: crop it about its centre",
                ));
            }
            let total = psf.sum();
            if !(total.is_finite() && total > 0.0) {
                return Err(Error::invalid(
                    field,
                    format!("sum {total}"),
                    "the PSF must have a positive finite sum",
                ));
            }
            let mut wrapped = vec![0.0; rows * cols];
            let (cy, cx) = (pr / 2, pc / 2);
            for ((a, b), v) in psf.indexed_iter() {
                let y = (a + rows - cy) % rows;
                let x = (b + cols - cx) % cols;
                wrapped[y * cols + x] += v / total;
            }
            fft.forward(&wrapped, &mut otf);
        }
    }
    Ok(otf)
}

impl LinearOperator for MultiFrameOperator {
    fn domain_len(&self) -> usize {
        self.fine.0 * self.fine.1
    }

    fn range_len(&self) -> usize {
        self.frames.len() * self.lowres.0 * self.lowres.1
    }

    fn apply(&mut self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.domain_len(), "x length");
        assert_eq!(y.len(), self.range_len(), "y length");
        let (rows, cols) = self.fine;
        let (m, n) = self.lowres;
        let r = self.scale;
        let half = cols / 2 + 1;
        self.fine_fft.forward(x, &mut self.fine_spec);
        // Z_o = Ĥ_o·X per distinct OTF
        let xs = &self.fine_spec;
        for (z, h) in self.blurred.iter_mut().zip(&self.otfs) {
            z.par_chunks_mut(rows)
                .zip(xs.par_chunks(rows).zip(h.par_chunks(rows)))
                .for_each(|(z, (x, h))| {
                    for ((z, x), h) in z.iter_mut().zip(x).zip(h) {
                        *z = x * h;
                    }
                });
        }
        // fold along y per group: W_g[kx, ky'] = Σ_b ty_g[ky' + b·m]·Z[kx, ky' + b·m]
        let blurred = &self.blurred;
        for gr in self.groups.iter_mut() {
            let z = match gr.otf {
                Some(o) => &blurred[o][..],
                None => &xs[..],
            };
            let ty = &gr.ty;
            gr.folded
                .par_chunks_mut(m)
                .zip(z.par_chunks(rows))
                .for_each(|(w, zc)| {
                    w.copy_from_slice(&zc[..m]);
                    for (v, t) in w.iter_mut().zip(&ty[..m]) {
                        *v *= t;
                    }
                    for b in 1..r {
                        let (zb, tb) = (&zc[b * m..(b + 1) * m], &ty[b * m..(b + 1) * m]);
                        for ((v, z), t) in w.iter_mut().zip(zb).zip(tb) {
                            *v += z * t;
                        }
                    }
                });
        }
        // fold along x per frame, then the coarse inverse FFT
        let inv = 1.0 / (r * r) as f64;
        let (tx, groups, group_of) = (&self.tx, &self.groups, &self.group_of);
        self.frames
            .par_iter_mut()
            .zip(y.par_chunks_mut(m * n))
            .enumerate()
            .for_each(|(k, (fr, out))| {
                let hn = fr.fft.half();
                let tx = &tx[k];
                let w = &groups[group_of[k]].folded;
                for kxl in 0..hn {
                    let col = &mut fr.spec[kxl * m..(kxl + 1) * m];
                    col.iter_mut().for_each(|v| *v = Complex64::default());
                    for a in 0..r {
                        let kx = kxl + a * n;
                        if kx < half {
                            let t = tx[kx] * inv;
                            let wc = &w[kx * m..(kx + 1) * m];
                            for (c, v) in col.iter_mut().zip(wc) {
                                *c += v * t;
                            }
                        } else {
                            // Hermitian mirror: conj of (C − kx, −ky')
                            let kxm = cols - kx;
                            let t = tx[kxm].conj() * inv;
                            let wc = &w[kxm * m..(kxm + 1) * m];
                            col[0] += wc[0].conj() * t;
                            for (c, v) in col[1..].iter_mut().zip(wc[1..].iter().rev()) {
                                *c += v.conj() * t;
                            }
                        }
                    }
                }
                fr.fft.inverse(&mut fr.spec, out);
            });
    }

    fn adjoint(&mut self, y: &[f64], x: &mut [f64]) {
        assert_eq!(y.len(), self.range_len(), "y length");
        assert_eq!(x.len(), self.domain_len(), "x length");
        let rows = self.fine.0;
        let (m, n) = self.lowres;
        self.frames
            .par_iter_mut()
            .zip(y.par_chunks(m * n))
            .for_each(|(fr, yk)| fr.fft.forward(yk, &mut fr.spec));
        let hn = n / 2 + 1;
        // V_g[kx, ky'] = Σ_{k∈g} conj(tx_k[kx])·U_k(kx, ky'), U_k the
        // replicated coarse spectrum
        let (tx, frames) = (&self.tx, &self.frames);
        for gr in self.groups.iter_mut() {
            let members = &gr.members;
            gr.folded.par_chunks_mut(m).enumerate().for_each(|(kx, v)| {
                v.iter_mut().for_each(|c| *c = Complex64::default());
                let kxl = kx % n;
                for &k in members {
                    let t = tx[k][kx].conj();
                    let spec = &frames[k].spec;
                    if kxl < hn {
                        let yc = &spec[kxl * m..(kxl + 1) * m];
                        for (c, u) in v.iter_mut().zip(yc) {
                            *c += u * t;
                        }
                    } else {
                        let yc = &spec[(n - kxl) * m..(n - kxl + 1) * m];
                        v[0] += yc[0].conj() * t;
                        for (c, u) in v[1..].iter_mut().zip(yc[1..].iter().rev()) {
                            *c += u.conj() * t;
                        }
                    }
                }
            });
        }
        // acc[kx, ky] = Σ_o conj(Ĥ_o)·Σ_{g∈o} conj(ty_g[ky])·V_g[kx, ky mod m]
        let (groups, otfs) = (&self.groups, &self.otfs);
        let n_otf = otfs.len();
        self.fine_spec
            .par_chunks_mut(rows)
            .enumerate()
            .for_each_init(
                || vec![Complex64::default(); rows],
                |tmp, (kx, col)| {
                    col.iter_mut().for_each(|c| *c = Complex64::default());
                    for o in (0..n_otf).map(Some).chain(std::iter::once(None)) {
                        let mut any = false;
                        tmp.iter_mut().for_each(|c| *c = Complex64::default());
                        for gr in groups.iter().filter(|g| g.otf == o) {
                            any = true;
                            let v = &gr.folded[kx * m..(kx + 1) * m];
                            for (cb, tb) in tmp.chunks_mut(m).zip(gr.ty.chunks(m)) {
                                for ((c, t), v) in cb.iter_mut().zip(tb).zip(v) {
                                    *c += v * t.conj();
                                }
                            }
                        }
                        if !any {
                            continue;
                        }
                        match o {
                            Some(o) => {
                                let h = &otfs[o][kx * rows..(kx + 1) * rows];
                                for ((c, t), h) in col.iter_mut().zip(tmp.iter()).zip(h) {
                                    *c += t * h.conj();
                                }
                            }
                            None => {
                                for (c, t) in col.iter_mut().zip(tmp.iter()) {
                                    *c += t;
                                }
                            }
                        }
                    }
                },
            );
        self.fine_fft.inverse(&mut self.fine_spec, x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixel_weights_cover_the_active_area() {
        assert_eq!(pixel_weights(4, 1.0), vec![0.25; 4]);
        // r = 4, ff = 0.25: active width 2 fine pixels, the middle two
        let g = pixel_weights(4, 0.25);
        assert!((g[0]).abs() < 1e-15 && (g[1] - 0.5).abs() < 1e-15);
        // r = 3, ff = 1/9: width 1 centred on the middle pixel
        let g = pixel_weights(3, 1.0 / 9.0);
        assert!((g[1] - 1.0).abs() < 1e-12 && g[0].abs() < 1e-12);
        let g = pixel_weights(2, 0.5);
        assert!((g.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn box_pixel_no_shift_is_the_block_mean() {
        let (m, n, r) = (3, 5, 2);
        let x = Array2::from_shape_fn((r * m, r * n), |(i, j)| (i * 7 + j * j) as f64 * 0.1);
        let mut op =
            MultiFrameOperator::new((m, n), r, 1.0, &[Shift::default()], &[Optics::None]).unwrap();
        let f = op.frames_of(&x).unwrap();
        for i in 0..m {
            for j in 0..n {
                let mean = (0..r)
                    .flat_map(|a| (0..r).map(move |b| (a, b)))
                    .map(|(a, b)| x[[r * i + a, r * j + b]])
                    .sum::<f64>()
                    / (r * r) as f64;
                assert!((f[0][[i, j]] - mean).abs() < 1e-12);
            }
        }
    }
}
