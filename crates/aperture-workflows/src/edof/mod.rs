//! The digital-EDOF study of a design: over an object-distance range it
//! compares the clear lens at the design f-number, the same lens stopped
//! down until its geometric depth of field covers the range (and the
//! f-number that restores best), a logarithmic asphere and a cubic mask
//! (and the design's own pupil when asked), each restored with ONE Wiener
//! filter built for its PSF at the focus distance (Brady §10.2; Dowski &
//! Cathey 1995). The coded designs' parameters are searched to maximise the
//! worst-case restored PSNR at the nominal noise
//! ([`aperture::edof::search`]), then every design is scored over a sweep of
//! light level and read noise: the regime map of Cossairt, Gupta & Nayar
//! (IEEE TIP 2013). The model of one score is [`aperture::edof::study`].
//!
//! Data flow: [`EdofSpec`] (design, settings, scene array, optional depth
//! map) → [`run`] → [`EdofStudy`] (frame, candidates with their PSF banks,
//! scores, search rows, regime rows) → [`EdofStudy::summary`] →
//! [`EdofSummary`], whose serde form is `summary.json`; the CSV tables come
//! from [`EdofStudy`]'s `*_csv` methods.

mod candidates;
mod csv;
mod frame;
mod kinds;
mod optics;
mod regimes;
mod scene;
mod search;
mod ser;
mod summary;

pub use crate::table::file_safe;
pub use candidates::{Candidate, Parameters};
pub use frame::{distances_uniform_in_diopters, study_pixels, study_sample_m, Frame};
pub use kinds::CandidateKind;
pub use optics::{LensOptics, LensWavefront, StudyOptics, LENS_MAP_SAMPLES};
pub use regimes::RegimeRow;
pub use scene::{check_scene, crop_depth, crop_scene, study_settings, Target};
pub use search::SearchRow;
pub use ser::sig;
pub use summary::{
    DepthLayerSummary, DepthSummary, DesignSummary, EdofSummary, Gains, LensSummary, NoiseSummary,
    PixelSummary, RegimeCell, RestorationSummary, SceneSummary, TracedLensSummary,
};

use crate::{Progress, WorkflowResult};
use aperture::edof::study::{DepthScore, ScoredDistance, StudyPrior};
use aperture::imaging::depth::DepthMap;
use aperture_io::design::Design;
use aperture_io::edof::EdofSettings;
use aperture_io::lens::LensDesign;
use ndarray::Array2;

/// What the study is asked to do: the design (its lens, pupil and optional
/// `[detector]`), the validated `[edof]` settings, the scene (full-well
/// fractions in `[0, 1]`, one sample per study pixel, already cropped) and,
/// optionally, the scene's depth map (same shape), which turns on the
/// layer-by-layer score of the scene at its own depths.
#[derive(Debug, Clone)]
pub struct EdofSpec {
    /// The design file, validated.
    pub design: Design,
    /// The study settings.
    pub settings: EdofSettings,
    /// The designs to compare, in order.
    pub kinds: Vec<CandidateKind>,
    /// The Wiener signal prior.
    pub prior: StudyPrior,
    /// The scene.
    pub scene: Array2<f64>,
    /// Its depth map, when the scene is not planar.
    pub depth: Option<DepthMap>,
    /// The optics the designs share: the ideal lens, or a traced
    /// prescription ([`EdofSpec::for_lens`]).
    pub optics: StudyOptics,
}

impl EdofSpec {
    /// The spec of `settings` (its design kinds and prior read into enums).
    ///
    /// # Errors
    /// [`crate::WorkflowError::InvalidSpec`] for an unknown design kind or
    /// prior, or a depth map whose shape is not the scene's.
    pub fn new(
        design: Design,
        settings: EdofSettings,
        scene: Array2<f64>,
        depth: Option<DepthMap>,
    ) -> WorkflowResult<Self> {
        let kinds = settings
            .designs
            .iter()
            .map(|k| k.parse())
            .collect::<WorkflowResult<Vec<CandidateKind>>>()?;
        let prior = kinds::prior_of(&settings.prior)?;
        if let Some(z) = &depth {
            if z.dim() != scene.dim() {
                return Err(crate::WorkflowError::invalid(
                    "--depth",
                    format!("shape {:?}", z.dim()),
                    format!(
                        "does not match the scene's {:?}; give one depth (m) per scene pixel",
                        scene.dim()
                    ),
                ));
            }
        }
        Ok(EdofSpec {
            design,
            settings,
            kinds,
            prior,
            scene,
            depth,
            optics: StudyOptics::Ideal,
        })
    }

    /// The spec of a traced lens as the study's clear lens (see
    /// [`StudyOptics`]): its camera is the lens's EFL, paraxial working
    /// f-number and primary wavelength, point-sampled at `λN/2`, and every
    /// compared design carries the lens's wavefront.
    ///
    /// # Errors
    /// As [`EdofSpec::new`]; the lens's paraxial errors; `edof.designs`
    /// naming `design` (with a lens, `clear` is the lens itself).
    pub fn for_lens(
        lens: LensDesign,
        settings: EdofSettings,
        scene: Array2<f64>,
        depth: Option<DepthMap>,
    ) -> WorkflowResult<Self> {
        let design = lens_camera_design(&lens)?;
        let mut spec = EdofSpec::new(design, settings, scene, depth)?;
        if spec.kinds.contains(&CandidateKind::Design) {
            return Err(crate::WorkflowError::invalid(
                "edof.designs",
                "\"design\"",
                "a lens design has no pupil of its own beside the lens: `clear` is the traced lens; remove \"design\"",
            ));
        }
        spec.optics = StudyOptics::lens(lens);
        Ok(spec)
    }
}

/// The camera of a traced lens as an imaging design: its EFL, paraxial
/// working f-number and primary wavelength, a clear circle (the lens's
/// wavefront enters through [`StudyOptics`]), 256 pupil samples and
/// `Q = 2` (the study's scene sample `λN/2`, Nyquist for the optics), no
/// detector; its `[edof]` settings kept.
///
/// # Errors
/// The lens's paraxial errors.
pub fn lens_camera_design(lens: &LensDesign) -> WorkflowResult<Design> {
    use aperture::system::{Sampling, Spectrum, System};
    let lam = lens.lens.primary_wavelength_nm;
    let fo = aperture_lens::paraxial::first_order(&lens.lens, lam)?;
    let system = System {
        spectrum: Spectrum::mono(lam * 1e-9),
        focal_length_m: fo.efl_mm.abs() * 1e-3,
        f_number: fo.f_number,
        pupil: aperture::pupil::Pupil::circle(),
        sampling: Sampling {
            pupil_samples: 256,
            padding: 2.0,
            precision: Default::default(),
        },
        detector: None,
    };
    let cutoff = system.cutoff_cyc_per_m();
    Ok(Design {
        name: lens.name.clone(),
        system,
        mtf_frequencies_cyc_per_m: vec![0.1 * cutoff, 0.25 * cutoff, 0.5 * cutoff],
        edof: lens.edof.clone(),
    })
}

/// Everything the study computed.
#[derive(Debug, Clone)]
pub struct EdofStudy {
    /// The design's name.
    pub design_name: String,
    /// The fixed frame: camera, distances, scene, settings.
    pub frame: Frame,
    /// The compared designs, after their parameter search.
    pub candidates: Vec<Candidate>,
    /// Per candidate: the scores at the nominal noise, with images.
    pub scored: Vec<Vec<ScoredDistance>>,
    /// Every candidate the searches scored, in order.
    pub search: Vec<SearchRow>,
    /// The noise-regime sweep: per candidate, full well and read noise.
    pub regimes: Vec<RegimeRow>,
    /// The f-number of the stopped-down lens (when it is compared).
    pub stopped_f_number: Option<f64>,
    /// Per candidate: the depth-map scene's score (with a depth map).
    pub depth_scores: Option<Vec<DepthScore>>,
}

/// Runs the study of `spec`, reporting its three stages (designs and
/// search, scoring, noise regimes) to `progress`.
///
/// # Errors
/// [`crate::WorkflowError::InvalidSpec`] for a range, detector or scene the
/// study cannot take (naming the key, the value and the fix), and the core's
/// errors (e.g. [`aperture::Error::Undersampled`] for a mask that the
/// largest pupil sampling does not resolve).
pub fn run(spec: &EdofSpec, progress: &dyn Progress) -> WorkflowResult<EdofStudy> {
    let frame = Frame::new(spec)?;
    progress.stage(
        "designs and mask search",
        search::evaluations(&spec.kinds, &spec.settings) as u64,
    );
    let tick = || progress.advance(1);
    let mut search_rows = Vec::new();
    let (candidates, stopped) = candidates::build(&frame, spec, &tick, &mut search_rows)?;
    progress.stage("scoring", candidates.len() as u64);
    let mut scored = Vec::new();
    for c in &candidates {
        scored.push(
            c.bank
                .score_images(&frame.scene, &frame.camera.noise, frame.prior)?,
        );
        tick();
    }
    let regimes = regimes::sweep(&frame, &candidates, progress)?;
    let depth_scores = match &spec.depth {
        Some(z) => Some(
            candidates
                .iter()
                .map(|c| {
                    c.bank.score_depth_map(
                        &frame.camera,
                        &frame.scene,
                        z.distances_m(),
                        &frame.camera.noise,
                        frame.prior,
                    )
                })
                .collect::<Result<Vec<_>, _>>()?,
        ),
        None => None,
    };
    Ok(EdofStudy {
        design_name: spec.design.name.clone(),
        frame,
        candidates,
        scored,
        search: search_rows,
        regimes,
        stopped_f_number: stopped,
        depth_scores,
    })
}
