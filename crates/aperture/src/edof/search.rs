//! The one optimiser of the EDOF designs: a grid search of a scalar design
//! parameter (cubic strength, log-asphere half-range, stopped-down
//! f-number), then a golden-section refinement inside the best grid cell.
//!
//! The score is maximised (the worst-case restored PSNR over the range, in
//! the study). A candidate may be invalid (`None`: e.g. a log asphere whose
//! far end lies beyond infinity); it then scores −∞ in the refinement and is
//! skipped on the grid.
//!
//! # Algorithm
//! 1. Every grid value is scored; the best is the first one with the
//!    largest score (ties keep the earlier value).
//! 2. With at least three grid values and `golden_steps ≥ 1`, the bracket
//!    `[v_{k−1}, v_{k+1}]` around the best grid value `v_k` (clamped to the
//!    grid) is shrunk by the golden ratio `g = (√5 − 1)/2`: the interior
//!    points `c = b − g(b − a)`, `d = a + g(b − a)` are scored (two
//!    evaluations), then each of the `golden_steps − 1` further steps keeps
//!    the better side and scores one new point (Kiefer 1953; Press et al.,
//!    *Numerical Recipes*, 3rd ed., §10.2). After `s` steps the bracket is
//!    `g^s` of its width (6 steps: about 6 %). Any point scoring above the
//!    best so far replaces it.
//! 3. A best value on an end of the grid is flagged ([`SearchEdge`]): the
//!    optimum may lie beyond the searched interval.

use crate::error::Result;

/// Which end of the searched interval the best value sits on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SearchEdge {
    /// The smallest grid value.
    Lower,
    /// The largest grid value.
    Upper,
}

impl SearchEdge {
    /// `"lower"` or `"upper"`.
    pub fn as_str(self) -> &'static str {
        match self {
            SearchEdge::Lower => "lower",
            SearchEdge::Upper => "upper",
        }
    }
}

/// The best candidate of a search.
#[derive(Debug, Clone)]
pub struct SearchBest<T> {
    /// The best parameter value.
    pub value: f64,
    /// Its score.
    pub score: f64,
    /// What its evaluation produced.
    pub payload: T,
    /// The valid grid candidates with their payloads, in grid order (empty
    /// when the grid has one value).
    pub grid: Vec<(f64, T)>,
    /// `Some` when the best value is an end of a grid of three or more.
    pub edge: Option<SearchEdge>,
}

/// `steps` values uniform over `[lo, hi]`, both ends included; one value
/// (`lo`) when the interval is empty or `steps ≤ 1` (a fixed parameter).
pub fn uniform_grid(lo: f64, hi: f64, steps: usize) -> Vec<f64> {
    if hi <= lo || steps <= 1 {
        return vec![lo];
    }
    (0..steps)
        .map(|k| lo + (hi - lo) * k as f64 / (steps - 1) as f64)
        .collect()
}

/// Evaluations a search over `grid_len` values with `golden_steps`
/// refinement steps makes (for progress bars).
pub fn evaluation_count(grid_len: usize, golden_steps: usize) -> usize {
    if grid_len >= 3 && golden_steps > 0 {
        grid_len + golden_steps + 1
    } else {
        grid_len
    }
}

/// Maximises `eval` over `values` (module doc): grid, then `golden_steps`
/// golden-section steps in the best grid cell. `eval(v)` returns the score
/// and a payload, or `None` for an invalid candidate. Returns `None` when
/// no grid value is valid.
///
/// # Errors
/// The first error of `eval`.
pub fn grid_then_golden<T: Clone, E>(
    values: &[f64],
    golden_steps: usize,
    mut eval: impl FnMut(f64) -> std::result::Result<Option<(f64, T)>, E>,
) -> std::result::Result<Option<SearchBest<T>>, E> {
    let grid = values
        .iter()
        .map(|&v| eval(v))
        .collect::<std::result::Result<Vec<_>, E>>()?;
    golden_after_grid(values, golden_steps, grid, eval)
}

/// [`grid_then_golden`] with the grid already scored (`grid_scores[k]` is
/// `eval(values[k])`, e.g. scored in parallel): the same best, payload,
/// grid and edge (a value without an entry counts as invalid). `eval`
/// scores the refinement points only.
///
/// # Errors
/// The first error of `eval`.
pub fn golden_after_grid<T: Clone, E>(
    values: &[f64],
    golden_steps: usize,
    grid_scores: Vec<Option<(f64, T)>>,
    mut eval: impl FnMut(f64) -> std::result::Result<Option<(f64, T)>, E>,
) -> std::result::Result<Option<SearchBest<T>>, E> {
    let mut best: Option<(f64, f64, T)> = None;
    let mut best_k = 0;
    let mut grid = Vec::new();
    for (k, (&v, r)) in values.iter().zip(grid_scores).enumerate() {
        if let Some((w, t)) = r {
            if values.len() > 1 {
                grid.push((v, t.clone()));
            }
            if best.as_ref().is_none_or(|x| w > x.1) {
                best = Some((v, w, t));
                best_k = k;
            }
        }
    }
    let Some(mut best) = best else {
        return Ok(None);
    };
    if values.len() >= 3 && golden_steps > 0 {
        let mut keep = |v: f64, r: Option<(f64, T)>| -> f64 {
            match r {
                Some((w, t)) => {
                    if w > best.1 {
                        best = (v, w, t);
                    }
                    w
                }
                None => f64::NEG_INFINITY,
            }
        };
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let mut a = values[best_k.saturating_sub(1)];
        let mut b = values[(best_k + 1).min(values.len() - 1)];
        let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
        let mut sc = keep(c, eval(c)?);
        let mut sd = keep(d, eval(d)?);
        for _ in 1..golden_steps {
            if sc >= sd {
                (b, d, sd) = (d, c, sc);
                c = b - g * (b - a);
                sc = keep(c, eval(c)?);
            } else {
                (a, c, sc) = (c, d, sd);
                d = a + g * (b - a);
                sd = keep(d, eval(d)?);
            }
        }
    }
    let edge = if values.len() >= 3 {
        let (first, last) = (values[0], values[values.len() - 1]);
        let tol = 1e-9 * (last - first).abs();
        if (best.0 - first).abs() <= tol {
            Some(SearchEdge::Lower)
        } else if (best.0 - last).abs() <= tol {
            Some(SearchEdge::Upper)
        } else {
            None
        }
    } else {
        None
    };
    Ok(Some(SearchBest {
        value: best.0,
        score: best.1,
        payload: best.2,
        grid,
        edge,
    }))
}

/// [`grid_then_golden`] for an `eval` that always gives a score, with the
/// crate's error type.
///
/// # Errors
/// The first error of `eval`.
pub fn grid_search(
    values: &[f64],
    mut eval: impl FnMut(f64) -> Result<f64>,
) -> Result<Option<SearchBest<()>>> {
    grid_then_golden(values, 0, |v| eval(v).map(|w| Some((w, ()))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn golden_refines_a_parabola_inside_the_best_cell() {
        let values = uniform_grid(0.0, 10.0, 11);
        let f = |v: f64| -(v - 3.3) * (v - 3.3);
        let r = grid_then_golden(&values, 6, |v| Ok::<_, ()>(Some((f(v), v))))
            .unwrap()
            .unwrap();
        assert!((r.value - 3.3).abs() < 0.07, "{}", r.value);
        assert_eq!(r.grid.len(), 11);
        assert_eq!(r.edge, None);
        assert_eq!(evaluation_count(11, 6), 18);
    }

    #[test]
    fn ties_keep_the_first_and_edges_are_flagged() {
        let r = grid_search(&[1.0, 2.0, 3.0], |_| Ok(0.0)).unwrap().unwrap();
        assert_eq!((r.value, r.edge), (1.0, Some(SearchEdge::Lower)));
        let none = grid_then_golden(&[1.0, 2.0], 6, |_| Ok::<Option<(f64, ())>, ()>(None));
        assert!(none.unwrap().is_none());
        assert_eq!(uniform_grid(2.0, 2.0, 9), vec![2.0]);
    }
}
