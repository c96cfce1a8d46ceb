//! The superresolution workflow as a library call: a TOMBO capture of a
//! smooth scene reconstructed with known shifts beats the bicubic
//! baseline, registration runs, and the result serialises with the summary's keys.

use aperture::superres::{simulate, TomboDesign};
use aperture_workflows::superres::{
    run, ForwardModel, LambdaRule, Method, RecordedModel, Register, Shifts, Source, SuperresSpec,
};
use ndarray::Array2;

fn capture() -> (aperture::superres::Capture, Array2<f64>) {
    let scene = Array2::from_shape_fn((128, 128), |(i, j)| {
        let (y, x) = (i as f64 / 128.0, j as f64 / 128.0);
        0.5 + 0.2 * (9.0 * x).sin() * (7.0 * y).cos() + 0.2 * (23.0 * (x + y)).sin()
    });
    let design = TomboDesign {
        apertures_per_axis: 4,
        magnification: 0.25,
        lowres: (32, 32),
        cutoff_cyc_per_lowres_px: Some(1.5),
        fill_factor: 1.0,
        snr_db: Some(40.0),
        seed: 1,
    };
    (simulate(&design, &scene).unwrap(), scene)
}

fn spec(frames: Vec<Array2<f64>>, shifts: Shifts, truth: Array2<f64>) -> SuperresSpec {
    SuperresSpec {
        frames,
        channels: None,
        scale: 4,
        method: Method::Tikhonov,
        shifts,
        forward: ForwardModel {
            cutoff_cyc_per_lowres_px: Some(1.5),
            fill_factor: 1.0,
        },
        sigma: None,
        lambda: None,
        lambda_rule: LambdaRule::GradientPrior,
        iterations: None,
        flat_field: None,
        truth: Some(truth),
    }
}

#[test]
fn known_and_registered_shifts_beat_bicubic_and_serialise() {
    let (cap, truth) = capture();
    let known = run(&spec(
        cap.frames.clone(),
        Shifts::Known(cap.shifts.clone()),
        truth.clone(),
    ))
    .unwrap();
    let s = known.scores.unwrap();
    assert!(s.gain_over_bicubic_db > 1.0, "{s:?}");
    assert_eq!(known.output, [128, 128]);
    let reg = run(&spec(
        cap.frames.clone(),
        Shifts::Register(Register::Phase),
        truth,
    ))
    .unwrap();
    assert!(reg.scores.unwrap().psnr_db.is_finite());
    let v = serde_json::to_value(&reg).unwrap();
    for key in [
        "psnr_db",
        "bicubic_psnr_db",
        "noise_estimate",
        "shifts",
        "lambda_rule",
    ] {
        assert!(!v[key].is_null(), "{key}: {v}");
    }
    assert_eq!(v["registration"]["method"], "phase");
    assert_eq!(v["registration"]["frames"].as_array().unwrap().len(), 16);
}

#[test]
fn bad_specs_name_the_field() {
    let (cap, truth) = capture();
    let mut s = spec(
        cap.frames[..2].to_vec(),
        Shifts::Register(Register::Phase),
        truth,
    );
    s.method = Method::ShiftAdd;
    let e = run(&s).unwrap_err().to_string();
    assert!(
        e.contains("--method") && e.contains("at least 16 frames"),
        "{e}"
    );
    s.scale = 0;
    assert!(run(&s).unwrap_err().to_string().contains("--scale"));
}

#[test]
fn flags_override_the_recorded_model() {
    let rec = RecordedModel::from_summary_json(
        r#"{"optical_cutoff_cyc_per_lowres_px": 1.5, "fill_factor": 0.5, "scale": 4, "apertures_per_axis": 4}"#,
    )
    .unwrap();
    let (m, scale, src) = ForwardModel::resolve(None, Some(1.0), None, Some(rec));
    assert_eq!(
        (m.cutoff_cyc_per_lowres_px, m.fill_factor, scale),
        (Some(1.5), 1.0, 4)
    );
    assert_eq!(
        (src.cutoff, src.fill_factor, src.scale),
        (Source::Recorded, Source::Flag, Source::Recorded)
    );
    // a superres summary is not a simulation's
    assert!(RecordedModel::from_summary_json(r#"{"fill_factor": 1.0, "scale": 4}"#).is_none());
}
