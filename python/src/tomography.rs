//! Parallel-beam tomography with scikit-image's conventions (sinogram
//! `(detectors, angles)`, angles in degrees, the inscribed circle, the
//! detector centre at the image centre), on `aperture_tomography`.
//!
//! `radon` and `iradon` take the arguments of scikit-image's functions of
//! the same names; `reconstruct_native` runs any method and scores it
//! against a truth (the public `aperture.tomography.reconstruct` wraps it).

use crate::arrays::{image as array2, out2, vector, AnyArray};
use crate::errors::{compute, invalid, Failure};
use aperture_tomography::{fbp, radon as rt, Angles, Filter, Method, Quality, Solver};
use numpy::PyArray2;
use pyo3::prelude::*;

fn angles(
    theta: Option<AnyArray<'_>>,
    default_count: usize,
    default_stop: f64,
) -> Result<Angles, Failure> {
    match theta {
        Some(t) => Ok(Angles::list(vector("theta", &t)?)?),
        None => Ok(Angles::grid(0.0, default_stop, default_count)?),
    }
}

fn filter_of(name: &str) -> Result<Filter, Failure> {
    Filter::ALL
        .into_iter()
        .find(|f| f.name() == name)
        .ok_or_else(|| {
            invalid(
                "filter_name",
                format!("'{name}'"),
                "use 'ramp', 'shepp-logan', 'cosine', 'hamming' or 'hann'",
            )
        })
}

fn method_of(name: &str) -> Result<Method, Failure> {
    [
        Method::Fbp,
        Method::Sart,
        Method::Sirt,
        Method::Cgls,
        Method::Tv,
    ]
    .into_iter()
    .find(|m| m.name() == name)
    .ok_or_else(|| {
        invalid(
            "method",
            format!("'{name}'"),
            "use 'fbp', 'sart', 'sirt', 'cgls' or 'tv'",
        )
    })
}

/// radon(image, theta=None) -> ndarray
///
/// The parallel-beam Radon transform, scikit-image's
/// `radon(image, theta, circle=True)`: bilinear samples of the image
/// rotated about pixel (N/2, N/2), summed over the rows. Returns the
/// sinogram (N, len(theta)). `theta` in degrees (default 0, 1, …, 179).
///
/// Example:
///     >>> sino = aperture.tomography.radon(phantom, np.linspace(0, 180, 160, endpoint=False))
#[pyfunction]
#[pyo3(signature = (image, theta=None))]
pub fn radon(
    py: Python<'_>,
    image: AnyArray<'_>,
    theta: Option<AnyArray<'_>>,
) -> PyResult<Py<PyArray2<f64>>> {
    let img = array2("image", &image)?;
    let angles = match theta {
        Some(t) => Angles::list(vector("theta", &t)?).map_err(Failure::from)?,
        None => Angles::list((0..180).map(f64::from).collect()).map_err(Failure::from)?,
    };
    let out = compute(py, move || Ok(rt::forward(&img, &angles)?))?;
    Ok(out2(py, out))
}

/// iradon(radon_image, theta=None, filter_name="ramp") -> ndarray
///
/// Filtered backprojection, scikit-image's `iradon(…, circle=True,
/// interpolation="linear")`: the projections zero-padded to a power of two
/// (at least 64, at least twice the diagonal), filtered in the Fourier
/// domain ("ramp", "shepp-logan", "cosine", "hamming", "hann"),
/// backprojected with linear interpolation and scaled by π/(2·angles).
/// `theta` defaults to linspace(0, 180, angles, endpoint=False).
#[pyfunction]
#[pyo3(signature = (radon_image, theta=None, filter_name="ramp"))]
pub fn iradon(
    py: Python<'_>,
    radon_image: AnyArray<'_>,
    theta: Option<AnyArray<'_>>,
    filter_name: &str,
) -> PyResult<Py<PyArray2<f64>>> {
    let sino = array2("radon_image", &radon_image)?;
    let angles = angles(theta, sino.ncols(), 180.0)?;
    let filter = filter_of(filter_name)?;
    let out = compute(py, move || Ok(fbp::reconstruct(&sino, &angles, filter)?))?;
    Ok(out2(py, out))
}

/// The result of `reconstruct_native`: image, iterations, residual and,
/// with a truth, (psnr_db, rms_error, ssim).
type Reconstructed = (
    Py<PyArray2<f64>>,
    usize,
    f64,
    f64,
    Option<(f64, f64, Option<f64>)>,
);

/// reconstruct_native(sinogram, theta, method, filter_name, iterations, non_negative, truth)
///
/// Backs `aperture.tomography.reconstruct`.
#[pyfunction]
#[pyo3(signature = (sinogram, theta=None, method="fbp", filter_name="ramp", iterations=None, non_negative=false, truth=None))]
#[allow(clippy::too_many_arguments)]
pub fn reconstruct_native(
    py: Python<'_>,
    sinogram: AnyArray<'_>,
    theta: Option<AnyArray<'_>>,
    method: &str,
    filter_name: &str,
    iterations: Option<usize>,
    non_negative: bool,
    truth: Option<AnyArray<'_>>,
) -> PyResult<Reconstructed> {
    let sino = array2("sinogram", &sinogram)?;
    let angles = angles(theta, sino.ncols(), 180.0)?;
    let mut solver = Solver::new(method_of(method)?);
    solver.filter = filter_of(filter_name)?;
    solver.non_negative = non_negative;
    if let Some(it) = iterations {
        solver.iterations = it;
    }
    let truth = truth.map(|t| array2("truth", &t)).transpose()?;
    let (rec, seconds, quality) = compute(py, move || {
        let start = std::time::Instant::now();
        let rec = solver.run(&sino, &angles)?;
        let seconds = start.elapsed().as_secs_f64();
        let quality = truth
            .as_ref()
            .map(|t| Quality::of(&rec.image, t))
            .transpose()?;
        Ok((rec, seconds, quality))
    })?;
    let q = quality.map(|q| (q.psnr_db, q.rms_error, q.ssim));
    Ok((
        out2(py, rec.image),
        rec.iterations,
        rec.residual,
        seconds,
        q,
    ))
}
