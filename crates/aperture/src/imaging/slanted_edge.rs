//! Slanted-edge MTF measurement (the e-SFR method of ISO 12233).
//!
//! This module owns the measurement of the spatial frequency response of an
//! imaging system from an image of a slightly tilted straight edge. Steps
//! (ISO 12233:2017 §6, the method of P. D. Burns' `sfrmat` programs):
//! 1. **Orientation.** The edge is taken as near-vertical when the mean
//!    difference between the last and first columns exceeds that between the
//!    last and first rows; a near-horizontal edge is transposed and treated
//!    the same way. The sign of that difference fixes the polarity, so dark-to-
//!    bright and bright-to-dark edges give the same result.
//! 2. **Edge location.** In each row the two-tap derivative `a[j+1] − a[j]`
//!    (sited at `j + ½`) is weighted by a Hamming window centred on a first
//!    estimate, and its centroid is the edge position. A straight line
//!    `x = x₀ + b·row` is fitted by least squares; a second pass centres the
//!    windows on that line and the line is fitted again. The edge angle is
//!    `atan(b)`.
//! 3. **Rows used.** The rows are cut (keeping the middle ones) to the largest
//!    count over which the edge moves by a whole number of pixels, so that
//!    every sub-pixel phase is equally represented.
//! 4. **Edge-spread function.** Each pixel is projected onto the edge normal,
//!    at the distance `d = (column − x_edge(row))·cos θ` pixels, and averaged
//!    into bins of width `h = cos θ/oversampling` along the normal, i.e.
//!    `1/oversampling` pixel along the row (4× by default). With the rows cut
//!    as in step 3 every bin then holds the same set of sub-pixel phases;
//!    bins of a fixed width along the normal would drift against the pixel
//!    lattice and make the MTF near Nyquist depend on the edge's sub-pixel
//!    position. Empty bins are filled by linear interpolation between their
//!    neighbours.
//! 5. **Line-spread function.** Central difference `(e[k+1] − e[k−1])/2`,
//!    then a Hamming window `0.54 + 0.46·cos(π(k − c)/H)` centred on the LSF
//!    centroid `c`, `H` the distance to the farther end.
//! 6. **MTF.** `|DFT|` of the windowed LSF, divided by its zero-frequency
//!    value, and divided by the response of the central difference,
//!    `sinc(2·f·h) = sin(2πfh)/(2πfh)` (`h` the bin width, `f` in cycles per
//!    pixel), that correction limited to at most 10 as `sfrmat` does.
//!
//! ## Conventions
//! - The input is a region of interest `[row][column]`, one sample per pixel.
//!   Frequencies are in **cycles per pixel** along the edge normal (Nyquist
//!   is 0.5); multiply by `1/pitch` for cycles per metre. The MTF is returned
//!   up to the bin Nyquist frequency `oversampling/2` cycles/pixel; values
//!   above 0.5 hold whatever the image aliases there.
//! - The angle is in degrees: from the vertical for a near-vertical edge
//!   (positive when the edge moves towards larger column indices as the row
//!   index grows), from the horizontal for a near-horizontal one (positive
//!   when it moves towards larger row indices as the column index grows).
//! - Accepted angles: [`MIN_EDGE_ANGLE_DEG`] to [`MAX_EDGE_ANGLE_DEG`] from the
//!   nearer axis. Below the lower limit the edge barely shifts across the
//!   rows and the sub-pixel phases are not sampled; above the upper limit
//!   the per-row centroid is less reliable, and near 45° the orientation is
//!   ambiguous. ISO 12233 recommends about 5°.
//! - Averaging into bins of width `h` multiplies the measured MTF by
//!   `sinc(f·h)` (0.975 at 0.5 cycle/pixel for 4× bins at 5°). The standard leaves
//!   this in; [`SfrOptions::correct_bin_width`] divides it out.
//!
//! ## Sources
//! - ISO 12233:2017, *Photography — Electronic still picture imaging —
//!   Resolution and spatial frequency responses*, Annex D (edge SFR).
//! - P. D. Burns, "Slanted-edge MTF for digital camera and scanner analysis",
//!   Proc. IS&T PICS 2000, pp. 135–138.

use crate::detector::sinc;
use crate::error::{Error, Result};
use ndarray::Array2;
use num_complex::Complex64;
use rustfft::FftPlanner;

/// Smallest accepted edge angle from the nearer axis, in degrees.
pub const MIN_EDGE_ANGLE_DEG: f64 = 2.0;

/// Largest accepted edge angle from the nearer axis, in degrees.
pub const MAX_EDGE_ANGLE_DEG: f64 = 22.0;

/// Smallest region accepted, in pixels along each side.
pub const MIN_REGION_PX: usize = 16;

/// Closest the fitted edge may come to the first or last column (pixels).
pub const MIN_EDGE_MARGIN_PX: f64 = 4.0;

/// Upper limit of the derivative (and bin-width) correction factor.
pub const MAX_CORRECTION: f64 = 10.0;

/// Which way the edge runs in the region.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeOrientation {
    /// Near-vertical edge: the MTF is measured along x (rows).
    Vertical,
    /// Near-horizontal edge: the MTF is measured along y (columns).
    Horizontal,
}

/// Options of [`slanted_edge_mtf`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SfrOptions {
    /// Bins per pixel of the edge-spread function (ISO: 4); 2..=8.
    pub oversampling: usize,
    /// Divide out the `sinc(f·h)` of averaging into bins of width `h`
    /// (not part of ISO 12233; default `false`).
    pub correct_bin_width: bool,
}

impl Default for SfrOptions {
    fn default() -> Self {
        SfrOptions {
            oversampling: 4,
            correct_bin_width: false,
        }
    }
}

/// The result of a slanted-edge measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct SfrResult {
    /// Frequencies along the edge normal in cycles per pixel, from 0 in steps
    /// of `1/(bins·bin_width_px)` up to `oversampling/2`.
    pub freq_cyc_per_px: Vec<f64>,
    /// The MTF (spatial frequency response) at those frequencies, 1 at 0.
    pub mtf: Vec<f64>,
    /// The edge angle found, in degrees (sign convention in the module doc).
    pub edge_angle_deg: f64,
    /// Near-vertical or near-horizontal.
    pub orientation: EdgeOrientation,
    /// The binned edge-spread function, in the image's own levels, from the
    /// dark (or, for a falling edge, the first) side.
    pub esf: Vec<f64>,
    /// The windowed line-spread function (positive peak), one value per bin.
    pub lsf: Vec<f64>,
    /// Bin width along the edge normal, `cos θ/oversampling` pixels.
    pub bin_width_px: f64,
    /// Rows along the edge used (see the module doc, step 3).
    pub rows_used: usize,
}

impl SfrResult {
    /// The MTF at `f_cyc_per_px` by linear interpolation; `None` outside the
    /// measured range.
    pub fn mtf_at(&self, f_cyc_per_px: f64) -> Option<f64> {
        let f = &self.freq_cyc_per_px;
        if f_cyc_per_px.is_nan() || f_cyc_per_px < 0.0 || f.len() < 2 {
            return None;
        }
        let k = f.iter().position(|&v| v >= f_cyc_per_px)?;
        if k == 0 {
            return self.mtf.first().copied();
        }
        let t = (f_cyc_per_px - f[k - 1]) / (f[k] - f[k - 1]);
        Some(self.mtf[k - 1] + t * (self.mtf[k] - self.mtf[k - 1]))
    }

    /// The lowest frequency (cycles per pixel) where the MTF falls to 0.5, by
    /// linear interpolation; `None` if it never does.
    pub fn mtf50_cyc_per_px(&self) -> Option<f64> {
        let k = self.mtf.iter().position(|&m| m < 0.5)?;
        if k == 0 {
            return None;
        }
        let (m0, m1) = (self.mtf[k - 1], self.mtf[k]);
        let (f0, f1) = (self.freq_cyc_per_px[k - 1], self.freq_cyc_per_px[k]);
        Some(f0 + (m0 - 0.5) / (m0 - m1) * (f1 - f0))
    }
}

/// Hamming weight `0.54 + 0.46·cos(π(x − c)/h)` (1 at the centre, 0.08 at `±h`).
fn hamming(x: f64, c: f64, h: f64) -> f64 {
    if h > 0.0 {
        0.54 + 0.46 * (std::f64::consts::PI * (x - c) / h).cos()
    } else {
        1.0
    }
}

/// Centroid of `d` (sample `j` sited at `j + offset`), weighted by a Hamming
/// window centred at `centre` when given; `None` when the weights do not sum
/// to a positive value.
fn centroid(d: &[f64], offset: f64, centre: Option<f64>) -> Option<f64> {
    let last = d.len() as f64 - 1.0 + offset;
    let (mut s, mut m) = (0.0, 0.0);
    for (j, v) in d.iter().enumerate() {
        let x = j as f64 + offset;
        let w = match centre {
            Some(c) => hamming(x, c, (c - offset).max(last - c)),
            None => 1.0,
        };
        s += w * v;
        m += w * v * x;
    }
    if s > 0.0 && m.is_finite() {
        Some(m / s)
    } else {
        None
    }
}

/// Least-squares line `p = a + b·i` through the points `(i, p_i)`.
fn fit_line(p: &[f64]) -> (f64, f64) {
    let n = p.len() as f64;
    let mean_i = (n - 1.0) / 2.0;
    let mean_p = p.iter().sum::<f64>() / n;
    let (mut sip, mut sii) = (0.0, 0.0);
    for (i, v) in p.iter().enumerate() {
        let di = i as f64 - mean_i;
        sip += di * (v - mean_p);
        sii += di * di;
    }
    let b = if sii > 0.0 { sip / sii } else { 0.0 };
    (mean_p - b * mean_i, b)
}

/// Edge positions of every row of `a` (columns across the edge), the window
/// of row `i` centred at `centre(i)` or at an unwindowed first estimate.
fn edge_positions(a: &Array2<f64>, sign: f64, line: Option<(f64, f64)>) -> Result<Vec<f64>> {
    let cols = a.ncols();
    let mut d = vec![0.0; cols - 1];
    let mut out = Vec::with_capacity(a.nrows());
    for (i, row) in a.rows().into_iter().enumerate() {
        for (dj, w) in d.iter_mut().zip(row.windows(2)) {
            *dj = sign * (w[1] - w[0]);
        }
        let start = match line {
            Some((x0, b)) => Some(x0 + b * i as f64),
            None => centroid(&d, 0.5, None),
        };
        let p = start.and_then(|c| centroid(&d, 0.5, Some(c)));
        match p {
            Some(p) => out.push(p),
            None => {
                return Err(Error::invalid(
                    "image",
                    format!("row {i} along the edge"),
                    "no edge found in this row (its derivative does not have a \
                     positive sum); crop the region to a single clean edge",
                ))
            }
        }
    }
    Ok(out)
}

/// Fills empty bins (count 0) by linear interpolation between the nearest
/// filled neighbours, or by the nearest one at the ends.
fn fill_empty(values: &mut [f64], counts: &[usize]) {
    let filled: Vec<usize> = (0..values.len()).filter(|&k| counts[k] > 0).collect();
    let (Some(&first), Some(&last)) = (filled.first(), filled.last()) else {
        return;
    };
    let (vf, vl) = (values[first], values[last]);
    values[..first].iter_mut().for_each(|v| *v = vf);
    values[last + 1..].iter_mut().for_each(|v| *v = vl);
    for w in filled.windows(2) {
        let (k0, k1) = (w[0], w[1]);
        let (v0, v1) = (values[k0], values[k1]);
        for (k, v) in values.iter_mut().enumerate().take(k1).skip(k0 + 1) {
            let t = (k - k0) as f64 / (k1 - k0) as f64;
            *v = v0 + t * (v1 - v0);
        }
    }
}

/// Measures the MTF of the imaging chain from a region holding one slanted
/// straight edge (e-SFR of ISO 12233; steps and conventions in the module doc).
///
/// # Errors
/// [`Error::InvalidInput`] when
/// - `options.oversampling` is outside 2..=8;
/// - the region is smaller than [`MIN_REGION_PX`] on a side, or holds a
///   non-finite value;
/// - there is no edge (a flat region, or one whose opposite sides differ by
///   less than a tenth of its range);
/// - the edge is less than [`MIN_EDGE_ANGLE_DEG`] or more than
///   [`MAX_EDGE_ANGLE_DEG`] from the vertical or horizontal;
/// - the edge comes within [`MIN_EDGE_MARGIN_PX`] of the region's side, or the
///   region has too few rows for the edge to move by one pixel along it.
pub fn slanted_edge_mtf(image: &Array2<f64>, options: &SfrOptions) -> Result<SfrResult> {
    check_region(image, options)?;
    let (orientation, sign, a) = orient(image)?;
    let edge = locate_edge(&a, sign, orientation)?;
    let (r0, rows_used) = whole_pixel_rows(&a, &edge)?;
    let (esf, h) = binned_esf(&a, &edge, r0, rows_used, options.oversampling);
    let lsf = windowed_lsf(&esf, sign)?;
    let (freq, mtf) = corrected_mtf(&lsf, h, options)?;
    Ok(SfrResult {
        freq_cyc_per_px: freq,
        mtf,
        edge_angle_deg: edge.angle_deg,
        orientation,
        esf,
        lsf,
        bin_width_px: h,
        rows_used,
    })
}

/// The options and the region: oversampling in 2..=8, at least
/// [`MIN_REGION_PX`] on a side, every pixel finite.
fn check_region(image: &Array2<f64>, options: &SfrOptions) -> Result<()> {
    if !(2..=8).contains(&options.oversampling) {
        return Err(Error::invalid(
            "oversampling",
            options.oversampling,
            "must be in 2..=8 bins per pixel (ISO 12233 uses 4)",
        ));
    }
    let (rows, cols) = image.dim();
    if rows < MIN_REGION_PX || cols < MIN_REGION_PX {
        return Err(Error::invalid(
            "image",
            format!("{rows}×{cols} pixels"),
            format!(
                "the region must be at least {MIN_REGION_PX}×{MIN_REGION_PX} pixels \
                 (50 or more along and across the edge is better)"
            ),
        ));
    }
    if let Some(v) = image.iter().find(|v| !v.is_finite()) {
        return Err(Error::invalid("image", v, "every pixel must be finite"));
    }
    Ok(())
}

/// Step 1: orientation and polarity. Returns the orientation, the sign of
/// the edge (+1 dark to bright) and the region with the edge near-vertical
/// (transposed for a near-horizontal edge).
fn orient(image: &Array2<f64>) -> Result<(EdgeOrientation, f64, Array2<f64>)> {
    let (rows, cols) = image.dim();
    let (lo, hi) = image
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let range = hi - lo;
    let lr = image
        .rows()
        .into_iter()
        .map(|r| r[cols - 1] - r[0])
        .sum::<f64>()
        / rows as f64;
    let tb = image
        .columns()
        .into_iter()
        .map(|c| c[rows - 1] - c[0])
        .sum::<f64>()
        / cols as f64;
    let (orientation, contrast) = if lr.abs() >= tb.abs() {
        (EdgeOrientation::Vertical, lr)
    } else {
        (EdgeOrientation::Horizontal, tb)
    };
    let tiny = 1e-12 * lo.abs().max(hi.abs()).max(1e-300);
    if range <= tiny || contrast.abs() < 0.1 * range {
        return Err(Error::invalid(
            "image",
            format!("range {range:.3e}, side-to-side contrast {contrast:.3e}"),
            "no edge found: the region must hold one straight edge between two \
             uniform levels, reaching from one side of the region to the other",
        ));
    }
    let a = match orientation {
        EdgeOrientation::Vertical => image.to_owned(),
        EdgeOrientation::Horizontal => image.t().to_owned(),
    };
    Ok((orientation, contrast.signum(), a))
}

/// The fitted edge `x = x0 + b·row` of the near-vertical region.
struct Edge {
    x0: f64,
    b: f64,
    angle_deg: f64,
}

impl Edge {
    /// Column of the edge in row `i`.
    fn at(&self, i: usize) -> f64 {
        self.x0 + self.b * i as f64
    }
}

/// Step 2: edge location in two passes, and the angle check.
fn locate_edge(a: &Array2<f64>, sign: f64, orientation: EdgeOrientation) -> Result<Edge> {
    let first = edge_positions(a, sign, None)?;
    let line = fit_line(&first);
    let second = edge_positions(a, sign, Some(line))?;
    let (x0, b) = fit_line(&second);
    let angle_deg = b.atan().to_degrees();
    let axis = match orientation {
        EdgeOrientation::Vertical => "vertical",
        EdgeOrientation::Horizontal => "horizontal",
    };
    if !(MIN_EDGE_ANGLE_DEG..=MAX_EDGE_ANGLE_DEG).contains(&angle_deg.abs()) {
        return Err(Error::invalid(
            "edge_angle_deg",
            format!("{angle_deg:.3} (from {axis})"),
            format!(
                "the edge must be tilted by {MIN_EDGE_ANGLE_DEG}° to {MAX_EDGE_ANGLE_DEG}° \
                 from the vertical or horizontal (about 5° is typical)"
            ),
        ));
    }
    Ok(Edge { x0, b, angle_deg })
}

/// Step 3: the middle rows over which the edge moves by a whole number of
/// pixels, as (first row, count); the edge must keep its margin from the
/// sides over them.
fn whole_pixel_rows(a: &Array2<f64>, edge: &Edge) -> Result<(usize, usize)> {
    let (rows, cols) = a.dim();
    let b = edge.b;
    let shift = rows as f64 * b.abs();
    let whole = shift.floor();
    if whole < 1.0 {
        return Err(Error::invalid(
            "image",
            format!("{rows} rows along the edge"),
            format!(
                "the edge moves by only {shift:.2} pixel over the region; at \
                 {:.2}° at least {} rows along the edge are needed",
                edge.angle_deg.abs(),
                (1.0 / b.abs()).ceil() as usize
            ),
        ));
    }
    let rows_used = ((whole / b.abs()).round() as usize).clamp(1, rows);
    let r0 = (rows - rows_used) / 2;
    for i in [r0, r0 + rows_used - 1] {
        let x = edge.at(i);
        if x < MIN_EDGE_MARGIN_PX || x > cols as f64 - 1.0 - MIN_EDGE_MARGIN_PX {
            return Err(Error::invalid(
                "image",
                format!("edge at column {x:.1} of {cols} in row {i}"),
                format!(
                    "the edge must stay at least {MIN_EDGE_MARGIN_PX} pixels from the sides \
                     of the region; centre the region on the edge"
                ),
            ));
        }
    }
    Ok((r0, rows_used))
}

/// Step 4: the edge-spread function in bins of 1/oversampling pixel along
/// the row, `h = cos θ/oversampling` along the normal (the same sub-pixel
/// phases in every bin); returns the bins and `h`.
fn binned_esf(
    a: &Array2<f64>,
    edge: &Edge,
    r0: usize,
    rows_used: usize,
    oversampling: usize,
) -> (Vec<f64>, f64) {
    let cols = a.ncols();
    let b = edge.b;
    let h_row = 1.0 / oversampling as f64;
    let h = h_row / (1.0 + b * b).sqrt();
    let dist = |i: usize, j: usize| (j as f64 - edge.at(i)) / h_row;
    let (mut kmin, mut kmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in [r0, r0 + rows_used - 1] {
        kmin = kmin.min(dist(i, 0).floor());
        kmax = kmax.max(dist(i, cols - 1).floor());
    }
    let nbins = (kmax - kmin) as usize + 1;
    let mut esf = vec![0.0; nbins];
    let mut counts = vec![0usize; nbins];
    for i in r0..r0 + rows_used {
        for (j, v) in a.row(i).iter().enumerate() {
            let k = ((dist(i, j).floor() - kmin) as usize).min(nbins - 1);
            esf[k] += v;
            counts[k] += 1;
        }
    }
    for (e, c) in esf.iter_mut().zip(&counts) {
        if *c > 0 {
            *e /= *c as f64;
        }
    }
    fill_empty(&mut esf, &counts);
    (esf, h)
}

/// Step 5: the line-spread function (central difference of the ESF, made
/// positive by `sign`) under a Hamming window about its centroid.
fn windowed_lsf(esf: &[f64], sign: f64) -> Result<Vec<f64>> {
    let nbins = esf.len();
    let mut lsf = vec![0.0; nbins];
    for k in 1..nbins - 1 {
        lsf[k] = 0.5 * sign * (esf[k + 1] - esf[k - 1]);
    }
    lsf[0] = lsf[1];
    lsf[nbins - 1] = lsf[nbins - 2];
    let c = centroid(&lsf, 0.0, None).ok_or_else(|| {
        Error::invalid(
            "image",
            "edge-spread function",
            "the projected edge has no rising step; crop the region to a single clean edge",
        )
    })?;
    let half = c.max(nbins as f64 - 1.0 - c);
    for (k, v) in lsf.iter_mut().enumerate() {
        *v *= hamming(k as f64, c, half);
    }
    Ok(lsf)
}

/// Step 6: `|DFT|` of the LSF over its zero-frequency value, divided by the
/// central difference's `sinc(2fh)` (and the bins' `sinc(fh)` when asked),
/// the correction capped at [`MAX_CORRECTION`]; returns (frequencies, MTF).
fn corrected_mtf(lsf: &[f64], h: f64, options: &SfrOptions) -> Result<(Vec<f64>, Vec<f64>)> {
    let nbins = lsf.len();
    let mut spec: Vec<Complex64> = lsf.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(nbins).process(&mut spec);
    let dc = spec[0].norm();
    if dc <= 0.0 || !dc.is_finite() {
        return Err(Error::invalid(
            "image",
            "line-spread function",
            "the line-spread function sums to zero; the region holds no usable edge",
        ));
    }
    let df = 1.0 / (nbins as f64 * h);
    let count = nbins / 2 + 1;
    let freq: Vec<f64> = (0..count).map(|k| k as f64 * df).collect();
    let mtf: Vec<f64> = freq
        .iter()
        .zip(&spec)
        .map(|(&f, s)| {
            let mut response = sinc(2.0 * f * h).abs();
            if options.correct_bin_width {
                response *= sinc(f * h).abs();
            }
            let correction = (1.0 / response.max(1e-300)).min(MAX_CORRECTION);
            s.norm() / dc * correction
        })
        .collect();
    Ok((freq, mtf))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imaging::targets::slanted_edge;

    fn edge(n: usize, angle: f64) -> Array2<f64> {
        slanted_edge(n, 1e-6, angle, 0.1, 0.9).unwrap().data
    }

    #[test]
    fn hard_edge_gives_the_box_pixel_mtf() {
        // a box-sampled step: MTF = |sinc(f)| of the pixel (times the bins' sinc(f/4))
        let r = slanted_edge_mtf(&edge(64, 5.0), &SfrOptions::default()).unwrap();
        assert_eq!(r.orientation, EdgeOrientation::Vertical);
        assert!(
            (r.edge_angle_deg - 5.0).abs() < 0.02,
            "{}",
            r.edge_angle_deg
        );
        assert!((r.mtf[0] - 1.0).abs() < 1e-12);
        for f in [0.1, 0.25, 0.4, 0.5] {
            let m = r.mtf_at(f).unwrap();
            let expected = sinc(f) * sinc(f * r.bin_width_px);
            assert!((m - expected).abs() < 0.02, "f={f}: {m} vs {expected}");
        }
        assert_eq!(r.rows_used, 57);
        assert!(r.mtf50_cyc_per_px().is_some());
    }

    #[test]
    fn falling_and_horizontal_edges() {
        let e = edge(64, -6.0);
        let falling = e.mapv(|v| 1.0 - v);
        let r = slanted_edge_mtf(&falling, &SfrOptions::default()).unwrap();
        assert!(
            (r.edge_angle_deg + 6.0).abs() < 0.02,
            "{}",
            r.edge_angle_deg
        );
        let h = slanted_edge_mtf(&e.t().to_owned(), &SfrOptions::default()).unwrap();
        assert_eq!(h.orientation, EdgeOrientation::Horizontal);
        assert!((h.edge_angle_deg + 6.0).abs() < 0.02);
        let v = slanted_edge_mtf(&e, &SfrOptions::default()).unwrap();
        for k in 0..v.mtf.len() {
            assert!((v.mtf[k] - r.mtf[k]).abs() < 1e-9);
            assert!((v.mtf[k] - h.mtf[k]).abs() < 1e-9);
        }
    }

    #[test]
    fn rejects_flat_straight_steep_and_small_regions() {
        let opts = SfrOptions::default();
        let flat = Array2::from_elem((64, 64), 0.3);
        assert!(slanted_edge_mtf(&flat, &opts).is_err());
        // texture without an edge
        let noise =
            Array2::from_shape_fn((64, 64), |(i, j)| ((i * 37 + j * 91) % 17) as f64 / 17.0);
        assert!(slanted_edge_mtf(&noise, &opts).is_err());
        // 0.5° and 1.5°: too close to vertical
        assert!(slanted_edge_mtf(&edge(64, 0.5), &opts).is_err());
        assert!(slanted_edge_mtf(&edge(64, 1.5), &opts).is_err());
        assert!(slanted_edge_mtf(&edge(64, 2.5), &opts).is_ok());
        // 30° and 45°: too far from the axes
        assert!(slanted_edge_mtf(&edge(64, 30.0), &opts).is_err());
        assert!(slanted_edge_mtf(&edge(64, 45.0), &opts).is_err());
        assert!(slanted_edge_mtf(&edge(12, 5.0), &opts).is_err());
        // 5° over 16 rows moves the edge by 1.4 px: accepted; at 3° (0.84 px) not
        assert!(slanted_edge_mtf(&edge(16, 5.0), &opts).is_ok());
        assert!(slanted_edge_mtf(&edge(16, 3.0), &opts).is_err());
        let mut nan = edge(32, 5.0);
        nan[[3, 3]] = f64::NAN;
        assert!(slanted_edge_mtf(&nan, &opts).is_err());
        let bad = SfrOptions {
            oversampling: 1,
            ..opts
        };
        assert!(slanted_edge_mtf(&edge(32, 5.0), &bad).is_err());
        // an edge off to one side of the region
        let side = edge(64, 5.0).slice(ndarray::s![.., 28..]).to_owned();
        assert!(slanted_edge_mtf(&side, &opts).is_err());
        match slanted_edge_mtf(&flat, &opts) {
            Err(Error::InvalidInput { field, .. }) => assert_eq!(field, "image"),
            other => panic!("{other:?}"),
        }
        match slanted_edge_mtf(&edge(64, 30.0), &opts) {
            Err(Error::InvalidInput { field, .. }) => assert_eq!(field, "edge_angle_deg"),
            other => panic!("{other:?}"),
        }
    }
}
