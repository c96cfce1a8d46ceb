//! The sweep file.
//!
//! ```toml
//! base = "clear_f2.toml"        # a design file, relative to this file
//! command = "psf"               # validate | psf | through-focus | edof
//! seed = 1                      # the sweep's seed (default 1)
//! [[axis]]
//! key = "optics.f_number"       # a dotted key of the design schema
//! values = [2.0, 2.8, 4.0, 5.6]
//! [[axis]]
//! key = "optics.wavelength_nm"
//! range = { start = 450, stop = 650, count = 3 }   # both ends included; log = true for geometric
//! [sample]                      # optional: random designs instead of the grid
//! kind = "latin-hypercube"
//! count = 100
//! seed = 7
//! [options]                     # the command's options
//! w20_waves = { start = -2, stop = 2, count = 41 }  # through-focus planes (or dz_um)
//! max_memory_gb = 8
//! ```
//!
//! The spec's hash (FNV-1a, 64 bit, over the sweep file's text and the base
//! design's text) is written with every record, so records of two sweeps
//! are never merged into one table.

use crate::error::{read_error, SweepError};
use aperture_workflows::through_focus::{Planes, Range};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The workflow run at every point.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepCommand {
    /// Only build and validate each point's design (no metrics): checks a
    /// design space, and measures the sweep's own overhead.
    Validate,
    /// `aperture psf`: Strehl, energy in grid, encircled energy, MTF at the
    /// design's frequencies.
    Psf,
    /// `aperture through-focus` over the planes of `[options]`.
    ThroughFocus(Planes),
    /// `aperture edof`: the EDOF study of the design's `[edof]` section.
    Edof,
    /// A multiaperture design's capture of a scene (the embedded camera
    /// image, or `[options] scene`), noise seeded by the point, then
    /// `aperture superres` with its scores against the truth.
    Superres(SuperresOptions),
}

/// The superresolution options of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SuperresOptions {
    /// The reconstruction.
    pub method: aperture_workflows::superres::Method,
    /// Register the frames (`true`, phase correlation) or use the
    /// simulated shifts (`false`).
    pub register: bool,
    /// A scene image instead of the embedded camera image.
    pub scene: Option<PathBuf>,
    /// Side of the centre crop of the scene, pixels (default 256).
    pub scene_size: usize,
}

impl SweepCommand {
    /// The name as written in the sweep file.
    pub fn name(&self) -> &'static str {
        match self {
            SweepCommand::Validate => "validate",
            SweepCommand::Psf => "psf",
            SweepCommand::ThroughFocus(_) => "through-focus",
            SweepCommand::Edof => "edof",
            SweepCommand::Superres(_) => "superres",
        }
    }
}

/// An axis's values given as a range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisRange {
    /// First value.
    pub start: f64,
    /// Last value (included on a grid).
    pub stop: f64,
    /// Number of grid values (ignored by a Latin hypercube, which draws
    /// within `[start, stop]`).
    pub count: usize,
    /// Geometric instead of arithmetic spacing.
    pub log: bool,
    /// Both ends are integers and the spacing is linear: values are
    /// rounded to integers (for keys such as `sampling.pupil_samples`).
    pub integer: bool,
}

/// One axis: a design key and the values it takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Dotted key of the design schema, e.g. `optics.f_number`.
    pub key: String,
    /// The grid values, in order.
    pub values: Vec<toml::Value>,
    /// The range they came from, when given as one.
    pub range: Option<AxisRange>,
    /// Varies together with the other zipped axes (one factor of the grid).
    pub zip: bool,
}

/// Random designs: a Latin hypercube of `count` points over the axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Number of points.
    pub count: usize,
    /// Seed of the draw.
    pub seed: u64,
}

/// A parsed sweep file.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    /// The sweep file, as named in errors.
    pub label: String,
    /// The sweep file's absolute path (for scheduler scripts), when read
    /// from a file.
    pub path: Option<PathBuf>,
    /// The base design's text.
    pub base_text: String,
    /// The base design's folder (files named inside it are relative to it).
    pub base_dir: PathBuf,
    /// The base design's file stem (its default name).
    pub base_name: String,
    /// The workflow.
    pub command: SweepCommand,
    /// The axes, in the order of the file.
    pub axes: Vec<Axis>,
    /// Random designs instead of the grid.
    pub sample: Option<Sample>,
    /// The sweep's seed; point seeds derive from it.
    pub seed: u64,
    /// Refuse a point whose memory estimate exceeds this many GB.
    pub max_memory_gb: f64,
    /// FNV-1a hash of the sweep and base texts, 16 hex digits.
    pub hash: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    base: String,
    command: String,
    seed: Option<u64>,
    #[serde(default)]
    axis: Vec<AxisFile>,
    sample: Option<SampleFile>,
    #[serde(default)]
    options: OptionsFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisFile {
    key: String,
    values: Option<Vec<toml::Value>>,
    range: Option<RangeFile>,
    #[serde(default)]
    log: bool,
    #[serde(default)]
    zip: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeFile {
    start: toml::Value,
    stop: toml::Value,
    count: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SampleFile {
    kind: String,
    count: usize,
    seed: Option<u64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct OptionsFile {
    w20_waves: Option<PlanesFile>,
    dz_um: Option<PlanesFile>,
    max_memory_gb: Option<f64>,
    method: Option<String>,
    register: Option<bool>,
    scene: Option<String>,
    scene_size: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanesFile {
    start: f64,
    stop: f64,
    count: usize,
}

/// 64-bit FNV-1a of `parts`, each followed by a zero byte.
pub fn fnv1a(parts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for b in p.bytes().chain(std::iter::once(0)) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

/// The most points a sweep may have.
pub const MAX_POINTS: usize = 100_000_000;

impl SweepSpec {
    /// Reads the sweep file at `path` and its base design.
    ///
    /// # Errors
    /// [`SweepError::Spec`] naming the key at fault; a read error.
    pub fn load(path: &Path) -> Result<SweepSpec, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|e| read_error(path, e))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut spec = Self::parse(&text, dir, &path.display().to_string())?;
        spec.path = std::fs::canonicalize(path).ok();
        Ok(spec)
    }

    /// Parses a sweep file's `text`; `dir` is its folder (the base design
    /// is relative to it), `label` names it in errors.
    ///
    /// # Errors
    /// As [`SweepSpec::load`].
    pub fn parse(text: &str, dir: &Path, label: &str) -> Result<SweepSpec, SweepError> {
        let file: SpecFile = toml::from_str(text).map_err(|e| {
            SweepError::spec(
                label,
                "file",
                format!("not a sweep file: {}", e.message()),
                format!(
                    "{}write base = \"design.toml\", command = \"psf\" and [[axis]] tables (docs/sweep.md)",
                    e.span().map(|s| format!("at byte {}: ", s.start)).unwrap_or_default()
                ),
            )
        })?;
        let base_path = dir.join(&file.base);
        let (base_text, base_dir, base_name) = aperture_io::design::read_text(&base_path)?;
        let command = parse_command(label, &file, dir)?;
        let axes = file
            .axis
            .iter()
            .enumerate()
            .map(|(k, a)| parse_axis(label, k, a, file.sample.is_some()))
            .collect::<Result<Vec<_>, _>>()?;
        check_axes(label, &axes)?;
        let sample = file
            .sample
            .as_ref()
            .map(|s| parse_sample(label, s))
            .transpose()?;
        let max_memory_gb = file.options.max_memory_gb.unwrap_or(8.0);
        if !(max_memory_gb.is_finite() && max_memory_gb > 0.0) {
            return Err(SweepError::spec(
                label,
                "options.max_memory_gb",
                format!("{max_memory_gb}"),
                "give a positive number of GB",
            ));
        }
        let spec = SweepSpec {
            label: label.to_string(),
            path: None,
            hash: fnv1a(&[text, &base_text]),
            base_text,
            base_dir,
            base_name,
            command,
            axes,
            sample,
            seed: file.seed.unwrap_or(1),
            max_memory_gb,
        };
        let n = crate::points::count(&spec);
        if n > MAX_POINTS {
            return Err(SweepError::spec(
                label,
                "axis",
                format!("{n} points"),
                format!("split the sweep: at most {MAX_POINTS} points per sweep file"),
            ));
        }
        Ok(spec)
    }

    /// The axes' keys, in order.
    pub fn keys(&self) -> Vec<String> {
        self.axes.iter().map(|a| a.key.clone()).collect()
    }
}

fn parse_command(label: &str, file: &SpecFile, dir: &Path) -> Result<SweepCommand, SweepError> {
    let o = &file.options;
    let planes = |r: &PlanesFile, key: &str| -> Result<Range, SweepError> {
        if !(r.start.is_finite() && r.stop.is_finite() && (1..=10_000).contains(&r.count)) {
            return Err(SweepError::spec(
                label,
                format!("options.{key}"),
                format!(
                    "{{ start = {}, stop = {}, count = {} }}",
                    r.start, r.stop, r.count
                ),
                "give finite ends and 1 to 10000 planes",
            ));
        }
        Ok(Range {
            start: r.start,
            stop: r.stop,
            count: r.count,
        })
    };
    let command = match file.command.as_str() {
        "validate" => SweepCommand::Validate,
        "psf" => SweepCommand::Psf,
        "edof" => SweepCommand::Edof,
        "superres" => SweepCommand::Superres(superres_options(label, o, dir)?),
        "through-focus" => SweepCommand::ThroughFocus(match (&o.w20_waves, &o.dz_um) {
            (Some(r), None) => Planes::W20Waves(planes(r, "w20_waves")?),
            (None, Some(r)) => Planes::ImageShiftUm(planes(r, "dz_um")?),
            (None, None) => Planes::W20Waves(Range {
                start: -2.0,
                stop: 2.0,
                count: 41,
            }),
            (Some(_), Some(_)) => {
                return Err(SweepError::spec(
                    label,
                    "options",
                    "both w20_waves and dz_um",
                    "give the planes one way",
                ))
            }
        }),
        other => {
            return Err(SweepError::spec(
                label,
                "command",
                format!("\"{other}\""),
                "use one of validate, psf, through-focus, edof",
            ))
        }
    };
    if !matches!(command, SweepCommand::ThroughFocus(_))
        && (o.w20_waves.is_some() || o.dz_um.is_some())
    {
        return Err(SweepError::spec(
            label,
            "options",
            "w20_waves/dz_um with a command other than through-focus",
            "remove them, or set command = \"through-focus\"",
        ));
    }
    let superres_keys =
        o.method.is_some() || o.register.is_some() || o.scene.is_some() || o.scene_size.is_some();
    if superres_keys && !matches!(command, SweepCommand::Superres(_)) {
        return Err(SweepError::spec(
            label,
            "options",
            "method/register/scene/scene_size with a command other than superres",
            "remove them, or set command = \"superres\"",
        ));
    }
    Ok(command)
}

fn superres_options(
    label: &str,
    o: &OptionsFile,
    dir: &Path,
) -> Result<SuperresOptions, SweepError> {
    use aperture_workflows::superres::Method;
    let method = match &o.method {
        None => Method::Tikhonov,
        Some(m) => Method::from_name(m).ok_or_else(|| {
            let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
            SweepError::spec(
                label,
                "options.method",
                format!("\"{m}\""),
                format!("use one of {}", names.join(", ")),
            )
        })?,
    };
    let scene_size = o.scene_size.unwrap_or(256);
    if !(16..=4096).contains(&scene_size) {
        return Err(SweepError::spec(
            label,
            "options.scene_size",
            scene_size.to_string(),
            "give 16 to 4096 pixels",
        ));
    }
    Ok(SuperresOptions {
        method,
        register: o.register.unwrap_or(true),
        scene: o.scene.as_ref().map(|s| dir.join(s)),
        scene_size,
    })
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

fn parse_axis(label: &str, k: usize, a: &AxisFile, sampled: bool) -> Result<Axis, SweepError> {
    let at = |field: &str| format!("axis[{k}].{field}");
    if a.key.trim().is_empty() {
        return Err(SweepError::spec(
            label,
            at("key"),
            "empty",
            "give a dotted design key, e.g. optics.f_number",
        ));
    }
    let (values, range) = match (&a.values, &a.range) {
        (Some(v), None) => {
            if v.is_empty() {
                return Err(SweepError::spec(
                    label,
                    at("values"),
                    "[] (an empty axis)",
                    "give at least one value",
                ));
            }
            if a.log {
                return Err(SweepError::spec(
                    label,
                    at("log"),
                    "true with a list of values",
                    "log applies to range = { start, stop, count }",
                ));
            }
            (v.clone(), None)
        }
        (None, Some(r)) => {
            let (Some(start), Some(stop)) = (number(&r.start), number(&r.stop)) else {
                return Err(SweepError::spec(
                    label,
                    at("range"),
                    "a non-numeric end",
                    "give numbers for start and stop",
                ));
            };
            let count = match r.count {
                Some(c) => c,
                None if sampled => 0,
                None => {
                    return Err(SweepError::spec(
                        label,
                        at("range.count"),
                        "missing",
                        "give count, the number of values on the grid",
                    ))
                }
            };
            if !(start.is_finite() && stop.is_finite()) || (!sampled && count == 0) {
                return Err(SweepError::spec(
                    label,
                    at("range"),
                    format!("{{ start = {start}, stop = {stop}, count = {count} }}"),
                    "give finite ends and count ≥ 1",
                ));
            }
            if a.log && !(start > 0.0 && stop > 0.0) {
                return Err(SweepError::spec(
                    label,
                    at("range"),
                    format!("start = {start}, stop = {stop} with log = true"),
                    "a geometric range needs positive ends",
                ));
            }
            let integer = !a.log && r.start.is_integer() && r.stop.is_integer();
            let range = AxisRange {
                start,
                stop,
                count,
                log: a.log,
                integer,
            };
            (grid_values(&range), Some(range))
        }
        (Some(_), Some(_)) => {
            return Err(SweepError::spec(
                label,
                at("values"),
                "both values and range",
                "give one of them",
            ))
        }
        (None, None) => {
            return Err(SweepError::spec(
                label,
                format!("axis[{k}]"),
                "no values",
                "give values = [...] or range = { start, stop, count }",
            ))
        }
    };
    Ok(Axis {
        key: a.key.trim().to_string(),
        values,
        range,
        zip: a.zip,
    })
}

/// The grid values of a range: arithmetic or geometric, both ends
/// included; integer ranges rounded.
pub fn grid_values(r: &AxisRange) -> Vec<toml::Value> {
    (0..r.count)
        .map(|i| {
            let t = if r.count == 1 {
                0.0
            } else {
                i as f64 / (r.count - 1) as f64
            };
            range_value(r, t)
        })
        .collect()
}

/// The value at fraction `t` ∈ [0, 1] of a range.
pub fn range_value(r: &AxisRange, t: f64) -> toml::Value {
    let v = if r.log {
        (r.start.ln() + t * (r.stop.ln() - r.start.ln())).exp()
    } else {
        r.start + t * (r.stop - r.start)
    };
    if r.integer {
        toml::Value::Integer(v.round() as i64)
    } else {
        toml::Value::Float(v)
    }
}

fn check_axes(label: &str, axes: &[Axis]) -> Result<(), SweepError> {
    for (k, a) in axes.iter().enumerate() {
        if let Some(j) = axes[..k].iter().position(|b| b.key == a.key) {
            return Err(SweepError::spec(
                label,
                format!("axis[{k}].key"),
                format!("\"{}\", also axis[{j}]'s", a.key),
                "give each key one axis (zip = true makes axes vary together)",
            ));
        }
    }
    let zipped: Vec<&Axis> = axes.iter().filter(|a| a.zip).collect();
    if let Some(first) = zipped.first() {
        if let Some(bad) = zipped.iter().find(|a| a.values.len() != first.values.len()) {
            return Err(SweepError::spec(
                label,
                "axis.zip",
                format!(
                    "{} has {} values, {} has {}",
                    first.key,
                    first.values.len(),
                    bad.key,
                    bad.values.len()
                ),
                "zipped axes need the same number of values",
            ));
        }
    }
    Ok(())
}

fn parse_sample(label: &str, s: &SampleFile) -> Result<Sample, SweepError> {
    if s.kind != "latin-hypercube" {
        return Err(SweepError::spec(
            label,
            "sample.kind",
            format!("\"{}\"", s.kind),
            "use \"latin-hypercube\" (or drop [sample] for the grid)",
        ));
    }
    if s.count == 0 || s.count > MAX_POINTS {
        return Err(SweepError::spec(
            label,
            "sample.count",
            s.count.to_string(),
            format!("give 1 to {MAX_POINTS} points"),
        ));
    }
    Ok(Sample {
        count: s.count,
        seed: s.seed.unwrap_or(1),
    })
}
