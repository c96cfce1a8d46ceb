//! Polychromatic through focus: at each image plane, the incoherent
//! weighted sum of the per-wavelength defocused PSFs on one image grid
//! ([`crate::psf::spectral_psf_defocused`], MFT with the exact
//! per-wavelength scale), with its Strehl ratio and MTF along x and y.
//!
//! A plane is given by its defocus `W20` in waves **of the reference
//! wavelength** λ₀, i.e. the image-plane shift `Δz = 8N²λ₀·W20` common to
//! every wavelength (Brady §10.2); wavelength λᵢ sees
//! `W20ᵢ = Δz/(8N²λᵢ) = W20·λ₀/λᵢ` waves of its own, added to its own pupil
//! phase (for a traced lens, its OPD map in waves of λᵢ). The Strehl ratio
//! of a plane is its weighted on-axis intensity over that of the same
//! spectrum through an aberration-free pupil at focus (the polychromatic
//! diffraction-limited peak), as in [`crate::psf::spectral_psf`]. Each
//! plane's PSF has unit sum; its MTF is normalised to 1 at DC.

use crate::error::{Error, Result};
use crate::otf::{interpolate, mtf_of_psf};
use crate::psf::{sampling_warnings, spectral_psf_defocused, SpectralPart};
use crate::through_focus::ThroughFocus;
use rayon::prelude::*;

/// The optics shared by every wavelength of a polychromatic through focus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectralOptics {
    /// Working f-number `N`.
    pub f_number: f64,
    /// Zero-padding `Q` at the shortest wavelength (image sample `λ_min·N/Q`).
    pub padding: f64,
    /// Reference wavelength λ₀ of the planes' W20, metres.
    pub reference_m: f64,
    /// The image's stretch `[s_x, s_y]` from the paraxial layout (`[1, 1]`
    /// on axis; an off-axis lens field, see
    /// [`crate::psf::mono_psf_stretched`]).
    pub image_stretch: [f64; 2],
}

/// The polychromatic through-focus stack of `parts` at the planes
/// `w20_waves` (waves of the reference wavelength; see the module docs),
/// with the MTF along x and y at `frequencies_cyc_per_m`. Planes run in
/// parallel.
///
/// # Errors
/// [`Error::InvalidInput`] for no planes, a non-finite plane or the errors
/// of [`spectral_psf_defocused`] (no parts, mismatched pupils, bad weights);
/// [`Error::Undersampled`] when a plane's phase is not resolved at some
/// wavelength.
pub fn spectral_through_focus(
    parts: &[SpectralPart<'_>],
    optics: SpectralOptics,
    w20_waves: &[f64],
    frequencies_cyc_per_m: &[f64],
) -> Result<ThroughFocus> {
    if w20_waves.is_empty() {
        return Err(Error::invalid(
            "--w20",
            "no planes",
            "give START:STOP:COUNT with COUNT >= 1",
        ));
    }
    if let Some(w) = w20_waves.iter().find(|w| !w.is_finite()) {
        return Err(Error::invalid(
            "--w20",
            w,
            "every plane's W20 must be finite",
        ));
    }
    let SpectralOptics {
        f_number,
        padding,
        reference_m,
        image_stretch,
    } = optics;
    let planes: Vec<Result<_>> = w20_waves
        .par_iter()
        .map(|&w20| {
            let each: Vec<f64> = parts
                .iter()
                .map(|p| w20 * reference_m / p.wavelength_m)
                .collect();
            let psf = spectral_psf_defocused(
                parts,
                &each,
                f_number,
                padding,
                reference_m,
                image_stretch,
            )?;
            let sl = mtf_of_psf(&psf).slices();
            let at = |v: &[f64]| {
                frequencies_cyc_per_m
                    .iter()
                    .map(|f| interpolate(&sl.freq_cyc_per_m, v, *f))
                    .collect::<Vec<_>>()
            };
            let (x, y) = (at(&sl.x), at(&sl.y));
            Ok((psf, x, y))
        })
        .collect();
    let mut out: Option<ThroughFocus> = None;
    for r in planes {
        let (psf, x, y) = r?;
        let tf = out.get_or_insert_with(|| ThroughFocus {
            w20_waves: w20_waves.to_vec(),
            stack: Vec::with_capacity(w20_waves.len() * psf.data.len()),
            grid: psf.grid,
            strehl: Vec::with_capacity(w20_waves.len()),
            frequencies_cyc_per_m: frequencies_cyc_per_m.to_vec(),
            mtf_x: Vec::with_capacity(w20_waves.len()),
            mtf_y: Vec::with_capacity(w20_waves.len()),
            energy_in_grid: 1.0,
            warnings: Vec::new(),
        });
        tf.stack.extend(psf.data.iter());
        tf.strehl.push(psf.strehl);
        tf.energy_in_grid = tf.energy_in_grid.min(psf.energy_in_grid);
        tf.mtf_x.push(x);
        tf.mtf_y.push(y);
    }
    let mut tf = out.ok_or_else(|| Error::invalid("--w20", "no planes", "give a plane"))?;
    tf.warnings = sampling_warnings(padding, tf.energy_in_grid);
    Ok(tf)
}
