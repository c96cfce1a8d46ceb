//! Parallel sums whose value does not depend on the thread count.
//!
//! rayon's `sum` and `reduce` associate the partial sums as the work
//! happens to be split and stolen, so the last bits of a floating-point sum
//! change with the number of threads (and from run to run). The sums here
//! cut the input into fixed blocks of [`BLOCK`] elements, add each block
//! left to right (in parallel over blocks) and then add the block sums in
//! block order: one fixed association, whatever the pool.

use rayon::prelude::*;

/// Elements per block of the ordered sums.
pub const BLOCK: usize = 4096;

/// `Σ_k f(a_k, b_k)` over the common length of `a` and `b`, in the fixed
/// association of the module doc.
pub fn sum_pairs<F>(a: &[f64], b: &[f64], f: F) -> f64
where
    F: Fn(f64, f64) -> f64 + Sync,
{
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    a.par_chunks(BLOCK)
        .zip(b.par_chunks(BLOCK))
        .map(|(x, y)| x.iter().zip(y).fold(0.0, |s, (u, v)| s + f(*u, *v)))
        .collect::<Vec<f64>>()
        .iter()
        .sum()
}

/// The dot product `Σ a_k·b_k` (module doc).
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    sum_pairs(a, b, |u, v| u * v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(f)
    }

    #[test]
    fn the_same_bits_on_any_thread_count_and_the_exact_value_on_integers() {
        // values whose sum of products rounds: a thread-dependent association
        // would show in the last bits
        let n = 10 * BLOCK + 123;
        let a: Vec<f64> = (0..n).map(|k| ((k as f64) * 0.618).sin() * 1e3).collect();
        let b: Vec<f64> = (0..n).map(|k| ((k as f64) * 0.377).cos() / 7.0).collect();
        let one = on_threads(1, || dot(&a, &b));
        for t in [2, 3, 5] {
            assert_eq!(
                on_threads(t, || dot(&a, &b)).to_bits(),
                one.to_bits(),
                "{t}"
            );
        }
        // the fixed association: block sums left to right
        let want: f64 = a
            .chunks(BLOCK)
            .zip(b.chunks(BLOCK))
            .map(|(x, y)| x.iter().zip(y).fold(0.0, |s, (u, v)| s + u * v))
            .collect::<Vec<_>>()
            .iter()
            .sum();
        assert_eq!(one.to_bits(), want.to_bits());
        // exact on small integers: Σ k·1 = n(n−1)/2
        let k: Vec<f64> = (0..n).map(|k| k as f64).collect();
        let ones = vec![1.0; n];
        assert_eq!(dot(&k, &ones), (n * (n - 1) / 2) as f64);
        assert_eq!(sum_pairs(&k, &ones[..5], |u, _| u), 10.0);
        assert_eq!(dot(&[], &[]), 0.0);
    }
}
