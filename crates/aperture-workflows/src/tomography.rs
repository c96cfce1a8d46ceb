//! Parallel-beam tomography as two library calls: [`radon`] (image →
//! sinogram) and [`reconstruct`] (sinogram → image, scored against an
//! optional truth), on the pure core `aperture_tomography` (scikit-image's
//! conventions: sinogram `(detectors, angles)`, degrees, the inscribed
//! circle, the detector centre at the image centre).

use crate::error::{WorkflowError, WorkflowResult};
use aperture_tomography::{Angles, Filter, Method, Quality, Solver};
use ndarray::Array2;
use serde::Serialize;
use std::time::Instant;

/// Projection angles `START:STOP:COUNT` in degrees, the end point excluded
/// (numpy's `linspace(start, stop, count, endpoint=False)`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AngleGrid {
    /// First angle, degrees.
    pub start_deg: f64,
    /// End of the range (excluded), degrees.
    pub stop_deg: f64,
    /// Number of angles.
    pub count: usize,
}

impl AngleGrid {
    /// Parses `START:STOP:COUNT` given to `field`.
    ///
    /// # Errors
    /// [`WorkflowError::InvalidSpec`] naming `field` for another form,
    /// non-finite ends, `STOP ≤ START` or a count of zero.
    pub fn parse(field: &str, text: &str) -> WorkflowResult<Self> {
        let bad = |fix: &str| WorkflowError::invalid(field, text, fix);
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(bad(
                "expected START:STOP:COUNT in degrees, e.g. 0:180:180 (STOP excluded)",
            ));
        }
        let start_deg: f64 = parts[0]
            .trim()
            .parse()
            .map_err(|_| bad("START must be a number of degrees"))?;
        let stop_deg: f64 = parts[1]
            .trim()
            .parse()
            .map_err(|_| bad("STOP must be a number of degrees"))?;
        let count: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| bad("COUNT must be a whole number ≥ 1"))?;
        let grid = AngleGrid {
            start_deg,
            stop_deg,
            count,
        };
        grid.angles().map_err(|e| match e {
            aperture::Error::InvalidInput { fix, .. } => WorkflowError::invalid(field, text, fix),
            other => WorkflowError::Core(other),
        })?;
        Ok(grid)
    }

    /// The angles of the grid.
    ///
    /// # Errors
    /// As [`Angles::grid`].
    pub fn angles(&self) -> aperture::Result<Angles> {
        Angles::grid(self.start_deg, self.stop_deg, self.count)
    }
}

/// A reconstruction method (the command line's `--method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum TomographyMethod {
    /// Filtered backprojection.
    Fbp,
    /// SART (scikit-image's `iradon_sart`; `--iterations` sweeps).
    Sart,
    /// SIRT.
    Sirt,
    /// CGLS.
    Cgls,
    /// TV-regularised least squares (FISTA).
    Tv,
}

impl TomographyMethod {
    /// The method's name as `--method` and `summary.json` spell it (`fbp`, `sart`, …).
    pub fn name(self) -> &'static str {
        match self {
            TomographyMethod::Fbp => "fbp",
            TomographyMethod::Sart => "sart",
            TomographyMethod::Sirt => "sirt",
            TomographyMethod::Cgls => "cgls",
            TomographyMethod::Tv => "tv",
        }
    }
}

impl From<TomographyMethod> for Method {
    fn from(m: TomographyMethod) -> Self {
        match m {
            TomographyMethod::Fbp => Method::Fbp,
            TomographyMethod::Sart => Method::Sart,
            TomographyMethod::Sirt => Method::Sirt,
            TomographyMethod::Cgls => Method::Cgls,
            TomographyMethod::Tv => Method::Tv,
        }
    }
}

/// The FBP filter (the command line's `--filter`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum FbpFilter {
    /// Band-limited ramp.
    #[default]
    Ramp,
    /// Ramp × sinc.
    SheppLogan,
    /// Ramp × cosine.
    Cosine,
    /// Ramp × Hamming window.
    Hamming,
    /// Ramp × Hann window.
    Hann,
}

impl FbpFilter {
    /// The filter's name as `--filter` and `summary.json` spell it (`ramp`, `shepp-logan`, …).
    pub fn name(self) -> &'static str {
        match self {
            FbpFilter::Ramp => "ramp",
            FbpFilter::SheppLogan => "shepp-logan",
            FbpFilter::Cosine => "cosine",
            FbpFilter::Hamming => "hamming",
            FbpFilter::Hann => "hann",
        }
    }
}

impl From<FbpFilter> for Filter {
    fn from(f: FbpFilter) -> Self {
        match f {
            FbpFilter::Ramp => Filter::Ramp,
            FbpFilter::SheppLogan => Filter::SheppLogan,
            FbpFilter::Cosine => Filter::Cosine,
            FbpFilter::Hamming => Filter::Hamming,
            FbpFilter::Hann => Filter::Hann,
        }
    }
}

/// What [`radon`] computes.
#[derive(Debug, Clone)]
pub struct RadonSpec {
    /// The image (cropped to its central square; zero outside the inscribed circle).
    pub image: Array2<f64>,
    /// The projection angles.
    pub angles: AngleGrid,
}

/// The sinogram of an image.
#[derive(Debug, Clone, Serialize)]
pub struct RadonResult {
    /// The sinogram `(detectors, angles)`.
    #[serde(skip)]
    pub sinogram: Array2<f64>,
    /// Detectors (the image side).
    pub detectors: usize,
    /// The angles.
    pub angles: AngleGrid,
    /// Largest image value outside the inscribed circle (0 when the image
    /// follows the `circle=True` rule; the reconstruction cannot recover it).
    pub max_abs_outside_circle: f64,
    /// Wall time of the transform, seconds.
    pub seconds: f64,
}

/// The sinogram of `spec.image`.
///
/// # Errors
/// [`WorkflowError::Core`] for an empty, too large or non-finite image or a
/// bad angle grid.
pub fn radon(spec: &RadonSpec) -> WorkflowResult<RadonResult> {
    let angles = spec.angles.angles()?;
    let start = Instant::now();
    let sinogram = aperture_tomography::radon::forward(&spec.image, &angles)?;
    let seconds = start.elapsed().as_secs_f64();
    let sq = aperture_tomography::geometry::central_square("image", &spec.image)?;
    let n = sq.nrows();
    let mask = aperture_tomography::geometry::disc_mask(n);
    let max_abs_outside_circle = sq
        .iter()
        .zip(&mask)
        .filter(|(_, &inside)| !inside)
        .fold(0.0f64, |m, (v, _)| m.max(v.abs()));
    Ok(RadonResult {
        sinogram,
        detectors: n,
        angles: spec.angles,
        max_abs_outside_circle,
        seconds,
    })
}

/// What [`reconstruct`] computes.
#[derive(Debug, Clone)]
pub struct ReconstructSpec {
    /// The sinogram `(detectors, angles)`.
    pub sinogram: Array2<f64>,
    /// Its angles (one per column).
    pub angles: AngleGrid,
    /// The method.
    pub method: TomographyMethod,
    /// The FBP filter.
    pub filter: FbpFilter,
    /// Iterations (`None`: the method's default; FBP ignores it).
    pub iterations: Option<usize>,
    /// Clip the estimate at zero.
    pub non_negative: bool,
    /// The truth to score against (scaled to [0, 1]), detectors × detectors.
    pub truth: Option<Array2<f64>>,
}

/// A reconstruction and its scores.
#[derive(Debug, Clone, Serialize)]
pub struct ReconstructResult {
    /// The `N×N` image.
    #[serde(skip)]
    pub image: Array2<f64>,
    /// The method.
    pub method: TomographyMethod,
    /// The FBP filter (FBP only).
    pub filter: Option<FbpFilter>,
    /// Iterations run (1 for FBP).
    pub iterations: usize,
    /// The angles.
    pub angles: AngleGrid,
    /// Image side.
    pub size: usize,
    /// Relative data residual `‖R·x − b‖/‖b‖`.
    pub residual: f64,
    /// PSNR against the truth scaled to [0, 1] (peak 1), dB.
    pub psnr_db: Option<f64>,
    /// RMS error against the truth scaled to [0, 1].
    pub rms_error: Option<f64>,
    /// Mean SSIM against the truth scaled to [0, 1].
    pub ssim: Option<f64>,
    /// Wall time of the reconstruction, seconds.
    pub seconds: f64,
}

impl ReconstructResult {
    /// The method as printed: `fbp/<filter>` for filtered backprojection
    /// (e.g. `fbp/shepp-logan`), else the method's name (`sart`).
    pub fn method_label(&self) -> String {
        match (self.method, self.filter) {
            (TomographyMethod::Fbp, Some(f)) => format!("fbp/{}", f.name()),
            (m, _) => m.name().to_string(),
        }
    }
}

/// Reconstructs `spec.sinogram` and scores it against `spec.truth`.
///
/// # Errors
/// [`WorkflowError::Core`] naming the field: angles that do not match the
/// sinogram's width (`angles-deg`), non-finite values, bad iteration
/// counts; a truth of another shape (`truth`).
pub fn reconstruct(spec: &ReconstructSpec) -> WorkflowResult<ReconstructResult> {
    let angles = spec.angles.angles()?;
    aperture_tomography::geometry::check_sinogram(&spec.sinogram, &angles)?;
    let n = spec.sinogram.nrows();
    if let Some(t) = &spec.truth {
        if t.dim() != (n, n) {
            return Err(WorkflowError::invalid(
                "truth",
                format!("{}×{}", t.nrows(), t.ncols()),
                format!("the truth must be {n}×{n}, the sinogram's detector count on each side"),
            ));
        }
        aperture_tomography::geometry::check_finite("truth", t)?;
    }
    let mut solver = Solver::new(spec.method.into());
    solver.filter = spec.filter.into();
    solver.non_negative = spec.non_negative;
    if let Some(it) = spec.iterations {
        solver.iterations = it;
    }
    let start = Instant::now();
    let rec = solver.run(&spec.sinogram, &angles)?;
    let seconds = start.elapsed().as_secs_f64();
    let quality = spec
        .truth
        .as_ref()
        .map(|t| Quality::of(&rec.image, t))
        .transpose()?;
    Ok(ReconstructResult {
        method: spec.method,
        filter: (spec.method == TomographyMethod::Fbp).then_some(spec.filter),
        iterations: rec.iterations,
        angles: spec.angles,
        size: n,
        residual: rec.residual,
        psnr_db: quality.map(|q| q.psnr_db),
        rms_error: quality.map(|q| q.rms_error),
        ssim: quality.and_then(|q| q.ssim),
        seconds,
        image: rec.image,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_serialised_names() {
        use TomographyMethod::*;
        for m in [Fbp, Sart, Sirt, Cgls, Tv] {
            assert_eq!(serde_json::to_value(m).unwrap(), m.name());
        }
        use FbpFilter::*;
        for f in [Ramp, SheppLogan, Cosine, Hamming, Hann] {
            assert_eq!(serde_json::to_value(f).unwrap(), f.name());
        }
    }

    #[test]
    fn angle_grids_are_parsed_and_checked() {
        let g = AngleGrid::parse("angles-deg", "0:180:4").unwrap();
        assert_eq!(g.angles().unwrap().deg(), &[0.0, 45.0, 90.0, 135.0]);
        for bad in ["0:180", "0:180:0", "10:0:4", "a:180:4", "0:inf:3"] {
            let e = AngleGrid::parse("angles-deg", bad).unwrap_err().to_string();
            assert!(e.contains("angles-deg") && e.contains(bad), "{bad}: {e}");
        }
    }

    #[test]
    fn reconstruct_scores_against_the_truth_and_checks_shapes() {
        let n = 32;
        let truth = Array2::from_shape_fn((n, n), |(i, j)| {
            let r2 = (i as f64 - 16.0).powi(2) + (j as f64 - 16.0).powi(2);
            if r2 < 100.0 {
                1.0
            } else {
                0.0
            }
        });
        let angles = AngleGrid {
            start_deg: 0.0,
            stop_deg: 180.0,
            count: 32,
        };
        let sino = radon(&RadonSpec {
            image: truth.clone(),
            angles,
        })
        .unwrap();
        assert_eq!(sino.max_abs_outside_circle, 0.0);
        let mut spec = ReconstructSpec {
            sinogram: sino.sinogram,
            angles,
            method: TomographyMethod::Cgls,
            filter: FbpFilter::Ramp,
            iterations: Some(10),
            non_negative: false,
            truth: Some(truth),
        };
        let res = reconstruct(&spec).unwrap();
        assert_eq!(res.iterations, 10);
        let q = res.psnr_db.unwrap();
        assert!(
            (q + 20.0 * res.rms_error.unwrap().log10()).abs() < 1e-9 && q > 15.0,
            "{q}"
        );
        spec.truth = Some(Array2::zeros((8, 8)));
        assert!(reconstruct(&spec)
            .unwrap_err()
            .to_string()
            .contains("truth"));
        spec.truth = None;
        spec.angles.count = 31;
        assert!(reconstruct(&spec)
            .unwrap_err()
            .to_string()
            .contains("angles-deg"));
    }
}
