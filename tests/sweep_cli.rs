//! `aperture sweep`: the acceptance sweep (4 f-numbers × 3 wavelengths of
//! the PSF) run whole and as three shard processes, one of them killed with
//! SIGKILL mid-run and restarted, merged to the same table; bad input exits
//! 2 naming the cause and loses nothing.

mod common;

use common::{aperture_in, example, repo, s, tmp};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The table without its last column (`seconds`, which differs per run).
fn without_seconds(csv: &str) -> Vec<String> {
    csv.lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a).to_string())
        .collect()
}

fn merged(dir: &Path) -> String {
    let out = dir.join("results.csv");
    aperture_in(dir, &["sweep", "merge", s(dir), "--out", s(&out)]).expect_code(0);
    std::fs::read_to_string(out).unwrap()
}

#[test]
fn three_shards_one_killed_and_resumed_merge_to_the_whole_run() {
    let spec = example("sweep_psf.toml");
    let t = tmp();
    let whole = t.path().join("whole");
    let r = aperture_in(
        t.path(),
        &["sweep", "run", s(&spec), "--out", s(&whole), "--json"],
    );
    r.expect_code(0);
    let want = merged(&whole);
    assert_eq!(want.lines().count(), 13, "12 points and a header:\n{want}");
    let header = want.lines().next().unwrap();
    assert!(
        header.starts_with("index,optics.f_number,optics.wavelength_nm,seed,"),
        "{header}"
    );
    // the numbers are the PSF command's: Strehl 1 for the clear lens, and
    // the Airy first zero 1.21967 λN (µm) at every point
    let cols: Vec<&str> = header.split(',').collect();
    let col = |name: &str| {
        cols.iter()
            .position(|c| *c == name)
            .unwrap_or_else(|| panic!("no column {name}: {header}"))
    };
    for line in want.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        let n: f64 = v[1].parse().unwrap();
        let lam_um: f64 = v[2].parse::<f64>().unwrap() * 1e-3;
        let zero: f64 = v[col("airy_first_zero_um")].parse().unwrap();
        assert!((zero - 1.219_67 * lam_um * n).abs() < 1e-3 * zero, "{line}");
        assert!(
            (v[col("strehl")].parse::<f64>().unwrap() - 1.0).abs() < 1e-9,
            "{line}"
        );
    }

    let sharded = t.path().join("sharded");
    for i in [0, 2] {
        aperture_in(
            t.path(),
            &[
                "sweep",
                "run",
                s(&spec),
                "--out",
                s(&sharded),
                "--shard",
                &format!("{i}/3"),
            ],
        )
        .expect_code(0);
    }
    // shard 1 on one thread, killed as soon as its first record is written
    let records = sharded.join("records").join("shard-1-of-3.jsonl");
    let mut child = Command::new(env!("CARGO_BIN_EXE_aperture"))
        .args([
            "--quiet",
            "sweep",
            "run",
            s(&spec),
            "--out",
            s(&sharded),
            "--shard",
            "1/3",
            "--workers",
            "1",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        let lines = std::fs::read_to_string(&records).map_or(0, |t| t.matches('\n').count());
        if lines >= 1 || start.elapsed() > Duration::from_secs(120) {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let kept = std::fs::read_to_string(&records)
        .unwrap()
        .matches('\n')
        .count();
    assert!(
        (1..4).contains(&kept),
        "the kill must land mid-shard (shard 1 has 4 points): {kept} records"
    );

    let out = sharded.join("results.csv");
    let r = aperture_in(t.path(), &["sweep", "merge", s(&sharded), "--out", s(&out)]);
    r.expect_code(2);
    assert!(
        r.stderr
            .contains(&format!("{} of 12 points have no record", 4 - kept)),
        "{}",
        r.stderr
    );
    assert!(!out.exists(), "an incomplete sweep writes no table");
    let st = aperture_in(t.path(), &["sweep", "status", s(&sharded), "--shards", "3"]);
    st.expect_code(0);
    assert!(
        st.stdout.contains(&format!("1,{kept},{},0", 4 - kept)),
        "{}",
        st.stdout
    );

    let r = aperture_in(
        t.path(),
        &[
            "sweep",
            "run",
            s(&spec),
            "--out",
            s(&sharded),
            "--shard",
            "1/3",
            "--json",
        ],
    );
    r.expect_code(0);
    let summary: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(summary["already_done"], kept);
    assert_eq!(summary["ran"], 4 - kept);
    assert_eq!(without_seconds(&merged(&sharded)), without_seconds(&want));
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_sweeps_exit_2_naming_the_cause_and_write_nothing() {
    let t = tmp();
    let base = repo("examples/clear_f2.toml");
    let head = format!("base = {:?}\ncommand = \"psf\"\n", s(&base));
    let cases = [
        (
            "unknown.toml",
            format!("{head}[[axis]]\nkey = \"optics.f_numbr\"\nvalues = [2.0]\n"),
            "did you mean",
        ),
        (
            "range.toml",
            format!("{head}[[axis]]\nkey = \"optics.f_number\"\nvalues = [2.0, 0.01, 4.0]\n"),
            "point 1 (optics.f_number = 0.01)",
        ),
        (
            "empty.toml",
            format!("{head}[[axis]]\nkey = \"optics.f_number\"\nvalues = []\n"),
            "axis[0].values",
        ),
    ];
    for (name, text, needle) in &cases {
        let spec = write(t.path(), name, text);
        let out = t.path().join(format!("{name}.out"));
        let r = aperture_in(t.path(), &["sweep", "run", s(&spec), "--out", s(&out)]);
        r.expect_code(2);
        assert!(r.stderr.contains(needle), "{name}: {}", r.stderr);
        assert!(!out.exists(), "{name}: nothing may be written");
    }
    let spec = example("sweep_psf.toml");
    let out = t.path().join("shard");
    let r = aperture_in(
        t.path(),
        &["sweep", "run", s(&spec), "--out", s(&out), "--shard", "3/3"],
    );
    r.expect_code(2);
    assert!(
        r.stderr.contains("--shard = 3/3") && r.stderr.contains("0 to 2"),
        "{}",
        r.stderr
    );
    assert!(!out.exists());

    // a folder of one sweep refuses another sweep's shard and keeps its records
    let a = t.path().join("a");
    aperture_in(
        t.path(),
        &["sweep", "run", s(&spec), "--out", s(&a), "--shard", "0/4"],
    )
    .expect_code(0);
    let before = std::fs::read_to_string(a.join("records/shard-0-of-4.jsonl")).unwrap();
    let other = write(
        t.path(),
        "other.toml",
        &format!("{head}[[axis]]\nkey = \"optics.f_number\"\nvalues = [2.0, 4.0]\n"),
    );
    let r = aperture_in(
        t.path(),
        &["sweep", "run", s(&other), "--out", s(&a), "--shard", "1/4"],
    );
    r.expect_code(2);
    assert!(
        r.stderr.contains("belongs to another sweep"),
        "{}",
        r.stderr
    );
    assert_eq!(
        std::fs::read_to_string(a.join("records/shard-0-of-4.jsonl")).unwrap(),
        before
    );
    // records of another sweep copied into the folder are refused by merge
    let b = t.path().join("b");
    aperture_in(t.path(), &["sweep", "run", s(&other), "--out", s(&b)]).expect_code(0);
    std::fs::copy(
        b.join("records/shard-0-of-1.jsonl"),
        a.join("records/shard-0-of-1.jsonl"),
    )
    .unwrap();
    let r = aperture_in(
        t.path(),
        &["sweep", "merge", s(&a), "--out", s(&a.join("results.csv"))],
    );
    r.expect_code(2);
    assert!(
        r.stderr.contains("belongs to another sweep"),
        "{}",
        r.stderr
    );
    assert!(!a.join("results.csv").exists());
}

#[test]
fn submit_writes_the_array_and_merge_scripts_and_names_a_missing_sbatch() {
    let t = tmp();
    let spec = example("sweep_psf.toml");
    let out = t.path().join("slurm");
    let r = aperture_in(
        t.path(),
        &[
            "sweep",
            "submit",
            s(&spec),
            "--slurm",
            "--shards",
            "2",
            "--out",
            s(&out),
            "--dry-run",
        ],
    );
    r.expect_code(0);
    let array = std::fs::read_to_string(out.join("sweep.sbatch")).unwrap();
    assert!(
        array.contains("#SBATCH --array=0-1")
            && array.contains("--shard \"${SLURM_ARRAY_TASK_ID}/2\""),
        "{array}"
    );
    let merge = std::fs::read_to_string(out.join("merge.sbatch")).unwrap();
    assert!(
        merge.contains("sweep merge") && merge.contains("results.csv"),
        "{merge}"
    );
    let empty = t.path().join("no-bin");
    std::fs::create_dir(&empty).unwrap();
    let out2 = Command::new(env!("CARGO_BIN_EXE_aperture"))
        .args([
            "sweep",
            "submit",
            s(&spec),
            "--slurm",
            "--shards",
            "2",
            "--out",
            s(&t.path().join("s2")),
        ])
        .env("PATH", &empty)
        .output()
        .unwrap();
    assert_eq!(out2.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out2.stderr);
    assert!(
        err.contains("sbatch is not on PATH") && err.contains("--dry-run"),
        "{err}"
    );
}

/// Strehl ratio of the cubic mask `2πα(x³ + y³)` on a square aperture: the
/// pupil is separable and the sine part odd, so S = (∫₀¹ cos(2παx³) dx)⁴
/// (midpoint rule, 2·10⁵ panels).
fn cubic_strehl(alpha_waves: f64) -> f64 {
    let n = 200_000;
    let h = 1.0 / n as f64;
    let i: f64 = (0..n)
        .map(|k| (std::f64::consts::TAU * alpha_waves * ((k as f64 + 0.5) * h).powi(3)).cos())
        .sum::<f64>()
        * h;
    i.powi(4)
}

#[test]
fn an_indexed_key_sweeps_a_phase_term_of_the_base_design() {
    let t = tmp();
    let spec = write(
        t.path(),
        "cubic.toml",
        &format!(
            "base = \"{}\"\ncommand = \"psf\"\n\n[[axis]]\nkey = \"pupil.phase[0].alpha_waves\"\nvalues = [0.0, 5.0, 10.0]\n",
            example("cubic_f2.toml").display()
        ),
    );
    let out = t.path().join("out");
    aperture_in(t.path(), &["sweep", "run", s(&spec), "--out", s(&out)]).expect_code(0);
    let table = merged(&out);
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[1], "pupil.phase[0].alpha_waves");
    let col = header.iter().position(|h| *h == "strehl").unwrap();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let alpha: f64 = f[1].parse().unwrap();
        let strehl: f64 = f[col].parse().unwrap();
        let want = cubic_strehl(alpha);
        assert!(
            ((strehl - want) / want).abs() < 1e-5,
            "α = {alpha}: {strehl} vs {want}"
        );
    }
    // an index beyond the base's phase terms names the count
    let bad = write(
        t.path(),
        "bad.toml",
        &format!(
            "base = \"{}\"\ncommand = \"psf\"\n\n[[axis]]\nkey = \"pupil.phase[3].alpha_waves\"\nvalues = [1.0]\n",
            example("cubic_f2.toml").display()
        ),
    );
    let r = aperture_in(t.path(), &["sweep", "points", s(&bad)]);
    r.expect_code(2);
    assert!(r.stderr.contains("has 1 element(s)"), "{}", r.stderr);
}
