//! The OPD sampling of a lens, chosen when not given: the LAC9 singlet at
//! its paraxial image plane (6.6 waves RMS) is steeper than 128 samples
//! resolve, so the choice is raised to a count where every step between
//! neighbouring traced samples is under half a wave (measured on the
//! traced map by the lens crate, independently of the core's check), the PSF is the one the
//! same count gives when asked for, and a lens that 128 samples resolve
//! keeps 128.

use aperture_io::lens::LensDesign;
use aperture_lens::opd::opd_map;
use aperture_lens::paraxial::first_order;
use aperture_workflows::lens::{run, LensSpec, PupilSampling};
use aperture_workflows::lens_imaging::{lens_psf, LensPupilSpec, DEFAULT_OPD_SAMPLES};
use aperture_workflows::WorkflowError;

fn example(name: &str) -> LensDesign {
    let path = format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    aperture_io::lens::load(std::path::Path::new(&path)).expect("example lens")
}

/// The largest OPD change between horizontal or vertical neighbours that
/// are both traced, waves, on `n` samples across at the first field
/// ([`aperture_lens::opd::OpdMap::max_step_waves`], the lens crate's own
/// measure, not the core's pupil check that chooses the sampling).
fn max_step_waves(d: &LensDesign, n: usize) -> f64 {
    let lens = &d.lens;
    let lam = lens.primary_wavelength_nm;
    let fo = first_order(lens, lam).expect("first order");
    opd_map(lens, &fo, lens.field_angles_deg[0], lam, n, 0.0)
        .expect("opd")
        .max_step_waves()
}

fn trace(d: &LensDesign, opd_samples: Option<usize>) -> Result<usize, WorkflowError> {
    let r = run(&LensSpec {
        design: d.clone(),
        rays: 32,
        sampling: PupilSampling::Uniform,
        opd_samples,
        padding: 2.0,
    })?;
    Ok(r.summary.opd.samples)
}

#[test]
fn a_steep_wavefront_gets_the_samples_it_needs_and_the_same_psf_as_when_asked() {
    let d = example("singlet_lac9.toml");
    let step_128 = max_step_waves(&d, DEFAULT_OPD_SAMPLES);
    assert!(step_128 > 0.5, "{step_128}");
    let n = trace(&d, None).expect("chosen sampling");
    assert!(n > DEFAULT_OPD_SAMPLES && n.is_multiple_of(8), "{n}");
    assert!(max_step_waves(&d, n) <= 0.5, "{}", max_step_waves(&d, n));
    // no larger than the 1/n estimate from 128 samples with the core's 10 %
    // margin (aperture::pupil::sampling::undersampled), and one rounding step
    let estimate = 1.1 * step_128 / 0.5 * DEFAULT_OPD_SAMPLES as f64;
    assert!(((n - 8) as f64) < estimate, "{n} against {estimate}");

    let err = trace(&d, Some(DEFAULT_OPD_SAMPLES)).expect_err("128 is too few");
    let text = err.to_string();
    assert!(text.contains("--opd-samples = 128"), "{text}");
    assert!(text.contains("use --opd-samples >= "), "{text}");
    assert_eq!(trace(&d, Some(n)).expect("given"), n);

    let chosen = lens_psf(&d, &LensPupilSpec::default(), 1.0).expect("chosen");
    let given = lens_psf(
        &d,
        &LensPupilSpec {
            opd_samples: Some(n),
            ..LensPupilSpec::default()
        },
        1.0,
    )
    .expect("given");
    assert_eq!(chosen.psf.data, given.psf.data);
    assert_eq!(chosen.summary.design.pupil_samples, n);
}

#[test]
fn a_resolved_wavefront_keeps_the_default_sampling() {
    let d = example("cooke_triplet.toml");
    assert!(max_step_waves(&d, DEFAULT_OPD_SAMPLES) <= 0.5);
    assert_eq!(trace(&d, None).expect("chosen"), DEFAULT_OPD_SAMPLES);
}

#[test]
fn given_samples_outside_the_range_are_refused_naming_the_flag() {
    let d = example("cooke_triplet.toml");
    for bad in [0, 7, 2049] {
        let e = trace(&d, Some(bad)).expect_err("out of range").to_string();
        assert!(e.contains(&format!("--opd-samples = {bad}")), "{e}");
        assert!(e.contains("8..=2048"), "{e}");
    }
}
