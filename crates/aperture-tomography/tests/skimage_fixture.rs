//! The tomography core against scikit-image 0.26 on the same sinograms
//! (fixture written by `tests/fixtures/make_fixture.py`), and against the
//! published numbers of scikit-image's Radon gallery example (Shepp–Logan
//! 400² rescaled by 0.4 to 160², 160 angles over [0°, 180°)).

use aperture_tomography::{fbp, radon, sart::Sart, Angles, Filter, Method, Quality, Solver};
use ndarray::Array2;
use ndarray_npy::read_npy;
use serde_json::Value;

fn fixture(name: &str) -> Array2<f64> {
    let path = format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    read_npy(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn reference() -> Value {
    let path = format!("{}/tests/fixtures/skimage.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn psnr(image: &Array2<f64>, truth: &Array2<f64>) -> f64 {
    Quality::of(image, truth).unwrap().psnr_db
}

fn max_abs_diff(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// ±0.3 dB, the acceptance band of the comparison with scikit-image.
const DB_BAND: f64 = 0.3;

#[test]
fn radon_matches_skimage_radon() {
    let phantom = fixture("phantom160.npy");
    let theirs = fixture("sinogram160.npy");
    let angles = Angles::grid(0.0, 180.0, 160).unwrap();
    let ours = radon::forward(&phantom, &angles).unwrap();
    let peak = theirs.iter().copied().fold(0.0, f64::max);
    let diff = max_abs_diff(&ours, &theirs);
    println!("radon 160² × 160: max |ours − skimage| = {diff:.3e} (sinogram peak {peak:.2})");
    assert!(diff < 1e-9 * peak, "{diff}");
}

#[test]
fn fbp_matches_skimage_for_every_filter() {
    let phantom = fixture("phantom160.npy");
    let sino = fixture("sinogram160.npy");
    let angles = Angles::grid(0.0, 180.0, 160).unwrap();
    let reference = reference();
    println!("filter        skimage dB   ours dB   (RMS skimage / ours)");
    for filter in Filter::ALL {
        let rec = fbp::reconstruct(&sino, &angles, filter).unwrap();
        let q = Quality::of(&rec, &phantom).unwrap();
        let theirs = &reference["fbp"][filter.name()];
        let (t_db, t_rms) = (
            theirs["psnr_db"].as_f64().unwrap(),
            theirs["rms"].as_f64().unwrap(),
        );
        println!(
            "{:<12} {t_db:>9.3} {:>9.3}   ({t_rms:.5} / {:.5})",
            filter.name(),
            q.psnr_db,
            q.rms_error
        );
        assert!((q.psnr_db - t_db).abs() < DB_BAND, "{}", filter.name());
        // the same arithmetic: the same image to rounding
        assert!(
            (q.rms_error - t_rms).abs() < 1e-9,
            "{}: {:e}",
            filter.name(),
            q.rms_error - t_rms
        );
    }
    let rec = fbp::reconstruct(&sino, &angles, Filter::Ramp).unwrap();
    let diff = max_abs_diff(&rec, &fixture("fbp_ramp160.npy"));
    println!("ramp FBP: max |ours − skimage| = {diff:.3e}");
    assert!(diff < 1e-10, "{diff}");
    // the published figure: RMS 0.02827 (30.97 dB)
    let q = Quality::of(&rec, &phantom).unwrap();
    assert!((q.rms_error - 0.02827).abs() < 5e-6, "{}", q.rms_error);
}

#[test]
fn sart_matches_skimage_and_the_published_numbers() {
    let phantom = fixture("phantom160.npy");
    let sino = fixture("sinogram160.npy");
    let angles = Angles::grid(0.0, 180.0, 160).unwrap();
    let reference = reference();
    let one = Sart::default().run(&sino, &angles, None).unwrap();
    let two = Sart::default().run(&sino, &angles, Some(&one)).unwrap();
    let diff = max_abs_diff(&one, &fixture("sart1_160.npy"));
    println!("SART 1 it: max |ours − skimage| = {diff:.3e}");
    assert!(diff < 1e-10, "{diff}");
    // published: 0.03292 after one iteration, 0.02138 (33.40 dB) after two
    for (it, image, published) in [("1", &one, 0.03292), ("2", &two, 0.02138)] {
        let q = Quality::of(image, &phantom).unwrap();
        let t_db = reference["sart"][it]["psnr_db"].as_f64().unwrap();
        println!(
            "SART {it} it: skimage {t_db:.3} dB, ours {:.3} dB, RMS {:.5} (published {published})",
            q.psnr_db, q.rms_error
        );
        assert!((q.psnr_db - t_db).abs() < DB_BAND);
        assert!((q.rms_error - published).abs() < 5e-6, "{}", q.rms_error);
    }
}

#[test]
fn cgls_twenty_reaches_at_least_fbp() {
    let phantom = fixture("phantom160.npy");
    let sino = fixture("sinogram160.npy");
    let angles = Angles::grid(0.0, 180.0, 160).unwrap();
    let fbp = psnr(
        &Solver::new(Method::Fbp).run(&sino, &angles).unwrap().image,
        &phantom,
    );
    let cgls = Solver::new(Method::Cgls).run(&sino, &angles).unwrap();
    let q = Quality::of(&cgls.image, &phantom).unwrap();
    println!(
        "CGLS-20: {:.3} dB (RMS {:.5}); FBP ramp {fbp:.3} dB; ASTRA CGLS-20 35.15 dB (RMS 0.0175)",
        q.psnr_db, q.rms_error
    );
    assert_eq!(cgls.iterations, 20);
    assert!(q.psnr_db >= fbp, "{} < {fbp}", q.psnr_db);
}

#[test]
fn few_views_table_matches_skimage() {
    let phantom = fixture("phantom160.npy");
    let reference = reference();
    // the published table (SART-10 / FBP, dB)
    let published = [
        (4, 17.3, 7.5),
        (9, 20.0, 12.7),
        (16, 23.1, 16.7),
        (25, 26.5, 20.7),
        (45, 31.9, 27.1),
        (90, 35.7, 30.7),
    ];
    println!("  K   SART-10: published skimage ours   FBP: published skimage ours");
    for (k, pub_sart, pub_fbp) in published {
        let sino = fixture(&format!("sinogram160_k{k}.npy"));
        let angles = Angles::grid(0.0, 180.0, k).unwrap();
        let ours_fbp = psnr(
            &fbp::reconstruct(&sino, &angles, Filter::Ramp).unwrap(),
            &phantom,
        );
        let sart = Sart {
            iterations: 10,
            ..Sart::default()
        };
        let ours_sart = psnr(&sart.run(&sino, &angles, None).unwrap(), &phantom);
        let row = &reference["few_views"][k.to_string()];
        let (t_sart, t_fbp) = (
            row["sart10_psnr_db"].as_f64().unwrap(),
            row["fbp_psnr_db"].as_f64().unwrap(),
        );
        println!("{k:>3}   {pub_sart:>16.1} {t_sart:>7.2} {ours_sart:>5.2}   {pub_fbp:>12.1} {t_fbp:>7.2} {ours_fbp:>5.2}");
        assert!((ours_sart - t_sart).abs() < DB_BAND, "K={k} SART");
        assert!((ours_fbp - t_fbp).abs() < DB_BAND, "K={k} FBP");
        assert!(
            (ours_sart - pub_sart).abs() < DB_BAND && (ours_fbp - pub_fbp).abs() < DB_BAND,
            "K={k} published"
        );
    }
}
