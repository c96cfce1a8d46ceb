//! Third-order (Seidel) aberration sums and the wavefront coefficients.
//!
//! Surface contributions (Welford, *Aberrations of Optical Systems*, §8.3;
//! the sign convention of Sasian, *Introduction to Aberrations in Optical
//! Imaging Systems*, as used by rayoptics: a positive singlet's
//! under-corrected spherical aberration gives S-I > 0). With the paraxial
//! marginal ray (y, u → u′) and chief ray (ȳ, ū) at a surface of curvature c
//! between indices n and n′, the refraction invariants `A = n(u + yc)`,
//! `Ā = n(ū + ȳc)`, `Δ(u/n) = u′/n′ − u/n`, `P = c(1/n′ − 1/n)` and the
//! Lagrange invariant H:
//!
//! - `S-I = −A²·y·Δ(u/n)`, `S-II = −A·Ā·y·Δ(u/n)`, `S-III = −Ā²·y·Δ(u/n)`
//! - `S-IV = −H²·P`
//! - `S-V = −Ā·(Ā²·y·Δ(1/n²) − (H + Ā·y)·ȳ·P)`
//!
//! A conic adds `δS-I = k·c³·(n′ − n)·y⁴` and `δS-II, δS-III, δS-V` =
//! `δS-I·(ȳ/y)^m` for m = 1, 2, 3 (Welford §8.4). The wavefront coefficients
//! are `W040 = S-I/8λ`, `W131 = S-II/2λ`, `W222 = S-III/2λ`,
//! `W220 = (S-III + S-IV)/4λ` (sagittal field curvature) and `W311 = S-V/2λ`,
//! in waves, with `W = W040ρ⁴ + W131Hρ³cosθ + W222H²ρ²cos²θ + W220H²ρ² + W311H³ρcosθ`.

use crate::paraxial::FirstOrder;
use crate::prescription::Lens;

/// The five Seidel sums of one surface or of the whole lens, mm.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SeidelSums {
    /// Spherical aberration S-I.
    pub s1: f64,
    /// Coma S-II.
    pub s2: f64,
    /// Astigmatism S-III.
    pub s3: f64,
    /// Petzval curvature S-IV.
    pub s4: f64,
    /// Distortion S-V.
    pub s5: f64,
}

impl std::ops::AddAssign for SeidelSums {
    fn add_assign(&mut self, o: SeidelSums) {
        self.s1 += o.s1;
        self.s2 += o.s2;
        self.s3 += o.s3;
        self.s4 += o.s4;
        self.s5 += o.s5;
    }
}

/// Wavefront aberration coefficients, waves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WavefrontCoefficients {
    /// Spherical, `S-I/8λ`.
    pub w040: f64,
    /// Coma, `S-II/2λ`.
    pub w131: f64,
    /// Astigmatism, `S-III/2λ`.
    pub w222: f64,
    /// Field curvature (sagittal), `(S-III + S-IV)/4λ`.
    pub w220: f64,
    /// Distortion, `S-V/2λ`.
    pub w311: f64,
}

/// The Seidel analysis: per surface and total.
#[derive(Debug, Clone, PartialEq)]
pub struct Seidel {
    /// One entry per surface.
    pub per_surface: Vec<SeidelSums>,
    /// Their sum.
    pub total: SeidelSums,
}

/// Seidel sums from the paraxial marginal and chief rays of `fo` (traced at
/// the primary wavelength for the full entrance pupil and the largest field).
pub fn seidel(lens: &Lens, fo: &FirstOrder) -> Seidel {
    let n = &fo.indices;
    let h = fo.lagrange_mm;
    let (m, c) = (&fo.marginal, &fo.chief);
    let mut per_surface = Vec::with_capacity(lens.surfaces.len());
    let mut total = SeidelSums::default();
    for (j, s) in lens.surfaces.iter().enumerate() {
        let (n0, n1, cv) = (n[j], n[j + 1], s.curvature_per_mm);
        let (y, yb) = (m.y_mm[j], c.y_mm[j]);
        let a = n0 * (m.u[j] + y * cv);
        let ab = n0 * (c.u[j] + yb * cv);
        let d_un = m.u[j + 1] / n1 - m.u[j] / n0;
        let p = cv * (1.0 / n1 - 1.0 / n0);
        let d_n2 = 1.0 / (n1 * n1) - 1.0 / (n0 * n0);
        let mut sums = SeidelSums {
            s1: -a * a * y * d_un,
            s2: -a * ab * y * d_un,
            s3: -ab * ab * y * d_un,
            s4: -h * h * p,
            s5: -ab * (ab * ab * y * d_n2 - (h + ab * y) * yb * p),
        };
        if s.conic != 0.0 {
            let base = s.conic * cv.powi(3) * (n1 - n0);
            sums.s1 += base * y.powi(4);
            sums.s2 += base * y.powi(3) * yb;
            sums.s3 += base * y * y * yb * yb;
            sums.s5 += base * y * yb.powi(3);
        }
        total += sums;
        per_surface.push(sums);
    }
    Seidel { per_surface, total }
}

/// The wavefront coefficients of Seidel sums at `wavelength_nm`.
pub fn wavefront_coefficients(s: &SeidelSums, wavelength_nm: f64) -> WavefrontCoefficients {
    let l_mm = wavelength_nm * 1e-6;
    WavefrontCoefficients {
        w040: s.s1 / (8.0 * l_mm),
        w131: s.s2 / (2.0 * l_mm),
        w222: s.s3 / (2.0 * l_mm),
        w220: (s.s3 + s.s4) / (4.0 * l_mm),
        w311: s.s5 / (2.0 * l_mm),
    }
}
