//! Colour: spectra → CIE XYZ → linear sRGB → sRGB-encoded values, for
//! previews and for the synthetic scene.
//!
//! - `X = Σ s(λ)·x̄(λ)·Δλ` (likewise Y, Z) with the CIE 1931 2° functions.
//! - Linear sRGB from XYZ (D65 white) by the matrix of IEC 61966-2-1:1999,
//!   §5.2: `R = 3.2406X − 1.5372Y − 0.4986Z`, `G = −0.9689X + 1.8758Y +
//!   0.0415Z`, `B = 0.0557X − 0.2040Y + 1.0570Z`.
//! - Encoding (the same standard, §5.2): `12.92·c` for `c ≤ 0.0031308`, else
//!   `1.055·c^(1/2.4) − 0.055`; decoding is its inverse (`c/12.92` for
//!   `c ≤ 0.04045`, else `((c + 0.055)/1.055)^2.4`).

use crate::spectra::{cie1931_cmf, colorchecker_ohta, d65, interpolate};
use crate::Cube;
use ndarray::Array3;
use rayon::prelude::*;

/// XYZ → linear sRGB (IEC 61966-2-1).
pub const XYZ_TO_LINEAR_SRGB: [[f64; 3]; 3] = [
    [3.2406, -1.5372, -0.4986],
    [-0.9689, 1.8758, 0.0415],
    [0.0557, -0.2040, 1.0570],
];

/// Linear sRGB of an XYZ triple.
pub fn xyz_to_linear_srgb(xyz: [f64; 3]) -> [f64; 3] {
    let m = XYZ_TO_LINEAR_SRGB;
    [0, 1, 2].map(|r| m[r][0] * xyz[0] + m[r][1] * xyz[1] + m[r][2] * xyz[2])
}

/// sRGB encoding of a linear value (clipped to `[0, 1]` first).
pub fn srgb_encode(c: f64) -> f64 {
    let c = if c.is_finite() {
        c.clamp(0.0, 1.0)
    } else {
        0.0
    };
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// sRGB decoding of an encoded value in `[0, 1]` to linear light.
pub fn srgb_decode(v: f64) -> f64 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear sRGB of the 24 ColorChecker patches under D65, on the tables' 5 nm
/// grid: `XYZ = Σ R·D65·cmf / Σ D65·ȳ` (perfect white has Y = 1).
pub fn colorchecker_linear_srgb() -> Vec<[f64; 3]> {
    let (cmf, ill, cc) = (cie1931_cmf(), d65(), colorchecker_ohta());
    let n = cmf.wavelengths_nm.len();
    let white: f64 = (0..n).map(|i| ill.columns[0][i] * cmf.columns[1][i]).sum();
    cc.columns
        .iter()
        .map(|r| {
            let xyz = [0, 1, 2].map(|c| {
                (0..n)
                    .map(|i| r[i] * ill.columns[0][i] * cmf.columns[c][i])
                    .sum::<f64>()
                    / white
            });
            xyz_to_linear_srgb(xyz)
        })
        .collect()
}

/// sRGB-encoded preview `(rows, columns, 3)` in `[0, 1]` of a radiance cube:
/// `XYZ = Σ_k f_k·cmf(λ_k)` normalised so that a flat spectrum at the cube's
/// maximum has `Y = 1`, then linear sRGB, clipping and encoding. A cube of
/// reflectance × D65 renders its white as neutral (D65 is sRGB's white).
pub fn render_srgb(cube: &Cube) -> Array3<f64> {
    render_srgb_with_peak(cube, cube.max())
}

/// As [`render_srgb`] with the normalising radiance `peak` given: a flat
/// spectrum at `peak` has `Y = 1`. Render a reconstruction with its truth
/// cube's maximum so the two previews share one scale and compare pixel
/// for pixel (a non-positive or non-finite `peak` renders black).
pub fn render_srgb_with_peak(cube: &Cube, peak: f64) -> Array3<f64> {
    let (r, c, l) = cube.dim();
    let cmf = cie1931_cmf();
    let w: Vec<[f64; 3]> = cube
        .bands_nm
        .iter()
        .map(|b| [0, 1, 2].map(|i| interpolate(&cmf.wavelengths_nm, &cmf.columns[i], *b)))
        .collect();
    let ysum: f64 = w.iter().map(|v| v[1]).sum();
    let norm = if ysum > 0.0 && peak.is_finite() && peak > 0.0 {
        1.0 / (ysum * peak)
    } else {
        0.0
    };
    let mut out = Array3::<f64>::zeros((r, c, 3));
    out.axis_iter_mut(ndarray::Axis(0))
        .into_par_iter()
        .enumerate()
        .for_each(|(i, mut row)| {
            for j in 0..c {
                let mut xyz = [0.0; 3];
                for (k, wk) in w.iter().enumerate().take(l) {
                    let v = cube.data[[i, j, k]];
                    for (x, wc) in xyz.iter_mut().zip(wk) {
                        *x += v * wc;
                    }
                }
                let rgb = xyz_to_linear_srgb(xyz.map(|v| v * norm));
                for (ch, v) in rgb.iter().enumerate() {
                    row[[j, ch]] = srgb_encode(*v);
                }
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encoding_round_trips_and_white_is_neutral() {
        for v in [0.0, 0.02, 0.2, 0.5, 1.0] {
            assert!((srgb_encode(srgb_decode(v)) - v).abs() < 1e-12);
        }
        // the standard's two thresholds disagree in the 7th digit
        // (0.04045/12.92 = 0.00313080 vs 0.0031308): 1e-7 at the knee
        assert!((srgb_encode(srgb_decode(0.04045)) - 0.04045).abs() < 1e-7);
        // D65's XYZ (0.95047, 1, 1.08883) maps to linear sRGB ≈ (1, 1, 1)
        let w = xyz_to_linear_srgb([0.95047, 1.0, 1.08883]);
        assert!(w.iter().all(|c| (c - 1.0).abs() < 2e-3), "{w:?}");
        let cc = colorchecker_linear_srgb();
        // white 9.5: near-neutral, Y about 0.9; black 2: dark
        let white = cc[18];
        assert!(
            (white[0] - white[2]).abs() < 0.05 && white[1] > 0.8,
            "{white:?}"
        );
        assert!(cc[23].iter().all(|c| *c < 0.05));
        // the red patch is red
        assert!(cc[14][0] > 3.0 * cc[14][1]);
    }

    #[test]
    fn a_shared_peak_keeps_a_dimmer_cube_dimmer() {
        let bands: Vec<f64> = (0..8).map(|k| 450.0 + 25.0 * k as f64).collect();
        let bright = crate::synthetic::colorchecker_chart(8, 12, &bands).unwrap();
        let mut dim = bright.clone();
        dim.data.mapv_inplace(|v| 0.5 * v);
        // each on its own maximum the two previews are identical
        let (a, b) = (render_srgb(&bright), render_srgb(&dim));
        assert!(a.iter().zip(b.iter()).all(|(x, y)| (x - y).abs() < 1e-12));
        // on the bright cube's maximum the dim one has half the linear light
        let c = render_srgb_with_peak(&dim, bright.max());
        let mut checked = 0;
        for (x, y) in a.iter().zip(c.iter()) {
            let (lx, ly) = (srgb_decode(*x), srgb_decode(*y));
            if lx > 1e-3 && lx < 0.999 {
                assert!((ly - 0.5 * lx).abs() < 1e-9, "{lx} {ly}");
                checked += 1;
            }
        }
        assert!(checked > 100, "{checked}");
        assert!(render_srgb_with_peak(&dim, f64::NAN)
            .iter()
            .all(|v| *v == 0.0));
    }
}
