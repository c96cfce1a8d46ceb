//! Embedded spectral data and spectral resampling.
//!
//! The tables (in `data/`, exported once by `scripts/export_spectra.py` from
//! the colour-science package, 380–780 nm at 5 nm) are:
//! - the CIE 1931 2° standard observer colour-matching functions x̄, ȳ, z̄
//!   (CIE 015:2018; ISO/CIE 11664-1);
//! - the CIE standard illuminant D65, relative spectral power, 100 at 560 nm
//!   (ISO/CIE 11664-2);
//! - the reflectances of the 24 ColorChecker patches as measured by N. Ohta
//!   ("ColorChecker N Ohta" in colour-science), patches 1 (dark skin) to 24
//!   (black) in chart order, row by row.
//!
//! Between samples a table is the piecewise-linear interpolant of its
//! samples; a band of centre `c` and width `w` takes the box average
//! `(1/w)·∫_{c−w/2}^{c+w/2} s(λ) dλ` of that interpolant, computed exactly.

use crate::{Error, Result};
use std::sync::OnceLock;

const CMF_CSV: &str = include_str!("../data/cie1931_2deg_5nm.csv");
const D65_CSV: &str = include_str!("../data/d65_5nm.csv");
const OHTA_CSV: &str = include_str!("../data/colorchecker_ohta_5nm.csv");

/// Number of ColorChecker patches.
pub const PATCHES: usize = 24;

/// A sampled table: wavelengths (nm, increasing) and named columns.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralTable {
    /// Sample wavelengths in nm.
    pub wavelengths_nm: Vec<f64>,
    /// Column names, as in the data file.
    pub names: Vec<String>,
    /// One vector per column, one value per wavelength.
    pub columns: Vec<Vec<f64>>,
}

fn parse(csv: &str) -> SpectralTable {
    let mut lines = csv.lines();
    let header: Vec<String> = lines
        .next()
        .expect("embedded table has a header")
        .split(',')
        .skip(1)
        .map(str::to_string)
        .collect();
    let mut wl = Vec::new();
    let mut columns = vec![Vec::new(); header.len()];
    for line in lines.filter(|l| !l.trim().is_empty()) {
        let mut f = line
            .split(',')
            .map(|v| v.trim().parse::<f64>().expect("embedded number"));
        wl.push(f.next().expect("wavelength"));
        for c in columns.iter_mut() {
            c.push(f.next().expect("value"));
        }
    }
    SpectralTable {
        wavelengths_nm: wl,
        names: header,
        columns,
    }
}

/// The CIE 1931 2° colour-matching functions (columns x̄, ȳ, z̄).
pub fn cie1931_cmf() -> &'static SpectralTable {
    static T: OnceLock<SpectralTable> = OnceLock::new();
    T.get_or_init(|| parse(CMF_CSV))
}

/// The D65 illuminant (one column, 100 at 560 nm).
pub fn d65() -> &'static SpectralTable {
    static T: OnceLock<SpectralTable> = OnceLock::new();
    T.get_or_init(|| parse(D65_CSV))
}

/// The 24 ColorChecker reflectances of N. Ohta (24 columns, chart order).
pub fn colorchecker_ohta() -> &'static SpectralTable {
    static T: OnceLock<SpectralTable> = OnceLock::new();
    T.get_or_init(|| parse(OHTA_CSV))
}

/// Linear interpolation of `values` sampled at `wl` at `x` (0 outside the table).
pub fn interpolate(wl: &[f64], values: &[f64], x: f64) -> f64 {
    let n = wl.len();
    if n == 0 || x < wl[0] || x > wl[n - 1] {
        return 0.0;
    }
    let i = wl.partition_point(|w| *w <= x).clamp(1, n - 1);
    let (a, b) = (wl[i - 1], wl[i]);
    let t = (x - a) / (b - a);
    values[i - 1] * (1.0 - t) + values[i] * t
}

/// Box average `(1/w)·∫ s` over `[centre − w/2, centre + w/2]` of the
/// piecewise-linear interpolant (exact: each linear piece integrates to its
/// overlap length times the mean of its end values).
///
/// # Errors
/// [`Error::InvalidInput`] for a non-positive width or a box that leaves the
/// table's range (`bands_nm` named).
pub fn box_average(wl: &[f64], values: &[f64], centre_nm: f64, width_nm: f64) -> Result<f64> {
    if !(width_nm.is_finite() && width_nm > 0.0) {
        return Err(Error::invalid(
            "band_width_nm",
            width_nm,
            "must be positive",
        ));
    }
    let (a, b) = (centre_nm - 0.5 * width_nm, centre_nm + 0.5 * width_nm);
    let (lo, hi) = (wl[0], wl[wl.len() - 1]);
    if !(a >= lo - 1e-9 && b <= hi + 1e-9) {
        return Err(Error::invalid(
            "bands_nm",
            centre_nm,
            format!("band [{a:.2}, {b:.2}] nm leaves the embedded spectra's range {lo}–{hi} nm"),
        ));
    }
    let (a, b) = (a.max(lo), b.min(hi));
    let mut integral = 0.0;
    for i in 0..wl.len() - 1 {
        let (s, e) = (wl[i].max(a), wl[i + 1].min(b));
        if e > s {
            let f = |x: f64| interpolate(&wl[i..i + 2], &values[i..i + 2], x);
            integral += (e - s) * 0.5 * (f(s) + f(e));
        }
    }
    Ok(integral / width_nm)
}

/// Box averages of every column of `table` over the bands (centre
/// `bands_nm[k]`, common width `width_nm`): `[column][band]`.
///
/// # Errors
/// As [`box_average`].
pub fn band_averages(
    table: &SpectralTable,
    bands_nm: &[f64],
    width_nm: f64,
) -> Result<Vec<Vec<f64>>> {
    table
        .columns
        .iter()
        .map(|c| {
            bands_nm
                .iter()
                .map(|b| box_average(&table.wavelengths_nm, c, *b, width_nm))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_load_with_known_values() {
        let cmf = cie1931_cmf();
        assert_eq!(cmf.wavelengths_nm.len(), 81);
        // ȳ(555 nm) = 1.0 and ȳ(560) = 0.995 in the CIE 1931 table
        let i555 = cmf.wavelengths_nm.iter().position(|w| *w == 555.0).unwrap();
        assert!((cmf.columns[1][i555] - 1.0).abs() < 1e-6);
        let d = d65();
        let i560 = d.wavelengths_nm.iter().position(|w| *w == 560.0).unwrap();
        assert!((d.columns[0][i560] - 100.0).abs() < 1e-6);
        let cc = colorchecker_ohta();
        assert_eq!(cc.columns.len(), PATCHES);
        assert!(cc.names[0].contains("dark skin") && cc.names[23].contains("black"));
    }

    #[test]
    fn box_average_is_exact_for_linear_and_constant() {
        let wl = [400.0, 405.0, 410.0, 415.0];
        let lin = [1.0, 2.0, 3.0, 4.0];
        // a linear function averages to its value at the centre
        assert!((box_average(&wl, &lin, 407.3, 7.41).unwrap() - (1.0 + 7.3 / 5.0)).abs() < 1e-12);
        let step = [0.0, 0.0, 1.0, 1.0];
        // over [405, 410] the interpolant rises 0 → 1: mean 1/2
        assert!((box_average(&wl, &step, 407.5, 5.0).unwrap() - 0.5).abs() < 1e-12);
        assert!(box_average(&wl, &lin, 399.0, 4.0).is_err());
    }
}
