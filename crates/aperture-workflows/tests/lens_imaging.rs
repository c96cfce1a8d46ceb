//! A traced lens as a design like any other: its PSF through the core
//! against the OPD's own Strehl, Maréchal's estimate and the Airy pattern;
//! the through-focus scan against the traced best focus; the polychromatic
//! sum against the monochromatic case and the analytic polychromatic Airy.

use aperture::analytic::airy_intensity;
use aperture::pupil::Pupil;
use aperture_io::lens::{parse, LensDesign};
use aperture_lens::opd::{marechal_strehl, opd_map};
use aperture_lens::paraxial::first_order;
use aperture_workflows::lens_imaging::{imaging_design, lens_psf, LensPupilSpec};
use aperture_workflows::psf::{psf, PsfSpec};
use aperture_workflows::through_focus::{through_focus, ThroughFocusSpec};

fn example(name: &str) -> LensDesign {
    let path = format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    aperture_io::lens::load(std::path::Path::new(&path)).expect("example lens")
}

/// The LAC9 singlet stopped down to `f_number` (entrance pupil EFL/N), its
/// image plane at the paraxial focus.
fn singlet_at(f_number: f64) -> LensDesign {
    let mut d = example("singlet_lac9.toml");
    let fo = first_order(&d.lens, d.lens.primary_wavelength_nm).expect("first order");
    d.lens = d.lens.with_entrance_pupil(fo.efl_mm / f_number);
    if let Some(last) = d.lens.surfaces.last_mut() {
        last.thickness_mm = fo.bfl_mm;
    }
    d
}

fn spec(n: usize) -> LensPupilSpec {
    LensPupilSpec {
        field_deg: None,
        opd_samples: Some(n),
        padding: 2.0,
    }
}

#[test]
fn singlet_at_f11_psf_strehl_matches_opd_strehl_and_marechal() {
    let d = singlet_at(11.0);
    let lens = &d.lens;
    let lam = lens.primary_wavelength_nm;
    let fo = first_order(lens, lam).expect("first order");
    let map = opd_map(lens, &fo, 0.0, lam, 128, 0.0).expect("opd");
    let design = imaging_design(&d, &spec(128)).expect("design");
    assert!((design.system.f_number - 11.0).abs() < 1e-9);
    assert!((design.system.focal_length_m - fo.efl_mm * 1e-3).abs() < 1e-12);
    let r = psf(&PsfSpec {
        design: design.clone(),
        max_memory_gb: 1.0,
    })
    .expect("psf");
    // the peak of the FFT PSF over the peak of the same pupil unaberrated
    let mut clear = design.clone();
    clear.system.pupil = Pupil::circle();
    let r0 = psf(&PsfSpec {
        design: clear,
        max_memory_gb: 1.0,
    })
    .expect("clear psf");
    let peak_ratio = r.psf.centre_value() / r0.psf.centre_value();
    let s_opd = map.strehl();
    let s_marechal = marechal_strehl(map.rms_waves);
    assert!(
        map.rms_waves < 0.08 && map.rms_waves > 0.01,
        "{}",
        map.rms_waves
    );
    assert!((peak_ratio - s_opd).abs() < 1e-6, "{peak_ratio} vs {s_opd}");
    assert!(
        (r.psf.strehl - s_opd).abs() < 1e-6,
        "{} vs {s_opd}",
        r.psf.strehl
    );
    // Maréchal agrees to O((2πσ)⁴) for small aberrations: 2e-3 at σ ≈ 0.04 wave
    assert!((s_opd - s_marechal).abs() < 2e-3, "{s_opd} vs {s_marechal}");
}

#[test]
fn cooke_through_focus_best_plane_is_the_traced_best_focus() {
    let d = example("cooke_triplet.toml");
    let lens = &d.lens;
    let lam = lens.primary_wavelength_nm;
    let fo = first_order(lens, lam).expect("first order");
    let design = imaging_design(&d, &spec(128)).expect("design");
    let n = design.system.f_number;
    // planes Δz = −200 … +100 µm every 5 µm, as W20 = Δz/(8N²λ)
    let dz_um: Vec<f64> = (0..61).map(|k| -200.0 + 5.0 * k as f64).collect();
    let w20: Vec<f64> = dz_um
        .iter()
        .map(|dz| dz * 1e-6 / (8.0 * n * n * lam * 1e-9))
        .collect();
    let tf = through_focus(&ThroughFocusSpec {
        design,
        w20_waves: w20,
        max_memory_gb: 1.0,
    })
    .expect("through focus");
    let best = (0..dz_um.len())
        .max_by(|a, b| tf.tf.strehl[*a].total_cmp(&tf.tf.strehl[*b]))
        .unwrap();
    // the traced best focus: the reference sphere re-centred on the chief
    // ray at each shifted plane t (no W20 model). A lens whose best image
    // lies t behind the prescription's plane is sharp in the core's plane
    // Δz = −t (the defocus that brings that image onto the detector; Δz > 0
    // is an image behind the detector), so plane k is compared with t = −Δz.
    let traced: Vec<(f64, f64)> = dz_um
        .iter()
        .map(|dz| {
            let t_mm = -dz * 1e-3;
            let m = opd_map(lens, &fo, 0.0, lam, 64, t_mm).expect("opd");
            (t_mm * 1e3, m.strehl())
        })
        .collect();
    let traced_best = traced.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap().0;
    assert!(
        (-dz_um[best] - traced_best).abs() <= 5.0,
        "{} vs {traced_best}",
        dz_um[best]
    );
    // well behind the prescription's plane (a real shift, not 0)
    assert!(traced_best > 30.0, "{traced_best}");
    // the plane-by-plane Strehl of the two routes agrees near focus
    for (k, (t, s)) in traced.iter().enumerate() {
        if (t - traced_best).abs() <= 40.0 {
            assert!(
                (tf.tf.strehl[k] - s).abs() < 0.02,
                "{t}: {} vs {s}",
                tf.tf.strehl[k]
            );
        }
    }
}

#[test]
fn one_wavelength_spectral_psf_is_the_monochromatic_psf() {
    let mut d = example("cooke_triplet.toml");
    // on axis: off axis the spectral path stretches the image and the FFT
    // path does not (tests/lens_off_axis.rs)
    d.lens = d.lens.monochromatic(0.0, 550.0);
    d.weights = vec![1.0];
    let s = LensPupilSpec {
        field_deg: Some(0.0),
        ..spec(96)
    };
    let poly = lens_psf(&d, &s, 1.0).expect("spectral");
    let mono = psf(&PsfSpec {
        design: imaging_design(&d, &s).expect("design"),
        max_memory_gb: 1.0,
    })
    .expect("mono");
    assert_eq!(poly.psf.data.dim(), mono.psf.data.dim());
    let peak = mono.psf.data.iter().cloned().fold(0.0, f64::max);
    let diff = poly
        .psf
        .data
        .iter()
        .zip(mono.psf.data.iter())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff < 1e-9 * peak, "{diff} vs peak {peak}");
    assert!((poly.psf.strehl - mono.psf.strehl).abs() < 1e-9);
}

/// A slow singlet of a dispersion-free glass: every wavelength is
/// diffraction-limited at the same focus.
const ACHROMATIC_SLOW: &str = r#"
name = "slow"
[lens]
entrance_pupil_diameter_mm = 1.5
wavelengths_nm = [450, 550, 650]
primary_wavelength_nm = 550
weights = [1, 2, 0.5]
[[lens.surface]]
radius_mm = 63.73364157
thickness_mm = 10
index = 1.7
[[lens.surface]]
radius_mm = 653.29392320
material = "air"
stop = true
"#;

#[test]
fn polychromatic_psf_is_the_weighted_sum_of_airy_patterns() {
    let d = parse(ACHROMATIC_SLOW, "slow").expect("lens");
    let r = lens_psf(&d, &spec(128), 1.0).expect("psf");
    assert!(r.psf.strehl > 0.999, "{}", r.psf.strehl);
    let n = r.psf.f_number;
    let g = r.psf.grid;
    let c = g.cols / 2;
    // energy per unit area of a unit-power Airy pattern: π/(4λ²N²)·[2J₁(v)/v]²,
    // v = πr/(λN) (Born & Wolf §8.5.2), summed with the weights
    let (waves, weights) = ([450e-9, 550e-9, 650e-9], [1.0, 2.0, 0.5]);
    let analytic = |r_m: f64| -> f64 {
        waves
            .iter()
            .zip(weights)
            .map(|(l, w)| {
                let v = std::f64::consts::PI * r_m / (l * n);
                w * std::f64::consts::PI / (4.0 * l * l * n * n) * airy_intensity(v)
            })
            .sum::<f64>()
            / 3.5
    };
    let peak = r.psf.data[[c, c]];
    let mut worst: f64 = 0.0;
    for k in 0..40 {
        let got = r.psf.data[[c, c + k]] * r.psf.energy_in_grid;
        let want = analytic(k as f64 * g.dx) * g.dx * g.dx;
        worst = worst.max((got - want).abs() / peak);
    }
    assert!(worst < 2e-3, "worst deviation {worst} of the peak");
    // and the sum is not the primary wavelength's Airy pattern alone
    let mono = |r_m: f64| airy_intensity(std::f64::consts::PI * r_m / (550e-9 * n));
    let k = (1.0 * 550e-9 * n / g.dx).round() as usize; // v = π at 550 nm
    let ratio = r.psf.data[[c, c + k]] / peak;
    assert!((ratio - mono(k as f64 * g.dx)).abs() > 0.01, "{ratio}");
}

/// The centroid of a PSF is the mean wavefront slope, i.e. the geometric
/// ray centroid (Mahajan, *Optical Imaging and Aberrations* II §1.6): off
/// axis, the polychromatic PSF's centroid relative to the primary chief ray
/// is the weighted mean of each wavelength's spot centroid — the lateral
/// colour is kept because every map is referred to one image point.
#[test]
fn off_axis_polychromatic_centroid_keeps_lateral_colour() {
    use aperture_lens::sampling::Sampling;
    use aperture_lens::spot::Bundle;
    let mut d = example("cooke_triplet.toml");
    d.lens.wavelengths_nm = vec![480.0, 650.0];
    d.lens.primary_wavelength_nm = 480.0;
    d.weights = vec![1.0, 3.0];
    let field = 20.0;
    let r = lens_psf(
        &d,
        &LensPupilSpec {
            field_deg: Some(field),
            ..spec(256)
        },
        1.0,
    )
    .expect("psf");
    let g = r.psf.grid;
    let (mut sy, mut sx, mut s) = (0.0, 0.0, 0.0);
    for ((i, j), v) in r.psf.data.indexed_iter() {
        sy += v * g.y(i);
        sx += v * g.x(j);
        s += v;
    }
    let (psf_x_um, psf_y_um) = (sx / s * 1e6, sy / s * 1e6);
    let chief = Bundle::trace(&d.lens, field, 480.0, Sampling::Uniform(3))
        .expect("chief")
        .spot()
        .chief_mm;
    let mut want_y_um = 0.0;
    for (w, wt) in [(480.0, 1.0), (650.0, 3.0)] {
        let c = Bundle::trace(&d.lens, field, w, Sampling::Uniform(256))
            .expect("spot")
            .spot()
            .centroid_mm;
        want_y_um += wt / 4.0 * (c[1] - chief[1]) * 1e3;
    }
    assert!(psf_x_um.abs() < 0.05, "{psf_x_um}");
    // several µm of lateral colour, found within a tenth of a PSF sample
    assert!(want_y_um.abs() > 2.0, "{want_y_um}");
    // The PSF is laid out stretched by the bundle's obliquity (about
    // 1/cos³θ' tangentially, θ' the chief ray's image-space angle): the
    // centroid lands at the rays' centroid. On the paraxial scale λN/Q it
    // would land at the rays' centroid × cos³θ' (0.84 here), as it did
    // before the stretch.
    let b = Bundle::trace(&d.lens, field, 480.0, Sampling::Uniform(3)).expect("chief");
    let cos3 = b.chief.d[2].powi(3);
    let ratio = psf_y_um / want_y_um;
    assert!(
        (ratio - 1.0).abs() < 0.01 && cos3 < 0.9,
        "PSF centroid {psf_y_um} µm vs rays {want_y_um} µm: ratio {ratio}, cos³θ' {cos3}"
    );
}
