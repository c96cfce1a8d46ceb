//! A traced lens as an imaging design: the seam through which a `[lens]`
//! prescription enters `psf`, `through-focus`, `report` and the EDOF study
//! like any idealised pupil.
//!
//! The lens's wavefront at one field angle ([`aperture_lens::opd`]: the OPD
//! to the reference sphere centred on the chief ray at the prescription's
//! image plane, piston removed, tilt kept) becomes a user phase map
//! (`PhaseTerm::Map`, waves) of a clear circular pupil, with the lens's EFL
//! as focal length and its paraxial working f-number `N`. The core's
//! phase-sampling check (no step over half a wave between pupil samples,
//! else the PSF aliases) then either raises the map's sampling, when the
//! user gave none ([`resolve_opd_samples`]), or refuses the given one,
//! naming `--opd-samples`. Through focus, the core's defocus `W20 = Δz/(8N²λ)` is
//! added to this map (Brady §10.2).
//!
//! Monochromatic designs ([`imaging_design`]) are at the primary wavelength.
//! The polychromatic PSF ([`lens_psf`]) traces one OPD map per wavelength,
//! each in waves of its own wavelength and every one referred to the same
//! image point (the primary wavelength's chief ray), so that longitudinal
//! colour appears as defocus and lateral colour as tilt; the PSFs are summed
//! incoherently with the lens's weights on one image grid by the core's
//! [`aperture::psf::spectral_psf`] (MFT, exact per-wavelength scaling). All
//! wavelengths share the primary wavelength's working f-number: the
//! chromatic change of the pupil's scale is neglected (it is the relative
//! change of the EFL, 1e-3 for the Cooke triplet over 480–650 nm).
//! Through focus ([`lens_through_focus`]) the same maps take one image-plane
//! shift per plane, `W20·λ₀/λ` waves at each wavelength
//! ([`aperture::spectral_focus`]).
//!
//! Off axis the bundle converges obliquely on the flat image plane, and its
//! pattern there is wider than the paraxial layout (sample λN/Q): the
//! polychromatic PSF and through focus lay each wavelength's pattern out
//! stretched by [`aperture_lens::bundle::image_stretch`] (the traced
//! bundle's direction-cosine slopes against the on-axis ones; about
//! `1/cos θ'` sagittally and `1/cos³ θ'` tangentially, θ' the chief ray's
//! image-space angle: 1.061 and 1.206 at the Cooke triplet's 20° field), by
//! the MFT ([`aperture::psf::mono_psf_stretched`]). On axis the stretch is
//! exactly 1. Left out: the nonlinear part of the pupil-to-direction map
//! (pupil distortion), and through focus the obliquity of the planes' shift
//! (a plane's defocus stays the paraxial `W20·ρ²`; the true shift also walks
//! the pattern along the chief ray by `Δz·tan θ'`). The monochromatic
//! [`imaging_design`] (FFT path of the core: the EDOF study and the report's
//! imaging sections, at the lens's first field) keeps the paraxial layout
//! off axis.

use crate::psf::{psf_result, PsfResult};
use crate::table::sig;
use crate::through_focus::{result_of, ThroughFocusResult, ThroughFocusSpec};
use crate::{WorkflowError, WorkflowResult};
use aperture::memory;
use aperture::psf::{check_system_sampling, spectral_psf_defocused, SpectralPart};
use aperture::pupil::map::SampledMap;
use aperture::pupil::SampledPupil;
use aperture::pupil::{Aperture, PhaseTerm, Pupil};
use aperture::spectral_focus::{spectral_through_focus, SpectralOptics};
use aperture::system::{Sampling, Spectrum, System};
use aperture_io::design::Design;
use aperture_io::lens::LensDesign;
use aperture_lens::bundle::image_stretch;
use aperture_lens::opd::{chief_point_mm, opd_map, opd_map_about, OpdMap, Reference};
use aperture_lens::paraxial::{first_order, FirstOrder};
use aperture_lens::sampling::pixel_centre;
use ndarray::Array2;

/// Default samples across the OPD map and the FFT pupil, and where the
/// automatic choice ([`resolve_opd_samples`]) starts.
pub const DEFAULT_OPD_SAMPLES: usize = 128;

/// Most samples across the OPD map, given or chosen.
pub const MAX_OPD_SAMPLES: usize = 2048;

/// How a lens becomes a pupil.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LensPupilSpec {
    /// Field angle, degrees (`None`: the lens's first field angle).
    pub field_deg: Option<f64>,
    /// Samples across the OPD map, which is the FFT pupil (8..=2048);
    /// `None`: chosen by [`resolve_opd_samples`].
    pub opd_samples: Option<usize>,
    /// Zero-padding Q of the PSF (image sample λN/Q).
    pub padding: f64,
}

impl Default for LensPupilSpec {
    fn default() -> Self {
        LensPupilSpec {
            field_deg: None,
            opd_samples: None,
            padding: 2.0,
        }
    }
}

impl LensPupilSpec {
    /// The pupil of `--field-deg` and `--opd-samples` (either may be absent)
    /// at the default padding, as `psf`, `through-focus` and the report
    /// build it.
    pub fn of_flags(field_deg: Option<f64>, opd_samples: Option<usize>) -> Self {
        LensPupilSpec {
            field_deg,
            opd_samples,
            ..Default::default()
        }
    }
}

/// The field angle of `spec` for `lens`, checked.
fn field_of(d: &LensDesign, spec: &LensPupilSpec) -> WorkflowResult<f64> {
    let f = spec.field_deg.unwrap_or(d.lens.field_angles_deg[0]);
    if !(f.is_finite() && f.abs() < 89.0) {
        return Err(WorkflowError::invalid(
            "--field-deg",
            f,
            "give a field angle between -89 and 89 degrees",
        ));
    }
    check_opd_samples(spec.opd_samples)?;
    Ok(f)
}

/// Refuses a given OPD sampling outside `8..=MAX_OPD_SAMPLES`.
///
/// # Errors
/// [`WorkflowError::InvalidSpec`] naming `--opd-samples`.
pub fn check_opd_samples(requested: Option<usize>) -> WorkflowResult<()> {
    match requested {
        Some(n) if !(8..=MAX_OPD_SAMPLES).contains(&n) => Err(WorkflowError::invalid(
            "--opd-samples",
            n,
            format!("use 8..={MAX_OPD_SAMPLES} samples across the pupil, or leave it out to have it chosen"),
        )),
        _ => Ok(()),
    }
}

/// The automatic OPD sampling gave up: resolving the wavefront needs more
/// than [`MAX_OPD_SAMPLES`] samples across the pupil.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unresolved {
    /// The last sampling tried.
    pub samples: usize,
    /// Its largest phase step between neighbouring samples, waves.
    pub step_waves: f64,
    /// The samples the core's check asks for.
    pub needed_samples: usize,
}

impl Unresolved {
    /// Why, in words, for `what` (the wavefront's name).
    pub fn cause(&self, what: &str) -> String {
        format!(
            "the wavefront of {what} is not resolved: its phase changes by {:.3} waves \
             between neighbouring pupil samples (over half a wave, π, the PSF aliases)",
            self.step_waves
        )
    }

    /// [`Unresolved::cause`] with the samples it would need: the first half
    /// of both the error of [`resolve_opd_samples`] and the warning of a
    /// caller that goes on without a PSF.
    pub fn explain(&self, what: &str) -> String {
        format!(
            "{}, and resolving it needs {} samples across the pupil, more than \
             {MAX_OPD_SAMPLES}; the wavefront error is too large for a diffraction PSF",
            self.cause(what),
            self.needed_samples
        )
    }
}

/// Runs `attempt` (one OPD trace and its phase-sampling check at `n`
/// samples across the pupil) at the sampling the user asked for, or, when
/// `requested` is `None`, at [`DEFAULT_OPD_SAMPLES`] raised until the
/// wavefront is resolved: the core's check says how many samples keep every
/// phase step between neighbours under half a wave, the count is rounded
/// up to a multiple of 8 and the trace repeated (the steps of a traced
/// wavefront shrink about as 1/n, so one repeat is the rule). Returns the
/// result and the samples it used. `what` names the wavefront in errors.
///
/// # Errors
/// The errors of `attempt`; an undersampled wavefront at the requested
/// sampling, or one that needs more than [`MAX_OPD_SAMPLES`], as
/// [`WorkflowError::InvalidSpec`] naming `--opd-samples` with the count
/// that would do.
pub fn resolve_opd_samples<T>(
    requested: Option<usize>,
    what: &str,
    attempt: impl FnMut(usize) -> WorkflowResult<Result<T, aperture::Error>>,
) -> WorkflowResult<(T, usize)> {
    resolve_or_give_up(requested, what, attempt)?.map_err(|u| {
        WorkflowError::invalid(
            "--opd-samples",
            format!("automatic ({})", u.samples),
            format!(
                "{}: check that the image plane is near focus, or read the spot diagram instead",
                u.explain(what)
            ),
        )
    })
}

/// As [`resolve_opd_samples`], with the automatic sampling's giving up
/// (more than [`MAX_OPD_SAMPLES`] needed) returned as [`Unresolved`]
/// instead of an error, for a caller that has results without a PSF.
///
/// # Errors
/// The errors of `attempt`; an undersampled wavefront at the requested
/// sampling.
pub fn resolve_or_give_up<T>(
    requested: Option<usize>,
    what: &str,
    mut attempt: impl FnMut(usize) -> WorkflowResult<Result<T, aperture::Error>>,
) -> WorkflowResult<Result<(T, usize), Unresolved>> {
    check_opd_samples(requested)?;
    let mut n = requested.unwrap_or(DEFAULT_OPD_SAMPLES);
    loop {
        let u = match attempt(n)? {
            Ok(t) => return Ok(Ok((t, n))),
            Err(aperture::Error::Undersampled {
                max_step_waves,
                needed_samples,
                ..
            }) => Unresolved {
                samples: n,
                step_waves: max_step_waves,
                needed_samples,
            },
            Err(e) => return Err(e.into()),
        };
        let raised = u.needed_samples.max(n + 1).next_multiple_of(8);
        match requested {
            None if raised <= MAX_OPD_SAMPLES => n = raised,
            None => return Ok(Err(u)),
            Some(g) => {
                return Err(WorkflowError::invalid(
                    "--opd-samples",
                    g,
                    format!(
                        "{}; use --opd-samples >= {}, or leave it out to have it chosen",
                        u.cause(what),
                        u.needed_samples
                    ),
                ))
            }
        }
    }
}

/// The OPD map as the core's `[y][x]` phase map (waves), with the sign
/// turned: the lens's OPD is positive where the wavefront *leads* the
/// reference sphere (Hopkins' convention, W040 > 0 under-corrected, a
/// positive W20 a focus before the image plane, a positive tilt a shift
/// towards −y), while the core's pupil phase `exp(+i2πW)` moves the PSF
/// towards +x for a positive tilt and reads W20 > 0 as an image behind the
/// detector. So the core's phase is `−W`: the PSF lands where the rays do.
pub fn phase_map(map: &OpdMap) -> SampledMap {
    let data = Array2::from_shape_vec((map.n, map.n), map.waves.iter().map(|w| -w).collect())
        .unwrap_or_else(|_| Array2::zeros((map.n, map.n)));
    SampledMap { data }
}

/// The pupil of `map`: a clear circle carrying its phase, or, when rays
/// inside the circle were lost (a clear semi-diameter clips them: vignetting),
/// the map's own mask, so that the lost samples transmit nothing.
fn pupil_of(map: &OpdMap) -> Pupil {
    let n = map.n;
    let vignetted = map.mask.iter().enumerate().any(|(k, &valid)| {
        let (x, y) = (pixel_centre(k % n, n), pixel_centre(k / n, n));
        !valid && x * x + y * y <= 1.0
    });
    let phase = PhaseTerm::Map(phase_map(map));
    if !vignetted {
        return Pupil::circle().with(phase);
    }
    let mask = Array2::from_shape_fn((n, n), |(i, j)| f64::from(map.mask[i * n + j]));
    Pupil {
        aperture: Aperture::Mask(SampledMap { data: mask }),
        phase: vec![phase],
    }
}

/// A monochromatic system: the pupil of `map` ([`pupil_of`]), at the lens's
/// EFL and working f-number.
fn system_of(fo: &FirstOrder, wavelength_nm: f64, map: &OpdMap, padding: f64) -> System {
    System {
        spectrum: Spectrum::mono(wavelength_nm * 1e-9),
        focal_length_m: fo.efl_mm.abs() * 1e-3,
        f_number: fo.f_number,
        pupil: pupil_of(map),
        sampling: Sampling {
            pupil_samples: map.n,
            padding,
            precision: Default::default(),
        },
        detector: None,
    }
}

/// The lens at one field angle and its primary wavelength as an imaging
/// design (see the module docs): `psf`, `through_focus` and the studies take
/// it as they take any design. Its MTF frequencies are 0.1, 0.25 and 0.5 of
/// the cutoff `1/(λN)`, as for a design file without `[analysis]`. The OPD
/// sampling is `spec`'s, or chosen ([`resolve_opd_samples`]).
///
/// # Errors
/// Paraxial or tracing errors of the lens, an out-of-range spec, or an OPD
/// too steep for the pupil sampling.
pub fn imaging_design(d: &LensDesign, spec: &LensPupilSpec) -> WorkflowResult<Design> {
    imaging_design_for_defocus(d, spec, 0.0)
}

/// The imaging design of a lens file for the report: at its first field
/// angle and primary wavelength, the OPD sampling chosen automatically, and
/// the lens file's `[edof]` as the design's (it drives the report's EDOF
/// search on the traced lens). `file` names the lens file in errors.
///
/// # Errors
/// [`WorkflowError::InvalidInput`] (field `lens`) when no OPD sampling
/// resolves the wavefront: the report has no `--opd-samples` to name, so
/// the message names the file and `aperture lens`, which traces it without
/// a PSF; else as [`imaging_design`].
pub fn report_design(lens: &LensDesign, file: &str) -> WorkflowResult<Design> {
    let mut d = imaging_design(lens, &LensPupilSpec::default()).map_err(|e| match e {
        WorkflowError::InvalidSpec { field, fix, .. } if field == "--opd-samples" => {
            WorkflowError::InvalidInput {
                field: "lens".into(),
                value: file.into(),
                message: format!(
                    "invalid lens design {file}: {fix}. The report's PSF, MTF and EDOF sections need a \
                     diffraction PSF; `aperture lens {file}` traces its rays without one"
                ),
            }
        }
        e => e,
    })?;
    d.edof = lens.edof.clone();
    Ok(d)
}

/// As [`imaging_design`], with the OPD sampling resolving an extra defocus
/// of up to `max_abs_w20` waves either way (a through focus).
///
/// # Errors
/// As [`imaging_design`].
pub fn imaging_design_for_defocus(
    d: &LensDesign,
    spec: &LensPupilSpec,
    max_abs_w20: f64,
) -> WorkflowResult<Design> {
    let field = field_of(d, spec)?;
    let lens = &d.lens;
    let lam = lens.primary_wavelength_nm;
    let fo = first_order(lens, lam)?;
    let what = format!(
        "{} at {field}° and {lam} nm{}",
        d.name,
        defocus_note(max_abs_w20)
    );
    let (system, _) = resolve_opd_samples(spec.opd_samples, &what, |n| {
        let map = opd_map(lens, &fo, field, lam, n, 0.0)?;
        let system = system_of(&fo, lam, &map, spec.padding);
        Ok(check_system_sampling(&system, max_abs_w20).map(|()| system))
    })?;
    Ok(design_of(d, system))
}

/// " with up to W waves of defocus", or nothing in focus.
fn defocus_note(max_abs_w20: f64) -> String {
    if max_abs_w20 > 0.0 {
        format!(" with up to {max_abs_w20} waves of defocus")
    } else {
        String::new()
    }
}

/// `system` as the lens's imaging design (see [`imaging_design`]).
fn design_of(d: &LensDesign, system: System) -> Design {
    let cutoff = system.cutoff_cyc_per_m();
    Design {
        name: d.name.clone(),
        system,
        mtf_frequencies_cyc_per_m: vec![0.1 * cutoff, 0.25 * cutoff, 0.5 * cutoff],
        edof: None,
    }
}

/// The OPD maps (`n` samples across) of every wavelength of the lens at
/// one field, referred to the primary wavelength's chief ray at the image
/// plane (see the module docs).
fn spectral_maps(
    d: &LensDesign,
    fo: &FirstOrder,
    field: f64,
    n: usize,
) -> WorkflowResult<Vec<OpdMap>> {
    let lens = &d.lens;
    let c = chief_point_mm(lens, fo, field, lens.primary_wavelength_nm, 0.0)?;
    Ok(lens
        .wavelengths_nm
        .iter()
        .map(|&w| opd_map_about(lens, fo, field, w, n, Reference::Point(c)))
        .collect::<Result<Vec<_>, _>>()?)
}

/// The polychromatic PSF of the lens at one field angle (the incoherent,
/// weighted sum over the lens's wavelengths; see the module docs), with the
/// MTF, metrics and tables of `aperture psf`. The summary's design lists the
/// lens's wavelengths and weights, its reference wavelength is the primary.
///
/// # Errors
/// As [`imaging_design`], the memory limit, or a wavelength whose OPD is
/// too steep for the pupil sampling.
pub fn lens_psf(
    d: &LensDesign,
    spec: &LensPupilSpec,
    max_memory_gb: f64,
) -> WorkflowResult<PsfResult> {
    let (design, fo, pupils) = spectral_design(d, spec, 0.0)?;
    memory::check("the PSF", memory::psf_bytes(&design.system), max_memory_gb)?;
    let parts = spectral_parts(d, &pupils);
    let zero = vec![0.0; parts.len()];
    let stretch = stretch_of(d, &fo, spec)?;
    let psf = spectral_psf_defocused(
        &parts,
        &zero,
        fo.f_number,
        spec.padding,
        d.lens.primary_wavelength_nm * 1e-9,
        stretch,
    )?;
    let mut r = psf_result(&design, psf);
    r.summary.image_stretch = Some(stretch.map(sig));
    Ok(r)
}

/// The off-axis stretch of the field's image (see the module docs), at the
/// primary wavelength for every wavelength.
fn stretch_of(d: &LensDesign, fo: &FirstOrder, spec: &LensPupilSpec) -> WorkflowResult<[f64; 2]> {
    let field = field_of(d, spec)?;
    Ok(image_stretch(
        &d.lens,
        fo,
        field,
        d.lens.primary_wavelength_nm,
    )?)
}

/// The lens's imaging design with its full spectrum, the primary
/// wavelength's first order and one sampled pupil per wavelength (its OPD
/// map, see [`spectral_maps`]), the primary wavelength's checked in focus
/// and every wavelength's with an extra defocus of up to `max_abs_w20`
/// waves of the primary wavelength; one OPD sampling for all, `spec`'s or
/// the smallest that resolves every one ([`resolve_opd_samples`]).
fn spectral_design(
    d: &LensDesign,
    spec: &LensPupilSpec,
    max_abs_w20: f64,
) -> WorkflowResult<(Design, FirstOrder, Vec<SampledPupil>)> {
    let field = field_of(d, spec)?;
    let lens = &d.lens;
    let l0 = lens.primary_wavelength_nm;
    let fo = first_order(lens, l0)?;
    let what = format!(
        "{} at {field}° (every wavelength{})",
        d.name,
        defocus_note(max_abs_w20)
    );
    let ((system, pupils), _) = resolve_opd_samples(spec.opd_samples, &what, |n| {
        let primary = system_of(
            &fo,
            l0,
            &opd_map(lens, &fo, field, l0, n, 0.0)?,
            spec.padding,
        );
        if let Err(e) = check_system_sampling(&primary, 0.0) {
            return Ok(Err(e));
        }
        let diameter_m = primary.diameter_m();
        let mut pupils = Vec::with_capacity(lens.wavelengths_nm.len());
        for (map, w) in spectral_maps(d, &fo, field, n)?
            .iter()
            .zip(&lens.wavelengths_nm)
        {
            let sys = system_of(&fo, *w, map, spec.padding);
            if let Err(e) = check_system_sampling(&sys, max_abs_w20 * l0 / w) {
                return Ok(Err(e));
            }
            pupils.push(sys.pupil.sample(n, diameter_m));
        }
        Ok(Ok((primary, pupils)))
    })?;
    let mut design = design_of(d, system);
    design.system.spectrum = Spectrum {
        wavelengths_m: lens.wavelengths_nm.iter().map(|w| w * 1e-9).collect(),
        weights: d.weights.clone(),
        reference_m: l0 * 1e-9,
    };
    Ok((design, fo, pupils))
}

/// The spectral parts of `pupils` (one per wavelength of the lens, its OPD
/// in waves of its own wavelength: `phase_scale = 1`) with the lens's weights.
fn spectral_parts<'a>(d: &LensDesign, pupils: &'a [SampledPupil]) -> Vec<SpectralPart<'a>> {
    pupils
        .iter()
        .zip(&d.lens.wavelengths_nm)
        .zip(&d.weights)
        .map(|((p, l), wt)| SpectralPart {
            pupil: p,
            phase_scale: 1.0,
            wavelength_m: l * 1e-9,
            weight: *wt,
        })
        .collect()
}

/// The polychromatic through focus of the lens at one field angle: at each
/// plane the weighted incoherent sum over the lens's wavelengths of the PSFs
/// of their own OPD maps ([`spectral_maps`]) plus the plane's defocus, one
/// image-plane shift `Δz = 8N²λ₀·W20` for every wavelength (`W20` in waves
/// of the primary wavelength λ₀); the Strehl ratio of a plane is relative
/// to the polychromatic diffraction-limited peak
/// ([`aperture::spectral_focus`]). With one wavelength it is the
/// monochromatic through focus of [`imaging_design`] (MFT instead of FFT).
///
/// # Errors
/// As [`lens_psf`], no planes, or a plane whose defocus is too steep for
/// the pupil sampling at some wavelength.
pub fn lens_through_focus(
    d: &LensDesign,
    spec: &LensPupilSpec,
    w20_waves: &[f64],
    max_memory_gb: f64,
) -> WorkflowResult<ThroughFocusResult> {
    let max_w20 = w20_waves.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
    let (design, fo, pupils) = spectral_design(d, spec, max_w20)?;
    memory::check(
        "the through-focus stack",
        memory::through_focus_bytes(&design.system, w20_waves.len()),
        max_memory_gb,
    )?;
    let parts = spectral_parts(d, &pupils);
    let stretch = stretch_of(d, &fo, spec)?;
    let optics = SpectralOptics {
        f_number: fo.f_number,
        padding: spec.padding,
        reference_m: d.lens.primary_wavelength_nm * 1e-9,
        image_stretch: stretch,
    };
    let tf = spectral_through_focus(&parts, optics, w20_waves, &design.mtf_frequencies_cyc_per_m)?;
    let mut r = result_of(&design, tf);
    r.summary.image_stretch = Some(stretch.map(sig));
    Ok(r)
}

/// The through focus of a lens design as `aperture through-focus` and
/// Python's `aperture.lens.through_focus` run it: polychromatic
/// ([`lens_through_focus`]) when the lens has several wavelengths and
/// `monochromatic` is false, else the primary wavelength's through focus:
/// on axis that of [`imaging_design`] (the core's FFT path), off axis
/// [`lens_through_focus`] of the primary wavelength alone (the stretched
/// image of the module docs).
///
/// # Errors
/// As [`lens_through_focus`] or [`crate::through_focus::through_focus`].
pub fn lens_focus_stack(
    d: &LensDesign,
    spec: &LensPupilSpec,
    w20_waves: &[f64],
    monochromatic: bool,
    max_memory_gb: f64,
) -> WorkflowResult<ThroughFocusResult> {
    if !monochromatic && d.lens.wavelengths_nm.len() > 1 {
        return lens_through_focus(d, spec, w20_waves, max_memory_gb);
    }
    if field_of(d, spec)? != 0.0 {
        // off axis the core's FFT cannot stretch the image: the primary
        // wavelength alone through the MFT path
        let l0 = d.lens.primary_wavelength_nm;
        let mut mono = d.clone();
        mono.lens.wavelengths_nm = vec![l0];
        mono.weights = vec![1.0];
        return lens_through_focus(&mono, spec, w20_waves, max_memory_gb);
    }
    let max_w20 = w20_waves.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
    let mut r = crate::through_focus::through_focus(&ThroughFocusSpec {
        design: imaging_design_for_defocus(d, spec, max_w20)?,
        w20_waves: w20_waves.to_vec(),
        max_memory_gb,
    })?;
    // on axis the image is not stretched
    r.summary.image_stretch = Some([1.0, 1.0]);
    Ok(r)
}
