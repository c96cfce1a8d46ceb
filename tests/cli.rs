//! End-to-end tests of the `aperture` binary: each test runs the real
//! executable in a temporary folder and checks exit codes, messages and the
//! numbers in the files it writes against closed-form optics.

use ndarray::{Array2, Array3, Axis};
use serde_json::Value;
use std::f64::consts::PI;
use std::path::Path;

mod common;
use common::{aperture_in, example, read_json, s, tmp};

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {v}"))
}

/// A CSV of numbers: its header and its rows.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let text = std::fs::read_to_string(path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .expect("empty CSV")
            .split(',')
            .map(str::to_string)
            .collect();
        let rows: Vec<Vec<f64>> = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                let r: Vec<f64> = l
                    .split(',')
                    .map(|c| {
                        c.trim()
                            .parse()
                            .unwrap_or_else(|_| panic!("bad number {c:?}"))
                    })
                    .collect();
                assert_eq!(r.len(), header.len(), "ragged row {l:?}");
                r
            })
            .collect();
        Csv { header, rows }
    }

    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name:?} in {:?}", self.header))
    }

    fn column(&self, name: &str) -> Vec<f64> {
        let k = self.col(name);
        self.rows.iter().map(|r| r[k]).collect()
    }
}

fn assert_close(actual: f64, expected: f64, tol: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tol,
        "{what}: got {actual}, expected {expected} ± {tol}"
    );
}

fn assert_rel(actual: f64, expected: f64, rel: f64, what: &str) {
    assert!(
        ((actual - expected) / expected).abs() <= rel,
        "{what}: got {actual}, expected {expected} within {}%",
        rel * 100.0
    );
}

/// Strehl ratio of pure defocus on a clear circular pupil: [sin(πW)/(πW)]².
fn defocus_strehl(w20: f64) -> f64 {
    if w20 == 0.0 {
        1.0
    } else {
        let a = PI * w20;
        (a.sin() / a).powi(2)
    }
}

/// Diffraction-limited MTF of a circular pupil at normalised frequency ν.
fn circular_mtf(nu: f64) -> f64 {
    if nu >= 1.0 {
        0.0
    } else {
        2.0 / PI * (nu.acos() - nu * (1.0 - nu * nu).sqrt())
    }
}

/// 1-based line of the first line of `text` containing `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("{needle:?} not in the design text"))
        + 1
}

/// Header of a valid design with one wavelength and a clear circle.
const OPTICS: &str = "[optics]
wavelength_nm = 550
focal_length_mm = 50
f_number = 2.0

[pupil]
shape = \"circle\"
";

/// The minimal design form of the README, with 0.5 wave of defocus.
const MINIMAL: &str = "[optics]
wavelength_nm = 550
focal_length_mm = 50
f_number = 2.0

[pupil]
shape = \"circle\"

[[pupil.phase]]
kind = \"defocus\"
w20_waves = 0.5

[sampling]
pupil_samples = 256
padding = 2

[detector]
pixel_pitch_um = 4.0
fill_factor = 1.0
";

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

/// Checks the four files of `psf` and returns the PSF array.
fn assert_psf_outputs(out: &Path, side: usize) -> Array2<f64> {
    for f in ["psf.npy", "psf.png", "mtf.csv", "summary.json"] {
        assert!(out.join(f).is_file(), "{f} missing in {}", out.display());
    }
    let psf: Array2<f64> = ndarray_npy::read_npy(out.join("psf.npy")).expect("psf.npy");
    assert_eq!(psf.dim(), (side, side), "psf.npy shape");
    assert!(
        psf.iter().all(|v| v.is_finite() && *v >= 0.0),
        "psf.npy holds negative or non-finite values"
    );
    assert_close(psf.sum(), 1.0, 1e-9, "psf.npy sum");
    let png = std::fs::read(out.join("psf.png")).expect("psf.png");
    assert!(png.starts_with(&PNG_SIGNATURE), "psf.png is not a PNG");
    psf
}

// ---------------------------------------------------------------- dof

#[test]
fn dof_json_matches_thin_lens_values() {
    let dir = tmp();
    let r = aperture_in(
        dir.path(),
        &[
            "dof",
            "--focal-length-mm",
            "50",
            "--f-number",
            "2.8",
            "--coc-um",
            "30",
            "--focus-m",
            "3",
            "--json",
        ],
    );
    r.expect_code(0);
    let v: Value = serde_json::from_str(r.stdout.trim()).expect("dof --json is not JSON");
    assert_rel(num(&v, "hyperfocal_m"), 29.81, 2e-3, "hyperfocal_m");
    assert_rel(num(&v, "near_m"), 2.729, 2e-3, "near_m");
    assert_rel(num(&v, "far_m"), 3.330, 2e-3, "far_m");
    // and exactly the closed forms H = F²/(NC) + F, near = s(H−F)/(H+s−2F), far = s(H−F)/(H−s)
    let (f, n, c, s) = (0.05, 2.8, 30e-6, 3.0);
    let h = f * f / (n * c) + f;
    assert_rel(num(&v, "hyperfocal_m"), h, 1e-12, "hyperfocal_m exact");
    assert_rel(
        num(&v, "near_m"),
        s * (h - f) / (h + s - 2.0 * f),
        1e-12,
        "near_m exact",
    );
    assert_rel(
        num(&v, "far_m"),
        s * (h - f) / (h - s),
        1e-12,
        "far_m exact",
    );
    assert_close(num(&v, "focus_m"), 3.0, 0.0, "focus_m");
}

#[test]
fn dof_far_limit_is_null_at_and_beyond_hyperfocal() {
    let dir = tmp();
    let base = [
        "dof",
        "--focal-length-mm",
        "50",
        "--f-number",
        "2.8",
        "--coc-um",
        "30",
        "--json",
    ];
    // no --focus-m: focused at the hyperfocal distance itself
    let at = aperture_in(dir.path(), &base);
    at.expect_code(0);
    let v: Value = serde_json::from_str(at.stdout.trim()).unwrap();
    let h = num(&v, "hyperfocal_m");
    assert_close(
        num(&v, "focus_m"),
        h,
        1e-12,
        "default focus is the hyperfocal",
    );
    assert!(v["far_m"].is_null(), "far_m at H: {}", v["far_m"]);
    assert!(v["depth_of_field_m"].is_null());
    assert_rel(num(&v, "near_m"), h / 2.0, 1e-9, "near limit at H is H/2");

    let mut beyond = base.to_vec();
    beyond.extend(["--focus-m", "100"]);
    let b = aperture_in(dir.path(), &beyond);
    b.expect_code(0);
    let v: Value = serde_json::from_str(b.stdout.trim()).unwrap();
    assert!(v["far_m"].is_null(), "far_m beyond H: {}", v["far_m"]);
    assert!(num(&v, "near_m") > h / 2.0 && num(&v, "near_m") < h);
}

#[test]
fn dof_rejects_bad_numbers_with_exit_2_and_the_flag() {
    let dir = tmp();
    let cases: [(&[&str], &str); 5] = [
        (
            &[
                "--focal-length-mm",
                "50",
                "--f-number",
                "0",
                "--coc-um",
                "30",
            ],
            "invalid --f-number = 0",
        ),
        (
            &[
                "--focal-length-mm",
                "50",
                "--f-number",
                "2.8",
                "--coc-um=-30",
            ],
            "invalid --coc-um = -30",
        ),
        (
            &[
                "--focal-length-mm",
                "NaN",
                "--f-number",
                "2.8",
                "--coc-um",
                "30",
            ],
            "invalid --focal-length-mm = NaN",
        ),
        (
            &[
                "--focal-length-mm",
                "50",
                "--f-number",
                "nan",
                "--coc-um",
                "30",
            ],
            "invalid --f-number = NaN",
        ),
        (
            &[
                "--focal-length-mm",
                "50",
                "--f-number",
                "2.8",
                "--coc-um",
                "30",
                "--focus-m",
                "NaN",
            ],
            "invalid --focus-m = NaN",
        ),
    ];
    for (args, fragment) in cases {
        let mut all = vec!["dof"];
        all.extend_from_slice(args);
        let r = aperture_in(dir.path(), &all);
        r.expect_code(2).stderr_has(&[fragment]);
        assert!(r.stdout.is_empty(), "stdout on error: {}", r.stdout);
    }
}

// ---------------------------------------------------------------- psf

#[test]
fn psf_clear_f2_files_and_values() {
    let dir = tmp();
    let out = dir.path().join("out");
    let r = aperture_in(
        dir.path(),
        &[
            "psf",
            s(&example("clear_f2.toml")),
            "--out",
            s(&out),
            "--json",
        ],
    );
    r.expect_code(0);
    let psf = assert_psf_outputs(&out, 512);
    // the Airy peak sits at the grid centre
    let peak = psf.iter().cloned().fold(0.0, f64::max);
    assert_eq!(psf[[256, 256]], peak, "PSF peak not at the centre");

    let mtf = Csv::read(&out.join("mtf.csv"));
    assert!(
        mtf.header
            .join(",")
            .starts_with("freq_cyc_per_mm,freq_norm,mtf_x,mtf_y,mtf_radial"),
        "mtf.csv header: {:?}",
        mtf.header
    );
    let x = mtf.column("mtf_x");
    let nu = mtf.column("freq_norm");
    assert_close(nu[0], 0.0, 0.0, "first frequency");
    assert_close(x[0], 1.0, 1e-9, "MTF at DC");
    let k = (0..nu.len())
        .min_by(|a, b| (nu[*a] - 0.5).abs().total_cmp(&(nu[*b] - 0.5).abs()))
        .unwrap();
    assert_close(nu[k], 0.5, 0.01, "a row near half the cutoff");
    assert_close(
        x[k],
        circular_mtf(nu[k]),
        3e-3,
        "mtf_x vs the circular-pupil MTF",
    );
    // freq_cyc_per_mm = freq_norm · 1/(λN) = freq_norm · 909.09 cycles/mm
    let f = mtf.column("freq_cyc_per_mm");
    assert_rel(f[k], nu[k] / (550e-6 * 2.0), 1e-9, "freq vs freq_norm");

    let summary = read_json(&out.join("summary.json"));
    assert_close(num(&summary, "strehl"), 1.0, 1e-9, "strehl");
    assert_close(num(&summary, "psf_sample_um"), 0.55, 1e-9, "psf_sample_um");
    let e = num(&summary, "energy_in_grid");
    assert!(e > 0.99 && e <= 1.0, "energy_in_grid = {e}");
    assert_eq!(summary["design"]["name"], "clear_f2");
    assert_eq!(summary["grid_size"], 512);

    let printed: Value = serde_json::from_str(r.stdout.trim()).expect("stdout is not JSON");
    assert_eq!(printed, summary, "stdout JSON differs from summary.json");
}

/// Strehl ratio `|Σ A·e^{i2πW}|²/(Σ A)²` and `Σ A` of a binary pupil sampled
/// at the pixel centres `x_j = (j − (n−1)/2)·2/n` (the aberration-free peak
/// is on axis, so this is the on-axis intensity over the clear pupil's peak).
fn sampled_strehl(
    n: usize,
    inside: impl Fn(f64, f64) -> bool,
    w: impl Fn(f64, f64) -> f64,
) -> (f64, f64) {
    let c = |j: usize| (j as f64 - (n as f64 - 1.0) / 2.0) * 2.0 / n as f64;
    let (mut re, mut im, mut a) = (0.0, 0.0, 0.0);
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (c(j), c(i));
            if inside(x, y) {
                let ph = 2.0 * PI * w(x, y);
                re += ph.cos();
                im += ph.sin();
                a += 1.0;
            }
        }
    }
    ((re * re + im * im) / (a * a), a)
}

#[test]
fn psf_runs_the_other_examples() {
    // cubic_f2: a 512² square with W = 14.32·(x³ + y³); log_asphere_f2: a
    // 256-sample disk with W = 6·ln(1 + ρ²) − 4.5·ρ² (the log asphere of
    // crates/aperture/src/pupil/phase.rs plus the re-centring defocus)
    let cubic = sampled_strehl(512, |_, _| true, |x, y| 14.32 * (x.powi(3) + y.powi(3)));
    let log_asphere = sampled_strehl(
        256,
        |x, y| x * x + y * y <= 1.0,
        |x, y| {
            let r2 = x * x + y * y;
            6.0 * (1.0 + r2).ln() - 4.5 * r2
        },
    );
    let dir = tmp();
    for (file, name, side, (strehl, a_sum)) in [
        ("cubic_f2.toml", "cubic_f2", 1024, cubic),
        ("log_asphere_f2.toml", "log_asphere_f2", 512, log_asphere),
    ] {
        let out = dir.path().join(name);
        aperture_in(dir.path(), &["psf", s(&example(file)), "--out", s(&out)]).expect_code(0);
        let psf = assert_psf_outputs(&out, side);
        let summary = read_json(&out.join("summary.json"));
        assert_eq!(summary["design"]["name"], name);
        eprintln!(
            "{name}: strehl {} (direct sum {strehl})",
            num(&summary, "strehl")
        );
        assert_rel(
            num(&summary, "strehl"),
            strehl,
            1e-9,
            &format!("{name}: strehl"),
        );
        // the unit-sum clear PSF peaks at (Σ A)²/(M²·Σ A²) = Σ A/M² (Parseval, A ∈ {0, 1})
        let centre = psf[[side / 2, side / 2]];
        let clear_peak = a_sum / (side * side) as f64;
        assert_rel(
            centre / clear_peak,
            strehl,
            1e-9,
            &format!("{name}: on-axis ratio"),
        );
        let mtf = Csv::read(&out.join("mtf.csv"));
        assert_close(mtf.column("mtf_x")[0], 1.0, 1e-9, "MTF at DC");
    }
}

#[test]
fn minimal_design_runs_with_defocus_strehl_and_pixel_mtf() {
    let dir = tmp();
    let design = dir.path().join("minimal.toml");
    std::fs::write(&design, MINIMAL).unwrap();
    let out = dir.path().join("out");
    aperture_in(dir.path(), &["psf", s(&design), "--out", s(&out)]).expect_code(0);
    assert_psf_outputs(&out, 512);

    let summary = read_json(&out.join("summary.json"));
    assert_eq!(
        summary["design"]["name"], "minimal",
        "name from the file stem"
    );
    assert_close(
        num(&summary, "strehl"),
        defocus_strehl(0.5),
        2e-3,
        "strehl of 0.5 wave of defocus",
    );
    assert_close(defocus_strehl(0.5), 0.40528, 1e-5, "reference value");

    let mtf = Csv::read(&out.join("mtf.csv"));
    let f = mtf.column("freq_cyc_per_mm");
    let pixel = mtf.column("pixel_mtf");
    for axis in ["x", "y", "radial"] {
        let optical = mtf.column(&format!("mtf_{axis}"));
        let system = mtf.column(&format!("system_mtf_{axis}"));
        for k in 0..f.len() {
            assert_close(
                system[k],
                optical[k] * pixel[k],
                1e-9,
                &format!("system_mtf_{axis} at {} cyc/mm", f[k]),
            );
        }
    }
    // a 4 µm pixel with fill factor 1: |sinc(4 µm · f)|
    for k in 0..f.len() {
        let t = f[k] * 1e3 * 4e-6;
        let expected = if t == 0.0 {
            1.0
        } else {
            ((PI * t).sin() / (PI * t)).abs()
        };
        assert_close(pixel[k], expected, 1e-9, "pixel_mtf");
    }
}

#[test]
fn coarse_pupil_sampling_warns_about_energy_in_grid() {
    let dir = tmp();
    let design = dir.path().join("coarse.toml");
    std::fs::write(
        &design,
        format!("{OPTICS}\n[sampling]\npupil_samples = 16\npadding = 2\n"),
    )
    .unwrap();
    let out = dir.path().join("out");
    let r = aperture_in(dir.path(), &["psf", s(&design), "--out", s(&out)]);
    r.expect_code(0).stderr_has(&["warning: energy_in_grid"]);
    let summary = read_json(&out.join("summary.json"));
    let e = num(&summary, "energy_in_grid");
    assert!(e < 0.99 && e > 0.5, "energy_in_grid = {e}");
    let warnings = summary["warnings"].as_array().expect("warnings array");
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap_or("").contains("energy_in_grid")),
        "summary warnings: {warnings:?}"
    );
    assert_psf_outputs(&out, 32);
}

// ---------------------------------------------------------------- through focus

#[test]
fn through_focus_w20_stack_and_strehl() {
    let dir = tmp();
    let out = dir.path().join("tf");
    aperture_in(
        dir.path(),
        &[
            "through-focus",
            s(&example("clear_f2.toml")),
            "--w20",
            "-1:1:5",
            "--out",
            s(&out),
        ],
    )
    .expect_code(0);
    let stack: Array3<f64> = ndarray_npy::read_npy(out.join("stack.npy")).expect("stack.npy");
    assert_eq!(stack.dim(), (5, 512, 512), "stack shape");
    for (p, plane) in stack.axis_iter(Axis(0)).enumerate() {
        assert_close(plane.sum(), 1.0, 1e-9, &format!("plane {p} sum"));
        assert!(plane.iter().all(|v| v.is_finite() && *v >= 0.0));
    }

    let csv = Csv::read(&out.join("through_focus.csv"));
    assert!(
        csv.header.join(",").starts_with("w20_waves,"),
        "header: {:?}",
        csv.header
    );
    assert_eq!(csv.rows.len(), 5);
    let w20 = csv.column("w20_waves");
    let strehl = csv.column("strehl");
    for (k, w) in [-1.0, -0.5, 0.0, 0.5, 1.0].iter().enumerate() {
        assert_close(w20[k], *w, 1e-12, "w20 plane");
    }
    assert_close(strehl[2], 1.0, 1e-9, "strehl in focus");
    assert_close(strehl[1], 0.40528, 2e-3, "strehl at w20 = -0.5");
    assert_close(strehl[3], 0.40528, 2e-3, "strehl at w20 = +0.5");
    assert_close(strehl[0], defocus_strehl(-1.0), 2e-3, "strehl at w20 = -1");

    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["planes"], 5);
    assert_close(
        num(&summary, "best_focus_w20_waves"),
        0.0,
        1e-12,
        "best focus",
    );

    // the in-focus plane is the PSF of `aperture psf`
    let pout = dir.path().join("psf");
    aperture_in(
        dir.path(),
        &["psf", s(&example("clear_f2.toml")), "--out", s(&pout)],
    )
    .expect_code(0);
    let psf: Array2<f64> = ndarray_npy::read_npy(pout.join("psf.npy")).unwrap();
    let diff = (&stack.index_axis(Axis(0), 2) - &psf)
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        diff < 1e-12,
        "in-focus plane differs from psf.npy by {diff}"
    );
}

#[test]
fn through_focus_dz_um_converts_to_w20() {
    // f/2 at 550 nm: Δz = 8·N²·λ·W20 = 17.6 µm per wave
    let dir = tmp();
    let out = dir.path().join("tf");
    let r = aperture_in(
        dir.path(),
        &[
            "through-focus",
            s(&example("clear_f2.toml")),
            "--dz-um",
            "-17.6:17.6:3",
            "--out",
            s(&out),
            "--json",
        ],
    );
    r.expect_code(0);
    let csv = Csv::read(&out.join("through_focus.csv"));
    let w20 = csv.column("w20_waves");
    let dz = csv.column("dz_um");
    let strehl = csv.column("strehl");
    for (k, (w, z)) in [(-1.0, -17.6), (0.0, 0.0), (1.0, 17.6)].iter().enumerate() {
        assert_close(w20[k], *w, 1e-9, "w20 from dz");
        assert_close(dz[k], *z, 1e-9, "dz column");
    }
    // one wave of defocus: the first zero of [sin(πW)/(πW)]²
    assert_close(strehl[0], 0.0, 2e-3, "strehl at dz = -17.6 µm");
    assert_close(strehl[2], 0.0, 2e-3, "strehl at dz = +17.6 µm");
    assert_close(strehl[1], 1.0, 1e-9, "strehl at dz = 0");
    let printed: Value = serde_json::from_str(r.stdout.trim()).expect("stdout JSON");
    assert_eq!(printed, read_json(&out.join("summary.json")));
    assert_close(num(&printed, "dz_per_w20_um"), 17.6, 1e-9, "dz_per_w20_um");
}

#[test]
fn through_focus_needs_exactly_one_plane_range() {
    let dir = tmp();
    let out = dir.path().join("tf");
    let design = example("clear_f2.toml");
    let none = aperture_in(dir.path(), &["through-focus", s(&design), "--out", s(&out)]);
    none.expect_code(2).stderr_has(&["--w20", "--dz-um"]);
    let both = aperture_in(
        dir.path(),
        &[
            "through-focus",
            s(&design),
            "--w20",
            "0:1:2",
            "--dz-um",
            "0:1:2",
            "--out",
            s(&out),
        ],
    );
    both.expect_code(2).stderr_has(&["cannot be used with"]);
    for range in ["1:2", "-1:1:0", "a:1:3", "0:inf:3"] {
        let r = aperture_in(
            dir.path(),
            &[
                "through-focus",
                s(&design),
                "--w20",
                range,
                "--out",
                s(&out),
            ],
        );
        r.expect_code(2)
            .stderr_has(&[&format!("invalid --w20 = {range}")]);
    }
    let r = aperture_in(
        dir.path(),
        &[
            "through-focus",
            s(&design),
            "--w20",
            "1:2",
            "--out",
            s(&out),
        ],
    );
    r.expect_code(2).stderr_has(&["START:STOP:COUNT"]);
    assert!(!out.exists(), "output folder created on a bad range");
}

// ---------------------------------------------------------------- report

#[test]
fn report_of_the_embedded_default() {
    let dir = tmp();
    let out = dir.path().join("rep");
    aperture_in(dir.path(), &["report", "--out", s(&out)]).expect_code(0);
    let report = read_json(&out.join("report.json"));
    let designs = report["designs"].as_array().expect("designs array");
    let names: Vec<&str> = designs.iter().filter_map(|d| d["name"].as_str()).collect();
    assert_eq!(names, ["clear_f2", "cubic_f2", "log_asphere_f2"]);
    assert_close(
        num(&designs[0]["psf"], "strehl"),
        1.0,
        1e-9,
        "report strehl",
    );
    assert_eq!(designs[0]["through_focus"]["planes"], 33);
    // Strehl ≥ 0.8 while sinc²(W20) ≥ 0.8, i.e. |W20| ≤ 0.2575 waves; Δz = 8N²λ·W20 = 17.6 µm per wave at f/2, 550 nm
    // (linear interpolation between planes 0.125 wave apart)
    let x = {
        // solve sin(x)/x = √0.8 by bisection, W20 = x/π
        let (mut lo, mut hi) = (0.1f64, 1.5f64);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if mid.sin() / mid > 0.8f64.sqrt() {
                lo = mid
            } else {
                hi = mid
            }
        }
        0.5 * (lo + hi)
    };
    let expected_um = 2.0 * x / std::f64::consts::PI * 17.6;
    let got = num(&report["depth_of_field"][0], "strehl_0_8_depth_of_focus_um");
    assert!(
        (got / expected_um - 1.0).abs() < 0.01,
        "depth of focus {got} µm vs {expected_um} µm"
    );
    for f in ["through_focus_clear_f2.csv", "mtf_clear_f2.csv"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
}

// ---------------------------------------------------------------- bad input

/// Writes `text` as `dir/name`, runs `psf` and `validate` on it and checks
/// exit 2, every fragment in stderr, and that no output folder appeared.
fn assert_design_rejected(dir: &Path, name: &str, text: &str, fragments: &[&str]) {
    let design = dir.join(name);
    std::fs::write(&design, text).unwrap();
    let out = dir.join(format!("out_{name}"));
    let r = aperture_in(dir, &["psf", s(&design), "--out", s(&out)]);
    r.expect_code(2).stderr_has(fragments);
    assert!(!out.exists(), "{name}: output folder created");
    let v = aperture_in(dir, &["validate", s(&design)]);
    v.expect_code(2).stderr_has(fragments);
}

#[test]
fn bad_design_values_are_rejected_with_key_and_line() {
    let dir = tmp();
    std::fs::write(
        dir.path().join("garbage.npy"),
        b"this is not a numpy file at all",
    )
    .unwrap();
    let optics = |wl: &str, f: &str, n: &str| {
        format!(
            "[optics]\nwavelength_nm = {wl}\nfocal_length_mm = {f}\nf_number = {n}\n\n[pupil]\nshape = \"circle\"\n"
        )
    };
    let cases: Vec<(&str, String, &str, &str)> = vec![
        // (file, text, key, text on the offending line)
        (
            "negative_wavelength.toml",
            optics("-550", "50", "2.0"),
            "optics.wavelength_nm",
            "wavelength_nm = -550",
        ),
        (
            "zero_fnumber.toml",
            optics("550", "50", "0"),
            "optics.f_number",
            "f_number = 0",
        ),
        (
            "typo.toml",
            OPTICS.replace("focal_length_mm", "focal_lenght_mm"),
            "focal_lenght_mm",
            "focal_lenght_mm",
        ),
        (
            "zero_samples.toml",
            format!("{OPTICS}\n[sampling]\npupil_samples = 0\n"),
            "sampling.pupil_samples",
            "pupil_samples = 0",
        ),
        (
            "low_padding.toml",
            format!("{OPTICS}\n[sampling]\npupil_samples = 64\npadding = 0.5\n"),
            "sampling.padding",
            "padding = 0.5",
        ),
        (
            "hexagon.toml",
            OPTICS.replace("\"circle\"", "\"hexagon\""),
            "pupil.shape",
            "hexagon",
        ),
        (
            "foreign_key.toml",
            format!("{OPTICS}\n[[pupil.phase]]\nkind = \"defocus\"\nw20_waves = 0.5\nalpha_waves = 3.0\n"),
            "pupil.phase[0].alpha_waves",
            "alpha_waves",
        ),
        (
            "noll_zero.toml",
            format!("{OPTICS}\n[[pupil.phase]]\nkind = \"zernike\"\nnoll = 0\nrms_waves = 0.1\n"),
            "pupil.phase[0].noll",
            "noll = 0",
        ),
        (
            "missing_mask.toml",
            OPTICS.replace("\"circle\"", "\"mask\"\nfile = \"no_such_mask.png\""),
            "pupil.file",
            "no_such_mask.png",
        ),
        (
            "corrupt_map.toml",
            format!("{OPTICS}\n[[pupil.phase]]\nkind = \"map\"\nfile = \"garbage.npy\"\n"),
            "pupil.phase[0].file",
            "garbage.npy",
        ),
    ];
    for (name, text, key, needle) in &cases {
        let line = format!("line {}:", line_of(text, needle));
        assert_design_rejected(dir.path(), name, text, &[key, line.as_str()]);
    }
}

#[test]
fn wrong_type_names_the_key_and_line() {
    let dir = tmp();
    let text = OPTICS.replace("= 50", "= \"fifty\"");
    let line = format!("line {}:", line_of(&text, "fifty"));
    assert_design_rejected(
        dir.path(),
        "wrong_type.toml",
        &text,
        &[&line, "fifty", "focal_length_mm"],
    );
}

#[test]
fn every_problem_of_a_file_is_reported() {
    let dir = tmp();
    let text = "[optics]\nwavelength_nm = -550\nfocal_length_mm = 50\nf_number = 0\n\n[pupil]\nshape = \"circle\"\n";
    assert_design_rejected(
        dir.path(),
        "two_problems.toml",
        text,
        &[
            "2 problem(s)",
            "line 2: optics.wavelength_nm",
            "line 4: optics.f_number",
        ],
    );
}

fn undersampled_cubic() -> String {
    format!("{OPTICS}\n[[pupil.phase]]\nkind = \"cubic\"\nalpha_waves = 200\n\n[sampling]\npupil_samples = 64\n")
}

#[test]
fn undersampled_phase_is_refused_with_the_needed_sampling() {
    let dir = tmp();
    let design = dir.path().join("steep.toml");
    std::fs::write(&design, undersampled_cubic()).unwrap();
    let out = dir.path().join("out");
    aperture_in(dir.path(), &["psf", s(&design), "--out", s(&out)])
        .expect_code(2)
        .stderr_has(&["pupil_samples >=", "pupil_samples = 64"]);
    assert!(!out.exists(), "psf created its output folder");
    aperture_in(
        dir.path(),
        &[
            "through-focus",
            s(&design),
            "--w20",
            "0:1:3",
            "--out",
            s(&out),
        ],
    )
    .expect_code(2)
    .stderr_has(&["pupil_samples >="]);
    assert!(!out.exists(), "through-focus created its output folder");
}

#[test]
fn validate_accepts_the_examples() {
    let dir = tmp();
    for e in [
        "clear_f2.toml",
        "cubic_f2.toml",
        "log_asphere_f2.toml",
        "edof.toml",
        "tombo.toml",
        "tombo_analysis_a.toml",
        "tombo_analysis_b.toml",
    ] {
        let r = aperture_in(dir.path(), &["validate", s(&example(e))]);
        r.expect_code(0);
        assert!(r.stdout.contains("OK"), "validate {e}: {}", r.stdout);
        assert!(r.stderr.is_empty(), "validate {e}: {}", r.stderr);
    }
}

#[test]
fn validate_rejects_undersampled_phase() {
    // `psf` refuses this design, so `validate` must not call it OK
    let dir = tmp();
    let design = dir.path().join("steep.toml");
    std::fs::write(&design, undersampled_cubic()).unwrap();
    aperture_in(dir.path(), &["validate", s(&design)])
        .expect_code(2)
        .stderr_has(&["pupil_samples >="]);
}

#[test]
fn memory_limit_is_enforced_before_any_output() {
    let dir = tmp();
    let design = dir.path().join("big.toml");
    std::fs::write(
        &design,
        format!("{OPTICS}\n[sampling]\npupil_samples = 256\npadding = 2\n"),
    )
    .unwrap();
    let out = dir.path().join("out");
    let runs: [Vec<&str>; 3] = [
        vec![
            "--max-memory-gb",
            "0.001",
            "psf",
            s(&design),
            "--out",
            s(&out),
        ],
        vec![
            "through-focus",
            s(&design),
            "--w20",
            "-1:1:5",
            "--max-memory-gb",
            "0.001",
            "--out",
            s(&out),
        ],
        vec![
            "report",
            s(&design),
            "--max-memory-gb",
            "0.001",
            "--out",
            s(&out),
        ],
    ];
    for args in &runs {
        aperture_in(dir.path(), args)
            .expect_code(2)
            .stderr_has(&["--max-memory-gb", "0.001 GB"]);
        assert!(!out.exists(), "{args:?}: output folder created");
    }
    aperture_in(
        dir.path(),
        &["--max-memory-gb", "0", "psf", s(&design), "--out", s(&out)],
    )
    .expect_code(2)
    .stderr_has(&["invalid --max-memory-gb = 0"]);
    assert!(!out.exists());
}

#[test]
fn missing_design_file_is_exit_2() {
    let dir = tmp();
    let design = dir.path().join("does_not_exist.toml");
    let out = dir.path().join("out");
    for cmd in ["psf", "validate"] {
        let mut args = vec![cmd, s(&design)];
        if cmd == "psf" {
            args.extend(["--out", s(&out)]);
        }
        aperture_in(dir.path(), &args)
            .expect_code(2)
            .stderr_has(&["cannot read", "does_not_exist.toml"]);
    }
    aperture_in(
        dir.path(),
        &[
            "through-focus",
            s(&design),
            "--w20",
            "0:1:2",
            "--out",
            s(&out),
        ],
    )
    .expect_code(2)
    .stderr_has(&["does_not_exist.toml"]);
    assert!(!out.exists());
}

#[test]
fn init_writes_a_valid_design_and_refuses_to_overwrite() {
    let dir = tmp();
    aperture_in(dir.path(), &["init", "mylens"]).expect_code(0);
    let path = dir.path().join("mylens.toml");
    assert!(path.is_file());
    aperture_in(dir.path(), &["validate", "mylens.toml"]).expect_code(0);
    aperture_in(dir.path(), &["init", "mylens"]).expect_code(2);
    aperture_in(dir.path(), &["init", "mylens", "--force"]).expect_code(0);
    aperture_in(dir.path(), &["init", "../escape"]).expect_code(2);
}

#[test]
fn completions_for_each_shell() {
    let dir = tmp();
    for shell in ["bash", "zsh", "fish"] {
        let o = aperture_in(dir.path(), &["completions", shell]);
        o.expect_code(0);
        assert!(
            o.stdout.contains("through-focus"),
            "{shell} completions name the subcommands"
        );
    }
}

// ---------------------------------------------------------------- multiaperture

#[test]
fn multiaperture_analyze_reproduces_the_chapter_cases() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tmp();
    // (a) 4×4, M = 0.25, Δ = 4 λf/#, 20 dB: excess noise factor passes 2 near 0.025 (0.20 of 1/(2Δ)) and 10 near 0.045
    let out = dir.path().join("a");
    aperture_in(
        dir.path(),
        &[
            "multiaperture",
            "analyze",
            s(&repo.join("examples/tombo_analysis_a.toml")),
            "--out",
            s(&out),
        ],
    )
    .expect_code(0);
    let a = read_json(&out.join("summary.json"));
    let within = |got: f64, want: f64, what: &str| {
        assert!((got / want - 1.0).abs() < 0.1, "{what}: {got} vs {want}")
    };
    within(
        num(&a["excess_noise_factor_passes_2"], "of_cutoff"),
        0.025,
        "ENF = 2",
    );
    within(
        num(&a["excess_noise_factor_passes_2"], "of_aliasing_limit"),
        0.20,
        "ENF = 2 (aliasing units)",
    );
    within(
        num(&a["excess_noise_factor_passes_10"], "of_cutoff"),
        0.045,
        "ENF = 10",
    );
    assert_close(
        num(&a, "array_optical_cutoff"),
        0.25,
        1e-12,
        "array cutoff u = M",
    );
    // (b) and (c): 2×2, M = 0.5, 40 dB
    let out = dir.path().join("b");
    aperture_in(
        dir.path(),
        &[
            "multiaperture",
            "analyze",
            s(&repo.join("examples/tombo_analysis_b.toml")),
            "--out",
            s(&out),
        ],
    )
    .expect_code(0);
    let b = read_json(&out.join("summary.json"));
    within(
        num(&b, "fraction_of_aliasing_band_with_mse_below_0_1_sf"),
        0.96,
        "MSE ≤ 0.1 S_f",
    );
    let r = &b["aliased_mse_ratio_array_over_single_below_0_05"];
    within(num(r, "min"), 0.34, "aliased ratio min");
    within(num(r, "max"), 0.44, "aliased ratio max");
    within(
        num(&b["aliased_mse_crossover"], "of_cutoff"),
        0.12,
        "crossover",
    );
    // both CSVs carry both frequency units
    let mse = std::fs::read_to_string(out.join("mse.csv")).unwrap();
    assert!(mse.starts_with("u_cutoff,u_aliasing,mse_array,mse_single,excess_noise_factor,"));
    let stf = std::fs::read_to_string(out.join("stf.csv")).unwrap();
    assert!(stf.starts_with("u_cutoff,u_aliasing,stf_array,stf_single"));
}

#[test]
fn multiaperture_bad_design_names_key_and_line() {
    let dir = tmp();
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, "[multiaperture]\napertures_per_axis = 0\nmagnification = 1.5\npixel_pitch_lambda_fnum = 4\n").unwrap();
    let out = dir.path().join("o");
    let r = aperture_in(
        dir.path(),
        &["multiaperture", "analyze", s(&p), "--out", s(&out)],
    );
    r.expect_code(2);
    assert!(
        r.stderr.contains("multiaperture.apertures_per_axis") && r.stderr.contains("line 2"),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr.contains("multiaperture.magnification") && r.stderr.contains("line 3"),
        "{}",
        r.stderr
    );
    assert!(!out.exists());
}
