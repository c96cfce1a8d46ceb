//! Characterisation of a lenslet array: the explicit measurement matrix H
//! by a point-source scan (as the COMP-I experiment built it, Brady §10.4),
//! its singular values and condition, and the truncated-SVD reconstruction
//! of a test object, with the truncation chosen by the discrepancy
//! principle (Hansen, *Rank-Deficient and Discrete Ill-Posed Problems*,
//! §7.2), against the full pseudo-inverse. Models:
//! [`aperture::superres`] (forward operator) and [`aperture_tsvd`].

use crate::error::{WorkflowError, WorkflowResult};
use crate::superres::ser::sig;
use aperture::restore::psnr;
use aperture::superres::{
    measurement_matrix, simulate::box_downsample, MultiFrameOperator, Optics,
};
use aperture_io::multiaperture::MultiapertureDesign;
use aperture_tsvd::{Truncation, Tsvd, TsvdSolution};
use ndarray::{s, Array1, Array2};
use rand::{rngs::StdRng, Rng, SeedableRng};
use rand_distr::StandardNormal;
use serde::Serialize;

/// Largest object side (unknowns = side²; the SVD is cubic in it).
pub const MAX_OBJECT_SIDE: usize = 64;

/// A characterisation run.
#[derive(Debug, Clone)]
pub struct CharacteriseSpec {
    /// The lenslet array.
    pub design: MultiapertureDesign,
    /// Side of the object grid (a multiple of the scale, at most [`MAX_OBJECT_SIDE`]).
    pub object_side: usize,
    /// Leading singular terms dropped by the reduced model (0: not computed).
    pub drop: usize,
    /// The noise seed.
    pub seed: u64,
    /// The test scene, box-averaged down to the object grid (its top-left
    /// square of a multiple of the side is used).
    pub scene: Array2<f64>,
}

/// One reconstruction of the test object.
#[derive(Debug, Clone, Serialize)]
pub struct SolutionSummary {
    /// Which solution.
    pub solution: &'static str,
    /// Terms kept (`dropped..terms`).
    pub terms: usize,
    /// Leading terms dropped.
    pub dropped: usize,
    /// `‖x̂ − x‖/‖x‖`.
    #[serde(serialize_with = "sig")]
    pub relative_error: f64,
    /// PSNR of the estimate clipped to [0, 1] (dB).
    #[serde(serialize_with = "sig")]
    pub psnr_db: f64,
    /// Noise gain of the kept terms.
    #[serde(serialize_with = "sig")]
    pub noise_gain: f64,
    /// Condition number of the kept terms.
    #[serde(serialize_with = "sig")]
    pub condition_number: f64,
}

/// What a characterisation produced; its serialisation is the command's `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct CharacteriseResult {
    /// The measurement matrix: column `i·side + j` is the response to a unit
    /// point at object pixel `(i, j)`.
    #[serde(skip)]
    pub h: Array2<f64>,
    /// Singular values of H, descending.
    #[serde(skip)]
    pub singular_values: Vec<f64>,
    /// The test object.
    #[serde(skip)]
    pub object: Array2<f64>,
    /// Its truncated-SVD reconstruction (discrepancy principle).
    #[serde(skip)]
    pub tsvd_image: Array2<f64>,
    /// The design's name.
    pub design: String,
    /// The object side.
    pub object_side: usize,
    /// Frames (sub-imagers).
    pub frames: usize,
    /// Sub-image size.
    pub lowres: [usize; 2],
    /// Shape of H.
    pub h_shape: [usize; 2],
    /// Numerical rank of H.
    pub numerical_rank: usize,
    /// Largest singular value.
    #[serde(serialize_with = "sig")]
    pub sigma_max: f64,
    /// Smallest nonzero singular value.
    #[serde(serialize_with = "sig")]
    pub sigma_min_nonzero: f64,
    /// Their ratio.
    #[serde(serialize_with = "sig")]
    pub condition_number: f64,
    /// The TSVD report, as text.
    pub report: String,
    /// Noise std of the measurement.
    #[serde(serialize_with = "sig")]
    pub noise_sigma: f64,
    /// The design's SNR.
    pub snr_db: f64,
    /// The seed.
    pub seed: u64,
    /// Pseudo-inverse, truncated SVD and (with `drop`) the reduced model.
    pub solutions: Vec<SolutionSummary>,
    /// Conventions of H and the noise.
    pub conventions: &'static str,
}

impl CharacteriseResult {
    /// `singular_values.csv`: `index,singular_value,relative`, one row per
    /// singular value of H (descending), `relative` = σᵢ/σ₀, both in
    /// exponent form with 10 decimals.
    pub fn singular_values_csv(&self) -> String {
        let mut sv = String::from("index,singular_value,relative\n");
        let s0 = self.singular_values.first().copied().unwrap_or(1.0);
        for (i, v) in self.singular_values.iter().enumerate() {
            sv.push_str(&format!("{i},{v:.10e},{:.10e}\n", v / s0));
        }
        sv
    }
}

/// Builds H, its SVD and the reconstructions of the noisy measurement of the test object.
///
/// # Errors
/// [`WorkflowError::InvalidSpec`] for an object side that is not a multiple
/// of the scale between `2r` and [`MAX_OBJECT_SIDE`] or a scene smaller
/// than it; core and TSVD errors otherwise.
pub fn run(spec: &CharacteriseSpec) -> WorkflowResult<CharacteriseResult> {
    let d = &spec.design;
    let r = crate::tombo::scale_of(d)?;
    let side = spec.object_side;
    if !(2 * r..=MAX_OBJECT_SIDE).contains(&side) || !side.is_multiple_of(r) {
        return Err(WorkflowError::invalid(
            "--object",
            side,
            format!("the object grid side must be a multiple of the scale {r} between {} and {MAX_OBJECT_SIDE} (H has side² columns and the SVD grows as its cube)", 2 * r),
        ));
    }
    let f = spec.scene.nrows().min(spec.scene.ncols()) / side;
    if f == 0 {
        return Err(WorkflowError::invalid(
            "scene",
            format!("{:?}", spec.scene.dim()),
            format!("give a scene of at least {side}×{side}"),
        ));
    }
    let lowres = (side / r, side / r);
    let (design, _) = crate::tombo::design_for(d, lowres, spec.seed)?;
    let optics = vec![Optics::Diffraction {
        cutoff_cyc_per_lowres_px: d.system.pixel_pitch_lambda_fnum(),
    }];
    let mut op = MultiFrameOperator::new(lowres, r, design.fill_factor, &design.shifts(), &optics)?;
    // the point-source scan: column i·n + j is the response to a point at (i, j)
    let h = measurement_matrix(&mut op)?;
    let tsvd = Tsvd::new(&h)?;
    let report = tsvd.report();
    let object = box_downsample(&spec.scene.slice(s![..f * side, ..f * side]).to_owned(), f)?;
    let x: Vec<f64> = object.iter().copied().collect();
    let clean: Vec<f64> = h.dot(&Array1::from(x.clone())).to_vec();
    let mean = clean.iter().sum::<f64>() / clean.len() as f64;
    let std = (clean.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / clean.len() as f64).sqrt();
    let sigma = std * 10f64.powf(-d.snr_db / 20.0);
    let mut rng = StdRng::seed_from_u64(spec.seed);
    let y: Vec<f64> = clean
        .iter()
        .map(|v| v + sigma * rng.sample::<f64, _>(StandardNormal))
        .collect();
    let full = tsvd.solve(&y, tsvd.numerical_rank())?;
    let rule = Truncation::Discrepancy {
        noise_sigma: sigma,
        safety: 1.0,
    };
    let trunc = tsvd.solve_with(&y, rule, 0)?;
    let mut solutions = vec![
        summary("pseudo-inverse (all nonzero terms)", &full, &x, &object)?,
        summary("truncated SVD (discrepancy principle)", &trunc, &x, &object)?,
    ];
    if spec.drop > 0 {
        let rd = tsvd.solve_reduced(&y, trunc.terms, spec.drop)?;
        solutions.push(summary(
            "reduced model (leading terms dropped)",
            &rd,
            &x,
            &object,
        )?);
    }
    Ok(CharacteriseResult {
        tsvd_image: to_image(&trunc.x, side)?,
        singular_values: tsvd.singular_values().to_vec(),
        design: d.name.clone(),
        object_side: side,
        frames: design.frame_count(),
        lowres: [lowres.0, lowres.1],
        h_shape: [h.nrows(), h.ncols()],
        numerical_rank: report.numerical_rank,
        sigma_max: report.sigma_max,
        sigma_min_nonzero: report.sigma_min_nonzero,
        condition_number: report.condition_number,
        report: report.to_string(),
        noise_sigma: sigma,
        snr_db: d.snr_db,
        seed: spec.seed,
        solutions,
        conventions: "H column i·side + j is the sub-images' response (frames stacked in order, rows of each frame) to a unit point at object pixel (i, j); circular boundaries; noise σ = std(H·x)·10^(−SNR/20)",
        h,
        object,
    })
}

fn to_image(v: &[f64], side: usize) -> WorkflowResult<Array2<f64>> {
    Array2::from_shape_vec((side, side), v.to_vec())
        .map_err(|e| WorkflowError::invalid("solution", v.len(), e.to_string()))
}

fn summary(
    name: &'static str,
    s: &TsvdSolution,
    x: &[f64],
    object: &Array2<f64>,
) -> WorkflowResult<SolutionSummary> {
    let e: f64 =
        s.x.iter()
            .zip(x)
            .map(|(p, q)| (p - q).powi(2))
            .sum::<f64>()
            .sqrt();
    let relative_error = e / x.iter().map(|q| q * q).sum::<f64>().sqrt();
    let img = to_image(&s.x, object.nrows())?.mapv(|p| p.clamp(0.0, 1.0));
    Ok(SolutionSummary {
        solution: name,
        terms: s.terms,
        dropped: s.dropped,
        relative_error,
        psnr_db: psnr(&img, object, 1.0)?,
        noise_gain: s.noise_gain,
        condition_number: s.condition_number,
    })
}
