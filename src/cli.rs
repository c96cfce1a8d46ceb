//! Command-line arguments (clap).

use aperture_workflows::superres::{LambdaRule, Method, Register};
use aperture_workflows::tombo::FrameFormat;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// Wave-optics and computational-imaging design toolkit.
#[derive(Debug, Parser)]
#[command(name = "aperture", version, about, long_about = None)]
pub struct Cli {
    /// Refuse any computation whose memory estimate exceeds this many GB.
    #[arg(long, global = true, default_value_t = 8.0)]
    pub max_memory_gb: f64,
    /// No progress bars (they are also hidden when stderr is not a terminal).
    #[arg(long, global = true)]
    pub quiet: bool,
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// Commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Thin-lens depth of field: hyperfocal distance, near and far limits.
    ///
    /// Example: aperture dof --focal-length-mm 50 --f-number 2.8 --coc-um 30 --focus-m 3
    Dof(DofArgs),
    /// PSF, MTF and Strehl of a design file.
    ///
    /// Example: aperture psf examples/clear_f2.toml --out psf-out
    Psf(PsfArgs),
    /// PSF stack, Strehl and MTF over a range of defocus.
    ///
    /// Example: aperture through-focus examples/clear_f2.toml --w20 -2:2:41
    ThroughFocus(ThroughFocusArgs),
    /// The architect's report: through-focus summary of one or more designs
    /// (the embedded default when none is given).
    ///
    /// Example: aperture report --out report
    Report(ReportArgs),
    /// Digital extended depth of field: restored PSNR/SSIM over an object
    /// range for a clear lens, the lens stopped down, a log asphere and a
    /// cubic mask (parameters searched), each with one mid-range Wiener
    /// filter, and a noise-regime map. The range may reach infinity
    /// (`far_m = inf`); a `[detector]` in the design gives box pixels of its
    /// pitch (the optics integrated over each pixel and aliased as on the
    /// sensor), else point samples of λN/Q.
    ///
    /// Example: aperture edof examples/edof.toml --out edof-out
    /// (examples/edof_sensor.toml: the same with 2 µm pixels)
    Edof(EdofArgs),
    /// Multiaperture (TOMBO-style) imaging: analysis of a lenslet array.
    #[command(subcommand)]
    Multiaperture(MultiapertureCommand),
    /// Write a commented example design file to start from.
    ///
    /// Example: aperture init my_lens   (writes my_lens.toml)
    Init(InitArgs),
    /// Print shell completions.
    ///
    /// Example: aperture completions bash > /etc/bash_completion.d/aperture
    Completions(CompletionsArgs),
    /// Digital superresolution: one high-resolution image from several
    /// low-resolution frames (a camera array or a video), registered or with
    /// known shifts.
    ///
    /// Example: aperture superres sim/ --scale 4 --shifts sim/shifts.csv --cutoff 1.5 --truth sim/truth.png
    Superres(SuperresArgs),
    /// Check a design file and list every problem found.
    ///
    /// Example: aperture validate examples/cubic_f2.toml
    Validate(ValidateArgs),
    /// Design sweeps: axes over a base design, run locally (threads, shard
    /// processes) or as a Slurm job array, resumable, merged to one table.
    #[command(subcommand)]
    Sweep(crate::cli_sweep::SweepCommand),
    /// Parallel-beam projection tomography (scikit-image's conventions):
    /// the Radon transform of an image and reconstructions from a sinogram.
    #[command(subcommand)]
    Tomography(crate::commands::tomography::TomographyCommand),
    /// Coded aperture snapshot spectral imaging: simulate, reconstruct, compare.
    #[command(subcommand)]
    Cassi(crate::commands::cassi::CassiCommand),
    /// Trace a lens prescription: first order, Seidel sums, real-ray spots
    /// and fans, the exit-pupil wavefront and its PSF/MTF.
    ///
    /// Example: aperture lens examples/cooke_triplet.toml --out lens-out
    Lens(LensArgs),
    /// Brady's lens-scale law: best-focus spot and Strehl of a lens scaled
    /// by s at f-number N, the crossover N* against the Airy radius and its
    /// exponent against Lohmann's 1/3.
    ///
    /// Example: aperture lens-scale examples/singlet_lac9.toml --scales 1,4,16,64 --f-numbers 4,6,8,12,16,24
    LensScale(LensScaleArgs),
    /// Brady's chapter 10 figures redrawn from the library, each with the
    /// claim it illustrates checked: SVG (PNG for the x–z maps), CSV/.npy
    /// data, figures.json and index.html.
    ///
    /// Example: aperture figures --only 10.2,10.4 --out figures
    Figures(FiguresArgs),
    /// Light fields from a camera array: refocus after capture, depth by
    /// matching the frames, a volume of depth planes.
    #[command(subcommand)]
    Lightfield(crate::commands::lightfield::LightfieldCommand),
}

/// `aperture dof`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct DofArgs {
    /// Focal length in mm.
    #[arg(long, allow_hyphen_values = true)]
    pub focal_length_mm: f64,
    /// f-number N = F/D.
    #[arg(long, allow_hyphen_values = true)]
    pub f_number: f64,
    /// Circle of confusion (diameter on the detector) in µm.
    #[arg(long, allow_hyphen_values = true)]
    pub coc_um: f64,
    /// Focus distance in metres, `inf` for infinity (default: the hyperfocal distance).
    #[arg(long, allow_hyphen_values = true)]
    pub focus_m: Option<f64>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// `aperture psf`.
#[derive(Debug, Args)]
pub struct PsfArgs {
    /// Design file (TOML).
    pub design: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "aperture-out")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// A lens design ([lens]): the field angle in degrees (default: its first).
    #[arg(long, allow_hyphen_values = true)]
    pub field_deg: Option<f64>,
    /// A lens design ([lens]): samples across its OPD map and the FFT pupil
    /// (default: 128, raised as far as the wavefront needs, up to 2048).
    #[arg(long)]
    pub opd_samples: Option<usize>,
    /// FFT precision of an imaging design, overriding its `[sampling] precision`
    /// (f32: single-precision transforms, f64 inputs, sums and outputs).
    #[arg(long, value_parser = ["f64", "f32"])]
    pub precision: Option<String>,
}

/// `aperture through-focus`.
#[derive(Debug, Args)]
pub struct ThroughFocusArgs {
    /// Design file (TOML).
    pub design: PathBuf,
    /// Defocus planes START:STOP:COUNT in waves W20 (inclusive, like linspace).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "dz_um")]
    pub w20: Option<String>,
    /// Or image-plane shifts START:STOP:COUNT in µm (W20 = Δz/(8N²)).
    #[arg(long, allow_hyphen_values = true)]
    pub dz_um: Option<String>,
    /// Output folder.
    #[arg(long, default_value = "aperture-out")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// A lens design ([lens]): the field angle in degrees (default: its first).
    #[arg(long, allow_hyphen_values = true)]
    pub field_deg: Option<f64>,
    /// A lens design ([lens]): samples across its OPD map and the FFT pupil
    /// (default: 128, raised as far as the wavefront needs, up to 2048).
    #[arg(long)]
    pub opd_samples: Option<usize>,
    /// FFT precision of an imaging design, overriding its `[sampling] precision`
    /// (f32: single-precision transforms, f64 inputs, sums and outputs).
    #[arg(long, value_parser = ["f64", "f32"])]
    pub precision: Option<String>,
    /// A lens design with several wavelengths: only its primary wavelength
    /// (default: polychromatic, every wavelength with its own OPD, weighted).
    #[arg(long)]
    pub monochromatic: bool,
}

/// `aperture report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Design files (none: the embedded default).
    pub designs: Vec<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "report")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Print the wall time of each stage of the report on stderr when done.
    #[arg(long)]
    pub timings: bool,
}

/// `aperture validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Design file (TOML).
    pub design: PathBuf,
}

/// `aperture init`.
#[derive(Debug, Args)]
pub struct InitArgs {
    /// Design name; the file written is NAME.toml (default: design).
    #[arg(default_value = "design")]
    pub name: String,
    /// Overwrite an existing file.
    #[arg(long)]
    pub force: bool,
}

/// `aperture completions`.
#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell.
    pub shell: clap_complete::Shell,
}

/// `aperture multiaperture …`.
#[derive(Debug, Subcommand)]
pub enum MultiapertureCommand {
    /// System transfer function, Wiener MSE with and without aliasing, and the
    /// excess noise factor against the single full-size aperture (Brady §10.4).
    ///
    /// Example: aperture multiaperture analyze examples/tombo_analysis_a.toml --out ma
    Analyze(AnalyzeArgs),
    /// Simulate the capture of a scene by the lenslet array: the sub-images,
    /// their true shifts (shifts.csv) and the scene on the reconstruction
    /// grid (truth.png), ready for `aperture superres`.
    ///
    /// Example: aperture multiaperture simulate examples/tombo.toml --scene data/images/camera.png --out sim
    Simulate(SimulateArgs),
    /// Build the measurement matrix H by a point-source scan through the
    /// array, report its singular values and condition, and compare the
    /// truncated-SVD reconstruction of a test object with the pseudo-inverse.
    ///
    /// Example: aperture multiaperture characterise examples/tombo.toml --object 48 --out char
    Characterise(CharacteriseArgs),
}

/// `aperture multiaperture characterise`.
#[derive(Debug, Args)]
pub struct CharacteriseArgs {
    /// Multiaperture design file (TOML; 1/magnification = the scale).
    pub design: PathBuf,
    /// Side of the object grid (point positions per axis; a multiple of the scale, at most 64).
    #[arg(long, default_value_t = 48)]
    pub object: usize,
    /// Leading singular terms dropped by the reduced model (0: not computed).
    #[arg(long, default_value_t = 0)]
    pub drop: usize,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder.
    #[arg(long, default_value = "characterise-out")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `aperture multiaperture simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Multiaperture design file (TOML, with a [multiaperture] section; 1/magnification = the scale).
    pub design: PathBuf,
    /// Scene image on the fine (reconstruction) grid, values in [0, 1] (PNG/TIFF/.npy; colour → luminance).
    #[arg(long)]
    pub scene: PathBuf,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Frame files: tiff32 (float, exact) or png16.
    #[arg(long, value_enum, default_value_t = FrameFormat::Tiff32)]
    pub format: FrameFormat,
    /// Colour images: luminance (Rec. 709), red, green or blue.
    #[arg(long, value_enum, default_value_t = crate::color::ChannelArg::Luminance)]
    pub color: crate::color::ChannelArg,
    /// Depth map (.npy, 2D float, object distance in metres per scene pixel, the scene's shape): each lenslet sees the scene with its parallax −b·f/(z·Δ) (needs [camera] lens_pitch_mm).
    #[arg(long)]
    pub depth: Option<PathBuf>,
    /// Fixed-pattern non-uniformity GAIN_STD,OFFSET_STD: per-pixel gain 1 + GAIN_STD·N(0,1) (a fraction) and offset OFFSET_STD·N(0,1) (full-scale units) on every frame, seeded from --seed.
    #[arg(long, value_name = "GAIN_STD,OFFSET_STD", allow_hyphen_values = true)]
    pub fixed_pattern: Option<String>,
    /// With --fixed-pattern: also write the flat field, gain.npy and offset.npy (float64, frames × rows × columns).
    #[arg(long, requires = "fixed_pattern")]
    pub write_flat_field: bool,
    /// Output folder.
    #[arg(long, default_value = "sim-out")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `aperture superres`.
#[derive(Debug, Args)]
pub struct SuperresArgs {
    /// Frames (PNG or TIFF, 8/16-bit or float; colour → luminance), frame 0 the reference; or one folder holding frame*.png/.tiff.
    #[arg(required = true)]
    pub frames: Vec<PathBuf>,
    /// Integer scale of the output grid (default: the scale recorded in FOLDER/summary.json by `multiaperture simulate`, else 2).
    #[arg(long)]
    pub scale: Option<usize>,
    /// The reconstruction: CG least squares with a Tikhonov or TV prior, shift-and-add (mean or median), smoothed interpolation, or bicubic.
    #[arg(long, value_enum, default_value_t = Method::Tikhonov)]
    pub method: Method,
    /// CSV of the frames' shifts (columns dx_px, dy_px, low-resolution pixels, in frame order).
    #[arg(long, conflicts_with = "register")]
    pub shifts: Option<PathBuf>,
    /// Registration when no shift file is given: phase (phase correlation, 1/100 px) or com (centre of mass).
    #[arg(long, value_enum, default_value_t = Register::Phase)]
    pub register: Register,
    /// Diffraction-limited optics with this cutoff in cycles per low-resolution pixel (default: the cutoff recorded in FOLDER/summary.json by `multiaperture simulate`, else no optical blur in the model).
    #[arg(long, allow_hyphen_values = true)]
    pub cutoff: Option<f64>,
    /// Pixel fill factor (box pixels; default: recorded in FOLDER/summary.json, else 1).
    #[arg(long, allow_hyphen_values = true)]
    pub fill_factor: Option<f64>,
    /// Flat-field correction before registration: GAIN.npy,OFFSET.npy, each
    /// (frames, rows, columns) as `multiaperture simulate --write-flat-field`
    /// writes them, or one (rows, columns) map for every frame; each frame
    /// becomes (frame − offset)/gain.
    #[arg(long, value_name = "GAIN.npy,OFFSET.npy")]
    pub flat_field: Option<String>,
    /// Noise standard deviation of the frames (default: estimated from them, across frames where they are one scene at sub-pixel shifts, else from the smooth blocks of each; see summary.json noise_estimate).
    #[arg(long, allow_hyphen_values = true)]
    pub sigma: Option<f64>,
    /// Fixed regularisation weight λ (default: chosen by --lambda-rule).
    #[arg(long, allow_hyphen_values = true)]
    pub lambda: Option<f64>,
    /// gradient-prior (λ = σ²/ŝ², default) or discrepancy (Morozov).
    #[arg(long, value_enum, default_value_t = LambdaRule::GradientPrior)]
    pub lambda_rule: LambdaRule,
    /// CG iterations at most.
    #[arg(long)]
    pub iterations: Option<usize>,
    /// The true high-resolution image: prints PSNR and SSIM against it.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Colour images: luminance (Rec. 709), red, green, blue, or per-channel (each channel reconstructed with the shifts registered on the luminance; an RGB PNG beside the per-channel files).
    #[arg(long, value_enum, default_value_t = crate::color::ColorArg::Luminance)]
    pub color: crate::color::ColorArg,
    /// Output folder.
    #[arg(long, default_value = "superres-out")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `aperture multiaperture analyze`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// Multiaperture design file (TOML, one [multiaperture] section).
    pub design: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "aperture-out")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `aperture edof`.
#[derive(Debug, Args)]
pub struct EdofArgs {
    /// Design file (TOML): an imaging design, or a lens prescription ([lens]) as the study's clear lens; its optional [edof] section holds the study settings.
    pub design: PathBuf,
    /// Scene image (PNG/TIFF, gray or colour → luminance), overriding edof.scene.
    #[arg(long, conflicts_with = "target")]
    pub scene: Option<PathBuf>,
    /// Depth map (.npy, float, object distance in metres per scene pixel; inf for the sky) of the scene.
    #[arg(long, requires = "scene")]
    pub depth: Option<PathBuf>,
    /// Synthetic target instead of an image.
    #[arg(long, value_enum)]
    pub target: Option<aperture_workflows::edof::Target>,
    /// Colour images: luminance (Rec. 709), red, green or blue.
    #[arg(long, default_value = "luminance", value_parser = ["luminance", "red", "green", "blue"])]
    pub color: String,
    /// Output folder.
    #[arg(long, default_value = "edof-out")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Precision of the study's transforms (PSF banks, blur, Wiener) for an
    /// imaging design, overriding its `[sampling] precision` (f32: single-
    /// precision FFTs; noise, sums and scores stay f64).
    #[arg(long, value_parser = ["f64", "f32"])]
    pub precision: Option<String>,
}

/// `aperture lens`.
#[derive(Debug, Args)]
pub struct LensArgs {
    /// Lens design file (TOML with [lens] and [[lens.surface]]).
    pub design: PathBuf,
    /// Samples across the pupil diameter for the spots (hexapolar: rays/2 rings).
    #[arg(long, default_value_t = 128)]
    pub rays: usize,
    /// Pupil sampling of the spots.
    #[arg(long, value_enum, default_value = "uniform")]
    pub sampling: aperture_workflows::lens::PupilSampling,
    /// Samples across the OPD map and the FFT pupil (default: 128, raised as
    /// far as the wavefront needs, up to 2048).
    #[arg(long)]
    pub opd_samples: Option<usize>,
    /// Output folder.
    #[arg(long, default_value = "lens-out")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `aperture lens-scale`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct LensScaleArgs {
    /// Lens design file (TOML with [lens] and [[lens.surface]]).
    pub design: PathBuf,
    /// Scale factors s, comma separated.
    #[arg(
        long,
        value_delimiter = ',',
        required = true,
        allow_hyphen_values = true
    )]
    pub scales: Vec<f64>,
    /// f-numbers N, comma separated.
    #[arg(
        long,
        value_delimiter = ',',
        required = true,
        allow_hyphen_values = true
    )]
    pub f_numbers: Vec<f64>,
    /// Field angle, degrees.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub field_deg: f64,
    /// Uniform samples across the pupil for the spot.
    #[arg(long, default_value_t = 128)]
    pub rays: usize,
    /// Output folder (summary.json, lens_scale.csv, lens_scale.svg).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `aperture figures`.
#[derive(Debug, Args)]
pub struct FiguresArgs {
    /// Figures to draw, comma separated (e.g. 10.2,10.4,dowski-cathey); all when absent.
    #[arg(long, value_delimiter = ',')]
    pub only: Option<Vec<String>>,
    /// Output folder.
    #[arg(long, default_value = "figures")]
    pub out: PathBuf,
    /// Print figures.json on stdout.
    #[arg(long)]
    pub json: bool,
}
