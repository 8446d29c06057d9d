//! G2 clothoid splines (Bertolazzi & Frego 2018): a clothoid per pair of waypoints, the
//! node angles chosen so the curvature is continuous at every interior node.
//!
//! Unknowns are the node angles `θ_0..θ_{n−1}`; segment `j` is the G1 fit between
//! `(p_j, θ_j)` and `(p_{j+1}, θ_{j+1})`. The equations are
//! `κ_end(j−1) − κ_start(j) = 0` at the interior nodes plus two end conditions:
//!
//! | [`SplineEnds`] | equations at the ends |
//! | --- | --- |
//! | `Clamped` (P1) | `θ_0 = θ_start`, `θ_{n−1} = θ_end` |
//! | `Cyclic` (P2) | `θ_{n−1} ≡ θ_0` (mod 2π) and curvature continuous across the closing node |
//! | `Free` | `θ_0 = θ_start`, natural end `κ_end(n−2) = 0` (for a path that keeps growing) |
//!
//! Each row depends on at most three consecutive angles, so the Newton matrix is
//! tridiagonal (cyclic-tridiagonal for P2) and is solved in O(n). Its entries are the
//! analytic derivatives of the G1 solutions ([`crate::fit_g1_with_derivatives`]). The step is
//! damped as in the 2018 paper: `α ← 0.75α` until the simplified Newton correction
//! shrinks, `‖J⁻¹F(θ − αd)‖ ≤ (1 − α/2)‖d‖`, or the residual drops, `‖F₁‖₁ < 0.99‖F₀‖₁`.

mod banded;
mod incremental;
mod newton;

pub use incremental::{IncrementalSpline, IncrementalSplineParams};
pub use newton::fit_spline;

use crate::error::PathError;
use footsteps_core::Point2;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// End conditions of a G2 spline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum SplineEnds {
    /// P1: both end angles given, rad (`None`: the first / last chord direction).
    Clamped {
        /// Heading at the first waypoint, rad.
        theta_start: Option<f64>,
        /// Heading at the last waypoint, rad.
        theta_end: Option<f64>,
    },
    /// P2: a closed curve; the last node's angle and curvature equal the first's.
    Cyclic,
    /// Start angle given (`None`: the first chord), natural (zero-curvature) free end.
    Free {
        /// Heading at the first waypoint, rad.
        theta_start: Option<f64>,
    },
}

/// Solver settings of the G2 spline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SplineParams {
    /// Newton stops when max |F| ≤ this (curvature jumps, 1/m). Default 1e-12.
    pub tolerance: f64,
    /// A result with max |F| above this after `max_iterations` is an error. Default 1e-8.
    pub accept_tolerance: f64,
    /// Newton iteration cap. Default 50 (3–6 are typical).
    pub max_iterations: usize,
    /// Consecutive waypoints closer than this are duplicates (an error), m. Default 1e-9.
    pub min_segment_length: f64,
}

impl Default for SplineParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            accept_tolerance: 1e-8,
            max_iterations: 50,
            min_segment_length: 1e-9,
        }
    }
}

/// A fitted G2 spline: the path, its node angles and solver statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct SplineFit {
    /// The clothoid path through the waypoints.
    pub path: crate::ClothoidPath,
    /// Node angles θ_0..θ_{n−1}, rad (unwrapped along the path).
    pub theta: Vec<f64>,
    /// The initial guess of the node angles, rad.
    pub theta_guess: Vec<f64>,
    /// Newton iterations used.
    pub iterations: usize,
    /// Final max-norm residual (curvature jump), 1/m.
    pub residual: f64,
}

/// Checks the waypoints: finite, no consecutive duplicates, enough of them.
pub(crate) fn validate_points(
    points: &[Point2],
    needed: usize,
    params: &SplineParams,
) -> Result<(), PathError> {
    if points.len() < needed {
        return Err(PathError::TooFewPoints {
            operation: "G2 clothoid spline",
            needed,
            got: points.len(),
        });
    }
    for (i, p) in points.iter().enumerate() {
        if !p.x.is_finite() {
            return Err(PathError::NonFinite {
                what: "x",
                index: i,
                value: p.x,
            });
        }
        if !p.y.is_finite() {
            return Err(PathError::NonFinite {
                what: "y",
                index: i,
                value: p.y,
            });
        }
    }
    for (i, w) in points.windows(2).enumerate() {
        let d = w[0].distance(w[1]);
        if d < params.min_segment_length {
            return Err(PathError::DuplicatePoints {
                index: i,
                distance: d,
            });
        }
    }
    Ok(())
}

/// The initial node angles: unwrapped chord angles, and at interior nodes their mean
/// weighted by inverse chord length (the shorter chord dominates, like a circle through
/// three points would).
pub fn guess_angles(points: &[Point2]) -> Vec<f64> {
    let n = points.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let mut omega = Vec::with_capacity(n - 1);
    let mut len = Vec::with_capacity(n - 1);
    for (j, w) in points.windows(2).enumerate() {
        let d = w[1] - w[0];
        let mut a = d.angle();
        if j > 0 {
            let prev: f64 = omega[j - 1];
            a = prev + (a - prev - TAU * ((a - prev) / TAU).round());
        }
        omega.push(a);
        len.push(d.norm());
    }
    let mut theta = vec![0.0; n];
    theta[0] = omega[0];
    theta[n - 1] = omega[n - 2];
    for j in 1..n - 1 {
        let (wa, wb) = (1.0 / len[j - 1], 1.0 / len[j]);
        theta[j] = (omega[j - 1] * wa + omega[j] * wb) / (wa + wb);
    }
    theta
}

#[cfg(test)]
mod tests;
