//! `[edof]` with an empty regimes list skips the noise-regime sweep: the
//! file parses, the regime map is empty, and every nominal result (the
//! searches, the scores per design and distance) is the same number, to
//! the bit, as in the study with the sweep.

use aperture_workflows::edof::{run, EdofSpec, Target};
use aperture_workflows::Silent;
use std::path::Path;

const CLEAR: &str = include_str!("../../../examples/clear_f2.toml");

/// The clear f/2 design with a small `[edof]` study (64² Siemens star,
/// five distances, the stopped-down optimum searched) and `regimes`.
fn design(regimes: &str) -> aperture_io::design::Design {
    let text = format!(
        "{CLEAR}\n[edof]\ndistances = 5\ndesigns = [\"clear\", \"stopped\", \"stopped_optimal\"]\noptimise_steps = 4\n{regimes}\n"
    );
    aperture_io::design::parse(&text, Path::new("."), "clear_f2").expect("design")
}

fn study(regimes: &str) -> aperture_workflows::edof::EdofStudy {
    let d = design(regimes);
    let settings = d.edof.clone().expect("[edof] settings");
    let sys = &d.system;
    let sample_m = sys.spectrum.reference_m * sys.f_number / sys.sampling.padding;
    let scene = Target::SiemensStar.render(64, sample_m).expect("scene");
    run(
        &EdofSpec::new(d, settings, scene, None).expect("spec"),
        &Silent,
    )
    .expect("study")
}

#[test]
fn an_empty_regimes_list_skips_the_sweep_and_keeps_the_nominal_numbers() {
    let swept = study("regimes_full_well_e = [1000, 20000]\nregimes_read_noise_e = [3]");
    for skip in [
        "regimes_full_well_e = []",
        "regimes_read_noise_e = []\nregimes_full_well_e = [1000]",
    ] {
        let nominal = study(skip);
        let st = &nominal.frame.settings;
        assert!(st.regimes_full_well_e.is_empty() || st.regimes_read_noise_e.is_empty());
        let (a, b) = (swept.summary(), nominal.summary());
        assert_eq!(a.regime_map.len(), 2, "the swept study has its 2 × 1 cells");
        assert!(b.regime_map.is_empty(), "{skip}: the sweep ran");
        assert_eq!(nominal.regimes_csv().lines().count(), 1, "header only");
        // every nominal number, to the bit (the JSON prints 10 digits; compare the values)
        assert_eq!(a.designs.len(), b.designs.len());
        for (x, y) in swept
            .scored
            .iter()
            .flatten()
            .zip(nominal.scored.iter().flatten())
        {
            assert_eq!(x.row.psnr_db.to_bits(), y.row.psnr_db.to_bits(), "{skip}");
            assert_eq!(x.row.ssim.to_bits(), y.row.ssim.to_bits(), "{skip}");
        }
        assert_eq!(swept.search_csv(), nominal.search_csv(), "{skip}");
    }
}

#[test]
fn a_regimes_list_over_32_values_is_refused_naming_the_key() {
    let many: Vec<String> = (1..=33).map(|k| format!("{}", 100 * k)).collect();
    let text = format!(
        "{CLEAR}\n[edof]\nregimes_full_well_e = [{}]\n",
        many.join(", ")
    );
    let problems =
        aperture_io::design::parse(&text, Path::new("."), "clear_f2").expect_err("33 values");
    let all = format!("{problems:?}");
    assert!(
        all.contains("regimes_full_well_e") && all.contains("at most 32"),
        "{all}"
    );
}
