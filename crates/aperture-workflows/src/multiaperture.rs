//! `multiaperture analyze`: the analytic model of a lenslet array against
//! the single full-size aperture with the same pixels (Brady §10.4,
//! eqs. 10.47–10.48): the system transfer function STF(u) = c·ĥ(u/M)·p̂(u/M)
//! of both, the Wiener error per frequency for flat signal and noise spectra
//! without and with aliasing noise, the frequencies where the excess noise
//! factor passes 2 and 10, where the aliased curves cross, and the
//! depth-of-field gain of the shorter lenses (Brady eq. 10.3). Frequency u
//! is in units of the single aperture's cutoff 1/(λ f/#).

use crate::table::{header, sig, CsvRow};
use crate::WorkflowResult;
use aperture::multiaperture::{
    comparison_curve, first_curve_crossing, first_level_crossing, fraction_at_or_below,
    local_maxima, noise_for_snr_db, ComparisonRow, MultiApertureSystem, SamplingLattice,
};
use aperture_io::multiaperture::{Camera, MultiapertureDesign};
use serde::Serialize;

/// What to analyse: a validated lenslet-array design (its SNR and
/// frequency samples included).
#[derive(Debug, Clone)]
pub struct AnalysisSpec {
    /// The design.
    pub design: MultiapertureDesign,
}

/// Below this frequency (units of the cutoff) a crossing of the aliased MSE
/// curves is not searched: there the two differ by less than 1% of the noise
/// (the array's STF falls faster near DC before the single aperture's aliasing
/// takes over), and a sign change there is not the crossover the text means.
const CROSSING_SEARCH_FROM: f64 = 1e-3;

/// The conventions line of the summary.
const CONVENTIONS: &str = "frequency u in units of the single-aperture cutoff 1/(λ f/#) (column u_cutoff) and of its aliasing limit 1/(2Δ) (u_aliasing); flat spectra S_f = 1, S_n = 10^(−SNR/10); light collection c = K·M² (equal étendue) unless given; aliasing on the shifted-array lattice (sub-pixel shifts kΔ/√K)";

/// The array as the summary names it.
#[derive(Debug, Clone, Serialize)]
pub struct ArraySummary {
    /// Name.
    pub name: String,
    /// Lenslets per axis √K.
    pub apertures_per_axis: usize,
    /// Lenslets K.
    pub apertures: usize,
    /// Focal-length ratio M of a lenslet to the single aperture.
    pub magnification: f64,
    /// Pixel pitch Δ in units of λ f/#.
    pub pixel_pitch_lambda_fnum: f64,
    /// Pixel fill factor.
    pub fill_factor: f64,
    /// Light collection c.
    pub light_collection_c: f64,
    /// Signal-to-noise ratio, dB.
    pub snr_db: f64,
}

/// A frequency in both units.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct BothUnits {
    /// Units of the single-aperture cutoff 1/(λ f/#).
    pub of_cutoff: f64,
    /// Units of the single-aperture aliasing limit 1/(2Δ).
    pub of_aliasing_limit: f64,
}

/// A local maximum of the excess noise factor.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct FactorPeak {
    /// Where, units of the cutoff.
    pub u_cutoff: f64,
    /// The factor there.
    pub factor: f64,
}

/// Smallest and largest value of a ratio over a band.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MinMax {
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

/// A near object seen by a lens focused at its hyperfocal distance.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct NearObject {
    /// Object distance, m.
    pub object_m: f64,
    /// Geometric blur diameter, pixels.
    pub blur_pixels: f64,
    /// Defocus, waves.
    pub w20_waves: f64,
    /// Strehl ratio of that defocus.
    pub strehl: f64,
}

/// One lens of the depth-of-field comparison.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct LensDof {
    /// Focal length, mm.
    pub focal_length_mm: f64,
    /// Hyperfocal distance H = F²/(N·C) + F, m.
    pub hyperfocal_m: f64,
    /// Near limit when focused at H, m.
    pub near_point_at_hyperfocal_m: f64,
    /// The near object, when the design gives one.
    pub near_object: Option<NearObject>,
}

/// The depth-of-field gain of the array's shorter lenses (Brady eq. 10.3).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct DepthOfField {
    /// Pixel pitch, µm.
    pub pixel_pitch_um: f64,
    /// Circle of confusion, µm.
    pub coc_um: f64,
    /// The single full-size lens.
    pub single: LensDof,
    /// One sub-imager, focal length M·F.
    pub sub_imager: LensDof,
    /// Near point of the sub-imager over that of the single lens.
    pub near_point_ratio: f64,
    /// The ratio eq. 10.3 predicts, M².
    pub eq_10_3_prediction_m_squared: f64,
}

/// The numbers of `summary.json` (rounded to ten significant digits).
#[derive(Debug, Clone, Serialize)]
pub struct AnalysisSummary {
    /// The array.
    pub design: ArraySummary,
    /// Units and assumptions.
    pub conventions: String,
    /// Optical cutoff of the array, units of the single cutoff.
    pub array_optical_cutoff: f64,
    /// The first three nulls of the array's pixel transfer function.
    pub array_pixel_nulls: Vec<f64>,
    /// 1/(2Δ) of the single aperture.
    pub single_aperture_aliasing_limit: f64,
    /// Aliasing limit of the shifted array.
    pub array_aliasing_limit: f64,
    /// Where the excess noise factor first passes 2.
    pub excess_noise_factor_passes_2: Option<BothUnits>,
    /// Where it first passes 10.
    pub excess_noise_factor_passes_10: Option<BothUnits>,
    /// Its three highest local maxima below the array cutoff.
    pub excess_noise_factor_peaks: Vec<FactorPeak>,
    /// Fraction of [0, 1/(2Δ)] where the array's MSE ≤ 0.1·S_f.
    pub fraction_of_aliasing_band_with_mse_below_0_1_sf: f64,
    /// Array-over-single aliased MSE for 0.005 ≤ u ≤ 0.05.
    pub aliased_mse_ratio_array_over_single_below_0_05: MinMax,
    /// First crossing of the aliased MSE curves.
    pub aliased_mse_crossover: Option<BothUnits>,
    /// The depth-of-field comparison, with a `[camera]`.
    pub depth_of_field: Option<DepthOfField>,
}

/// One row of `stf.csv`.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct StfRow {
    /// u, units of the cutoff.
    pub u_cutoff: f64,
    /// u, units of 1/(2Δ).
    pub u_aliasing: f64,
    /// STF of the array.
    pub stf_array: f64,
    /// STF of the single aperture.
    pub stf_single: f64,
}

impl CsvRow for StfRow {
    fn cells(&self) -> Vec<f64> {
        vec![
            self.u_cutoff,
            self.u_aliasing,
            self.stf_array,
            self.stf_single,
        ]
    }
}

/// One row of `mse.csv`: the comparison without (`plain`) and with aliasing.
#[derive(Debug, Clone, Copy)]
pub struct MseRow {
    /// Without aliasing noise.
    pub plain: ComparisonRow,
    /// With aliasing noise.
    pub aliased: ComparisonRow,
}

impl CsvRow for MseRow {
    fn cells(&self) -> Vec<f64> {
        let (p, a) = (&self.plain, &self.aliased);
        vec![
            p.u_cutoff,
            p.u_aliasing,
            p.mse_array,
            p.mse_reference,
            p.excess_noise_factor,
            a.mse_array,
            a.mse_reference,
            a.excess_noise_factor,
        ]
    }
}

/// The curves and the summary of one array.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// `summary.json`.
    pub summary: AnalysisSummary,
    /// Frequencies and the STF of both (`stf.csv`).
    pub stf: Vec<StfRow>,
    /// The Wiener errors per frequency (`mse.csv`).
    pub mse: Vec<MseRow>,
}

impl Analysis {
    /// The text of `stf.csv`.
    pub fn stf_csv(&self) -> String {
        let h = header(&["u_cutoff", "u_aliasing", "stf_array", "stf_single"]);
        crate::table::csv(&h, &self.stf)
    }

    /// The text of `mse.csv`.
    pub fn mse_csv(&self) -> String {
        let h = header(&[
            "u_cutoff",
            "u_aliasing",
            "mse_array",
            "mse_single",
            "excess_noise_factor",
            "mse_array_aliased",
            "mse_single_aliased",
            "excess_noise_factor_aliased",
        ]);
        crate::table::csv(&h, &self.mse)
    }

    /// Frequencies, units of the single-aperture cutoff.
    pub fn u(&self) -> Vec<f64> {
        self.stf.iter().map(|r| r.u_cutoff).collect()
    }
}

fn both_units(sys: &MultiApertureSystem, u: Option<f64>) -> Option<BothUnits> {
    u.map(|u| BothUnits {
        of_cutoff: sig(u),
        of_aliasing_limit: sig(sys.to_aliasing_units(u)),
    })
}

/// Analyses a lenslet array against the single aperture.
///
/// # Errors
/// A core refusal (SNR, sample count, an empty curve).
pub fn analyze(spec: &AnalysisSpec) -> WorkflowResult<Analysis> {
    let d = &spec.design;
    let array = &d.system;
    let single = array.reference();
    let s_f = 1.0;
    let s_n = noise_for_snr_db(s_f, d.snr_db)?;
    let plain = comparison_curve(array, &single, 1.0, d.samples, s_f, s_n, false)?;
    let aliased = comparison_curve(array, &single, 1.0, d.samples, s_f, s_n, true)?;
    let u: Vec<f64> = plain.iter().map(|r| r.u_cutoff).collect();
    let summary = summarise(d, &u, &plain, &aliased)?;
    let stf = u
        .iter()
        .map(|x| StfRow {
            u_cutoff: *x,
            u_aliasing: array.to_aliasing_units(*x),
            stf_array: array.stf(*x),
            stf_single: single.stf(*x),
        })
        .collect();
    let mse = plain
        .iter()
        .zip(&aliased)
        .map(|(p, a)| MseRow {
            plain: *p,
            aliased: *a,
        })
        .collect();
    Ok(Analysis { summary, stf, mse })
}

/// The figures of merit of the two comparison curves.
fn summarise(
    d: &MultiapertureDesign,
    u: &[f64],
    plain: &[ComparisonRow],
    aliased: &[ComparisonRow],
) -> WorkflowResult<AnalysisSummary> {
    let array = &d.system;
    let s_f = 1.0;
    let enf: Vec<f64> = plain.iter().map(|r| r.excess_noise_factor).collect();
    // (b)-style figure of merit: where the array's error stays below a tenth of the signal, over [0, 1/(2Δ)]
    let lim = array.single_aperture_aliasing_limit();
    let k_lim = u.iter().position(|x| *x > lim).unwrap_or(u.len());
    let below = if k_lim >= 2 {
        let mse: Vec<f64> = plain[..k_lim].iter().map(|r| r.mse_array).collect();
        fraction_at_or_below(&u[..k_lim], &mse, 0.1 * s_f)?
    } else {
        f64::NAN
    };
    // aliased comparison: the ratio in the low band and the crossover
    let k0 = u
        .iter()
        .position(|x| *x >= CROSSING_SEARCH_FROM)
        .unwrap_or(0);
    let ratio: Vec<f64> = aliased
        .iter()
        .map(|r| r.mse_array / r.mse_reference)
        .collect();
    let mse_a: Vec<f64> = aliased[k0..].iter().map(|r| r.mse_array).collect();
    let mse_s: Vec<f64> = aliased[k0..].iter().map(|r| r.mse_reference).collect();
    let crossing = first_curve_crossing(&u[k0..], &mse_a, &mse_s)?;
    let low: Vec<f64> = u
        .iter()
        .zip(&ratio)
        .filter(|(x, _)| **x >= 0.1 * 0.05 && **x <= 0.05)
        .map(|(_, r)| *r)
        .collect();
    let mut peaks = local_maxima(u, &enf)?;
    peaks.retain(|(x, _)| *x < array.optical_cutoff());
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    peaks.truncate(3);
    Ok(AnalysisSummary {
        design: ArraySummary {
            name: d.name.clone(),
            apertures_per_axis: array.apertures_per_axis(),
            apertures: array.aperture_count(),
            magnification: array.magnification(),
            pixel_pitch_lambda_fnum: array.pixel_pitch_lambda_fnum(),
            fill_factor: array.fill_factor(),
            light_collection_c: array.light_collection(),
            snr_db: d.snr_db,
        },
        conventions: CONVENTIONS.into(),
        array_optical_cutoff: sig(array.optical_cutoff()),
        array_pixel_nulls: (1..=3).map(|j| sig(array.pixel_null(j))).collect(),
        single_aperture_aliasing_limit: sig(lim),
        array_aliasing_limit: sig(array.aliasing_limit(SamplingLattice::ShiftedArray)),
        excess_noise_factor_passes_2: both_units(array, first_level_crossing(u, &enf, 2.0)?),
        excess_noise_factor_passes_10: both_units(array, first_level_crossing(u, &enf, 10.0)?),
        excess_noise_factor_peaks: peaks
            .iter()
            .map(|(x, y)| FactorPeak {
                u_cutoff: sig(*x),
                factor: sig(*y),
            })
            .collect(),
        fraction_of_aliasing_band_with_mse_below_0_1_sf: sig(below),
        aliased_mse_ratio_array_over_single_below_0_05: MinMax {
            min: sig(low.iter().cloned().fold(f64::INFINITY, f64::min)),
            max: sig(low.iter().cloned().fold(f64::NEG_INFINITY, f64::max)),
        },
        aliased_mse_crossover: both_units(array, crossing),
        depth_of_field: d.camera.map(|c| depth_of_field(array, &c)),
    })
}

/// The depth-of-field gain of the array's shorter lenses (Brady eq. 10.3,
/// H = F²/(N·C) + F): with the same pixels and circle of confusion, a
/// sub-imager of focal length M·F has a hyperfocal distance (and near point
/// when focused there) about M² times the reference's. For a near object,
/// each lens focused at its own hyperfocal distance: the geometric blur in
/// pixels and the defocus W20 (waves), with the Strehl ratio of that defocus.
pub fn depth_of_field(array: &MultiApertureSystem, c: &Camera) -> DepthOfField {
    use aperture::dof::{blur_diameter_m, dof_limits, hyperfocal_m, w20_waves};
    let pitch_m = array.pixel_pitch_lambda_fnum() * c.wavelength_m * c.f_number;
    let coc_m = c.coc_pixels * pitch_m;
    let lens = |f_m: f64| {
        let h = hyperfocal_m(f_m, c.f_number, coc_m);
        let near = dof_limits(f_m, c.f_number, coc_m, h).near_m;
        let near_object = c.near_object_m.map(|z| {
            let w20 = w20_waves(f_m, c.f_number, h, z, c.wavelength_m);
            NearObject {
                object_m: z,
                blur_pixels: sig(blur_diameter_m(f_m, c.f_number, h, z) / pitch_m),
                w20_waves: sig(w20),
                strehl: sig(aperture::analytic::defocus_strehl(w20)),
            }
        });
        let dof = LensDof {
            focal_length_mm: sig(f_m * 1e3),
            hyperfocal_m: sig(h),
            near_point_at_hyperfocal_m: sig(near),
            near_object,
        };
        (dof, near)
    };
    let m = array.magnification();
    let (single, n1) = lens(c.focal_length_m);
    let (sub_imager, nk) = lens(m * c.focal_length_m);
    DepthOfField {
        pixel_pitch_um: sig(pitch_m * 1e6),
        coc_um: sig(coc_m * 1e6),
        near_point_ratio: sig(nk / n1),
        eq_10_3_prediction_m_squared: sig(m * m),
        single,
        sub_imager,
    }
}
