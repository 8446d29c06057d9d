//! A G2 spline that grows one waypoint at a time, re-solving only a window at its end.
//!
//! **What it equals.** After each push with `n` waypoints and window `W` segments, let
//! `w = max(0, n − 1 − W)`. Segments `0..w` are frozen (never change again), and the
//! segments `w..n−1` are exactly the batch spline
//! `fit_spline(points[w..], Free { theta_start: Some(θ_w) })`, where `θ_w` is the frozen
//! node angle. So the cost of a push is that of a W-segment spline, independent of `n`.
//!
//! **What it gives up.** Curvature continuity at the window's first node `w` is not an
//! equation of the window solve (it would over-determine it: θ_w is fixed for G1
//! continuity and the free end is natural). It holds to the extent that appending a point
//! no longer moves θ_{w+1}: the influence of the end decays geometrically along a
//! clothoid spline (like a cubic spline's, about ×0.27 per node), so with the default
//! `W = 12` the curvature jump at frozen nodes is about 1.6e-6 1/m on a walk with
//! |κ| ≤ 1.25 1/m (4e-3 at W = 6, 8e-9 at W = 16), far below what a controller can feel.

use super::newton::fit_spline;
use super::{SplineEnds, SplineParams, validate_points};
use crate::clothoid::path::ClothoidPath;
use crate::error::PathError;
use footsteps_core::Point2;
use serde::{Deserialize, Serialize};

/// Settings of the incremental spline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IncrementalSplineParams {
    /// Segments re-solved at the growing end. Default 12; larger is smoother at the frozen
    /// boundary (jump ≈ 0.27^W), smaller is cheaper (cost ∝ W).
    pub window: usize,
    /// Heading at the first waypoint, rad; `None` uses the first chord. Default `None`.
    pub theta_start: Option<f64>,
    /// The Newton solver settings. Default [`SplineParams::default`].
    pub spline: SplineParams,
}

impl Default for IncrementalSplineParams {
    fn default() -> Self {
        Self {
            window: 12,
            theta_start: None,
            spline: SplineParams::default(),
        }
    }
}

/// A growing G2 clothoid spline with a natural free end.
#[derive(Debug, Clone)]
pub struct IncrementalSpline {
    params: IncrementalSplineParams,
    points: Vec<Point2>,
    theta: Vec<f64>,
    path: Option<ClothoidPath>,
    frozen: usize,
}

impl IncrementalSpline {
    /// An empty spline.
    pub fn new(params: IncrementalSplineParams) -> Result<Self, PathError> {
        if params.window == 0 {
            return Err(PathError::InvalidParameter {
                name: "window",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(Self {
            params,
            points: Vec::new(),
            theta: Vec::new(),
            path: None,
            frozen: 0,
        })
    }

    /// Appends a waypoint and re-solves the window; on error nothing changes.
    pub fn push(&mut self, point: Point2) -> Result<(), PathError> {
        let mut pair = Vec::with_capacity(2);
        if let Some(last) = self.points.last() {
            pair.push(*last);
        }
        pair.push(point);
        validate_points(&pair, 1, &self.params.spline)?;
        self.points.push(point);
        let result = self.resolve();
        if result.is_err() {
            self.points.pop();
        }
        result
    }

    fn resolve(&mut self) -> Result<(), PathError> {
        let n = self.points.len();
        if n < 2 {
            return Ok(());
        }
        let w = (n - 1).saturating_sub(self.params.window);
        let theta_start = if w == 0 {
            self.params.theta_start
        } else {
            Some(self.theta[w])
        };
        let fit = fit_spline(
            &self.points[w..],
            SplineEnds::Free { theta_start },
            &self.params.spline,
        )?;
        let segments = fit.path.segments().to_vec();
        match &mut self.path {
            Some(path) if w > 0 => path.replace_tail(w, segments)?,
            _ => self.path = Some(fit.path),
        }
        self.theta.truncate(w);
        self.theta.extend(fit.theta);
        self.frozen = w;
        Ok(())
    }

    /// The current path (`None` until two waypoints are in).
    pub fn path(&self) -> Option<&ClothoidPath> {
        self.path.as_ref()
    }

    /// The waypoints so far.
    pub fn points(&self) -> &[Point2] {
        &self.points
    }

    /// The node angles so far, rad.
    pub fn theta(&self) -> &[f64] {
        &self.theta
    }

    /// Number of leading segments that will never change again.
    pub fn frozen_segments(&self) -> usize {
        self.frozen
    }

    /// The settings.
    pub fn params(&self) -> &IncrementalSplineParams {
        &self.params
    }
}
