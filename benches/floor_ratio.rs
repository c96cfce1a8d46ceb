//! W2 over its row-FFT floor, the two interleaved call by call in one
//! process: on a shared host whose speed drifts by tens of per cent within
//! a minute, a ratio of two benches timed minutes apart measures the drift;
//! consecutive calls share the host's state, so their ratio does not.
//!
//! `cargo bench --bench floor_ratio [-- ROUNDS]` (default 40 rounds; one
//! round = one W2 call in f64, one in f32, one floor call, in turn). Prints
//! for each stack the minimum and median of its times, the floor's, and the
//! median with the 10–90 % range of the per-round ratios stack / floor (the
//! issue 16 target is W2 f64 ≤ 1.5× `w2_fft_floor`).

use aperture::fft::Precision;
use aperture::pupil::Pupil;
use std::time::Instant;

#[path = "w2_workload.rs"]
mod w2_workload;
use w2_workload::{Floor, Stack};

/// Milliseconds taken by `f`.
fn time_ms(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64() * 1e3
}

/// The `p`-quantile (nearest rank) of sorted `v`.
fn quantile(v: &[f64], p: f64) -> f64 {
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().next().unwrap_or("?").to_string())
        .unwrap_or_else(|_| "?".into())
}

fn main() {
    // cargo bench passes `--bench`; the first number given is the round count
    let rounds = std::env::args()
        .skip(1)
        .find_map(|a| a.parse::<usize>().ok())
        .unwrap_or(40)
        .max(1);
    let mut f64_stack = Stack::new(Pupil::circle(), Precision::F64);
    let mut f32_stack = Stack::new(Pupil::circle(), Precision::F32);
    let floor = Floor::default();
    // warm up: plans, pages of the stacks, the thread pool
    f64_stack.run();
    f32_stack.run();
    floor.run();
    let load_before = load_average();
    let (mut t64, mut t32, mut tf) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rounds {
        t64.push(time_ms(|| f64_stack.run()));
        t32.push(time_ms(|| f32_stack.run()));
        tf.push(time_ms(|| floor.run()));
    }
    let ratio = |t: &[f64]| sorted(t.iter().zip(&tf).map(|(a, b)| a / b).collect());
    let (r64, r32) = (ratio(&t64), ratio(&t32));
    println!(
        "{rounds} rounds, {} threads, load average {load_before} → {}",
        rayon::current_num_threads(),
        load_average()
    );
    println!("{:<34} {:>9} {:>9}", "time (ms)", "min", "median");
    for (name, t) in [
        ("w2_through_focus_41x256", &t64),
        ("w2_through_focus_41x256_f32", &t32),
        ("w2_fft_floor", &tf),
    ] {
        let t = sorted(t.clone());
        println!("{name:<34} {:>9.2} {:>9.2}", t[0], quantile(&t, 0.5));
    }
    println!(
        "{:<34} {:>9} {:>9} {:>9}",
        "per-round ratio / floor", "p10", "median", "p90"
    );
    for (name, r) in [("f64 (target ≤ 1.5)", &r64), ("f32", &r32)] {
        println!(
            "{name:<34} {:>9.2} {:>9.2} {:>9.2}",
            quantile(r, 0.1),
            quantile(r, 0.5),
            quantile(r, 0.9)
        );
    }
}
