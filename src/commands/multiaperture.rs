//! `aperture multiaperture analyze`: a lenslet array against the single
//! full-size aperture with the same pixels
//! ([`aperture_workflows::multiaperture`]); this file writes the outputs.

use crate::cli::AnalyzeArgs;
use crate::output::{ensure_dir, write_json, write_text};
use anyhow::Result;
use aperture_workflows::multiaperture::{analyze as analyse_array, AnalysisSpec};

pub fn analyze(a: &AnalyzeArgs) -> Result<()> {
    let d = aperture_io::multiaperture::load(&a.design)?;
    let r = analyse_array(&AnalysisSpec { design: d.clone() })?;
    let s = serde_json::to_value(&r.summary)?;
    ensure_dir(&a.out)?;
    write_text(&a.out.join("stf.csv"), &r.stf_csv())?;
    write_text(&a.out.join("mse.csv"), &r.mse_csv())?;
    write_json(&a.out.join("summary.json"), &s)?;
    if a.json {
        crate::say!("{s}");
        return Ok(());
    }
    // printed from the JSON values, so the console shows what summary.json holds
    crate::say!(
        "{}: K = {} sub-imagers at M = {}, Δ = {} λf/#, SNR {} dB",
        d.name,
        s["design"]["apertures"],
        s["design"]["magnification"],
        s["design"]["pixel_pitch_lambda_fnum"],
        d.snr_db
    );
    crate::say!(
        "excess noise factor passes 2 at u = {} and 10 at u = {} (units of 1/(λf/#))",
        s["excess_noise_factor_passes_2"]["of_cutoff"],
        s["excess_noise_factor_passes_10"]["of_cutoff"]
    );
    crate::say!(
        "MSE ≤ 0.1·S_f over {} of [0, 1/(2Δ)]",
        s["fraction_of_aliasing_band_with_mse_below_0_1_sf"]
    );
    crate::say!(
        "with aliasing: array/single MSE {}–{} below u = 0.05; curves cross at u = {}",
        s["aliased_mse_ratio_array_over_single_below_0_05"]["min"],
        s["aliased_mse_ratio_array_over_single_below_0_05"]["max"],
        s["aliased_mse_crossover"]["of_cutoff"]
    );
    crate::say!(
        "wrote stf.csv, mse.csv, summary.json to {}",
        a.out.display()
    );
    Ok(())
}
