//! # aperture-lightfield
//!
//! Light fields from a lenslet (camera) array (Brady §10.4.3, optical
//! projection tomography; Ng et al. 2005 for refocusing): every view of a
//! `n × n` array sees the scene from its own lens position, so the views
//! sample the radiance, and depth planes can be refocused, their depth
//! estimated and a volume reconstructed.
//!
//! ## Conventions
//! - Views are numbered row-major over the array, `k = a·n + b` (the order
//!   of `aperture multiaperture simulate`); arrays are `[row][column] =
//!   [y][x]` on the sub-image grid.
//! - A shift `(dx, dy)` px moves content towards larger column / row
//!   indices; view `k` sees a plane at range `z` shifted by its designed
//!   offset plus the disparity `d_k(z) = −b_k·f/(z·Δ)` ([`geometry`]).
//! - Depths are distances in metres `> 0`, `+inf` where unknown or at
//!   infinity; disparities are linear in `1/z`.
//! - The operator ([`operator::LightFieldOperator`]) is circular on the
//!   sub-image grid and has an exact adjoint; refocusing is its adjoint on
//!   one plane divided by the view count.
#![deny(missing_docs)]

pub mod geometry;
pub mod operator;

pub use geometry::{LensletArray, ShiftPx, ShiftTable};
pub use operator::{LightFieldOperator, PlaneOptics};
pub mod depth;
mod filters;
pub mod refocus;

pub use depth::{estimate_depth, DepthEstimate, DepthSearch};
pub use refocus::{all_in_focus, focal_stack, refocus, AllInFocus, FocalStack};
pub mod reconstruct;
pub use reconstruct::{reconstruct, Method, Volume};
pub mod optics;
pub use optics::LensletOptics;
pub mod occlusion;
pub use occlusion::occluding_views;
