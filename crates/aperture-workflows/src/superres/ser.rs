//! Serde helpers shared by the multiaperture results: numbers rounded to
//! ten significant digits as the summaries print them (the last digits of
//! a float are summation-order noise, not results).

use serde::Serializer;

/// `v` rounded to ten significant digits (0 and non-finite values as they are).
pub fn round10(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let d = 10f64.powi(9 - v.abs().log10().floor() as i32);
    (v * d).round() / d
}

/// Serialises an `f64` rounded by [`round10`].
pub fn sig<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(round10(*v))
}

/// Serialises an `Option<f64>` rounded by [`round10`].
pub fn sig_opt<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(x) => s.serialize_some(&round10(*x)),
        None => s.serialize_none(),
    }
}

/// Serialises a list of `[f64; 2]` rounded by [`round10`].
pub fn sig_pairs<S: Serializer>(v: &[[f64; 2]], s: S) -> Result<S::Ok, S::Error> {
    let r: Vec<[f64; 2]> = v.iter().map(|p| [round10(p[0]), round10(p[1])]).collect();
    serde::Serialize::serialize(&r, s)
}
