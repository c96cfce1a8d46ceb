//! The occluding layered scene (forward only: it is not linear in the
//! masks). Layers `p = 0 … P−1` are ordered from near to far, each with a
//! radiance `x_p` and an opacity `α_p ∈ [0, 1]`; view `k` sees them
//! composited front to back ("over", Porter & Duff 1984):
//!
//! `y_k = Σ_p S_kp(α_p·x_p) · Π_{q<p} (1 − S_kq(α_q))`,
//!
//! with `S_kp` the shift and blur of plane `p` in view `k` of
//! [`crate::operator`]. With every `α = 1` and disjoint supports seen in
//! one view, a far layer is hidden wherever a near one covers it; with
//! `α = 0` nothing is seen; a single layer reduces to the linear operator.

use crate::operator::LightFieldOperator;
use aperture::{Error, Result};
use ndarray::Array2;

/// The views of an occluding layered scene, layers ordered near to far in
/// the operator's plane order.
///
/// # Errors
/// [`Error::InvalidInput`] for layer and mask counts other than `P`, arrays
/// of another size, non-finite values or opacities outside `[0, 1]`.
pub fn occluding_views(
    op: &LightFieldOperator,
    radiance: &[Array2<f64>],
    alpha: &[Array2<f64>],
) -> Result<Vec<Array2<f64>>> {
    if radiance.len() != op.planes() || alpha.len() != op.planes() {
        return Err(Error::invalid(
            "layers",
            format!("{} radiances, {} opacities", radiance.len(), alpha.len()),
            format!("give one of each per plane ({})", op.planes()),
        ));
    }
    for (p, a) in alpha.iter().enumerate() {
        if let Some(v) = a.iter().find(|v| !(0.0..=1.0).contains(*v)) {
            return Err(Error::invalid(
                format!("alpha[{p}]"),
                v,
                "opacities must be in [0, 1]",
            ));
        }
    }
    let dim = op.dim();
    let mut views = vec![Array2::<f64>::zeros(dim); op.views()];
    let mut transmit = vec![Array2::<f64>::ones(dim); op.views()];
    for p in 0..op.planes() {
        let seen = op.plane_views(p, &(&radiance[p] * &alpha[p]))?;
        let cover = op.plane_views(p, &alpha[p])?;
        for k in 0..op.views() {
            views[k] += &(&seen[k] * &transmit[k]);
            transmit[k] *= &cover[k].mapv(|c| (1.0 - c).clamp(0.0, 1.0));
        }
    }
    Ok(views)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::operator::PlaneOptics;

    #[test]
    fn a_near_opaque_layer_hides_the_far_one() {
        let dim = (6, 12);
        // near plane shifts by +2 px in view 1, far plane does not move
        let table = vec![vec![(0.0, 0.0), (2.0, 0.0)], vec![(0.0, 0.0), (0.0, 0.0)]];
        let op =
            LightFieldOperator::new(dim, table, &[PlaneOptics::None, PlaneOptics::None]).unwrap();
        let mut a_near = Array2::zeros(dim);
        a_near.slice_mut(ndarray::s![.., 4..6]).fill(1.0);
        let near = Array2::from_elem(dim, 0.8);
        let far = Array2::from_elem(dim, 0.3);
        let y = occluding_views(
            &op,
            &[near.clone(), far.clone()],
            &[a_near.clone(), Array2::ones(dim)],
        )
        .unwrap();
        // view 0: the near strip at columns 4, 5; the far layer elsewhere
        assert!((y[0][[2, 4]] - 0.8).abs() < 1e-12 && (y[0][[2, 0]] - 0.3).abs() < 1e-12);
        // view 1: the strip moved to 6, 7, and the far layer shows through at 4, 5
        assert!((y[1][[2, 6]] - 0.8).abs() < 1e-12 && (y[1][[2, 4]] - 0.3).abs() < 1e-12);
        // the linear model would add the two layers under the strip
        let lin = op.forward(&[&near * &a_near, far]).unwrap();
        assert!((lin[0][[2, 4]] - 1.1).abs() < 1e-12);
        assert!(occluding_views(
            &op,
            &[near.clone(), near.clone()],
            &[Array2::from_elem(dim, 1.5), Array2::ones(dim)]
        )
        .is_err());
    }
}
