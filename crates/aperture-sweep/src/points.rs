//! The points of a sweep, in their fixed order, and each point's design.
//!
//! **Order.** On a grid, the axes are the factors of a Cartesian product
//! with the *last* factor varying fastest (row-major, as numpy's `ndindex`
//! and Python's `itertools.product`); all axes with `zip = true` form one
//! factor, at the place of the first of them, taking their k-th values
//! together. With `[sample] kind = "latin-hypercube"`, point i takes, on
//! every axis, stratum π_a(i) of `count` equal strata of [0, 1) with a
//! uniform offset inside it (McKay, Beckman & Conover 1979); a range maps
//! the fraction onto [start, stop] (geometrically with `log`), a list of
//! values onto its entries; zipped axes share their permutation.
//!
//! **Seeds.** Point i's seed is splitmix64(seed ⊕ splitmix64(i)) (Steele,
//! Lea & Flood 2014), so a point's result does not depend on which shard
//! ran it. Workflows with noise (`edof`) get it as `edof.seed` unless an
//! axis sets that key.

use crate::error::SweepError;
use crate::spec::{range_value, SweepCommand, SweepSpec};
use aperture_io::design::any::{parse_any, AnyDesign};
use rayon::prelude::*;

/// One point: its index, its axis values and its seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Position in the sweep's order, from 0.
    pub index: usize,
    /// `(key, value)` for every axis, in the order of the sweep file.
    pub values: Vec<(String, toml::Value)>,
    /// The point's seed.
    pub seed: u64,
}

/// splitmix64's output function of `x` (Steele, Lea & Flood 2014).
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of point `index` of a sweep seeded `seed`.
pub fn point_seed(seed: u64, index: usize) -> u64 {
    splitmix64(seed ^ splitmix64(index as u64))
}

/// The factors of the grid: groups of axis indices varying together.
fn factors(spec: &SweepSpec) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut zip_at: Option<usize> = None;
    for (k, a) in spec.axes.iter().enumerate() {
        if a.zip {
            match zip_at {
                Some(f) => out[f].push(k),
                None => {
                    zip_at = Some(out.len());
                    out.push(vec![k]);
                }
            }
        } else {
            out.push(vec![k]);
        }
    }
    out
}

/// Number of points (saturating, so an absurd grid is reported, not wrapped).
pub fn count(spec: &SweepSpec) -> usize {
    if let Some(s) = spec.sample {
        return s.count;
    }
    factors(spec)
        .iter()
        .map(|f| spec.axes[f[0]].values.len())
        .fold(1usize, usize::saturating_mul)
}

/// The point at `index`.
///
/// # Errors
/// An index outside the sweep.
pub fn point(spec: &SweepSpec, index: usize) -> Result<Point, SweepError> {
    let n = count(spec);
    if index >= n {
        return Err(SweepError::Argument {
            flag: "index".into(),
            value: index.to_string(),
            fix: format!("the sweep has {n} points, 0 to {}", n.saturating_sub(1)),
        });
    }
    Ok(Walker::new(spec).point(index))
}

/// Every point of the sweep, in order.
pub fn all(spec: &SweepSpec) -> Vec<Point> {
    let w = Walker::new(spec);
    (0..count(spec)).map(|i| w.point(i)).collect()
}

/// What it takes to produce any point: the factors and, for a Latin
/// hypercube, one seeded permutation per factor (built once, O(count)).
struct Walker<'a> {
    spec: &'a SweepSpec,
    factors: Vec<Vec<usize>>,
    /// Per factor: the offset stream and the permutation of strata.
    strata: Vec<(u64, Vec<usize>)>,
}

impl<'a> Walker<'a> {
    fn new(spec: &'a SweepSpec) -> Self {
        let factors = factors(spec);
        let strata = match spec.sample {
            None => Vec::new(),
            Some(s) => (0..factors.len())
                .map(|fi| {
                    let stream = splitmix64(s.seed ^ splitmix64(0x5eed_0000 + fi as u64));
                    (stream, permutation(stream, s.count))
                })
                .collect(),
        };
        Walker {
            spec,
            factors,
            strata,
        }
    }

    fn point(&self, index: usize) -> Point {
        let spec = self.spec;
        let mut values: Vec<Option<toml::Value>> = vec![None; spec.axes.len()];
        match spec.sample {
            None => {
                let mut rest = index;
                for f in self.factors.iter().rev() {
                    let len = spec.axes[f[0]].values.len();
                    for &a in f {
                        values[a] = Some(spec.axes[a].values[rest % len].clone());
                    }
                    rest /= len;
                }
            }
            Some(s) => {
                for (f, (stream, perm)) in self.factors.iter().zip(&self.strata) {
                    // a uniform offset in [0, 1) from the top 53 bits
                    let u = (splitmix64(stream ^ splitmix64(index as u64 + 0x1234_5678)) >> 11)
                        as f64
                        / (1u64 << 53) as f64;
                    let t = (perm[index] as f64 + u) / s.count as f64;
                    for &a in f {
                        let axis = &spec.axes[a];
                        values[a] = Some(match &axis.range {
                            Some(r) => range_value(r, t),
                            None => {
                                let len = axis.values.len();
                                axis.values[((t * len as f64) as usize).min(len - 1)].clone()
                            }
                        });
                    }
                }
            }
        }
        Point {
            index,
            values: spec
                .axes
                .iter()
                .zip(values)
                .filter_map(|(a, v)| v.map(|v| (a.key.clone(), v)))
                .collect(),
            seed: point_seed(spec.seed, index),
        }
    }
}

/// A seeded permutation of 0..n: a Fisher–Yates shuffle driven by splitmix64.
fn permutation(stream: u64, n: usize) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    let mut state = stream;
    for i in (1..n).rev() {
        state = splitmix64(state);
        let j = (state % (i as u64 + 1)) as usize;
        p.swap(i, j);
    }
    p
}

/// A value as a person writes it in TOML (`2.8`, `"square"`).
pub fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("\"{s}\""),
        other => other.to_string(),
    }
}

/// `point I (key = value, …)`.
pub fn describe(p: &Point) -> String {
    let kv: Vec<String> = p
        .values
        .iter()
        .map(|(k, v)| format!("{k} = {}", show(v)))
        .collect();
    format!("point {} ({})", p.index, kv.join(", "))
}

/// The TOML text of point `p`'s design: the base with the axis values set.
///
/// # Errors
/// A key that cannot be set (a bare name of several sections, a value
/// where a section is expected).
pub fn design_text(spec: &SweepSpec, base: &toml::Table, p: &Point) -> Result<String, String> {
    let mut t = base.clone();
    for (k, v) in &p.values {
        aperture_io::design::edit::set_key(&mut t, k, Some(v.clone()))
            .map_err(|e| e.to_string())?;
    }
    if spec.command == SweepCommand::Edof && !p.values.iter().any(|(k, _)| k == "edof.seed") {
        aperture_io::design::edit::set_key(
            &mut t,
            "edof.seed",
            Some(toml::Value::Integer((p.seed >> 1) as i64)),
        )
        .map_err(|e| e.to_string())?;
    }
    toml::to_string(&t).map_err(|e| format!("the design does not serialise: {e}"))
}

/// The base design's table.
///
/// # Errors
/// The base is not TOML.
pub fn base_table(spec: &SweepSpec) -> Result<toml::Table, SweepError> {
    spec.base_text.parse::<toml::Table>().map_err(|e| {
        SweepError::spec(
            &spec.label,
            "base",
            format!("not TOML: {}", e.message()),
            "fix the base design (aperture validate FILE)",
        )
    })
}

/// Point `p`'s validated design.
///
/// # Errors
/// The problems of the design, one line each (`key: message`), without
/// line numbers (they would point into the generated text).
pub fn design(spec: &SweepSpec, base: &toml::Table, p: &Point) -> Result<AnyDesign, String> {
    let text = design_text(spec, base, p)?;
    parse_any(&text, &spec.base_dir, &describe(p), &spec.base_name).map_err(|e| match e {
        aperture_io::IoError::Design { problems, .. } => problems
            .iter()
            .map(|d| format!("{}: {}", d.key, d.message))
            .collect::<Vec<_>>()
            .join("; "),
        other => other.to_string(),
    })
}

/// Checks every point's design before any work starts.
///
/// # Errors
/// [`SweepError::Points`] with the first ten invalid points.
pub fn validate_all(spec: &SweepSpec) -> Result<Vec<Point>, SweepError> {
    let base = base_table(spec)?;
    let points = all(spec);
    let mut bad: Vec<(usize, String)> = points
        .par_iter()
        .filter_map(|p| {
            let d = design(spec, &base, p);
            let d = d.and_then(|d| needs(&spec.command, &d));
            d.err().map(|e| (p.index, format!("{}: {e}", describe(p))))
        })
        .collect();
    if bad.is_empty() {
        return Ok(points);
    }
    bad.sort();
    let invalid = bad.len();
    Err(SweepError::Points {
        invalid,
        total: points.len(),
        shown: bad
            .into_iter()
            .take(10)
            .map(|(_, s)| format!("  {s}"))
            .collect(),
    })
}

/// Whether `command` can run on design `d`.
fn needs(command: &SweepCommand, d: &AnyDesign) -> Result<(), String> {
    match (command, d) {
        (SweepCommand::Validate, _)
        | (SweepCommand::Superres(_), AnyDesign::Multiaperture(_)) => Ok(()),
        (SweepCommand::Superres(_), AnyDesign::Imaging(_)) => Err(
            "design: the command superres needs a multiaperture design (a [multiaperture] section)".into(),
        ),
        (_, AnyDesign::Imaging(_)) => Ok(()),
        (c, AnyDesign::Multiaperture(_)) => Err(format!(
            "design: the command {} needs an imaging design ([optics] and [pupil]), not a multiaperture one",
            c.name()
        )),
    }
}
