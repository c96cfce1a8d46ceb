//! Restoration with a known PSF, in scikit-image's argument order
//! (`image, psf, …`); each returns a new float64 array of the image's shape.
//!
//! Conventions (the library's `aperture::restore`): the image and the PSF
//! share one pixel pitch; the PSF may be smaller than the image, is centred
//! at `[rows//2, cols//2]` of its own array and is scaled to unit sum; the
//! blur is a circular convolution unless `boundary` says otherwise
//! ("taper": edges blended into their blur over the PSF's half-width,
//! "mirror": the even extension restored and cropped, four times the work).

use crate::arrays::{image, out2, AnyArray};
use crate::errors::{compute, invalid, Failure};
use crate::optics::precision_keyword;
use aperture::restore::{
    convolve_periodic_in, Boundary, Deconvolver, NoiseLevel, Precision, RichardsonLucy,
    SignalPrior, TotalVariation, Wiener,
};
use aperture::superres::estimate_noise_sigma;
use ndarray::Array2;
use numpy::PyArray2;
use pyo3::prelude::*;

fn boundary(name: &str, psf: &Array2<f64>, image: &Array2<f64>) -> Result<Boundary, Failure> {
    match name {
        "periodic" => Ok(Boundary::Periodic),
        "mirror" => Ok(Boundary::Mirror),
        "taper" => {
            let half = (psf.nrows().max(psf.ncols()) / 2).max(1);
            let cap = (image.nrows().min(image.ncols()) / 2).max(1);
            Ok(Boundary::Taper {
                width_px: half.min(cap),
            })
        }
        other => Err(invalid(
            "boundary",
            format!("'{other}'"),
            "use 'periodic', 'taper' or 'mirror'",
        )),
    }
}

fn inputs(
    image_in: &AnyArray<'_>,
    psf_in: &AnyArray<'_>,
) -> Result<(Array2<f64>, Array2<f64>), Failure> {
    let img = image("image", image_in)?;
    let psf = image("psf", psf_in)?;
    if psf.nrows() > img.nrows() || psf.ncols() > img.ncols() {
        return Err(invalid(
            "psf",
            format!("shape {:?}", psf.dim()),
            &format!(
                "the PSF may not be larger than the image {:?}; crop it around its centre",
                img.dim()
            ),
        ));
    }
    if psf.iter().any(|v| *v < 0.0) || psf.sum() <= 0.0 {
        return Err(invalid(
            "psf",
            "negative samples or zero sum",
            "give a non-negative PSF with a positive sum",
        ));
    }
    Ok((img, psf))
}

fn run(
    py: Python<'_>,
    image_in: AnyArray<'_>,
    psf_in: AnyArray<'_>,
    boundary_name: String,
    make: impl FnOnce(&Array2<f64>, &Array2<f64>, Boundary) -> Result<Box<dyn Deconvolver + Send>, Failure>
        + Send,
) -> PyResult<Py<PyArray2<f64>>> {
    let (img, psf) = inputs(&image_in, &psf_in)?;
    let out = compute(py, move || {
        let b = boundary(&boundary_name, &psf, &img)?;
        let method = make(&img, &psf, b)?;
        Ok(method.restore(&img, &psf)?.0)
    })?;
    Ok(out2(py, out))
}

/// wiener(image, psf, balance=None, prior="spectrum", noise_sigma=None, boundary="periodic", precision="f64") -> ndarray
///
/// Wiener deconvolution W = H*·S_f / (|H|²·S_f + S_n) (N. Wiener 1949;
/// Gonzalez & Woods, Digital Image Processing, ch. 5).
///
/// prior="spectrum" (default): the signal spectrum S_f is a power law
/// A·f^(−β) fitted to the measured image itself (natural scenes fall as
/// f^(−2): Field, JOSA A 4, 2379 (1987)); the noise S_n is white with the
/// variance noise_sigma² (default: estimated from the image by the
/// Haar-wavelet MAD of aperture.superres), times `balance` (default 1, the
/// Wiener optimum; above 1 smoother, below 1 sharper).
/// prior="flat": the constant noise-to-signal filter H*/(|H|² + balance),
/// scikit-image's `wiener` with a unit-impulse regulariser; `balance` is
/// required. precision="f32" runs the transforms in single precision
/// (images in and out float64; restored PSNR within 0.01 dB of f64).
///
/// Example:
///     >>> restored = aperture.wiener(blurred, psf)             # fitted prior
///     >>> restored = aperture.wiener(blurred, psf, 1e-3, prior="flat")
#[pyfunction]
#[pyo3(signature = (image, psf, balance=None, prior="spectrum", noise_sigma=None, boundary="periodic", precision=None))]
#[allow(clippy::too_many_arguments)]
pub fn wiener(
    py: Python<'_>,
    image: AnyArray<'_>,
    psf: AnyArray<'_>,
    balance: Option<f64>,
    prior: &str,
    noise_sigma: Option<f64>,
    boundary: &str,
    precision: Option<&str>,
) -> PyResult<Py<PyArray2<f64>>> {
    let precision = precision_keyword(precision, Precision::F64)?;
    let prior = prior.to_string();
    run(py, image, psf, boundary.to_string(), move |img, _psf, b| {
        let filter = match prior.as_str() {
            "flat" => {
                let k = balance.ok_or_else(|| {
                    invalid(
                        "balance",
                        "None",
                        "prior='flat' needs balance = K, the noise-to-signal ratio (e.g. 1e-3)",
                    )
                })?;
                Wiener::flat(k)
            }
            "spectrum" => {
                let scale = balance.unwrap_or(1.0);
                if !(scale.is_finite() && scale > 0.0) {
                    return Err(invalid("balance", scale, "with prior='spectrum' balance scales the noise variance: give a number > 0"));
                }
                let sigma = match noise_sigma {
                    Some(s) if s.is_finite() && s >= 0.0 => s,
                    Some(s) => {
                        return Err(invalid(
                            "noise_sigma",
                            s,
                            "give the noise standard deviation, >= 0",
                        ))
                    }
                    None => estimate_noise_sigma(std::slice::from_ref(img))?,
                };
                Wiener::new(
                    SignalPrior::FitPowerLaw,
                    NoiseLevel::Variance(scale * sigma * sigma),
                )
            }
            other => {
                return Err(invalid(
                    "prior",
                    format!("'{other}'"),
                    "use 'spectrum' or 'flat'",
                ))
            }
        };
        Ok(Box::new(filter.boundary(b).precision(precision)))
    })
}

/// richardson_lucy(image, psf, num_iter=50, boundary="periodic", precision="f64") -> ndarray
///
/// Richardson–Lucy deconvolution, the maximum-likelihood estimate under
/// Poisson noise: x ← x · (ĥ ⊛ (y / (h ⊛ x))), ĥ the flipped PSF
/// (Richardson, JOSA 62, 55 (1972); Lucy, AJ 79, 745 (1974)). Starts from
/// the flat image at the measured mean (after one iteration any constant
/// start gives the same iterate), keeps the flux, stays non-negative
/// (negative samples are set to 0 first). Matches
/// skimage.restoration.richardson_lucy(image, psf, num_iter, clip=False)
/// wherever zero-padded and circular convolution agree. precision="f32"
/// runs the transforms in single precision (estimate and sums in float64).
///
/// Example:
///     >>> restored = aperture.richardson_lucy(blurred, psf, num_iter=30)
#[pyfunction]
#[pyo3(signature = (image, psf, num_iter=50, boundary="periodic", precision=None))]
pub fn richardson_lucy(
    py: Python<'_>,
    image: AnyArray<'_>,
    psf: AnyArray<'_>,
    num_iter: usize,
    boundary: &str,
    precision: Option<&str>,
) -> PyResult<Py<PyArray2<f64>>> {
    let precision = precision_keyword(precision, Precision::F64)?;
    run(py, image, psf, boundary.to_string(), move |_, _, b| {
        let rl = RichardsonLucy::new(num_iter).boundary(b);
        Ok(Box::new(rl.precision(precision)))
    })
}

/// tv_deconvolve(image, psf, weight, num_iter=300, boundary="periodic", precision="f64") -> ndarray
///
/// Total-variation regularised deconvolution,
/// min_x ½‖h ⊛ x − y‖² + weight·TV(x) (isotropic TV), by the primal–dual
/// algorithm of Chambolle & Pock (J. Math. Imaging Vis. 40, 120 (2011)).
/// `weight` is in the image's units: about the noise standard deviation is
/// a good start. precision="f32" runs the transforms and the Fourier-domain
/// step in single precision (fields and sums in float64; restored PSNR
/// within 0.01 dB of f64).
///
/// Example:
///     >>> restored = aperture.tv_deconvolve(blurred, psf, weight=0.01)
#[pyfunction]
#[pyo3(signature = (image, psf, weight, num_iter=300, boundary="periodic", precision=None))]
pub fn tv_deconvolve(
    py: Python<'_>,
    image: AnyArray<'_>,
    psf: AnyArray<'_>,
    weight: f64,
    num_iter: usize,
    boundary: &str,
    precision: Option<&str>,
) -> PyResult<Py<PyArray2<f64>>> {
    let precision = precision_keyword(precision, Precision::F64)?;
    run(py, image, psf, boundary.to_string(), move |_, _, b| {
        let tv = TotalVariation::new(weight, num_iter).boundary(b);
        Ok(Box::new(tv.precision(precision)))
    })
}

/// convolve(image, psf, precision="f64") -> ndarray
///
/// The circular convolution h ⊛ x that the restorations invert (the PSF
/// centred at [rows//2, cols//2] of its array, scaled to unit sum): the
/// forward model for building test problems. precision="f32" runs the
/// transforms in single precision (within 1e-6 of the f64 peak).
///
/// Example:
///     >>> blurred = aperture.convolve(scene, psf)
#[pyfunction]
#[pyo3(signature = (image, psf, precision=None))]
pub fn convolve(
    py: Python<'_>,
    image: AnyArray<'_>,
    psf: AnyArray<'_>,
    precision: Option<&str>,
) -> PyResult<Py<PyArray2<f64>>> {
    let precision = precision_keyword(precision, Precision::F64)?;
    let (img, psf) = inputs(&image, &psf)?;
    let out = compute(py, move || Ok(convolve_periodic_in(&img, &psf, precision)?))?;
    Ok(out2(py, out))
}
