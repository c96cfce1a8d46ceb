//! Registration: the translation of each low-resolution frame relative to a
//! reference frame, in low-resolution pixels.
//!
//! # Convention (written once, tested in `tests/registration.rs`)
//! - `+x` is the column index increasing, `+y` the row index increasing
//!   (arrays are `[row][column] = [y][x]`, as everywhere in the crate).
//! - An estimate `s = (shift_x_px, shift_y_px)` of `moved` against
//!   `reference` means the content moved by `+s`:
//!   `moved(x, y) ≈ reference(x − s_x, y − s_y)`. A bright point at column 10
//!   in the reference and at column 12.5 in the frame gives `shift_x_px = 2.5`.
//!   [`fourier_shift`] makes exactly such a frame.
//! - Phase-correlation shifts are circular: they are reported in
//!   `(−n/2, n/2]` along each axis of an `n`-sample frame.
//!
//! # Methods
//! - **Centre of mass** ([`centre_of_mass`]), the text's choice (Brady
//!   §10.4): the difference of the intensity centroids of the two frames,
//!   after an optional background subtraction ([`Background`]). It is exact
//!   for an isolated object that stays inside both frames, and biased by
//!   anything that enters or leaves the field.
//! - **Phase correlation** ([`PhaseCorrelator`]): both frames have their
//!   mean removed and are multiplied by a separable Hann window
//!   `w(j) = sin²(π(j + ½)/n)` (optional), their cross-power spectrum
//!   `P = F_m·F_r*` is normalised to unit magnitude (phase normalisation,
//!   optional) and its inverse DFT, the correlation surface
//!   `c(x) = Σ_u P(u)·exp(+i2πu·x/n)`, peaks at `x = s`. The integer peak is
//!   refined by evaluating `c` on a fine grid around it with a
//!   matrix-multiply DFT (Guizar-Sicairos, Thurman & Fienup, Opt. Lett. 33,
//!   156 (2008)): `c(y_k, x_l) = Σ_{u,v} E_y[k][v]·P[v][u]·E_x[l][u]`, two
//!   small matrix products instead of an FFT of an `upsample`-times larger
//!   array. The fine grid is searched in two stages: first at a step of
//!   `1/⌈√upsample⌉` px over ±0.75 px around the integer peak, then at
//!   `1/upsample` px over ±0.75 of the first step around the first result.
//!   This reaches the same `1/upsample` grid as one ±0.75 px stage (the
//!   paper's 1.5 px window) at about a tenth of the cost for `upsample = 100`;
//!   on a noise-free integer or grid-aligned shift the result is exact.
//!
//! # Reporting failures
//! Registration can fail grossly (a featureless crop, a periodic texture,
//! frames that do not overlap). Such failures are reported in
//! [`Registration::reliable`] and [`Registration::issue`], never hidden:
//! a constant frame is [`Issue::Featureless`]; a correlation peak that does
//! not stand out of the surface is [`Issue::LowPeak`]; a second peak nearly
//! as high as the first is [`Issue::Ambiguous`]. A featureless *reference*
//! is an error, since nothing can be registered against it.
//!
//! # Layout
//! - `centre_of_mass`: centroids and their difference ([`centre_of_mass()`]).
//! - `phase`: the phase correlator ([`PhaseCorrelator`]) (plans, window, band limit, the
//!   integer peak and its reliability checks).
//! - `refine` (private): the matrix-multiply DFT refinement of the peak and
//!   the peak statistics.
//! - `fourier_shift`: the exact circular sub-pixel translation
//!   ([`fourier_shift()`]) the tests and examples build shifted frames with.

mod centre_of_mass;
mod fourier_shift;
mod phase;
mod refine;

pub use centre_of_mass::{centre_of_mass, centroid_px, Background};
pub use fourier_shift::fourier_shift;
pub use phase::{phase_correlation, PhaseCorrelation, PhaseCorrelator};

use crate::error::{Error, Result};
use ndarray::Array2;
use rayon::prelude::*;

/// Why a registration is not reliable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Issue {
    /// The frame (after background removal) is constant: it holds no
    /// feature to register on. The shift is reported as 0.
    Featureless,
    /// The correlation peak does not stand out of the correlation surface
    /// (peak-to-noise ratio below [`PhaseCorrelation::min_peak_to_noise`]).
    LowPeak,
    /// A second, separate correlation peak is nearly as high as the first
    /// (ratio above [`PhaseCorrelation::max_second_peak_ratio`]), e.g. on a
    /// periodic texture: the shift may be off by a whole period.
    Ambiguous,
    /// Centre of mass only: the two frames hold different amounts of light
    /// above the background (ratio below [`MIN_MASS_RATIO`]), so content has
    /// entered or left the field and the centroids are biased.
    MassMismatch,
}

/// The estimated translation of one frame relative to the reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Registration {
    /// Shift along x (columns), in pixels; content moved by `+shift_x_px`.
    pub shift_x_px: f64,
    /// Shift along y (rows), in pixels; content moved by `+shift_y_px`.
    pub shift_y_px: f64,
    /// Quality of the match in `[0, 1]`. Phase correlation: the height of
    /// the refined correlation peak, `|c(s)|/n_pixels` with phase
    /// normalisation (1 for a pure circular shift), or the windowed
    /// correlation coefficient `|c(s)|/(n_pixels·‖m‖·‖r‖)` without it.
    /// Centre of mass: the smaller over the larger of the two frames' light
    /// above the background (1 when no light entered or left).
    pub peak: f64,
    /// Phase correlation: the integer correlation peak over the RMS of the
    /// surface away from it (unrelated noise frames stay below about 9, see
    /// [`PhaseCorrelation::min_peak_to_noise`]). 0 for centre of mass.
    pub peak_to_noise: f64,
    /// Phase correlation: the highest value of the integer correlation
    /// surface more than [`PEAK_EXCLUSION_PX`] px (scaled by the band limit)
    /// from the peak, over the
    /// peak. 0 for centre of mass.
    pub second_peak_ratio: f64,
    /// Whether the estimate passed the checks of its method.
    pub reliable: bool,
    /// Why it did not, when it did not.
    pub issue: Option<Issue>,
}

impl Registration {
    /// Radial size of the shift, `√(s_x² + s_y²)`, in pixels.
    pub fn magnitude_px(&self) -> f64 {
        self.shift_x_px.hypot(self.shift_y_px)
    }

    pub(super) fn featureless() -> Self {
        Registration {
            shift_x_px: 0.0,
            shift_y_px: 0.0,
            peak: 0.0,
            peak_to_noise: 0.0,
            second_peak_ratio: 0.0,
            reliable: false,
            issue: Some(Issue::Featureless),
        }
    }
}

/// Half-width (in pixels, along each axis) of the neighbourhood of the
/// integer correlation peak left out when measuring the noise floor and the
/// second peak: it holds the peak's own sub-pixel spread. With a band limit
/// `b < 1` the peak is `1/b` times wider and so is the neighbourhood
/// (`⌈PEAK_EXCLUSION_PX/b⌉`).
pub const PEAK_EXCLUSION_PX: usize = 3;

/// Centre of mass: the smallest accepted ratio of the two frames' light
/// above the background before the estimate is flagged
/// [`Issue::MassMismatch`].
pub const MIN_MASS_RATIO: f64 = 0.9;

pub(super) fn same_shape(field: &str, reference: &Array2<f64>, frame: &Array2<f64>) -> Result<()> {
    if reference.dim() != frame.dim() {
        return Err(Error::invalid(
            field,
            format!("shape {:?}", frame.dim()),
            format!(
                "every frame must have the reference's shape {:?}; crop or pad the frames to one size",
                reference.dim()
            ),
        ));
    }
    Ok(())
}

pub(super) fn is_flat(image: &Array2<f64>) -> bool {
    let (lo, hi) = image
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    hi - lo <= 1e-12 * hi.abs().max(lo.abs())
}

pub(super) fn featureless_reference() -> Error {
    Error::invalid(
        "reference",
        "a constant frame",
        "the reference frame holds no feature to register against; choose a textured frame or crop",
    )
}

/// A registration method, for choosing one at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Difference of intensity centroids ([`centre_of_mass`]).
    CentreOfMass(Background),
    /// Phase correlation with sub-pixel refinement ([`PhaseCorrelator`]).
    PhaseCorrelation(PhaseCorrelation),
}

impl Default for Method {
    fn default() -> Self {
        Method::PhaseCorrelation(PhaseCorrelation::default())
    }
}

/// Registers every frame against `reference` with `method`, in parallel
/// across frames; the result has one [`Registration`] per frame, in order.
///
/// # Errors
/// As [`centre_of_mass`] or [`PhaseCorrelator::register_all`], naming the
/// offending frame.
pub fn register_all(
    reference: &Array2<f64>,
    frames: &[Array2<f64>],
    method: Method,
) -> Result<Vec<Registration>> {
    match method {
        Method::PhaseCorrelation(opts) => {
            PhaseCorrelator::new(reference, opts)?.register_all(frames)
        }
        Method::CentreOfMass(bg) => frames
            .par_iter()
            .enumerate()
            .map(|(i, f)| {
                same_shape(&format!("frames[{i}]"), reference, f)?;
                centre_of_mass(reference, f, bg)
            })
            .collect(),
    }
}
