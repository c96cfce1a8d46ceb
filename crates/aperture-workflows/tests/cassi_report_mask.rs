//! The report's spectral section for a design with `[cassi.mask] kind =
//! "file"`: the file, resolved against the design's folder, is read and its
//! top-left corner used at the report's size; the numbers are the library's
//! on that cropped mask, and the previews share the chart's scale.

use aperture_cassi::colour::render_srgb_with_peak;
use aperture_cassi::mask::bernoulli;
use aperture_cassi::metrics::score;
use aperture_cassi::operator::{Architecture, CassiOperator};
use aperture_cassi::recon::{reconstruct, Method, Settings};
use aperture_cassi::synthetic::colorchecker_chart;
use ndarray::s;

fn design_with_mask(dir: &std::path::Path, side: usize) -> aperture_io::cassi::CassiDesign {
    let text = "name = \"file-mask\"\n[cassi]\nbands_nm = { start = 450, stop = 650, count = 8 }\n\
                rows = 80\ncolumns = 80\n[cassi.mask]\nkind = \"file\"\nfile = \"mask.npy\"\n";
    let m = bernoulli(side, side, 0.5, 9).unwrap();
    aperture_io::arrays::write_npy2(&dir.join("mask.npy"), &m).unwrap();
    aperture_io::cassi::parse(text, "m", dir).unwrap()
}

#[test]
fn a_mask_file_design_is_computed_on_the_mask_corner() {
    let dir = std::env::temp_dir().join(format!("aperture-report-mask-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let design = design_with_mask(&dir, 80);
    let r = aperture_workflows::cassi::report::run(&design).unwrap();
    // the library on the 64 × 64 corner of the same mask
    let chart = colorchecker_chart(64, 64, &design.bands_nm).unwrap();
    let t = bernoulli(80, 80, 0.5, 9)
        .unwrap()
        .slice(s![..64, ..64])
        .to_owned();
    let op = CassiOperator::new(Architecture::SingleDisperser, 2, vec![t], 64, 64, 8).unwrap();
    let x = chart.to_planes();
    let y = op.forward(&x).unwrap();
    let (rec, _) = reconstruct(&op, &y, &Settings::new(Method::GapTv), None).unwrap();
    let want = score(&rec, &x).unwrap();
    let got = r.reconstruction.scores.as_ref().unwrap();
    assert_eq!(got.psnr_db, want.psnr_db);
    assert_eq!(got.sam_deg, want.sam_deg);
    // the reconstruction's preview is on the chart's scale, not its own
    let cube = rec.to_cube(&design.bands_nm).unwrap();
    assert_eq!(
        r.reconstructed_rgb,
        render_srgb_with_peak(&cube, chart.max())
    );
    // a mask smaller than the report's 64 × 64: named, not a panic
    let small = design_with_mask(&dir, 40);
    let e = aperture_workflows::cassi::report::run(&small)
        .unwrap_err()
        .to_string();
    assert!(e.contains("cassi.mask.file") && e.contains("40×40"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
