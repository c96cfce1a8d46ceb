//! The harness shared by the CLI test binaries (each says `mod common;`):
//! run the real `aperture` executable, in a folder of the test's choosing,
//! and collect its exit code and streams; find files of the repository; make
//! temporary folders; read the JSON a command wrote.
#![allow(dead_code)] // every binary uses a different part

use serde_json::Value;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// What one run of the binary produced.
pub struct Run {
    /// Exit code (`None` when killed by a signal).
    pub code: Option<i32>,
    /// Standard output, lossily decoded.
    pub stdout: String,
    /// Standard error, lossily decoded.
    pub stderr: String,
}

impl From<Output> for Run {
    fn from(out: Output) -> Self {
        Run {
            code: out.status.code(),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        }
    }
}

impl Run {
    /// Panics with both streams unless the exit code is `expected`.
    pub fn expect_code(&self, expected: i32) -> &Self {
        assert_eq!(
            self.code,
            Some(expected),
            "expected exit code {expected}\n--- stdout\n{}\n--- stderr\n{}",
            self.stdout,
            self.stderr
        );
        self
    }

    /// Panics unless stderr contains every fragment.
    pub fn stderr_has(&self, fragments: &[&str]) -> &Self {
        for f in fragments {
            assert!(
                self.stderr.contains(f),
                "stderr lacks {f:?}\n--- stderr\n{}",
                self.stderr
            );
        }
        self
    }

    /// `(code, stdout, stderr)`.
    pub fn into_parts(self) -> (Option<i32>, String, String) {
        (self.code, self.stdout, self.stderr)
    }
}

/// Runs `aperture` with `args`, from inside `cwd` (the test's own working
/// folder when `None`), and returns the raw output.
pub fn output<S: AsRef<OsStr>>(cwd: Option<&Path>, args: &[S]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_aperture"));
    cmd.args(args);
    if let Some(dir) = cwd {
        cmd.current_dir(dir);
    }
    cmd.output().expect("cannot start the aperture binary")
}

/// Runs `aperture` with `args`, from inside `cwd`.
pub fn aperture_in<S: AsRef<OsStr>>(cwd: &Path, args: &[S]) -> Run {
    output(Some(cwd), args).into()
}

/// [`aperture_in`] as the tuple `(code, stdout, stderr)`.
pub fn aperture_parts(cwd: &Path, args: &[&str]) -> (Option<i32>, String, String) {
    aperture_in(cwd, args).into_parts()
}

/// A path in the repository, from its root.
pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// [`repo`] as a string, for argument lists.
pub fn repo_str(rel: &str) -> String {
    repo(rel).to_string_lossy().into_owned()
}

/// A file of the repository's `examples/` folder.
pub fn example(name: &str) -> PathBuf {
    repo("examples").join(name)
}

/// A fresh temporary folder, removed when dropped.
pub fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().expect("cannot create a temp dir")
}

/// A path as `&str` (temporary paths are UTF-8 on the test machines).
pub fn s(p: &Path) -> &str {
    p.to_str().expect("non-UTF-8 temp path")
}

/// The JSON file at `path`; panics naming the file when it is missing or
/// not JSON.
pub fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{} is not JSON: {e}", path.display()))
}

/// The LAC9 singlet of the examples with its image plane 32.7383463 mm
/// towards the lens (last thickness 60 mm instead of 92.7383463 mm), written
/// into `dir`: ~205 waves RMS of defocus, beyond any PSF the OPD sampling
/// resolves.
pub fn singlet_far_from_focus(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(example("singlet_lac9.toml")).expect("example singlet");
    assert!(
        text.contains("thickness_mm = 92.7383463"),
        "the example changed"
    );
    let far = dir.join("far.toml");
    std::fs::write(
        &far,
        text.replace("thickness_mm = 92.7383463", "thickness_mm = 60"),
    )
    .expect("write far.toml");
    far
}
