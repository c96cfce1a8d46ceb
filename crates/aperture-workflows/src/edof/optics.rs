//! The optics every compared design shares: the aberration-free lens of an
//! imaging design file, or a traced prescription (`aperture edof LENS.toml`)
//! whose wavefront every design then carries.
//!
//! With a lens, the study's camera is the lens at its primary wavelength,
//! its EFL and its paraxial working f-number `N0` (the lens's own
//! definition, [`aperture_lens::paraxial`]); the field is the lens's first
//! field angle (on axis in the examples). Each design's pupil is the lens's
//! OPD map as a pupil phase map ([`crate::lens_imaging::phase_map`]) on a
//! clear circle:
//! - **clear**: the lens at `N0`;
//! - **stopped** (and its searched f-numbers): the lens re-traced with its
//!   entrance pupil closed to `EFL/N`, so the smaller pupil has the smaller
//!   aberrations of the real rays through it (not a rescaled crop of the
//!   open map);
//! - **cubic** and **log asphere**: the mask added in the lens's circular
//!   stop (the ideal study's cubic sits on a square aperture).
//!
//! Focus: each f-number's wavefront is referred to its own minimum-RMS
//! focus ([`aperture_lens::wavefront_focus`]): the sensor is where the lens
//! images best, which is the study's `W20 = 0` plane at the focus distance;
//! the object range's defocus `W20` is added as for any pupil (Brady §10.2).
//! The aberrations are those of the prescription's object distance (usually
//! infinity); their change over the study's object range is neglected, as
//! is the lens's colour (the study is monochromatic).

use crate::{WorkflowError, WorkflowResult};
use aperture::pupil::{PhaseTerm, Pupil};
use aperture_io::lens::LensDesign;
use aperture_lens::paraxial::first_order;
use aperture_lens::wavefront_focus::min_rms_focus;
use serde::Serialize;
use std::sync::OnceLock;

/// Samples across a traced OPD map (the pupil phase map is interpolated
/// bilinearly onto whatever pupil grid a bank uses).
pub const LENS_MAP_SAMPLES: usize = 128;

/// The optics the study's designs share.
#[derive(Debug, Clone, Default)]
pub enum StudyOptics {
    /// The ideal lens of the design file: a clear circle.
    #[default]
    Ideal,
    /// A traced prescription.
    Lens(Box<LensOptics>),
}

/// A traced prescription as the study's lens.
#[derive(Debug, Clone)]
pub struct LensOptics {
    /// The lens design.
    pub design: LensDesign,
    /// Its field angle in the study, degrees.
    pub field_deg: f64,
    /// The open lens's pupil and wavefront, once traced.
    open: OnceLock<(Pupil, LensWavefront)>,
}

/// The lens's wavefront at one f-number, as `summary.json` states it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LensWavefront {
    /// The f-number (the stopped designs' are larger than the lens's).
    pub f_number: f64,
    /// Focus shift of the minimum-RMS focus from the prescription's image
    /// plane, mm (+ away from the lens).
    pub focus_shift_mm: f64,
    /// RMS wavefront error there, waves at the primary wavelength.
    pub rms_waves: f64,
    /// Peak to valley there, waves.
    pub pv_waves: f64,
}

impl StudyOptics {
    /// A traced lens at its first field angle.
    pub fn lens(design: LensDesign) -> Self {
        let field_deg = design.lens.field_angles_deg.first().copied().unwrap_or(0.0);
        StudyOptics::Lens(Box::new(LensOptics {
            design,
            field_deg,
            open: OnceLock::new(),
        }))
    }

    /// True for a traced lens.
    pub fn is_lens(&self) -> bool {
        matches!(self, StudyOptics::Lens(_))
    }

    /// The traced lens's name (`None` for the ideal lens).
    pub fn lens_name(&self) -> Option<&str> {
        match self {
            StudyOptics::Lens(l) => Some(&l.design.name),
            StudyOptics::Ideal => None,
        }
    }

    /// The clear pupil at `f_number` (the design's is `n0`) and, for a lens,
    /// its wavefront (see the module docs).
    ///
    /// # Errors
    /// The lens's tracing errors (every ray lost when the stop is closed
    /// that far, an exit pupil at infinity).
    pub fn clear_pupil(
        &self,
        f_number: f64,
        n0: f64,
    ) -> WorkflowResult<(Pupil, Option<LensWavefront>)> {
        let StudyOptics::Lens(l) = self else {
            return Ok((Pupil::circle(), None));
        };
        if f_number == n0 {
            if let Some((p, w)) = l.open.get() {
                return Ok((p.clone(), Some(w.clone())));
            }
            let (p, w) = l.traced(f_number, n0)?;
            let _ = l.open.set((p.clone(), w.clone()));
            return Ok((p, Some(w)));
        }
        let (p, w) = l.traced(f_number, n0)?;
        Ok((p, Some(w)))
    }

    /// `pupil`'s phase terms added to the clear pupil at `n0`: a mask in
    /// the lens's stop (for the ideal lens, `pupil` itself).
    ///
    /// # Errors
    /// As [`StudyOptics::clear_pupil`].
    pub fn with_mask(&self, pupil: Pupil, n0: f64) -> WorkflowResult<Pupil> {
        if !self.is_lens() {
            return Ok(pupil);
        }
        let (clear, _) = self.clear_pupil(n0, n0)?;
        Ok(pupil.phase.into_iter().fold(clear, |p, t| p.with(t)))
    }
}

impl LensOptics {
    /// The lens re-traced at `f_number` and referred to its minimum-RMS
    /// focus, as a pupil carrying its wavefront.
    fn traced(&self, f_number: f64, n0: f64) -> WorkflowResult<(Pupil, LensWavefront)> {
        let lens0 = &self.design.lens;
        let lam = lens0.primary_wavelength_nm;
        let lens = lens0.with_entrance_pupil(lens0.entrance_pupil_diameter_mm * n0 / f_number);
        let fo = first_order(&lens, lam)?;
        let best = min_rms_focus(&lens, &fo, self.field_deg, lam, LENS_MAP_SAMPLES)?;
        let wavefront = LensWavefront {
            f_number: fo.f_number,
            focus_shift_mm: best.shift_mm,
            rms_waves: best.map.rms_waves,
            pv_waves: best.map.pv_waves,
        };
        if !(best.map.rms_waves.is_finite() && best.map.pv_waves.is_finite()) {
            return Err(WorkflowError::invalid(
                "lens",
                format!("{} at f/{:.3}", self.design.name, fo.f_number),
                "its traced wavefront is not finite; check the prescription with `aperture lens`",
            ));
        }
        let map = crate::lens_imaging::phase_map(&best.map);
        Ok((Pupil::circle().with(PhaseTerm::Map(map)), wavefront))
    }
}
