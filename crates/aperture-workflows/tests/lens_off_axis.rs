//! The off-axis PSF of a traced lens on its flat image plane, against an
//! independent reference: the Debye sum of one plane wave per traced ray,
//! `U(x) = Σ_j exp(i2π/λ·[OPL_j + n'·d_j·(x − p_j)])` over the rays' image
//! points `p_j`, directions `d_j` and optical paths (Born & Wolf §8.8). It
//! uses neither the OPD map's sphere, nor the stretch's linear fit, nor the
//! MFT. Without the stretch the tangential width is ~17 % small at 20°.

use aperture_io::lens::LensDesign;
use aperture_lens::bundle::image_stretch;
use aperture_lens::launch::Launcher;
use aperture_lens::paraxial::first_order;
use aperture_lens::spot::trace_points;
use aperture_lens::trace::Tracer;
use aperture_workflows::lens_imaging::{lens_focus_stack, lens_psf, LensPupilSpec};
use num_complex::Complex64;

fn cooke_at(lam: f64) -> LensDesign {
    let path = format!(
        "{}/../../examples/cooke_triplet.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut d = aperture_io::lens::load(std::path::Path::new(&path)).expect("example lens");
    d.lens = d.lens.monochromatic(0.0, lam);
    d.weights = vec![1.0];
    d
}

/// Intensity-weighted centroid and RMS widths `(σ_x, σ_y)` of a window
/// `[y][x]` with sample `dx`.
fn widths(w: &[f64], m: usize, dx: f64) -> (f64, f64) {
    let total: f64 = w.iter().sum();
    let (mut cx, mut cy) = (0.0, 0.0);
    for (k, v) in w.iter().enumerate() {
        cx += v * (k % m) as f64;
        cy += v * (k / m) as f64;
    }
    (cx, cy) = (cx / total, cy / total);
    let (mut sx, mut sy) = (0.0, 0.0);
    for (k, v) in w.iter().enumerate() {
        sx += v * ((k % m) as f64 - cx).powi(2);
        sy += v * ((k / m) as f64 - cy).powi(2);
    }
    ((sx / total).sqrt() * dx, (sy / total).sqrt() * dx)
}

/// The lens's PSF at `field` (one wavelength) and the Debye sum of its
/// rays on a 48² window about the chief ray's point: the RMS widths (µm) of
/// both, `(ours_x, ours_y, reference_x, reference_y)`, and the patterns'
/// normalised correlation.
fn against_debye_sum(d: &LensDesign, field: f64) -> ([f64; 4], f64) {
    let lam = d.lens.primary_wavelength_nm;
    let spec = LensPupilSpec {
        field_deg: Some(field),
        opd_samples: None,
        padding: 2.0,
    };
    let psf = lens_psf(d, &spec, 1.0).expect("psf").psf;
    let (m, dx_mm) = (psf.grid.cols, psf.grid.dx * 1e3);
    let half = 24usize;
    let w = 2 * half;
    let ours: Vec<f64> = (0..w * w)
        .map(|k| psf.data[[m / 2 - half + k / w, m / 2 - half + k % w]])
        .collect();

    // the reference: one plane wave per ray of a 160² entrance-pupil grid
    // (lost rays carry nothing)
    let lens = &d.lens;
    let fo = first_order(lens, lam).expect("first order");
    let tracer = Tracer::new(lens, lam);
    let launcher = Launcher::for_lens(lens, &fo, &tracer, field).expect("launcher");
    let mut chief = launcher.ray(0.0, 0.0);
    assert!(tracer.trace(&mut chief).is_valid());
    let n = 160usize;
    let at = |i: usize| (2.0 * i as f64 - (n as f64 - 1.0)) / n as f64;
    let pupil: Vec<[f64; 2]> = (0..n * n)
        .map(|k| [at(k % n), at(k / n)])
        .filter(|q| q[0] * q[0] + q[1] * q[1] <= 1.0)
        .collect();
    let rays = trace_points(&tracer, &launcher, &pupil);
    let k0 = std::f64::consts::TAU / (lam * 1e-6);
    let ni = tracer.n_image();
    let coord = |a: usize| (a as f64 - half as f64) * dx_mm;
    let mut field_sum = vec![Complex64::default(); w * w];
    for r in rays.iter().filter(|r| r.status.is_valid()) {
        let (p, dvec) = (r.ray.p, r.ray.d);
        // phase at the chief ray's point c, then separable in x and y
        let base = k0
            * (r.ray.opl_mm + ni * (dvec[0] * (chief.p[0] - p[0]) + dvec[1] * (chief.p[1] - p[1])));
        let ex: Vec<Complex64> = (0..w)
            .map(|a| Complex64::from_polar(1.0, k0 * ni * dvec[0] * coord(a)))
            .collect();
        let c0 = Complex64::from_polar(1.0, base);
        for b in 0..w {
            let cy = c0 * Complex64::from_polar(1.0, k0 * ni * dvec[1] * coord(b));
            for (u, e) in field_sum[b * w..(b + 1) * w].iter_mut().zip(&ex) {
                *u += cy * e;
            }
        }
    }
    let reference: Vec<f64> = field_sum.iter().map(|u| u.norm_sqr()).collect();
    let (ox, oy) = widths(&ours, w, dx_mm * 1e3);
    let (rx, ry) = widths(&reference, w, dx_mm * 1e3);
    let dot: f64 = ours.iter().zip(&reference).map(|(a, b)| a * b).sum();
    let na: f64 = ours.iter().map(|a| a * a).sum();
    let nb: f64 = reference.iter().map(|b| b * b).sum();
    ([ox, oy, rx, ry], dot / (na * nb).sqrt())
}

/// Widths within 3 % of the Debye sum's along both axes, correlation > 0.99.
fn assert_matches([ox, oy, rx, ry]: [f64; 4], corr: f64) {
    assert!(
        (ox / rx - 1.0).abs() < 0.03,
        "sagittal width {ox} against {rx}"
    );
    assert!(
        (oy / ry - 1.0).abs() < 0.03,
        "tangential width {oy} against {ry}"
    );
    assert!(corr > 0.99, "pattern correlation {corr}");
}

#[test]
fn cooke_psf_at_20_degrees_matches_the_debye_sum_of_its_rays() {
    let (lam, field) = (550.0, 20.0);
    let d = cooke_at(lam);
    let ([ox, oy, rx, ry], corr) = against_debye_sum(&d, field);
    let fo = first_order(&d.lens, lam).expect("first order");
    let s = image_stretch(&d.lens, &fo, field, lam).expect("stretch");
    eprintln!(
        "widths µm: ours {ox:.4} × {oy:.4}, Debye sum {rx:.4} × {ry:.4}; correlation {corr:.5}; stretch {s:?}"
    );
    // the stretch matters here: without it σ_y would be ~1/s_y of the reference
    assert!(s[1] > 1.12, "tangential stretch {}", s[1]);
    assert_matches([ox, oy, rx, ry], corr);
}

/// The Cooke triplet with its front clear semi-diameter cut to 7 mm: at 20°
/// about a fifth of the entrance pupil's rays are clipped, and the PSF is
/// that of the vignetted pupil (its lost samples transmit nothing).
#[test]
fn vignetted_cooke_psf_is_that_of_the_rays_that_pass() {
    let path = format!(
        "{}/../../examples/cooke_triplet.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).expect("example").replacen(
        "radius_mm = 22.01359\n",
        "radius_mm = 22.01359\nsemi_diameter_mm = 7.0\n",
        1,
    );
    let mut d = aperture_io::lens::parse(&text, "cooke_vignetted").expect("lens");
    d.lens = d.lens.monochromatic(0.0, 550.0);
    d.weights = vec![1.0];
    let fo = first_order(&d.lens, 550.0).expect("first order");
    let map = aperture_lens::opd::opd_map(&d.lens, &fo, 20.0, 550.0, 128, 0.0).expect("opd");
    let inside = map.mask.len() as f64 * std::f64::consts::FRAC_PI_4;
    let clipped = 1.0 - map.mask.iter().filter(|m| **m).count() as f64 / inside;
    assert!(clipped > 0.15, "clipped fraction {clipped}");
    let ([ox, oy, rx, ry], corr) = against_debye_sum(&d, 20.0);
    eprintln!(
        "vignetted: ours {ox:.4} × {oy:.4}, Debye sum {rx:.4} × {ry:.4}; correlation {corr:.5}"
    );
    assert_matches([ox, oy, rx, ry], corr);
}

#[test]
fn stretch_follows_the_oblique_exit_pupil_and_is_one_on_axis() {
    let d = cooke_at(550.0);
    let lens = &d.lens;
    let fo = first_order(lens, 550.0).expect("first order");
    assert_eq!(
        image_stretch(lens, &fo, 0.0, 550.0).expect("axis"),
        [1.0, 1.0]
    );
    for field in [14.0, 20.0] {
        // the chief ray's image-space angle θ'
        let tracer = Tracer::new(lens, 550.0);
        let launcher = Launcher::for_lens(lens, &fo, &tracer, field).expect("launcher");
        let mut chief = launcher.ray(0.0, 0.0);
        assert!(tracer.trace(&mut chief).is_valid());
        let cos_t = chief.d[2];
        let s = image_stretch(lens, &fo, field, 550.0).expect("stretch");
        // an idealised exit pupil: 1/cos θ' and 1/cos³ θ'; the triplet's
        // pupil aberrations move them by a few per cent
        assert!(
            (s[0] * cos_t - 1.0).abs() < 0.04,
            "{field}°: s_x {} cos θ' {cos_t}",
            s[0]
        );
        assert!(
            (s[1] * cos_t.powi(3) - 1.0).abs() < 0.06,
            "{field}°: s_y {} cos θ' {cos_t}",
            s[1]
        );
    }
}

#[test]
fn monochromatic_through_focus_off_axis_is_the_stretched_psf_in_focus() {
    let d = cooke_at(550.0);
    let spec = LensPupilSpec {
        field_deg: Some(20.0),
        opd_samples: None,
        padding: 2.0,
    };
    let result = lens_psf(&d, &spec, 1.0).expect("psf");
    let psf = result.psf;
    // summary.json states the stretch applied: the bundle fit's
    let fo = first_order(&d.lens, 550.0).expect("first order");
    let fit = image_stretch(&d.lens, &fo, 20.0, 550.0).expect("stretch");
    let stated = result
        .summary
        .image_stretch
        .expect("a lens PSF states its stretch");
    for (a, b) in stated.iter().zip(&fit) {
        assert!((a - b).abs() <= 1e-9 * b, "stated {stated:?}, fit {fit:?}");
    }
    assert!(stated[1] > 1.12, "{stated:?}");
    let mut full = aperture_io::lens::load(std::path::Path::new(&format!(
        "{}/../../examples/cooke_triplet.toml",
        env!("CARGO_MANIFEST_DIR")
    )))
    .expect("example lens");
    full.lens.primary_wavelength_nm = 550.0;
    let tf = lens_focus_stack(&full, &spec, &[0.0], true, 1.0).expect("through focus");
    assert_eq!(tf.tf.grid.cols, psf.grid.cols);
    let worst = psf
        .data
        .iter()
        .zip(&tf.tf.stack)
        .fold(0.0_f64, |w, (a, b)| w.max((a - b).abs()));
    let peak = psf.data.iter().cloned().fold(0.0, f64::max);
    assert!(
        worst <= 1e-12 * peak,
        "in-focus plane differs by {worst} (peak {peak})"
    );
    assert!((tf.tf.strehl[0] - psf.strehl).abs() < 1e-12);
    assert_eq!(tf.summary.image_stretch, Some(stated));
    // on axis the FFT path states no stretch: [1, 1]
    let axis = LensPupilSpec {
        field_deg: Some(0.0),
        ..spec
    };
    let tf0 = lens_focus_stack(&full, &axis, &[0.0], true, 1.0).expect("on axis");
    assert_eq!(tf0.summary.image_stretch, Some([1.0, 1.0]));
    let psf0 = lens_psf(&d, &axis, 1.0).expect("psf on axis");
    assert_eq!(psf0.summary.image_stretch, Some([1.0, 1.0]));
}
