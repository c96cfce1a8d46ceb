//! `aperture dof`: thin-lens depth of field ([`aperture_workflows::dof`]);
//! this file prints it.

use crate::cli::DofArgs;
use anyhow::Result;
use aperture_workflows::dof::{dof, DofSpec};

pub fn run(a: &DofArgs) -> Result<()> {
    let r = dof(&DofSpec {
        focal_length_mm: a.focal_length_mm,
        f_number: a.f_number,
        coc_um: a.coc_um,
        focus_m: a.focus_m,
    })?;
    if a.json {
        crate::say!("{}", serde_json::to_value(r)?);
        return Ok(());
    }
    crate::say!(
        "hyperfocal distance  {:.4} m  (exact F²/(N·C) + F)",
        r.hyperfocal_m
    );
    crate::say!("focus distance       {:.4} m", r.focus_m);
    crate::say!("near limit           {:.4} m", r.near_m);
    match r.far_m {
        Some(x) => crate::say!("far limit            {x:.4} m"),
        None => crate::say!("far limit            infinity"),
    }
    crate::say!(
        "depth of focus       ±{:.2} µm at the detector",
        r.depth_of_focus_um * 0.5
    );
    Ok(())
}
