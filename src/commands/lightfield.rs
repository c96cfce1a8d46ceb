//! `aperture lightfield refocus | depth | reconstruct`: reads the design and
//! the frames through aperture-io, runs [`aperture_workflows::lightfield`],
//! then writes every output atomically. Everything is read and computed
//! before the output folder is touched, so bad input writes nothing.

use crate::output::{ensure_dir, write_json};
use anyhow::{Context, Result};
use aperture_io::arrays::write_npy2;
use aperture_io::images::{preview_range, write_npy_f64, write_png, IntDepth};
use aperture_io::lightfield::{frame_paths, read_frames, write_depth_png, write_stack};
use aperture_workflows::lightfield::{
    depth, depth_search, lenslet_array, reconstruct, refocus, DepthRange, DepthSpec, LensletArray,
    LightfieldMethod, ReconstructSpec, RefocusSpec,
};
use clap::{Args, Subcommand};
use ndarray::Array2;
use std::path::{Path, PathBuf};

/// `aperture lightfield`.
#[derive(Debug, Subcommand)]
pub enum LightfieldCommand {
    /// Refocus the frames of a camera array after capture (shift-and-add):
    /// writes stack.npy (planes × rows × columns), refocus_NN.png,
    /// all_in_focus.png, depth_from_focus_m.npy and summary.json.
    ///
    /// Example: aperture lightfield refocus capture/ --design examples/tombo.toml --depths-m 2:5:16 --out lf
    Refocus(RefocusArgs),
    /// Depth by matching the frames: writes depth_m.npy (frame 0's grid,
    /// inf where unknown), confidence.npy, depth.png (with a colour bar,
    /// near at the top) and summary.json.
    ///
    /// Example: aperture lightfield depth capture/ --design examples/tombo.toml --out lf
    Depth(DepthArgs),
    /// Reconstruct a volume of depth planes from the frames: writes
    /// volume.npy (planes × rows × columns) and summary.json.
    ///
    /// Example: aperture lightfield reconstruct capture/ --design examples/tombo.toml --depths-m 2:5:8 --method cgls
    Reconstruct(LfReconstructArgs),
}

/// The inputs every light-field command reads.
#[derive(Debug, Args)]
pub struct LightfieldInputs {
    /// The frames in lens order (frame k = lenslet row·n + column), or one
    /// folder holding frame*.png/.tif/.tiff/.npy (as `multiaperture simulate` writes).
    #[arg(required = true)]
    pub frames: Vec<PathBuf>,
    /// The multiaperture design with its [camera] (lens pitch, focal length, pixel pitch).
    #[arg(long)]
    pub design: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "lightfield-out")]
    pub out: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `aperture lightfield refocus`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct RefocusArgs {
    #[command(flatten)]
    pub inputs: LightfieldInputs,
    /// Ranges A:B:COUNT in metres, both ends included, even in 1/z.
    #[arg(long, allow_hyphen_values = true)]
    pub depths_m: String,
    /// Window radius of the focus measure of the all-in-focus image (px).
    #[arg(long, default_value_t = 3)]
    pub focus_window_px: usize,
}

/// `aperture lightfield depth`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct DepthArgs {
    #[command(flatten)]
    pub inputs: LightfieldInputs,
    /// Nearest range searched (m; default camera.near_object_m, else 1).
    #[arg(long, allow_hyphen_values = true)]
    pub near_m: Option<f64>,
    /// Farthest range searched (m; default inf).
    #[arg(long, allow_hyphen_values = true)]
    pub far_m: Option<f64>,
    /// Radius of the cost-aggregation window (px; 2 = 5×5).
    #[arg(long, default_value_t = 2)]
    pub window_px: usize,
    /// Pixels of lower confidence are written as inf (unknown).
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    pub min_confidence: f64,
}

/// `aperture lightfield reconstruct`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct LfReconstructArgs {
    #[command(flatten)]
    pub inputs: LightfieldInputs,
    /// The planes A:B:COUNT in metres, both ends included, even in 1/z.
    #[arg(long, allow_hyphen_values = true)]
    pub depths_m: String,
    /// Reconstruction method.
    #[arg(long, value_enum, default_value = "cgls")]
    pub method: LightfieldMethod,
    /// Iterations (default: SART 5, SIRT 50, CGLS 20; backproject ignores it).
    #[arg(long)]
    pub iterations: Option<usize>,
    /// Clip the estimate at zero (SART, SIRT).
    #[arg(long)]
    pub non_negative: bool,
}

/// Runs `aperture lightfield …`.
pub fn run(cmd: &LightfieldCommand) -> Result<()> {
    match cmd {
        LightfieldCommand::Refocus(a) => refocus_cmd(a),
        LightfieldCommand::Depth(a) => depth_cmd(a),
        LightfieldCommand::Reconstruct(a) => reconstruct_cmd(a),
    }
}

/// The design and its array.
fn load_design(
    i: &LightfieldInputs,
) -> Result<(
    aperture_io::multiaperture::MultiapertureDesign,
    LensletArray,
)> {
    let design = aperture_io::multiaperture::load(&i.design)?;
    let array = lenslet_array(&design, &i.design.display().to_string())?;
    Ok((design, array))
}

/// The design's array and the frames.
fn load(i: &LightfieldInputs) -> Result<(LensletArray, Vec<Array2<f64>>)> {
    let (_, array) = load_design(i)?;
    Ok((array, read_frames(&frame_paths(&i.frames)?)?))
}

fn finish(out: &Path, json: bool, summary: &serde_json::Value, line: String) -> Result<()> {
    write_json(&out.join("summary.json"), summary)?;
    if json {
        crate::say!("{}", serde_json::to_string_pretty(summary)?);
    } else {
        crate::say!("{line}; wrote {}", out.join("summary.json").display());
    }
    Ok(())
}

fn refocus_cmd(a: &RefocusArgs) -> Result<()> {
    let depths = DepthRange::parse("--depths-m", &a.depths_m)?;
    let (array, frames) = load(&a.inputs)?;
    let res = refocus(&RefocusSpec {
        array,
        frames,
        depths,
        focus_window_px: a.focus_window_px,
    })?;
    let out = &a.inputs.out;
    ensure_dir(out)?;
    write_stack(&out.join("stack.npy"), &res.stack)?;
    let (lo, hi) = preview_range(&res.stack);
    for (k, p) in res.stack.iter().enumerate() {
        write_png(
            &out.join(format!("refocus_{k:02}.png")),
            p,
            IntDepth::Sixteen,
            lo,
            hi,
        )
        .with_context(|| format!("refocus plane {k}"))?;
    }
    write_png(
        &out.join("all_in_focus.png"),
        &res.all_in_focus,
        IntDepth::Sixteen,
        lo,
        hi,
    )?;
    write_npy2(&out.join("depth_from_focus_m.npy"), &res.depth_from_focus_m)?;
    let summary = serde_json::to_value(&res)?;
    let line = format!(
        "focal stack of {} planes {}×{} in {:.3} s",
        res.depths_m.len(),
        res.shape[0],
        res.shape[1],
        res.seconds
    );
    finish(out, a.inputs.json, &summary, line)
}

fn depth_cmd(a: &DepthArgs) -> Result<()> {
    let (design, array) = load_design(&a.inputs)?;
    let search = depth_search(&design, a.near_m, a.far_m, a.window_px, a.min_confidence)?;
    let frames = read_frames(&frame_paths(&a.inputs.frames)?)?;
    let res = depth(&DepthSpec {
        array,
        frames,
        search,
    })?;
    let out = &a.inputs.out;
    ensure_dir(out)?;
    // inf marks the unknown pixels: written as is
    write_npy2(&out.join("depth_m.npy"), &res.depth_m)?;
    write_npy_f64(&out.join("confidence.npy"), &res.confidence)?;
    write_depth_png(&out.join("depth.png"), &res.depth_m, res.near_m, res.far_m)?;
    let summary = serde_json::to_value(&res)?;
    let line = format!(
        "depth {}×{}: median {:.3} m, {:.1} % unknown, {} candidates in {:.3} s",
        res.shape[0],
        res.shape[1],
        res.median_depth_m,
        100.0 * res.unknown_fraction,
        res.candidates,
        res.seconds
    );
    finish(out, a.inputs.json, &summary, line)
}

fn reconstruct_cmd(a: &LfReconstructArgs) -> Result<()> {
    let depths = DepthRange::parse("--depths-m", &a.depths_m)?;
    let (array, frames) = load(&a.inputs)?;
    let spec = ReconstructSpec {
        array,
        frames,
        depths,
        method: a.method,
        iterations: a.iterations,
        non_negative: a.non_negative,
    };
    let res = reconstruct(&spec)?;
    let out = &a.inputs.out;
    ensure_dir(out)?;
    write_stack(&out.join("volume.npy"), &res.volume)?;
    let summary = serde_json::to_value(&res)?;
    let line = format!(
        "volume {}×{}×{} ({} iterations) in {:.3} s, relative residual {:.4}",
        res.shape[0],
        res.shape[1],
        res.shape[2],
        res.iterations,
        res.seconds,
        res.relative_residual
    );
    finish(out, a.inputs.json, &summary, line)
}
