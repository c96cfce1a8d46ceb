//! The logarithmic asphere (Brady §10.2, eq. 10.10): a log asphere designed
//! for an object range keeps the on-axis intensity far steadier over that
//! range than the clear lens does.

use aperture::dof::w20_waves;
use aperture::edof::log_asphere_for_range;
use aperture::pupil::Pupil;
use aperture::system::System;
use aperture::through_focus::{linspace, through_focus};

#[test]
fn on_axis_intensity_varies_far_less_than_the_clear_lens() {
    let (f, n, lam, s) = (0.05, 2.0, 550e-9, 3.25);
    let (near, far) = (3.0, 3.5);
    // the object range spans about ±3.4 waves of defocus at f/2
    let objects = linspace(near, far, 21);
    let w20: Vec<f64> = objects
        .iter()
        .map(|z| w20_waves(f, n, s, *z, lam))
        .collect();
    let on_axis = |pupil: Pupil| {
        let sys = System::new(lam, f, n, pupil, 384, 2.0);
        // Strehl = on-axis intensity over the aberration-free peak of the same pupil
        through_focus(&sys, &w20, &[]).unwrap().strehl
    };
    let terms = log_asphere_for_range(f, n, lam, s, near, far).unwrap();
    let asphere = on_axis(Pupil {
        aperture: aperture::pupil::Aperture::Circle,
        phase: terms.to_vec(),
    });
    let clear = on_axis(Pupil::circle());
    let spread = |v: &[f64]| {
        v.iter().cloned().fold(0.0, f64::max) / v.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    let (sa, sc) = (spread(&asphere), spread(&clear));
    eprintln!("on-axis max/min over [{near}, {far}] m: log asphere {sa:.3}, clear lens {sc:.3e}; asphere mean {:.4}", asphere.iter().sum::<f64>() / asphere.len() as f64);
    // measured: asphere 6.7 (the ends of the range, served by the centre and
    // the rim of the pupil, get the least light), clear lens 4.9e3 (it passes
    // through on-axis zeros at W20 = ±1, ±2, ±3 waves)
    assert!(sa < 10.0, "log asphere on-axis max/min {sa}");
    assert!(sc > 100.0 * sa, "clear lens max/min {sc} vs asphere {sa}");
    // and the asphere's on-axis intensity never drops near zero inside the range
    assert!(asphere.iter().all(|v| *v > 0.02), "{asphere:?}");
}
