//! A workflow's summary as flat columns.
//!
//! The summary (the `summary.json` of the command) is walked depth first,
//! keys in alphabetical order at each level (serde_json's map): a scalar becomes one column named by its dotted path
//! (`ee80_radius_um`, `gain_db.cubic_over_clear`); an array of objects that
//! carry a `name` is keyed by that name (`designs.cubic.worst_psnr_db`),
//! any other array of at most [`MAX_INLINE`] objects or numbers by position
//! (`mtf_at[0].mtf_x`, `range_m[1]`); a longer unnamed array is left out (a
//! per-plane curve or per-frame detail, not a figure of merit); an array of strings (warnings) is joined with `"; "`. The
//! top-level `design` object (the echo of the design itself) is left out:
//! the axis columns already say what varies. A top-level field named like
//! one of the table's own columns (`index`, `seed`, `error`, `seconds`) is
//! prefixed `summary.` (`summary.seconds`: the workflow's own timing).

use serde_json::Value;

/// The table's own columns, which no metric may be named.
pub const RESERVED: [&str; 4] = ["index", "seed", "error", "seconds"];

/// The longest numeric array kept, one column per entry.
pub const MAX_INLINE: usize = 4;

/// One cell of the table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// An integer.
    Int(i64),
    /// A real number (non-finite values are written as `inf`, `-inf`, `nan`).
    Float(f64),
    /// true / false.
    Bool(bool),
    /// Text.
    Text(String),
    /// No value (`null`, an absent optional).
    Empty,
}

impl Cell {
    /// The cell of a TOML axis value.
    pub fn of_toml(v: &toml::Value) -> Cell {
        match v {
            toml::Value::Integer(i) => Cell::Int(*i),
            toml::Value::Float(f) => Cell::Float(*f),
            toml::Value::Boolean(b) => Cell::Bool(*b),
            toml::Value::String(s) => Cell::Text(s.clone()),
            other => Cell::Text(other.to_string()),
        }
    }

    /// The cell of a JSON scalar.
    pub fn of_json(v: &Value) -> Cell {
        match v {
            Value::Null => Cell::Empty,
            Value::Bool(b) => Cell::Bool(*b),
            Value::Number(n) => match n.as_i64() {
                Some(i) => Cell::Int(i),
                None => Cell::Float(n.as_f64().unwrap_or(f64::NAN)),
            },
            Value::String(s) => Cell::Text(s.clone()),
            other => Cell::Text(other.to_string()),
        }
    }

    /// The JSON of the cell (a record's field); non-finite floats as text.
    pub fn to_json(&self) -> Value {
        match self {
            Cell::Int(i) => Value::from(*i),
            Cell::Float(f) if f.is_finite() => Value::from(*f),
            Cell::Float(f) => Value::from(float_text(*f)),
            Cell::Bool(b) => Value::from(*b),
            Cell::Text(s) => Value::from(s.clone()),
            Cell::Empty => Value::Null,
        }
    }

    /// The CSV text of the cell: shortest round-trip numbers, text quoted
    /// when it holds a comma, a quote or a line break (RFC 4180).
    pub fn csv(&self) -> String {
        match self {
            Cell::Int(i) => i.to_string(),
            Cell::Float(f) => float_text(*f),
            Cell::Bool(b) => b.to_string(),
            Cell::Text(s) if s.contains([',', '"', '\n', '\r']) => {
                format!("\"{}\"", s.replace('"', "\"\""))
            }
            Cell::Text(s) => s.clone(),
            Cell::Empty => String::new(),
        }
    }
}

fn float_text(f: f64) -> String {
    if f.is_nan() {
        "nan".into()
    } else if f.is_infinite() {
        if f > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{f:?}")
    }
}

/// The columns of `summary`, in order.
pub fn flatten(summary: &Value) -> Vec<(String, Cell)> {
    let mut out = Vec::new();
    if let Value::Object(m) = summary {
        for (k, v) in m {
            if k == "design" && v.is_object() {
                continue;
            }
            if RESERVED.contains(&k.as_str()) {
                walk(&format!("summary.{k}"), v, &mut out);
            } else {
                walk(k, v, &mut out);
            }
        }
    } else {
        walk("value", summary, &mut out);
    }
    out
}

fn walk(path: &str, v: &Value, out: &mut Vec<(String, Cell)>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                walk(&format!("{path}.{k}"), x, out);
            }
        }
        Value::Array(a) if a.iter().all(Value::is_string) => {
            let texts: Vec<&str> = a.iter().filter_map(Value::as_str).collect();
            out.push((path.to_string(), Cell::Text(texts.join("; "))));
        }
        Value::Array(a) if a.iter().all(Value::is_object) => {
            let named: Vec<Option<&str>> = a
                .iter()
                .map(|x| x.get("name").and_then(Value::as_str))
                .collect();
            let unique = named.iter().all(Option::is_some)
                && (1..named.len()).all(|i| !named[..i].contains(&named[i]));
            if !unique && a.len() > MAX_INLINE {
                return;
            }
            for (i, x) in a.iter().enumerate() {
                let key = match named[i] {
                    Some(n) if unique => format!("{path}.{n}"),
                    _ => format!("{path}[{i}]"),
                };
                if let Value::Object(m) = x {
                    for (k, y) in m {
                        if unique && k == "name" {
                            continue;
                        }
                        walk(&format!("{key}.{k}"), y, out);
                    }
                }
            }
        }
        Value::Array(a)
            if a.len() <= MAX_INLINE && a.iter().all(|x| x.is_number() || x.is_null()) =>
        {
            for (i, x) in a.iter().enumerate() {
                out.push((format!("{path}[{i}]"), Cell::of_json(x)));
            }
        }
        Value::Array(_) => {}
        scalar => out.push((path.to_string(), Cell::of_json(scalar))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn summaries_flatten_by_the_documented_rules() {
        let s = json!({
            "design": {"name": "x", "f_number": 2.0},
            "strehl": 0.5,
            "grid_size": 512,
            "ok": true,
            "best": null,
            "gain": {"a": 1.5},
            "designs": [{"name": "clear", "psnr": 20.0}, {"name": "cubic", "psnr": 25.0}],
            "mtf_at": [{"f": 10.0}, {"f": 20.0}],
            "frames": [{"dx": 1.0}, {"dx": 1.0}, {"dx": 1.0}, {"dx": 1.0}, {"dx": 1.0}],
            "range_m": [1.0, 2.0],
            "strehl_curve": [1.0, 2.0, 3.0, 4.0, 5.0],
            "warnings": ["a, b", "c"],
            "seconds": 2.0
        });
        let cols = flatten(&s);
        let names: Vec<&str> = cols.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(
            names,
            [
                "best",
                "designs.clear.psnr",
                "designs.cubic.psnr",
                "gain.a",
                "grid_size",
                "mtf_at[0].f",
                "mtf_at[1].f",
                "ok",
                "range_m[0]",
                "range_m[1]",
                "summary.seconds",
                "strehl",
                "warnings"
            ]
        );
        assert_eq!(cols[4].1, Cell::Int(512));
        assert_eq!(cols[0].1, Cell::Empty);
        assert_eq!(cols[12].1.csv(), "\"a, b; c\"");
        assert_eq!(Cell::Float(0.1).csv(), "0.1");
        assert_eq!(Cell::Float(f64::INFINITY).csv(), "inf");
    }
}
