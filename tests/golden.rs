//! Golden results: the summary JSON of the acceptance runs, recorded from the
//! command line before the workflows moved into the library, compared field
//! by field with every new run so that a refactor that changes a number
//! fails loudly.
//!
//! Refresh (only when a number is meant to change, and say why in the
//! commit): `APERTURE_BLESS=1 cargo test --release --test golden`.
//!
//! ## Tolerances
//! Numbers must agree to `|new − golden| ≤ 1e-12 + 1e-9·|golden|`: the runs
//! are seeded and bit-reproducible on one machine, so the relative 1e-9
//! leaves room only for the last digits of a different summation order
//! (rayon's reductions, FFT plans chosen on another CPU), never for a
//! changed model. Strings must be equal except those that name a file or
//! folder of the run (keys in [`PATH_KEYS`]); wall-clock timings
//! ([`TIMING_KEYS`]) are not compared. Every golden field must be
//! present in the new run; a new run may add fields.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Relative tolerance on numbers (see the module doc).
const REL_TOL: f64 = 1e-9;
/// Absolute floor of the tolerance, for values that are zero in the golden.
const ABS_TOL: f64 = 1e-12;
/// Keys whose string values are paths of the run, not results.
const PATH_KEYS: [&str; 7] = [
    "source",
    "path",
    "out",
    "folder",
    "design_file",
    "file",
    "frames",
];
/// Keys whose values are wall-clock timings, not results.
const TIMING_KEYS: [&str; 1] = ["seconds"];

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn run(cwd: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_aperture"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("cannot start the aperture binary");
    assert_eq!(
        out.status.code(),
        Some(0),
        "aperture {args:?}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn read_json(p: &Path) -> Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Collects every difference between `golden` and `new` under `at`.
fn diff(at: &str, key: &str, golden: &Value, new: &Value, out: &mut Vec<String>) {
    match (golden, new) {
        (Value::Number(g), Value::Number(n)) => {
            let (g, n) = (g.as_f64().unwrap(), n.as_f64().unwrap());
            if (n - g).abs() > ABS_TOL + REL_TOL * g.abs() {
                out.push(format!("{at}: golden {g:e}, new {n:e}"));
            }
        }
        (Value::String(g), Value::String(n)) => {
            if g != n && !PATH_KEYS.contains(&key) {
                out.push(format!("{at}: golden {g:?}, new {n:?}"));
            }
        }
        (Value::Array(g), Value::Array(n)) => {
            if g.len() != n.len() {
                out.push(format!(
                    "{at}: golden has {} items, new {}",
                    g.len(),
                    n.len()
                ));
                return;
            }
            for (i, (gv, nv)) in g.iter().zip(n).enumerate() {
                diff(&format!("{at}[{i}]"), key, gv, nv, out);
            }
        }
        (Value::Object(g), Value::Object(n)) => {
            for (k, gv) in g {
                if TIMING_KEYS.contains(&k.as_str()) {
                    continue;
                }
                match n.get(k) {
                    Some(nv) => diff(&format!("{at}.{k}"), k, gv, nv, out),
                    None => out.push(format!("{at}.{k}: missing in the new run")),
                }
            }
        }
        (g, n) if g == n => {}
        (g, n) => out.push(format!("{at}: golden {g}, new {n}")),
    }
}

/// Compares `new` with `tests/golden/NAME.json`, or writes it there when
/// `APERTURE_BLESS` is set.
fn check(name: &str, new: &Value) {
    let path = repo(&format!("tests/golden/{name}.json"));
    if std::env::var_os("APERTURE_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, serde_json::to_string_pretty(new).unwrap() + "\n").unwrap();
        eprintln!("blessed {}", path.display());
        return;
    }
    let golden = read_json(&path);
    let mut out = Vec::new();
    diff(name, "", &golden, new, &mut out);
    assert!(
        out.is_empty(),
        "{name}: {} field(s) differ from the golden result:\n{}",
        out.len(),
        out.join("\n")
    );
}

#[test]
fn comparator_catches_a_changed_number_a_missing_field_and_a_changed_string() {
    let golden: Value =
        serde_json::json!({"a": 1.0, "b": [1.0, 2.0], "c": "x", "source": "/tmp/a"});
    let same: Value = serde_json::json!({"a": 1.0 + 1e-13, "b": [1.0, 2.0], "c": "x", "source": "/tmp/b", "extra": 3});
    let mut out = Vec::new();
    diff("t", "", &golden, &same, &mut out);
    assert!(out.is_empty(), "{out:?}");
    let changed: Value = serde_json::json!({"a": 1.0 + 1e-6, "b": [1.0], "c": "y"});
    diff("t", "", &golden, &changed, &mut out);
    assert_eq!(out.len(), 4, "{out:?}"); // a, b length, c, missing source
}

#[test]
fn golden_edof_study_on_the_embedded_camera() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("edof");
    let design = repo("examples/edof.toml");
    run(
        dir.path(),
        &[
            "edof",
            design.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
    );
    check("edof_camera", &read_json(&out.join("summary.json")));
}

#[test]
fn golden_tombo_simulate_and_superres_on_camera() {
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("sim");
    let (design, scene) = (repo("examples/tombo.toml"), repo("data/images/camera.png"));
    run(
        dir.path(),
        &[
            "multiaperture",
            "simulate",
            design.to_str().unwrap(),
            "--scene",
            scene.to_str().unwrap(),
            "--out",
            sim.to_str().unwrap(),
            "--quiet",
        ],
    );
    check(
        "tombo_simulate_camera",
        &read_json(&sim.join("summary.json")),
    );
    let sr = dir.path().join("sr");
    let truth = sim.join("truth.png");
    let args = [
        "superres",
        sim.to_str().unwrap(),
        "--scale",
        "4",
        "--cutoff",
        "1.5",
        "--shifts",
        &sim.join("shifts.csv").to_string_lossy(),
        "--truth",
        truth.to_str().unwrap(),
        "--out",
        sr.to_str().unwrap(),
        "--quiet",
    ]
    .map(str::to_string);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    run(dir.path(), &args);
    check(
        "tombo_superres_camera",
        &read_json(&sr.join("summary.json")),
    );
}

#[test]
fn golden_default_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    run(
        dir.path(),
        &["report", "--out", out.to_str().unwrap(), "--quiet"],
    );
    check("report", &read_json(&out.join("report.json")));
}

#[test]
fn golden_multiaperture_analyze_case_a() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ma");
    let design = repo("examples/tombo_analysis_a.toml");
    run(
        dir.path(),
        &[
            "multiaperture",
            "analyze",
            design.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
    );
    check(
        "multiaperture_analyze_a",
        &read_json(&out.join("summary.json")),
    );
}
