//! A traced lens as the EDOF study's clear lens (`aperture edof LENS.toml`):
//! a slow, nearly perfect singlet scores as the ideal lens of the same EFL,
//! f-number and wavelength; a fast, spherical-limited one scores worse open
//! but recovers when stopped down, its re-traced wavefront shrinking as
//! third-order spherical does, `W040 ∝ N⁻⁴`.

use aperture_io::edof::EdofSettings;
use aperture_io::lens::LensDesign;
use aperture_lens::paraxial::first_order;
use aperture_lens::seidel::{seidel, wavefront_coefficients};
use aperture_workflows::edof::{
    lens_camera_design, run, CandidateKind, EdofSpec, EdofStudy, Target,
};
use aperture_workflows::Silent;

/// The LAC9 singlet with its entrance pupil set to EFL/`f_number`.
fn singlet_at(f_number: f64) -> LensDesign {
    let path = format!(
        "{}/../../examples/singlet_lac9.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut d = aperture_io::lens::load(std::path::Path::new(&path)).expect("example lens");
    let fo = first_order(&d.lens, d.lens.primary_wavelength_nm).expect("first order");
    d.lens = d.lens.with_entrance_pupil(fo.efl_mm / f_number);
    d
}

/// A small study: 64² Siemens star, five distances, clear and stopped.
fn settings() -> EdofSettings {
    EdofSettings {
        distances: 5,
        designs: vec!["clear".into(), "stopped".into()],
        regimes_full_well_e: vec![20_000.0],
        regimes_read_noise_e: vec![3.0],
        ..EdofSettings::default()
    }
}

/// The study of `lens` traced, and of the ideal lens of its camera.
fn traced_and_ideal(lens: LensDesign) -> (EdofStudy, EdofStudy) {
    let design = lens_camera_design(&lens).expect("camera");
    let sys = &design.system;
    let sample_m = sys.spectrum.reference_m * sys.f_number / sys.sampling.padding;
    let scene = Target::SiemensStar.render(64, sample_m).expect("scene");
    let traced = EdofSpec::for_lens(lens, settings(), scene.clone(), None).expect("lens spec");
    let ideal = EdofSpec::new(design, settings(), scene, None).expect("ideal spec");
    (
        run(&traced, &Silent).expect("traced study"),
        run(&ideal, &Silent).expect("ideal study"),
    )
}

/// PSNR per distance of the design of `kind`.
fn psnr(s: &EdofStudy, kind: CandidateKind) -> Vec<f64> {
    let k = s
        .candidates
        .iter()
        .position(|c| c.kind == kind)
        .expect("kind");
    s.scored[k].iter().map(|d| d.row.psnr_db).collect()
}

#[test]
fn a_nearly_perfect_lens_scores_as_the_ideal_lens() {
    let (traced, ideal) = traced_and_ideal(singlet_at(16.0));
    let wf = traced.candidates[0]
        .lens_wavefront
        .clone()
        .expect("wavefront");
    assert!(wf.rms_waves < 0.005, "{wf:?}");
    for kind in [CandidateKind::Clear, CandidateKind::Stopped] {
        let (a, b) = (psnr(&traced, kind), psnr(&ideal, kind));
        eprintln!("{kind}: traced {a:.3?} ideal {b:.3?}");
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 0.05, "{kind}: {x} vs {y}");
        }
    }
}

#[test]
fn a_fast_singlet_loses_open_and_recovers_stopped_down() {
    let (traced, ideal) = traced_and_ideal(singlet_at(4.0));
    let (open, stopped) = (&traced.candidates[0], &traced.candidates[1]);
    let (wo, ws) = (
        open.lens_wavefront.clone().expect("open"),
        stopped.lens_wavefront.clone().expect("stopped"),
    );
    // min-RMS of third-order spherical is W040/(6√5): stopped down to
    // f/27 the traced wavefront is third order (open at f/4 it is not)
    let lam = 587.5618;
    let lens = singlet_at(ws.f_number).lens;
    let fo = first_order(&lens, lam).expect("first order");
    let w040 = wavefront_coefficients(&seidel(&lens, &fo).total, lam).w040;
    let third_order = w040 / (6.0 * 5f64.sqrt());
    eprintln!("open {wo:?}\nstopped {ws:?}\nthird-order min RMS {third_order:.4e}");
    assert!(wo.rms_waves > 0.3, "{wo:?}");
    assert!(
        (ws.rms_waves / third_order - 1.0).abs() < 0.05,
        "{} vs {third_order}",
        ws.rms_waves
    );
    let focus = |s: &EdofStudy, k| psnr(s, k)[2];
    let (to, io) = (
        focus(&traced, CandidateKind::Clear),
        focus(&ideal, CandidateKind::Clear),
    );
    let (ts, is) = (
        focus(&traced, CandidateKind::Stopped),
        focus(&ideal, CandidateKind::Stopped),
    );
    eprintln!("at focus: clear {to:.2} vs ideal {io:.2}; stopped {ts:.2} vs ideal {is:.2}");
    assert!(
        io - to > 3.0,
        "the aberrated lens restores worse open: {to} vs {io}"
    );
    assert!(
        (ts - is).abs() < 0.1,
        "stopped down it is nearly ideal: {ts} vs {is}"
    );
}

/// The LAC9 singlet opened to f/2 (third-order spherical 16× that of f/4)
/// needs about 5 000 pupil samples: the study refuses it naming the lens
/// and its entrance pupil, not a `[sampling]` key a lens file does not have.
#[test]
fn a_lens_beyond_the_study_is_refused_naming_the_lens() {
    let lens = singlet_at(2.0);
    let design = lens_camera_design(&lens).expect("camera");
    let sys = &design.system;
    let sample_m = sys.spectrum.reference_m * sys.f_number / sys.sampling.padding;
    let scene = Target::SiemensStar.render(64, sample_m).expect("scene");
    let spec = EdofSpec::for_lens(lens, settings(), scene, None).expect("lens spec");
    let message = match run(&spec, &Silent) {
        Ok(_) => panic!("an f/2 spherical-limited singlet passed the study"),
        Err(e) => e.to_string(),
    };
    for part in [
        "lens = singlet_lac9 at f/2.0",
        "would need",
        "at most 1024",
        "aperture lens",
        "lens.entrance_pupil_diameter_mm",
    ] {
        assert!(message.contains(part), "{part:?} not in: {message}");
    }
    assert!(!message.contains("sampling.pupil_samples"), "{message}");
}
