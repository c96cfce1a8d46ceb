//! Synthetic test targets made by code: Siemens star, slanted edge, USAF-1951
//! bar element and a grid of points.
//!
//! ## Conventions
//! - Every target is returned as a [`Field<f64>`] on the square image-plane grid
//!   [`Grid::centred`]`(n, dx_m, Plane::Image)`: `data[[row, col]] = data[[y, x]]`,
//!   the origin at index `n/2` on both axes (the centre of pixel `(n/2, n/2)`),
//!   `x_j = (j − n/2)·dx_m`, `y_i = (i − n/2)·dx_m`; `y` grows with the row
//!   index (downwards when the array is shown as an image).
//! - Values are intensities in `[0, 1]`.
//! - A pixel value is the mean of the continuous pattern over the pixel's full
//!   square `dx × dx` (a box pixel, fill factor 1). The edge and bar targets
//!   compute that mean exactly (area coverage); the star approximates it by
//!   `s × s` point samples per pixel; the points are point-sampled.
//! - Grids are limited to [`MAX_TARGET_SAMPLES`] samples across.
//!
//! ## Sources
//! - USAF-1951 resolution target (MIL-STD-150A): element `E` of group `G` has
//!   `2^(G + (E−1)/6)` line pairs per millimetre; each element is two sets of
//!   three bars, each bar `1/(2f)` wide and five times as long, the gaps equal
//!   to the bar width. The placement of the two sets used here is this
//!   module's own (see [`usaf_bars`]), not the printed chart layout.
//! - Siemens star: `N` bright sectors alternate with `N` dark ones, so the
//!   local frequency at radius `r` is `N/(2πr)` cycles per unit length.

use crate::error::{require_finite, require_positive, Error, Result};
use crate::field::Field;
use crate::grid::{Grid, Plane};
use ndarray::Array2;

/// Largest number of samples across a target grid (a 16384² grid holds 2.1 GB).
pub const MAX_TARGET_SAMPLES: usize = 16_384;

/// Largest supersampling factor per axis accepted by [`siemens_star`].
pub const MAX_SUPERSAMPLE: usize = 16;

/// Largest edge angle from vertical accepted by [`slanted_edge`], in degrees.
pub const MAX_EDGE_TARGET_ANGLE_DEG: f64 = 45.0;

/// Checks the size and spacing of a target grid and builds it.
fn target_grid(n: usize, dx_m: f64) -> Result<Grid> {
    if !(2..=MAX_TARGET_SAMPLES).contains(&n) {
        return Err(Error::invalid(
            "target.samples",
            n,
            format!("must be in 2..={MAX_TARGET_SAMPLES} samples across"),
        ));
    }
    require_positive("target.sample_um", dx_m * 1e6)?;
    Ok(Grid::centred(n, dx_m, Plane::Image))
}

/// Checks that an intensity level lies in `[0, 1]`.
fn check_level(field: &str, v: f64) -> Result<f64> {
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(Error::invalid(
            field,
            v,
            "intensity levels must lie in [0, 1]",
        ))
    }
}

/// Local spatial frequency of a Siemens star of `spokes` bright sectors at
/// radius `r_m`: `spokes/(2π·r)` cycles per metre.
pub fn siemens_star_frequency_cyc_per_m(spokes: usize, r_m: f64) -> f64 {
    spokes as f64 / (2.0 * std::f64::consts::PI * r_m)
}

/// A Siemens star of `spokes` bright sectors (and as many dark ones, each
/// `π/spokes` wide) inside a disc of radius `radius_m` centred on the grid
/// origin; outside the disc the value is the mid level 0.5.
///
/// The pattern is 1 where `sin(spokes·φ) ≥ 0` (`φ = atan2(y, x)`) and 0
/// elsewhere; each pixel is the mean of `supersample × supersample` point
/// samples spread evenly over its square (4 is a good choice), which
/// anti-aliases the sector boundaries. The mean of the whole target is
/// 0.5 up to the pixelation of the disc and of the centre.
///
/// # Errors
/// [`Error::InvalidInput`] for `n` outside `2..=`[`MAX_TARGET_SAMPLES`], a
/// non-positive spacing or radius, `spokes = 0`, or `supersample` outside
/// `1..=`[`MAX_SUPERSAMPLE`].
pub fn siemens_star(
    n: usize,
    dx_m: f64,
    spokes: usize,
    radius_m: f64,
    supersample: usize,
) -> Result<Field<f64>> {
    let grid = target_grid(n, dx_m)?;
    if spokes == 0 {
        return Err(Error::invalid(
            "target.spokes",
            spokes,
            "need at least one bright sector",
        ));
    }
    require_positive("target.radius_um", radius_m * 1e6)?;
    if !(1..=MAX_SUPERSAMPLE).contains(&supersample) {
        return Err(Error::invalid(
            "target.supersample",
            supersample,
            format!("must be in 1..={MAX_SUPERSAMPLE} samples per pixel along each axis"),
        ));
    }
    let s = supersample;
    // sub-sample offsets in pixel units, symmetric about the pixel centre
    let offsets: Vec<f64> = (0..s).map(|k| (k as f64 + 0.5) / s as f64 - 0.5).collect();
    let r2 = radius_m * radius_m;
    let m = spokes as f64;
    let inv = 1.0 / (s * s) as f64;
    let data = Array2::from_shape_fn((n, n), |(i, j)| {
        let (xc, yc) = (grid.x(j), grid.y(i));
        let mut acc = 0.0;
        for oy in &offsets {
            let y = yc + oy * dx_m;
            for ox in &offsets {
                let x = xc + ox * dx_m;
                acc += if x * x + y * y > r2 {
                    0.5
                } else if (m * y.atan2(x)).sin() >= 0.0 {
                    1.0
                } else {
                    0.0
                };
            }
        }
        acc * inv
    });
    Ok(Field::new(data, grid))
}

/// `∫ clamp(u, 0, 1)` over a pixel row, as the mean of `clamp(c − t·v, 0, 1)`
/// for `v ∈ [v0, v0 + 1]`: the function is piecewise linear with kinks where
/// `c − t·v` is 0 or 1, so the interval is cut there and each piece is
/// integrated exactly by its midpoint.
fn mean_clamped_linear(c: f64, t: f64, v0: f64) -> f64 {
    let v1 = v0 + 1.0;
    let mut cuts = [v0, v1, v0, v0];
    let mut k = 2;
    if t != 0.0 {
        for level in [0.0, 1.0] {
            let v = (c - level) / t;
            if v > v0 && v < v1 {
                cuts[k] = v;
                k += 1;
            }
        }
    }
    let cuts = &mut cuts[..k];
    cuts.sort_by(f64::total_cmp);
    cuts.windows(2)
        .map(|w| {
            let mid = 0.5 * (w[0] + w[1]);
            (c - t * mid).clamp(0.0, 1.0) * (w[1] - w[0])
        })
        .sum()
}

/// A straight edge through the grid origin, tilted by `angle_deg` from the
/// vertical (column) direction: `high` where `x > y·tan(angle)`, `low`
/// elsewhere. A positive angle moves the edge towards +x (larger column
/// index) as the row index grows, by `tan(angle)` pixels per row.
///
/// Each pixel is the exact mean of the step over its square (area
/// coverage), so the sum of a row that the edge crosses well inside the grid
/// changes by exactly `(high − low)·tan(angle)` from one row to the next. For
/// a near-horizontal edge, transpose the array (`data.t()`).
///
/// # Errors
/// [`Error::InvalidInput`] for a bad grid, `|angle_deg|` above
/// [`MAX_EDGE_TARGET_ANGLE_DEG`], or a level outside `[0, 1]`.
pub fn slanted_edge(
    n: usize,
    dx_m: f64,
    angle_deg: f64,
    low: f64,
    high: f64,
) -> Result<Field<f64>> {
    let grid = target_grid(n, dx_m)?;
    require_finite("target.angle_deg", angle_deg)?;
    if angle_deg.abs() > MAX_EDGE_TARGET_ANGLE_DEG {
        return Err(Error::invalid(
            "target.angle_deg",
            angle_deg,
            format!(
                "the edge angle from vertical must be within ±{MAX_EDGE_TARGET_ANGLE_DEG}°; \
                 transpose the target for a near-horizontal edge"
            ),
        ));
    }
    let low = check_level("target.low", low)?;
    let high = check_level("target.high", high)?;
    let t = angle_deg.to_radians().tan();
    let c0 = grid.centre_col;
    let r0 = grid.centre_row;
    let data = Array2::from_shape_fn((n, n), |(i, j)| {
        // pixel units relative to the origin: the pixel spans [u0, u0+1] × [v0, v0+1]
        let u1 = j as f64 - c0 + 0.5;
        let v0 = i as f64 - r0 - 0.5;
        // covered length of the row at height v: clamp(u1 − t·v, 0, 1)
        let cover = mean_clamped_linear(u1, t, v0);
        low + (high - low) * cover
    });
    Ok(Field::new(data, grid))
}

/// Lowest USAF-1951 group accepted.
pub const USAF_MIN_GROUP: i32 = -10;
/// Highest USAF-1951 group accepted.
pub const USAF_MAX_GROUP: i32 = 20;

/// Spatial frequency of USAF-1951 group `group`, element `element`:
/// `2^(group + (element − 1)/6)` line pairs per millimetre.
///
/// # Errors
/// [`Error::InvalidInput`] for an element outside 1..=6 or a group outside
/// [`USAF_MIN_GROUP`]..=[`USAF_MAX_GROUP`].
pub fn usaf_frequency_lp_per_mm(group: i32, element: u32) -> Result<f64> {
    if !(USAF_MIN_GROUP..=USAF_MAX_GROUP).contains(&group) {
        return Err(Error::invalid(
            "target.group",
            group,
            format!("must be in {USAF_MIN_GROUP}..={USAF_MAX_GROUP}"),
        ));
    }
    if !(1..=6).contains(&element) {
        return Err(Error::invalid(
            "target.element",
            element,
            "USAF-1951 elements are numbered 1..=6",
        ));
    }
    Ok(2f64.powf(group as f64 + (element as f64 - 1.0) / 6.0))
}

/// Bar width `1/(2f)` of a USAF-1951 element, in metres.
///
/// # Errors
/// As [`usaf_frequency_lp_per_mm`].
pub fn usaf_bar_width_m(group: i32, element: u32) -> Result<f64> {
    let f_lp_per_mm = usaf_frequency_lp_per_mm(group, element)?;
    Ok(1e-3 / (2.0 * f_lp_per_mm))
}

/// Overlap length of `[a0, a1]` and `[b0, b1]`.
fn overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    (a1.min(b1) - a0.max(b0)).max(0.0)
}

/// One USAF-1951 element (group `group`, element `element`) as bright bars
/// (1) on a dark background (0), on an `n × n` grid of pitch `pixel_pitch_m`.
///
/// Layout, with `w` the bar width [`usaf_bar_width_m`] and the origin at the
/// grid centre: the element occupies `x ∈ [−6w, 6w]`, `y ∈ [−2.5w, 2.5w]`.
/// - *Vertical set* (bars along y, spaced along x: it tests the frequency
///   along x) on the left, in `x ∈ [−6w, −w]`: bars at
///   `x ∈ [−6w + 2kw, −5w + 2kw]`, `k = 0, 1, 2`, each `5w` long.
/// - *Horizontal set* (bars along x, spaced along y) on the right, in
///   `x ∈ [w, 6w]`: bars at `y ∈ [−2.5w + 2kw, −1.5w + 2kw]`, `k = 0, 1, 2`.
///
/// The gap between the sets is `2w`. Pixel values are exact area coverage.
///
/// # Errors
/// As [`usaf_frequency_lp_per_mm`]; [`Error::InvalidInput`] for a bad grid or
/// when the element (`12w` wide) does not fit in `n·pixel_pitch_m`.
pub fn usaf_bars(group: i32, element: u32, pixel_pitch_m: f64, n: usize) -> Result<Field<f64>> {
    let grid = target_grid(n, pixel_pitch_m)?;
    let w = usaf_bar_width_m(group, element)?;
    // the grid reaches (c + 0.5)·p to the left and (n − 1 − c + 0.5)·p to the right
    let right_m = (n as f64 - 0.5 - grid.centre_col) * pixel_pitch_m;
    let left_m = (grid.centre_col + 0.5) * pixel_pitch_m;
    if 6.0 * w > right_m.min(left_m) * (1.0 + 1e-12) {
        return Err(Error::invalid(
            "target.samples",
            n,
            format!(
                "element G{group} E{element} is {:.1} pixels wide (12 bar widths); \
                 use at least {} samples or a larger pixel pitch",
                12.0 * w / pixel_pitch_m,
                (12.0 * w / pixel_pitch_m).ceil() as usize + 1
            ),
        ));
    }
    // rectangles [x0, x1, y0, y1] in metres
    let mut bars = Vec::with_capacity(6);
    for k in 0..3 {
        let kf = k as f64;
        bars.push([
            (-6.0 + 2.0 * kf) * w,
            (-5.0 + 2.0 * kf) * w,
            -2.5 * w,
            2.5 * w,
        ]);
        bars.push([w, 6.0 * w, (-2.5 + 2.0 * kf) * w, (-1.5 + 2.0 * kf) * w]);
    }
    let h = 0.5 * pixel_pitch_m;
    let area = pixel_pitch_m * pixel_pitch_m;
    let data = Array2::from_shape_fn((n, n), |(i, j)| {
        let (x, y) = (grid.x(j), grid.y(i));
        let covered: f64 = bars
            .iter()
            .map(|b| overlap(x - h, x + h, b[0], b[1]) * overlap(y - h, y + h, b[2], b[3]))
            .sum();
        (covered / area).clamp(0.0, 1.0)
    });
    Ok(Field::new(data, grid))
}

/// The shape of each point of [`point_grid`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointShape {
    /// A single pixel of value 1.
    Pixel,
    /// A Gaussian blob `exp(−r²/(2σ²))` of peak 1, point-sampled at pixel centres.
    Gaussian {
        /// Standard deviation σ in metres.
        sigma_m: f64,
    },
}

/// The column (or row) indices of the points of a grid of pitch `spacing_px`
/// through the centre index `c` of an axis of `n` samples.
fn lattice(n: usize, c: usize, spacing_px: usize) -> Vec<usize> {
    let first = c % spacing_px;
    (first..n).step_by(spacing_px).collect()
}

/// A square lattice of points every `spacing_px` pixels along x and y, one of
/// them at the grid origin (index `n/2`), covering the whole grid; 0 between
/// points.
///
/// With [`PointShape::Gaussian`] each pixel takes the value of the nearest
/// point's blob (the blobs do not add, so the values stay in `[0, 1]`; they
/// overlap by less than `exp(−s²/(8σ²))` for a spacing `s`). Blobs of points
/// near the border are cut by it.
///
/// # Errors
/// [`Error::InvalidInput`] for a bad grid, `spacing_px = 0` or a
/// non-positive σ.
pub fn point_grid(n: usize, dx_m: f64, spacing_px: usize, shape: PointShape) -> Result<Field<f64>> {
    let grid = target_grid(n, dx_m)?;
    if spacing_px == 0 {
        return Err(Error::invalid(
            "target.spacing_px",
            spacing_px,
            "the point spacing must be at least one pixel",
        ));
    }
    let c = n / 2;
    let points = lattice(n, c, spacing_px);
    let mut data = Array2::zeros((n, n));
    match shape {
        PointShape::Pixel => {
            for &i in &points {
                for &j in &points {
                    data[[i, j]] = 1.0;
                }
            }
        }
        PointShape::Gaussian { sigma_m } => {
            require_positive("target.sigma_um", sigma_m * 1e6)?;
            let sigma_px = sigma_m / dx_m;
            // distance in pixels from index k to the nearest lattice point
            let (lo, hi) = match (points.first(), points.last()) {
                (Some(&lo), Some(&hi)) => (lo as f64, hi as f64),
                _ => return Ok(Field::new(data, grid)),
            };
            let s = spacing_px as f64;
            let nearest = |k: usize| -> f64 {
                let kf = k as f64;
                let p = (lo + ((kf - lo) / s).round() * s).clamp(lo, hi);
                kf - p
            };
            let d: Vec<f64> = (0..n).map(nearest).collect();
            let g: Vec<f64> = d
                .iter()
                .map(|t| (-t * t / (2.0 * sigma_px * sigma_px)).exp())
                .collect();
            data = Array2::from_shape_fn((n, n), |(i, j)| g[i] * g[j]);
        }
    }
    Ok(Field::new(data, grid))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn usaf_group2_element3() {
        let f = usaf_frequency_lp_per_mm(2, 3).unwrap();
        assert!((f - 5.039_684_199_579_493).abs() < 1e-12, "{f}");
        let w = usaf_bar_width_m(2, 3).unwrap();
        assert!((w - 99.212_565_748e-6).abs() < 1e-14, "{w}");
        // at a 5 µm pitch a bar is 19.84 pixels wide
        let pitch = 5e-6;
        assert!((w / pitch - 19.842_5).abs() < 1e-3);
        let t = usaf_bars(2, 3, pitch, 256).unwrap();
        let c = 128;
        // the row through the centre crosses the three vertical bars: 3w of bar
        let left: f64 = (0..c).map(|j| t.data[[c, j]]).sum();
        assert!((left - 3.0 * w / pitch).abs() < 1e-9, "{left}");
        // a column through the middle of the horizontal set (x = 3.5w) crosses 3w
        let j = c + (3.5 * w / pitch).round() as usize;
        let down: f64 = t.data.column(j).sum();
        assert!((down - 3.0 * w / pitch).abs() < 1e-9, "{down}");
        // six bars of w × 5w
        let total = t.data.sum();
        assert!((total - 30.0 * (w / pitch).powi(2)).abs() < 1e-6, "{total}");
        assert!(t.data.iter().all(|v| (0.0..=1.0).contains(v)));
    }

    #[test]
    fn usaf_rejects_bad_element_and_small_grid() {
        assert!(usaf_frequency_lp_per_mm(0, 7).is_err());
        assert!(usaf_frequency_lp_per_mm(0, 0).is_err());
        assert!((usaf_frequency_lp_per_mm(0, 1).unwrap() - 1.0).abs() < 1e-15);
        assert!((usaf_frequency_lp_per_mm(-1, 1).unwrap() - 0.5).abs() < 1e-15);
        // 12 bar widths = 238 px do not fit in 200
        assert!(usaf_bars(2, 3, 5e-6, 200).is_err());
    }

    #[test]
    fn siemens_star_mean_and_sector_count() {
        let n = 256;
        let dx = 1e-6;
        let spokes = 36;
        let star = siemens_star(n, dx, spokes, 120.0 * dx, 4).unwrap();
        let mean = star.data.mean().unwrap_or(0.0);
        assert!((mean - 0.5).abs() < 2e-3, "mean {mean}");
        assert!(star.data.iter().all(|v| (0.0..=1.0).contains(v)));
        // anti-aliased: intermediate values occur
        assert!(star.data.iter().any(|v| *v > 0.1 && *v < 0.9));
        // a circle of radius 100 px crosses 2·spokes sector boundaries
        let r = 100.0;
        let k = 4000;
        let vals: Vec<f64> = (0..k)
            .map(|t| {
                let a = 2.0 * std::f64::consts::PI * (t as f64 + 0.5) / k as f64;
                let j = (128.0 + r * a.cos()).round() as usize;
                let i = (128.0 + r * a.sin()).round() as usize;
                star.data[[i, j]]
            })
            .collect();
        let crossings = (0..k)
            .filter(|&t| (vals[t] >= 0.5) != (vals[(t + 1) % k] >= 0.5))
            .count();
        assert_eq!(crossings, 2 * spokes);
        // local frequency N/(2πr)
        let f = siemens_star_frequency_cyc_per_m(spokes, 100e-6);
        assert!((f - 36.0 / (2.0 * std::f64::consts::PI * 100e-6)).abs() < 1e-6);
        assert!(siemens_star(n, dx, 36, 1e-4, 0).is_err());
        assert!(siemens_star(n, dx, 0, 1e-4, 4).is_err());
    }

    #[test]
    fn slanted_edge_rows_shift_by_tan_angle() {
        let n = 64;
        let angle: f64 = 5.0;
        let t = angle.to_radians().tan();
        let e = slanted_edge(n, 2e-6, angle, 0.0, 1.0).unwrap();
        let sums: Vec<f64> = (0..n).map(|i| e.data.row(i).sum()).collect();
        for i in 0..n - 1 {
            let step = sums[i] - sums[i + 1];
            assert!((step - t).abs() < 1e-12, "row {i}: {step} vs {t}");
        }
        // at the origin row the bright part is the right half plus half a pixel
        assert!((sums[32] - 31.5).abs() < 1e-12, "{}", sums[32]);
        // levels
        let e2 = slanted_edge(n, 2e-6, -8.0, 0.2, 0.7).unwrap();
        let t2 = (-8f64).to_radians().tan();
        let s0: f64 = e2.data.row(10).iter().map(|v| (v - 0.2) / 0.5).sum();
        let s1: f64 = e2.data.row(11).iter().map(|v| (v - 0.2) / 0.5).sum();
        assert!((s0 - s1 - t2).abs() < 1e-12);
        assert!(e2
            .data
            .iter()
            .all(|v| (0.2 - 1e-15..=0.7 + 1e-15).contains(v)));
        assert!(slanted_edge(n, 2e-6, 50.0, 0.0, 1.0).is_err());
        assert!(slanted_edge(n, 2e-6, 5.0, -0.1, 1.0).is_err());
        assert!(slanted_edge(n, 2e-6, f64::NAN, 0.0, 1.0).is_err());
    }

    #[test]
    fn exact_coverage_of_a_pixel() {
        // a line through the pixel centre at any slope covers half of it
        for t in [0.0, 0.1, -0.4, 1.0, 3.0] {
            let m = mean_clamped_linear(0.5, t, -0.5);
            assert!((m - 0.5).abs() < 1e-15, "{t}: {m}");
        }
        // 45° line through a corner: a triangle of area 1/2; shifted by 0.5: 1/8
        assert!((mean_clamped_linear(1.0, 1.0, 0.0) - 0.5).abs() < 1e-15);
        assert!((mean_clamped_linear(0.5, 1.0, 0.0) - 0.125).abs() < 1e-15);
        // any line: against a 20000-point midpoint sum of clamp(c − t·v, 0, 1)
        // over v ∈ [v0, v0 + 1] (piecewise linear, so the sum's error is at
        // most ~1/20000² per kink)
        let samples = 20_000;
        for c in [-0.7, 0.0, 0.2, 0.5, 0.93, 1.0, 1.6] {
            for t in [0.0, 0.3, -0.8, 1.7, -4.0, 25.0] {
                for v0 in [-0.5, 0.0, 0.25] {
                    let direct = (0..samples)
                        .map(|k| {
                            let v = v0 + (k as f64 + 0.5) / samples as f64;
                            (c - t * v).clamp(0.0, 1.0)
                        })
                        .sum::<f64>()
                        / samples as f64;
                    let m = mean_clamped_linear(c, t, v0);
                    assert!(
                        (m - direct).abs() < 1e-8,
                        "c {c}, t {t}, v0 {v0}: {m} vs {direct}"
                    );
                }
            }
        }
    }

    #[test]
    fn point_grid_counts_and_blob_volume() {
        let n = 72;
        let p = point_grid(n, 1e-6, 16, PointShape::Pixel).unwrap();
        // points at 4, 20, 36, 52, 68 on each axis
        assert_eq!(p.data.sum(), 25.0);
        assert_eq!(p.data[[36, 36]], 1.0);
        assert_eq!(p.data[[4, 68]], 1.0);
        let g = point_grid(n, 1e-6, 16, PointShape::Gaussian { sigma_m: 1e-6 }).unwrap();
        // each blob sums to 2πσ² (σ in pixels) up to its 4σ truncation
        let expected = 25.0 * 2.0 * std::f64::consts::PI;
        assert!(
            (g.data.sum() / expected - 1.0).abs() < 1e-3,
            "{}",
            g.data.sum()
        );
        assert_eq!(g.data[[36, 36]], 1.0);
        assert!(point_grid(n, 1e-6, 0, PointShape::Pixel).is_err());
        assert!(point_grid(n, 1e-6, 8, PointShape::Gaussian { sigma_m: 0.0 }).is_err());
    }
}
