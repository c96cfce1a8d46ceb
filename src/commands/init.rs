//! `aperture init`: writes the commented example design file of
//! [`aperture_io::design::template`] to start from.

use crate::cli::InitArgs;
use anyhow::{bail, Result};

pub fn run(a: &InitArgs) -> Result<()> {
    let text = aperture_io::design::template::template(&a.name)?;
    let path = std::path::PathBuf::from(format!("{}.toml", a.name));
    if path.exists() && !a.force {
        bail!("{} exists; pass --force to overwrite it", path.display());
    }
    crate::output::write_text(&path, &text)?;
    crate::say!(
        "wrote {} (check it with: aperture validate {})",
        path.display(),
        path.display()
    );
    Ok(())
}
