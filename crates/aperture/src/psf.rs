//! Incoherent point-spread functions: monochromatic by FFT, polychromatic by
//! MFT onto one common image grid, and their metrics.
//!
//! Normalisation: a [`Psf`] has unit sum over its grid. Its image-plane sample
//! is `λN/Q` (FFT, `Q` the padding). The Strehl ratio is the intensity at the
//! ideal image point (the grid centre, the chief ray) over the peak of the
//! aberration-free PSF of the same pupil amplitude; for a non-negative
//! amplitude that peak is on axis, so per wavelength
//! `S = |Σ A·e^{i2πW}|² / (Σ A)²` exactly (no second transform).
//! `energy_in_grid` is the fraction of the pupil's energy the grid holds: for
//! the MFT it is measured (Parseval); for the periodic FFT window it is the
//! geometric estimate of [`crate::pupil::sampling::geometric_energy_in_window`]
//! less the edge-diffraction tail of [`crate::pupil::sampling::diffraction_tail_fraction`].

use crate::error::Result;
use crate::fft::Precision;
use crate::grid::{Grid, Plane};
use crate::propagation::mft::Mft;
use crate::propagation::{FocusPlan, FocusWork, SeparableField};
use crate::pupil::sampling::{
    check_phase_sampling, diffraction_tail_fraction, fft_image_sample_m, max_phase_step_waves,
    padded_size, undersampled,
};
use crate::pupil::SampledPupil;
use crate::system::System;
use ndarray::Array2;
use num_complex::Complex64;

/// Largest workspace [`PsfEngine::psf`] keeps for a later call.
const SPARE_WORK_MAX_BYTES: usize = 256 << 20;

/// Most bytes of workspaces kept between calls, all shapes together.
const SPARE_WORK_POOL_BYTES: usize = 256 << 20;

/// Workspaces of [`PsfEngine::psf`] and [`PsfEngine::with_psf`] returned by
/// earlier calls, with their precision and bytes, oldest first. A later PSF
/// reuses one instead of allocating and zeroing its buffers again (half the
/// time of a 512-sample PSF; in the nominal EDOF study, whose banks each have
/// their own pupil sampling, fresh workspaces cost 3.8 s of kernel time
/// against 6 s of computing, BENCHMARKS.md session 17): a workspace serves
/// any plan of its precision, because every path of
/// [`PsfEngine::psf_into`] grows the buffers it needs, uses exactly the
/// slices of its shape and writes what it reads (as through focus's reuse of
/// one workspace over many planes already relies on). Shared by the
/// threads, because a PSF's own transforms run on rayon and a thread waiting
/// for them may start another PSF, which then needs a second workspace.
static SPARE_WORK: std::sync::Mutex<Vec<(Precision, usize, FocusWork)>> =
    std::sync::Mutex::new(Vec::new());

/// A sampled incoherent PSF.
#[derive(Debug, Clone)]
pub struct Psf {
    /// Intensity, unit sum, `[y][x]`, centre at `[m/2, m/2]`.
    pub data: Array2<f64>,
    /// Image-plane grid (metres).
    pub grid: Grid,
    /// Strehl ratio (see the module doc).
    pub strehl: f64,
    /// Fraction of the pupil energy inside the grid.
    pub energy_in_grid: f64,
    /// Reference wavelength (metres), for normalised frequencies.
    pub reference_wavelength_m: f64,
    /// Working f-number.
    pub f_number: f64,
    /// Non-fatal sampling problems found.
    pub warnings: Vec<String>,
}

/// Strehl ratio `|Σ A·e^{i2πW}|²/(Σ A)²` of a sampled pupil field.
pub fn strehl_of_field(field: &[Complex64], amplitude_sum: f64) -> f64 {
    strehl_of_sum(field.iter().sum(), amplitude_sum)
}

/// Strehl ratio `|s|²/(Σ A)²` from the field sum `s = Σ A·e^{i2πW}`.
pub fn strehl_of_sum(s: Complex64, amplitude_sum: f64) -> f64 {
    if amplitude_sum > 0.0 {
        s.norm_sqr() / (amplitude_sum * amplitude_sum)
    } else {
        0.0
    }
}

/// Standard warnings of a PSF computation.
pub fn sampling_warnings(padding: f64, energy_in_grid: f64) -> Vec<String> {
    let mut w = Vec::new();
    if padding < 2.0 {
        w.push(format!(
            "padding Q = {padding} < 2: the PSF intensity is not Nyquist-sampled and its MTF is aliased; use padding >= 2"
        ));
    }
    if energy_in_grid < 0.99 {
        w.push(format!(
            "energy_in_grid = {energy_in_grid:.4} < 0.99: the PSF spills out of its grid; raise pupil_samples (the FFT window is pupil_samples·λN wide)"
        ));
    }
    w
}

/// Reusable state for computing many monochromatic PSFs of one sampled pupil.
pub struct PsfEngine<'a> {
    pupil: &'a SampledPupil,
    plan: FocusPlan,
    wavelength_m: f64,
    f_number: f64,
    padding: f64,
    tail: f64,
    /// `A·exp(i2πW)` at phase scale 1, made on first use and reused by every plane.
    base_field: std::sync::OnceLock<Vec<Complex64>>,
    /// `(Σ|A|², Σ A)`, made on first use.
    sums: std::sync::OnceLock<(f64, f64)>,
    /// The phase-step bound of [`PsfEngine::resolved_by_bound`], made on first use.
    step_bound: std::sync::OnceLock<StepBound>,
}

/// What bounds the largest phase step of `scale·W + w20·ρ²` between
/// neighbouring samples without a scan: by the triangle inequality it is at
/// most `|scale|·s_W + |w20|·s_ρ²` (`s_W` the largest step of `W` between
/// transmitting neighbours, `s_ρ²` that of `x²` between any neighbours), up to
/// the rounding of the phase values, a few ulp of `|scale|·max|W| + 2|w20|·max x²`.
#[derive(Debug, Clone, Copy)]
struct StepBound {
    step_w: f64,
    max_w: f64,
    step_r2: f64,
    max_r2: f64,
}

impl<'a> PsfEngine<'a> {
    /// Plans the FFT for `pupil` with padding `q`.
    ///
    /// # Errors
    /// As [`FocusPlan::new`].
    pub fn new(pupil: &'a SampledPupil, q: f64, wavelength_m: f64, f_number: f64) -> Result<Self> {
        Self::new_in(pupil, q, wavelength_m, f_number, Precision::F64)
    }

    /// As [`PsfEngine::new`], with the FFTs in `precision` (the pupil field,
    /// the Strehl ratio and the output stay `f64`).
    ///
    /// # Errors
    /// As [`FocusPlan::new`].
    pub fn new_in(
        pupil: &'a SampledPupil,
        q: f64,
        wavelength_m: f64,
        f_number: f64,
        precision: Precision,
    ) -> Result<Self> {
        let n = pupil.n();
        let plan = FocusPlan::with_precision(n, padded_size(n, q), precision)?;
        Ok(Self::with_plan(pupil, plan, q, wavelength_m, f_number))
    }

    /// As [`PsfEngine::new`] with an existing plan (plans are cheap to clone).
    /// The plan must be for `pupil.n()` samples; `q` is only reported.
    pub fn with_plan(
        pupil: &'a SampledPupil,
        plan: FocusPlan,
        q: f64,
        wavelength_m: f64,
        f_number: f64,
    ) -> Self {
        let n = pupil.n();
        PsfEngine {
            pupil,
            plan,
            wavelength_m,
            f_number,
            padding: q,
            tail: diffraction_tail_fraction(pupil, 0.5 * n as f64),
            base_field: std::sync::OnceLock::new(),
            sums: std::sync::OnceLock::new(),
            step_bound: std::sync::OnceLock::new(),
        }
    }

    /// `A·exp(i2πW)` at phase scale 1 (made once).
    fn base_field(&self) -> &[Complex64] {
        self.base_field.get_or_init(|| {
            let n = self.pupil.n();
            let mut f = vec![Complex64::default(); n * n];
            self.pupil.field_into(1.0, 0.0, &mut f);
            f
        })
    }

    /// The separable defocus factor `e_j = exp(i2πW20·c_j²)`: at scale 1,
    /// `exp(i2πW20(x²+y²)) = e(x)·e(y)`, so a plane costs two complex
    /// products per sample instead of a sincos.
    fn defocus_factors(&self, w20: f64) -> Vec<Complex64> {
        let two_pi = 2.0 * std::f64::consts::PI;
        let c = &self.pupil.coords;
        c.iter()
            .map(|c| Complex64::from_polar(1.0, two_pi * w20 * c * c))
            .collect()
    }

    /// True when the bound of [`StepBound`] proves every phase step ≤ 0.5
    /// wave, so the scan of [`max_phase_step_waves`] would pass; false means
    /// "scan" (also for non-finite inputs, whose comparisons fail).
    fn resolved_by_bound(&self, scale: f64, w20: f64) -> bool {
        let b = self.step_bound.get_or_init(|| {
            let w = self.pupil.phase_waves.iter();
            let c2: Vec<f64> = self.pupil.coords.iter().map(|c| c * c).collect();
            StepBound {
                step_w: max_phase_step_waves(self.pupil, 1.0, 0.0),
                max_w: w.fold(0.0, |a: f64, v| a.max(v.abs())),
                step_r2: c2.windows(2).fold(0.0, |a, p| a.max((p[1] - p[0]).abs())),
                max_r2: c2.iter().fold(0.0, |a, v| a.max(*v)),
            }
        });
        let (s, w) = (scale.abs(), w20.abs());
        // the phase values are rounded a few ulp of their size: 1e-12 of it is generous
        let rounding = 1e-12 * (1.0 + s * b.max_w + 2.0 * w * b.max_r2);
        (s * b.step_w + w * b.step_r2) * (1.0 + 1e-12) + rounding <= 0.5
    }

    /// The FFT plan.
    pub fn plan(&self) -> &FocusPlan {
        &self.plan
    }

    /// Image grid of the PSFs.
    pub fn grid(&self) -> Grid {
        let m = self.plan.m();
        Grid::centred(
            m,
            fft_image_sample_m(self.wavelength_m, self.f_number, self.plan.n(), m),
            Plane::Image,
        )
    }

    /// PSF with an extra defocus `w20` (waves), phase scaled by `scale`.
    /// Writes the unit-sum intensity into `out` and returns (Strehl, energy in grid).
    ///
    /// # Errors
    /// [`crate::Error::Undersampled`] when the phase is not resolved.
    pub fn psf_into(
        &self,
        scale: f64,
        w20: f64,
        work: &mut FocusWork,
        out: &mut [f64],
        parallel: bool,
    ) -> Result<(f64, f64)> {
        self.psf_mtf_into(scale, w20, work, out, None, parallel)
    }

    /// As [`PsfEngine::psf_into`], and with `mtf_out` the PSF's MTF
    /// ([`FocusPlan::mtf_real`] of `out`) in the same pipeline, equal to the
    /// bit. At phase scale 1 the field, PSF and MTF run fused
    /// ([`FocusPlan::psf_mtf_separable`]).
    ///
    /// # Errors
    /// As [`PsfEngine::psf_into`].
    pub fn psf_mtf_into(
        &self,
        scale: f64,
        w20: f64,
        work: &mut FocusWork,
        out: &mut [f64],
        mtf_out: Option<&mut [f64]>,
        parallel: bool,
    ) -> Result<(f64, f64)> {
        let real = self.pupil.is_real(w20);
        let n = self.pupil.n();
        // The FFT window is n·λN wide and a resolved phase (steps ≤ 0.5 wave,
        // i.e. |∇W| ≤ n/4 per normalised unit) puts every ray intercept
        // 2λN·∇W inside it, so only the diffraction tail can spill.
        // The bound decides as the scan would whenever it passes; else scan.
        if !real && !self.resolved_by_bound(scale, w20) {
            let step = max_phase_step_waves(self.pupil, scale, w20);
            if step > 0.5 {
                return Err(undersampled(n, step));
            }
        }
        let m = self.plan.m();
        let (energy, amplitude_sum) = *self
            .sums
            .get_or_init(|| (self.pupil.energy(), self.pupil.amplitude_sum()));
        if energy.is_nan() || energy <= 0.0 {
            return Err(crate::Error::invalid(
                "pupil",
                "no transmission",
                "the pupil transmits nothing: check the mask or the obscuration",
            ));
        }
        let strehl = if real {
            let amp = self.pupil.amplitude.as_slice().unwrap_or(&[]);
            // unit sum by Parseval: Σ|E|² = M²·Σ|A|²
            self.plan
                .intensity_real(amp, 1.0 / ((m * m) as f64 * energy), work, out, parallel);
            if let Some(t) = mtf_out {
                self.plan.mtf_real(out, work, t, parallel);
            }
            1.0
        } else if scale == 1.0 {
            let e = self.defocus_factors(w20);
            let field = SeparableField {
                base: self.base_field(),
                e: &e,
            };
            let scale = 1.0 / ((m * m) as f64 * energy);
            let sum = self
                .plan
                .psf_mtf_separable(field, scale, work, out, mtf_out, parallel);
            strehl_of_sum(sum, amplitude_sum)
        } else {
            let mut field = std::mem::take(&mut work.field);
            field.resize(n * n, Complex64::default());
            self.pupil.field_into(scale, w20, &mut field);
            self.plan
                .intensity(&field, 1.0 / ((m * m) as f64 * energy), work, out, parallel);
            let s = strehl_of_field(&field, amplitude_sum);
            work.field = field;
            if let Some(t) = mtf_out {
                self.plan.mtf_real(out, work, t, parallel);
            }
            s
        };
        let eig = 1.0 - self.tail;
        Ok((strehl, eig.max(0.0)))
    }

    /// A full [`Psf`] with an extra defocus.
    ///
    /// # Errors
    /// As [`PsfEngine::psf_into`].
    pub fn psf(&self, w20: f64) -> Result<Psf> {
        let m = self.plan.m();
        let mut out = vec![0.0; m * m];
        let (strehl, eig) = self.with_work(|work| self.psf_into(1.0, w20, work, &mut out, true))?;
        let data = Array2::from_shape_vec((m, m), out).unwrap_or_else(|_| Array2::zeros((m, m)));
        Ok(Psf {
            data,
            grid: self.grid(),
            strehl,
            energy_in_grid: eig,
            reference_wavelength_m: self.wavelength_m,
            f_number: self.f_number,
            warnings: sampling_warnings(self.padding, eig),
        })
    }

    /// `reduce` applied to the data of [`PsfEngine::psf`] (the same unit-sum
    /// intensity, bit for bit, `M×M` row-major, centre at `[M/2, M/2]`),
    /// computed in a pooled workspace and image, with the Strehl ratio. For
    /// callers that reduce each PSF at once (fold it into a scene's period,
    /// sample it) and would otherwise fault in a fresh `M²` array per PSF.
    ///
    /// # Errors
    /// As [`PsfEngine::psf_into`].
    pub fn with_psf<R>(&self, w20: f64, reduce: impl FnOnce(&[f64]) -> R) -> Result<(R, f64)> {
        let m = self.plan.m();
        self.with_work(|work| {
            let mut out = std::mem::take(&mut work.image);
            out.resize(m * m, 0.0);
            let result = self.psf_into(1.0, w20, work, &mut out, true);
            let reduced = result.map(|(strehl, _)| (reduce(&out), strehl));
            work.image = out;
            reduced
        })
    }

    /// Runs `f` with the largest spare workspace of the plan's precision
    /// ([`SPARE_WORK`]; a new one if there is none), returned to the pool
    /// afterwards when not too large.
    fn with_work<R>(&self, f: impl FnOnce(&mut FocusWork) -> R) -> R {
        let precision = self.plan.precision();
        let spare = {
            let mut pool = SPARE_WORK.lock().unwrap_or_else(|e| e.into_inner());
            let largest = (0..pool.len())
                .filter(|&i| pool[i].0 == precision)
                .max_by_key(|&i| pool[i].1);
            largest.map(|i| pool.remove(i).2)
        };
        let mut work = spare.unwrap_or_else(|| self.plan.workspace());
        let r = f(&mut work);
        let bytes = work.bytes();
        if bytes <= SPARE_WORK_MAX_BYTES {
            let evicted = {
                let mut pool = SPARE_WORK.lock().unwrap_or_else(|e| e.into_inner());
                pool.push((precision, bytes, work));
                let mut total: usize = pool.iter().map(|e| e.1).sum();
                let mut evicted = Vec::new();
                while total > SPARE_WORK_POOL_BYTES {
                    let e = pool.remove(0);
                    total -= e.1;
                    evicted.push(e);
                }
                evicted
            };
            drop(evicted);
        }
        r
    }
}

/// Image grid of the polychromatic PSF: sample `λ_min·N/Q` and `M = n·Q`
/// samples, i.e. the FFT grid of the shortest wavelength. A wider window would
/// show that wavelength's replica: the PSF of an `n`-sample pupil repeats every
/// `n·λN`. Longer wavelengths are truncated at the window edge, which the
/// measured `energy_in_grid` reports.
pub fn polychromatic_grid(system: &System) -> Grid {
    let s = &system.spectrum;
    let lmin = s
        .wavelengths_m
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let n = system.sampling.pupil_samples;
    let dx = lmin * system.f_number / system.sampling.padding;
    Grid::centred(padded_size(n, system.sampling.padding), dx, Plane::Image)
}

/// PSF of one wavelength on a given image grid by MFT, in energy per pixel
/// (fraction of the pupil energy; sums to the energy in the window).
///
/// # Errors
/// [`crate::Error::Undersampled`] when the phase is not resolved at this wavelength.
pub fn mono_psf_on_grid(
    pupil: &SampledPupil,
    scale: f64,
    w20: f64,
    wavelength_m: f64,
    f_number: f64,
    grid: &Grid,
) -> Result<Array2<f64>> {
    mono_psf_stretched(pupil, scale, w20, wavelength_m, f_number, grid, [1.0, 1.0])
}

/// As [`mono_psf_on_grid`], the pattern stretched by `stretch = [s_x, s_y]`
/// on the image plane: the intensity at `(x, y)` is that of the unstretched
/// PSF at `(x/s_x, y/s_y)`, divided by `s_x·s_y` (energy per pixel kept).
/// It is the PSF of a pupil whose image-space ray bundle spans `1/s` of the
/// numerical aperture `1/(2N)` along each axis (the Fraunhofer kernel
/// `exp(i2π·(L·x + M·y)/λ)` over the bundle's direction cosines L, M;
/// Goodman §6.3 in the Debye form), as an off-axis field of a lens.
///
/// # Errors
/// As [`mono_psf_on_grid`].
pub fn mono_psf_stretched(
    pupil: &SampledPupil,
    scale: f64,
    w20: f64,
    wavelength_m: f64,
    f_number: f64,
    grid: &Grid,
    stretch: [f64; 2],
) -> Result<Array2<f64>> {
    check_phase_sampling(pupil, scale, w20)?;
    let n = pupil.n();
    let q = wavelength_m * f_number / grid.dx;
    let (qx, qy) = (q * stretch[0], q * stretch[1]);
    let mft = Mft::anisotropic(n, grid.cols, [qx, qy], [0.0, 0.0]);
    let mut field = vec![Complex64::default(); n * n];
    pupil.field_into(scale, w20, &mut field);
    let e = mft.forward(&field);
    let norm = 1.0 / ((n as f64 * qx) * (n as f64 * qy) * pupil.energy());
    let m = grid.cols;
    Ok(Array2::from_shape_fn((m, m), |(i, j)| {
        e[i * m + j].norm_sqr() * norm
    }))
}

/// Checks, without propagating, that the pupil phase of `system` (with an
/// extra defocus of up to `max_abs_w20` waves either way) is resolved at
/// every wavelength.
///
/// # Errors
/// Validation errors of the system, or [`crate::Error::Undersampled`].
pub fn check_system_sampling(system: &System, max_abs_w20: f64) -> Result<()> {
    system.validate()?;
    let pupil = system
        .pupil
        .sample(system.sampling.pupil_samples, system.diameter_m());
    if pupil.energy() <= 0.0 {
        return Err(crate::Error::invalid(
            "pupil",
            "no transmission",
            "the pupil transmits nothing: check the mask or the obscuration",
        ));
    }
    let s = &system.spectrum;
    for l in &s.wavelengths_m {
        let scale = s.reference_m / l;
        let planes: &[f64] = if max_abs_w20 == 0.0 {
            &[0.0]
        } else {
            &[-max_abs_w20, 0.0, max_abs_w20]
        };
        for w20 in planes {
            check_phase_sampling(&pupil, scale, w20 * scale)?;
        }
    }
    Ok(())
}

/// The PSF of a system with an extra defocus `w20` (waves at the reference
/// wavelength): FFT for one wavelength, weighted MFT sum on the common grid
/// of [`polychromatic_grid`] for several.
///
/// # Errors
/// Validation errors of the system, or undersampling.
pub fn system_psf(system: &System, w20: f64) -> Result<Psf> {
    system.validate()?;
    let s = &system.spectrum;
    let pupil = system
        .pupil
        .sample(system.sampling.pupil_samples, system.diameter_m());
    if s.is_mono() {
        let engine = PsfEngine::new_in(
            &pupil,
            system.sampling.padding,
            s.wavelengths_m[0],
            system.f_number,
            system.sampling.precision,
        )?;
        let mut psf = engine.psf(w20)?;
        psf.reference_wavelength_m = s.reference_m;
        return Ok(psf);
    }
    let parts: Vec<SpectralPart<'_>> = s
        .wavelengths_m
        .iter()
        .zip(&s.weights)
        .map(|(l, wt)| SpectralPart {
            pupil: &pupil,
            phase_scale: s.reference_m / l,
            wavelength_m: *l,
            weight: *wt,
        })
        .collect();
    spectral_psf(
        &parts,
        w20,
        system.f_number,
        system.sampling.padding,
        s.reference_m,
    )
}

/// One wavelength of an incoherent spectral sum: a sampled pupil whose phase
/// (waves at `reference`) is multiplied by `phase_scale` at this wavelength,
/// the wavelength and its relative weight. A pupil whose phase map was made
/// at this very wavelength (a traced lens's OPD in waves of λ) has
/// `phase_scale = 1`.
#[derive(Debug, Clone, Copy)]
pub struct SpectralPart<'a> {
    /// The sampled pupil of this wavelength.
    pub pupil: &'a SampledPupil,
    /// Factor applied to the pupil's phase (and to the extra defocus).
    pub phase_scale: f64,
    /// Wavelength, metres.
    pub wavelength_m: f64,
    /// Relative weight (> 0).
    pub weight: f64,
}

/// The polychromatic PSF `I(x) = Σ_λ w_λ·I_λ(x) / Σ w_λ`, each `I_λ` in
/// energy per pixel computed by MFT on one common image grid (sample
/// `λ_min·N/Q`, `M = n·Q` samples, as [`polychromatic_grid`]), so that the
/// per-wavelength scaling `x = λN·u` of the Fraunhofer integral is exact
/// (Goodman, *Introduction to Fourier Optics* §6.3; the MFT of Soummer et
/// al. 2007 evaluates any sampling). The result is renormalised to unit sum;
/// the Strehl ratio is the weighted on-axis intensity over the weighted
/// aberration-free one. `w20` is an extra defocus in waves at the
/// reference wavelength, multiplied by each part's `phase_scale`. Every
/// part must have the same pupil size `n`.
///
/// # Errors
/// [`crate::Error::InvalidInput`] for no parts, mismatched pupil sizes or a
/// non-positive weight; [`crate::Error::Undersampled`] when a part's phase
/// is not resolved.
pub fn spectral_psf(
    parts: &[SpectralPart<'_>],
    w20: f64,
    f_number: f64,
    padding: f64,
    reference_m: f64,
) -> Result<Psf> {
    let w20_each: Vec<f64> = parts.iter().map(|p| w20 * p.phase_scale).collect();
    spectral_psf_defocused(parts, &w20_each, f_number, padding, reference_m, [1.0, 1.0])
}

/// As [`spectral_psf`], with each part's extra defocus given on its own:
/// `w20_each[i]` waves (of part `i`'s own wavelength) at the pupil edge,
/// not multiplied by its `phase_scale`. A physical image-plane shift `Δz`
/// common to every wavelength is `w20_each[i] = Δz/(8N²λᵢ)` (Brady §10.2),
/// which is what a traced lens's parts (`phase_scale = 1`) need through
/// focus; [`spectral_psf`] is the case `w20_each[i] = w20·phase_scale[i]`.
///
/// # Errors
/// As [`spectral_psf`], and [`crate::Error::InvalidInput`] when
/// `w20_each` does not have one value per part or a stretch is not positive.
///
/// `image_stretch = [s_x, s_y]` lays every wavelength's pattern out `s`
/// times wider along x and y ([`mono_psf_stretched`]; `[1, 1]`: the
/// paraxial layout). The Strehl ratio is unchanged by it: the
/// aberration-free reference is stretched alike.
pub fn spectral_psf_defocused(
    parts: &[SpectralPart<'_>],
    w20_each: &[f64],
    f_number: f64,
    padding: f64,
    reference_m: f64,
    image_stretch: [f64; 2],
) -> Result<Psf> {
    if let Some(s) = image_stretch.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
        return Err(crate::Error::invalid(
            "image stretch",
            s,
            "the off-axis stretch of the image must be a positive number",
        ));
    }
    if w20_each.len() != parts.len() {
        return Err(crate::Error::invalid(
            "defocus per wavelength",
            w20_each.len(),
            format!("give one W20 per wavelength ({})", parts.len()),
        ));
    }
    let Some(first) = parts.first() else {
        return Err(crate::Error::invalid(
            "wavelengths",
            "[]",
            "give at least one wavelength",
        ));
    };
    let n_px = first.pupil.n();
    if let Some(p) = parts.iter().find(|p| p.pupil.n() != n_px) {
        return Err(crate::Error::invalid(
            "pupil samples",
            p.pupil.n(),
            format!("every wavelength's pupil must have {n_px} samples"),
        ));
    }
    if let Some(p) = parts
        .iter()
        .find(|p| !(p.weight > 0.0 && p.weight.is_finite()))
    {
        return Err(crate::Error::invalid(
            "weights",
            p.weight,
            "every spectral weight must be positive and finite",
        ));
    }
    let lmin = parts
        .iter()
        .map(|p| p.wavelength_m)
        .fold(f64::INFINITY, f64::min);
    let grid = Grid::centred(
        padded_size(n_px, padding),
        lmin * f_number / padding,
        Plane::Image,
    );
    let m = grid.cols;
    let mut sum = Array2::<f64>::zeros((m, m));
    let (mut strehl_num, mut strehl_den, mut wsum, mut energy) = (0.0, 0.0, 0.0, 0.0);
    let n = n_px as f64;
    for (part, &w20) in parts.iter().zip(w20_each) {
        let (pupil, scale, l, wt) = (part.pupil, part.phase_scale, part.wavelength_m, part.weight);
        let p = mono_psf_stretched(pupil, scale, w20, l, f_number, &grid, image_stretch)?;
        energy += wt * p.sum();
        sum.scaled_add(wt, &p);
        // on-axis values in energy per pixel: aberrated and aberration-free
        let a_sum = pupil.amplitude_sum();
        let q = l * f_number / grid.dx;
        let (qx, qy) = (q * image_stretch[0], q * image_stretch[1]);
        let peak0 = a_sum * a_sum / ((n * qx) * (n * qy) * pupil.energy());
        let mut field = vec![Complex64::default(); n_px * n_px];
        pupil.field_into(scale, w20, &mut field);
        strehl_num += wt * strehl_of_field(&field, a_sum) * peak0;
        strehl_den += wt * peak0;
        wsum += wt;
    }
    // quadrature of a band-limited field: at most 1 up to rounding
    let energy_in_grid = (energy / wsum).min(1.0);
    let total = sum.sum();
    if total > 0.0 {
        sum /= total;
    }
    Ok(Psf {
        data: sum,
        grid,
        strehl: strehl_num / strehl_den,
        energy_in_grid,
        reference_wavelength_m: reference_m,
        f_number,
        warnings: sampling_warnings(padding, energy_in_grid),
    })
}

impl Psf {
    /// Image-plane sample in micrometres.
    pub fn sample_um(&self) -> f64 {
        self.grid.dx * 1e6
    }

    /// Energy within radius `r_m` of the grid centre (pixel centres inside).
    pub fn encircled_energy(&self, r_m: f64) -> f64 {
        let g = &self.grid;
        let r2 = r_m * r_m;
        let mut s = 0.0;
        for ((i, j), v) in self.data.indexed_iter() {
            let (x, y) = (g.x(j), g.y(i));
            if x * x + y * y <= r2 {
                s += v;
            }
        }
        s
    }

    /// Energy within the square of half-width `h_m` about the centre.
    pub fn ensquared_energy(&self, h_m: f64) -> f64 {
        let g = &self.grid;
        self.data
            .indexed_iter()
            .filter(|((i, j), _)| g.x(*j).abs() <= h_m && g.y(*i).abs() <= h_m)
            .map(|(_, v)| v)
            .sum()
    }

    /// Smallest radius (metres) whose encircled energy reaches `fraction` of the grid's energy.
    pub fn encircled_radius(&self, fraction: f64) -> f64 {
        let g = &self.grid;
        let mut pairs: Vec<(f64, f64)> = self
            .data
            .indexed_iter()
            .map(|((i, j), v)| ((g.x(j).powi(2) + g.y(i).powi(2)).sqrt(), *v))
            .collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let target = fraction * self.data.sum();
        let mut acc = 0.0;
        for (r, v) in pairs {
            acc += v;
            if acc >= target {
                return r;
            }
        }
        f64::INFINITY
    }

    /// The intensity at the grid centre (the chief-ray position).
    pub fn centre_value(&self) -> f64 {
        self.data[[self.grid.rows / 2, self.grid.cols / 2]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pupil::{Aperture, PhaseTerm, Pupil};

    /// `psf` reuses a pooled workspace: after PSFs of other pupils
    /// (phased, clear, another size) a PSF equals, bit for bit, the one
    /// computed in a fresh workspace.
    #[test]
    fn a_reused_workspace_gives_the_fresh_workspace_bits() {
        let cubic = Pupil {
            aperture: Aperture::Square,
            phase: vec![PhaseTerm::Cubic {
                alpha_waves: 1.0,
                beta_waves: 0.5,
            }],
        }
        .sample(40, 0.01);
        let clear = Pupil::circle().sample(40, 0.01);
        let small = Pupil::circle().sample(24, 0.01);
        let fresh = |p: &SampledPupil, w20: f64| {
            let e = PsfEngine::new(p, 2.0, 550e-9, 10.0).unwrap();
            let m = e.plan().m();
            let mut out = vec![0.0; m * m];
            let s = e
                .psf_into(1.0, w20, &mut e.plan().workspace(), &mut out, true)
                .unwrap();
            (out, s)
        };
        let reused = |p: &SampledPupil, w20: f64| {
            let r = PsfEngine::new(p, 2.0, 550e-9, 10.0)
                .unwrap()
                .psf(w20)
                .unwrap();
            (
                r.data.iter().copied().collect::<Vec<_>>(),
                (r.strehl, r.energy_in_grid),
            )
        };
        for (p, w20) in [
            (&cubic, 1.5),
            (&clear, 0.0),
            (&small, 0.7),
            (&clear, 0.0),
            (&cubic, -1.0),
            (&clear, 0.3),
        ] {
            let (a, sa) = fresh(p, w20);
            let (b, sb) = reused(p, w20);
            assert!(
                a == b,
                "PSF differs after reuse (n = {}, w20 = {w20})",
                p.n()
            );
            assert_eq!(sa, sb);
        }
    }

    /// The bound that skips the phase-step scan never skips a scan that would
    /// fail: over pupils with and without phase, both signs of scale and
    /// defocus, up to and past undersampling, "resolved by the bound" implies
    /// the scan's step ≤ 0.5; and it does skip the ordinary planes.
    #[test]
    fn the_phase_step_bound_only_skips_scans_that_pass() {
        let pupils = [
            Pupil::circle(),
            Pupil {
                aperture: Aperture::Square,
                phase: vec![PhaseTerm::Cubic {
                    alpha_waves: 5.0,
                    beta_waves: -1.0,
                }],
            },
        ];
        for pupil in pupils {
            let sampled = pupil.sample(48, 0.01);
            let engine = PsfEngine::new(&sampled, 2.0, 550e-9, 10.0).unwrap();
            let mut skipped = 0;
            for w20 in (-40..=40).map(|k| k as f64 * 0.5) {
                for scale in [1.0, -0.7, 0.3, 2.5] {
                    if engine.resolved_by_bound(scale, w20) {
                        skipped += 1;
                        let step = max_phase_step_waves(&sampled, scale, w20);
                        assert!(step <= 0.5, "w20={w20} scale={scale} step={step}");
                    }
                }
            }
            assert!(skipped > 10, "the bound skips too little: {skipped}");
            assert!(!engine.resolved_by_bound(1.0, f64::NAN));
            assert!(!engine.resolved_by_bound(f64::INFINITY, 0.5));
        }
    }

    /// Past the bound the scan still runs and names the undersampling.
    #[test]
    fn undersampled_defocus_is_still_an_error() {
        let sampled = Pupil::circle().sample(32, 0.01);
        let engine = PsfEngine::new(&sampled, 2.0, 550e-9, 10.0).unwrap();
        assert!(engine.psf(30.0).is_err());
        assert!(engine.psf(2.0).is_ok());
    }
}
