//! `aperture multiaperture simulate` (a TOMBO capture of a scene, ready for
//! `superres`) and `aperture superres` (one high-resolution image from
//! several registered low-resolution frames). Models and conventions:
//! [`aperture::superres`] (shifts in low-resolution pixels, +x = columns,
//! a positive shift moves content towards +x; frame 0 is the reference).

pub use super::simulate_options::simulate_cmd;
use crate::cli::SuperresArgs;
use crate::output::{ensure_dir, write_json};
use anyhow::{bail, Result};
use aperture_io::images::{read_image, ColorMode};
use aperture_io::superres::{
    frame_paths, read_flat_field, read_frames, read_shifts, read_truth, recorded_summary,
    write_reconstruction,
};
use aperture_workflows::superres::{
    Channels, ForwardModel, ForwardModelSource, RecordedModel, RunSummary, Shifts, SuperresSpec,
};
use std::path::PathBuf;

/// The library spec of the flags; returns it with where the forward model came from.
fn spec_of(a: &SuperresArgs, paths: &[PathBuf]) -> Result<(SuperresSpec, ForwardModelSource)> {
    let mode = a.color.mode();
    // single-channel frames (the luminance in per-channel mode) for sizes and registration
    let read_mode = match mode {
        ColorMode::PerChannel => ColorMode::Luminance,
        m => m,
    };
    let frames = read_frames(paths, read_mode)?;
    let (k, dim) = (frames.len(), frames.first().map_or((0, 0), |f| f.dim()));
    let recorded = recorded_summary(&a.frames)?
        .and_then(|(p, text)| RecordedModel::from_summary_json(&text).map(|m| (p, m)));
    let (forward, scale, source) = ForwardModel::resolve(
        a.cutoff,
        a.fill_factor,
        a.scale,
        recorded.as_ref().map(|r| r.1),
    );
    if let Some((p, _)) = &recorded {
        eprintln!(
            "forward model: cutoff {}, fill factor {}, scale {scale} ({:?}; from {} unless a flag is given: --cutoff, --fill-factor, --scale)",
            forward
                .cutoff_cyc_per_lowres_px
                .map_or("none".to_string(), |c| format!("{c} cycles per low-resolution pixel")),
            forward.fill_factor,
            source,
            p.display()
        );
    }
    let flat_field = match &a.flat_field {
        Some(spec) => Some(read_flat_field(spec, k, dim)?),
        None => None,
    };
    let shifts = match &a.shifts {
        Some(p) => Shifts::Known(read_shifts(p, k)?),
        None => Shifts::Register(a.register),
    };
    let channels = if mode == ColorMode::PerChannel {
        let per: Result<Vec<_>, _> = paths
            .iter()
            .map(|p| read_image(p, mode).map(|img| img.channels))
            .collect();
        Some(Channels {
            frames: per?,
            luminance_weights: aperture_io::images::REC709_WEIGHTS,
        })
    } else {
        None
    };
    let truth = a
        .truth
        .as_ref()
        .map(|t| read_truth(t, read_mode, dim, scale))
        .transpose()?;
    let (method, lambda_rule) = (a.method, a.lambda_rule);
    let spec = SuperresSpec {
        frames,
        channels,
        scale,
        method,
        shifts,
        forward,
        sigma: a.sigma,
        lambda: a.lambda,
        lambda_rule,
        iterations: a.iterations,
        flat_field,
        truth,
    };
    Ok((spec, source))
}

/// `aperture superres`.
pub fn superres_cmd(a: &SuperresArgs) -> Result<()> {
    let paths = frame_paths(&a.frames)?;
    if paths.len() < 2 {
        bail!("superres needs at least two frames (got {})", paths.len());
    }
    let (spec, forward_model_source) = spec_of(a, &paths)?;
    let res = aperture_workflows::superres::run(&spec)?;
    if let Some(reg) = &res.registration {
        for &i in &reg.unreliable_frames {
            let g = &reg.frames[i];
            eprintln!(
                "warning: frame {} ({}): registration unreliable ({:?}); its shift ({:+.3}, {:+.3}) px may be wrong",
                i,
                paths[i].display(),
                g.issue,
                g.dx_px,
                g.dy_px
            );
        }
    }
    ensure_dir(&a.out)?;
    write_reconstruction(&a.out, &res.image, res.channels.as_deref())?;
    let summary = serde_json::to_value(RunSummary::new(
        &paths,
        &res,
        a.sigma.is_some(),
        a.shifts.is_some(),
        a.color,
        a.flat_field.as_deref(),
        forward_model_source,
    ))?;
    write_json(&a.out.join("summary.json"), &summary)?;
    if a.json {
        crate::say!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    crate::say!(
        "{} from {} frames of {}×{}: {}×{} ({} iterations, λ = {:.3e}, {:.2} s)",
        res.method,
        paths.len(),
        res.lowres[0],
        res.lowres[1],
        res.output[0],
        res.output[1],
        res.iterations,
        res.lambda,
        res.seconds
    );
    if let (Some(s), Some(t)) = (&res.scores, &a.truth) {
        crate::say!(
            "PSNR {:.2} dB, SSIM {:.4} against {}; aligned bicubic {:.2} dB",
            s.psnr_db,
            s.ssim,
            t.display(),
            s.bicubic_psnr_db
        );
    }
    crate::say!("wrote {}", a.out.join("superres.png").display());
    Ok(())
}
