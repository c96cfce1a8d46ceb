//! Tests of the real 2D FFT passes: the transforms against a direct DFT on
//! sizes whose row groups and column tiles do not divide evenly, and the
//! row-tiled inverse against the plain one, bit for bit.

use super::*;
use std::f64::consts::PI;

/// Sizes with odd and even sides, fewer rows than a row group, rows not a
/// multiple of it, and a half spectrum that ends in a partial tile.
const SIZES: [(usize, usize); 6] = [(1, 1), (5, 7), (16, 32), (33, 18), (40, 41), (3, 70)];

fn image(rows: usize, cols: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..rows * cols)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.3
        })
        .collect()
}

/// `Σ x(y, x) exp(−i2π(kx·x/cols + ky·y/rows))`, directly.
fn dft(img: &[f64], rows: usize, cols: usize, ky: usize, kx: usize) -> Complex<f64> {
    let mut sum = Complex::default();
    for y in 0..rows {
        for x in 0..cols {
            let ph = -2.0 * PI * ((ky * y) as f64 / rows as f64 + (kx * x) as f64 / cols as f64);
            sum += Complex::from_polar(img[y * cols + x], ph);
        }
    }
    sum
}

#[test]
fn forward_is_the_direct_dft_and_inverse_undoes_it() {
    for (rows, cols) in SIZES {
        let img = image(rows, cols, (rows * 100 + cols) as u64);
        let mut fft = Rfft2::new(rows, cols);
        let mut spec = fft.work_spectrum();
        fft.forward(&img, &mut spec);
        let scale = img.iter().map(|v| v.abs()).sum::<f64>();
        for kx in 0..fft.half() {
            for ky in 0..rows {
                let err = (spec[kx * rows + ky] - dft(&img, rows, cols, ky, kx)).norm();
                assert!(err <= 1e-13 * scale, "{rows}×{cols} ({ky}, {kx}): {err}");
            }
        }
        let mut back = vec![0.0; rows * cols];
        fft.inverse(&mut spec, &mut back);
        for (a, b) in img.iter().zip(&back) {
            assert!((a - b).abs() < 1e-14, "{rows}×{cols}: {a} vs {b}");
        }
    }
}

#[test]
fn listed_rows_transform_as_the_zero_filled_grid() {
    // rows 3, 4, 0 of a 9 × 10 grid (out of order, an odd count), the
    // first 6 samples of each; every other sample is zero
    let (rows, cols, in_cols) = (9, 10, 6);
    let listed = [3, 4, 0];
    let src = image(rows, cols, 7);
    let mut full = vec![0.0; rows * cols];
    for &y in &listed {
        full[y * cols..y * cols + in_cols].copy_from_slice(&src[y * cols..y * cols + in_cols]);
    }
    let plan = RealFft2::new(rows, cols);
    let mut rs = RowSpectra::default();
    let finite = plan.rows_forward(&listed, in_cols, &mut rs, |y, dst| {
        dst.copy_from_slice(&src[y * cols..y * cols + in_cols])
    });
    assert!(finite);
    let mut spec = plan.work_spectrum();
    plan.column_blocks(
        &mut spec,
        || plan.scratch(),
        |scratch, k0, block| {
            plan.columns_forward(&rs, k0, block, scratch);
            (0.0, 0.0)
        },
    );
    for kx in 0..plan.half() {
        for ky in 0..rows {
            let err = (spec[kx * rows + ky] - dft(&full, rows, cols, ky, kx)).norm();
            assert!(err < 1e-13, "({ky}, {kx}): {err}");
        }
    }
}

#[test]
fn the_row_tiled_inverse_equals_the_plain_inverse_to_the_bit() {
    for (rows, cols) in SIZES {
        let img = image(rows, cols, 3 + rows as u64);
        let mut fft = Rfft2::new(rows, cols);
        let mut spec = fft.work_spectrum();
        fft.forward(&img, &mut spec);
        let plan = &fft.plan;
        // the plain layout: columns inverted in place, rows read per column
        let mut plain = spec.to_vec();
        plan.column_blocks(
            &mut plain,
            || plan.scratch(),
            |scratch, _, block| {
                plan.columns_inverse(block, scratch);
                (0.0, 0.0)
            },
        );
        let mut tiled = spec.to_vec();
        plan.column_blocks_to_rows(
            &mut tiled,
            || plan.scratch(),
            |scratch, _, chunk, block| {
                block.copy_from_slice(chunk);
                plan.columns_inverse(block, scratch);
                (0.0, 0.0)
            },
        );
        // the whole grid and a window that starts inside it
        let (y0, x0) = (rows / 3, cols / 4);
        let (nr, nc) = (rows - y0, cols - x0);
        for (y0, x0, nr, nc) in [(0, 0, rows, cols), (y0, x0, nr, nc)] {
            let (mut a, mut b) = (vec![0.0; nr * nc], vec![0.0; nr * nc]);
            plan.rows_inverse_with(&plain, y0, x0, nc, &mut a, copy_row);
            plan.rows_inverse_tiled_with(&tiled, y0, x0, nc, &mut b, copy_row);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "{rows}×{cols} window ({y0}, {x0})");
        }
    }
}
