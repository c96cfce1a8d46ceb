//! How the study's numbers are written to JSON, once: rounded to ten
//! significant digits ([`sig`]), and object distances, which may be
//! infinite, as that number or the string `"inf"` (JSON has no infinity;
//! numpy's `float("inf")` reads the string). NaN is written as `null`.

use aperture::edof::search::SearchEdge;
use serde::ser::{SerializeMap, SerializeSeq, Serializer};
use std::collections::BTreeMap;

/// `v` rounded to ten significant digits (0, NaN and ±∞ unchanged): the
/// precision of the numbers in `summary.json`.
pub fn sig(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let d = 10f64.powi(9 - v.abs().log10().floor() as i32);
    (v * d).round() / d
}

/// `v` as a JSON number rounded by [`sig`] (NaN gives `null`), as text.
pub(crate) fn sig_text(v: f64) -> String {
    serde_json::Value::from(sig(v)).to_string()
}

/// Serialises `v` rounded by [`sig`].
pub(crate) fn round<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(sig(*v))
}

/// [`round`] of an optional value (`None`: `null`).
pub(crate) fn round_opt<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(v) => round(v, s),
        None => s.serialize_none(),
    }
}

/// [`round`] of every value of a list.
pub(crate) fn round_all<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
    let mut seq = s.serialize_seq(Some(v.len()))?;
    for x in v {
        seq.serialize_element(&sig(*x))?;
    }
    seq.end()
}

/// [`round`] of every value of a map.
pub(crate) fn round_map<S: Serializer>(v: &BTreeMap<String, f64>, s: S) -> Result<S::Ok, S::Error> {
    let mut map = s.serialize_map(Some(v.len()))?;
    for (k, x) in v {
        map.serialize_entry(k, &sig(*x))?;
    }
    map.end()
}

/// An object distance: the rounded number, or `"inf"` for any non-finite
/// value (a designed end that does not exist is written so too).
pub(crate) fn distance<S: Serializer>(z: &f64, s: S) -> Result<S::Ok, S::Error> {
    if z.is_finite() {
        round(z, s)
    } else {
        s.serialize_str("inf")
    }
}

/// A list of object distances ([`distance`] each).
pub(crate) fn distances<S: Serializer>(z: &[f64], s: S) -> Result<S::Ok, S::Error> {
    struct D(f64);
    impl serde::Serialize for D {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            distance(&self.0, s)
        }
    }
    let mut seq = s.serialize_seq(Some(z.len()))?;
    for x in z {
        seq.serialize_element(&D(*x))?;
    }
    seq.end()
}

/// An optional `[near, far]` pair of object distances (`None`: `null`).
pub(crate) fn distance_pair_opt<S: Serializer>(
    v: &Option<(f64, f64)>,
    s: S,
) -> Result<S::Ok, S::Error> {
    match v {
        Some((a, b)) => distances(&[*a, *b], s),
        None => s.serialize_none(),
    }
}

/// A search edge as `"lower"` / `"upper"`, or `null`.
pub(crate) fn edge<S: Serializer>(e: &Option<SearchEdge>, s: S) -> Result<S::Ok, S::Error> {
    match e {
        Some(e) => s.serialize_str(e.as_str()),
        None => s.serialize_none(),
    }
}
