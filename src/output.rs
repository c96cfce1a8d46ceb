//! Writing a command's outputs: all computed first, then each file written
//! atomically into the output folder.

use anyhow::{Context, Result};
use std::path::Path;

/// Creates the output folder.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output folder {}", dir.display()))
}

/// Writes a text file atomically.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    aperture_io::atomic::write_bytes(path, text.as_bytes())?;
    Ok(())
}

/// Writes pretty JSON atomically.
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    write_text(path, &(serde_json::to_string_pretty(value)? + "\n"))
}

/// Rounding of JSON summaries, in one place: the workflows' own.
pub use aperture_workflows::table::sig;

/// Writes a line to stdout; when the reader has gone away (a closed pipe, as
/// in `aperture report | head`) the program ends quietly instead of panicking.
pub fn say_line(line: std::fmt::Arguments<'_>) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = writeln!(out, "{line}") {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write to stdout: {e}");
        std::process::exit(2);
    }
}

/// `println!` that survives a closed pipe (see [`say_line`]).
#[macro_export]
macro_rules! say {
    () => { $crate::output::say_line(format_args!("")) };
    ($($arg:tt)*) => { $crate::output::say_line(format_args!($($arg)*)) };
}
