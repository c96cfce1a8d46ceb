//! Atomic writes: the bytes go to a temporary file in the destination folder,
//! which is then renamed over the target, so a reader never sees a
//! half-written file and an interrupted run leaves the old file intact.

use crate::error::IoError;
use std::io::Write;
use std::path::Path;

/// Writes whatever `fill` produces to `path` atomically.
///
/// # Errors
/// [`IoError::Write`] when the folder is not writable or `fill` fails.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<&mut std::fs::File>) -> Result<(), String>,
) -> Result<(), IoError> {
    let err = |reason: String| IoError::Write {
        path: path.display().to_string(),
        reason,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(&dir).map_err(|e| err(e.to_string()))?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        fill(&mut w).map_err(err)?;
        w.flush().map_err(|e| err(e.to_string()))?;
    }
    tmp.as_file().sync_all().map_err(|e| err(e.to_string()))?;
    // the temporary file is created private (0600); results are ordinary
    // files that others on the machine (or a web server) may read
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .map_err(|e| err(e.to_string()))?;
    }
    tmp.persist(path).map_err(|e| err(e.error.to_string()))?;
    Ok(())
}

/// Writes `bytes` to `path` atomically.
///
/// # Errors
/// As [`write_with`].
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    write_with(path, |w| w.write_all(bytes).map_err(|e| e.to_string()))
}

/// Removes the files `names` of `dir` that exist: outputs of an earlier
/// run that this run does not write, so that they cannot pass for its own.
///
/// # Errors
/// [`IoError::Remove`] naming the first file that exists but cannot be removed.
pub fn remove_stale(dir: &Path, names: &[&str]) -> Result<(), IoError> {
    for name in names {
        let p = dir.join(name);
        if p.exists() {
            std::fs::remove_file(&p).map_err(|e| IoError::Remove {
                path: p.display().to_string(),
                reason: e.to_string(),
            })?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_fill_leaves_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_bytes(&p, b"old").unwrap();
        let r = write_with(&p, |_| Err("boom".into()));
        assert!(r.is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn written_files_are_readable_by_others() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("b.txt");
        write_bytes(&p, b"x").unwrap();
        let mode = std::fs::metadata(&p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o644);
    }
}
