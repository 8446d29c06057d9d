//! One clothoid arc: heading linear in curvature, curvature linear in arc length.

use crate::error::PathError;
use crate::fresnel::generalized_fresnel_0;
use footsteps_core::{Point2, Pose2};
use serde::{Deserialize, Serialize};

/// A clothoid segment `θ(u) = θ0 + κ0 u + κ′ u²/2`, `u ∈ [0, length]`, starting at `(x0, y0)`.
///
/// Straight lines (`κ0 = κ′ = 0`) and circular arcs (`κ′ = 0`) are special cases.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClothoidSegment {
    /// Start x, m.
    pub x0: f64,
    /// Start y, m.
    pub y0: f64,
    /// Start heading, rad (not wrapped: continuous along a path).
    pub theta0: f64,
    /// Start curvature, 1/m (positive turns left).
    pub kappa0: f64,
    /// Curvature rate κ′ = dκ/ds, 1/m².
    pub dkappa: f64,
    /// Arc length, m (> 0).
    pub length: f64,
}

impl ClothoidSegment {
    /// Checks that every field is finite and the length positive.
    pub fn validate(&self, index: usize) -> Result<(), PathError> {
        let fields = [
            ("x0", self.x0),
            ("y0", self.y0),
            ("theta0", self.theta0),
            ("kappa0", self.kappa0),
            ("dkappa", self.dkappa),
            ("length", self.length),
        ];
        for (name, v) in fields {
            if !v.is_finite() {
                return Err(PathError::InvalidSegment {
                    index,
                    reason: format!("{name} = {v} is not finite"),
                });
            }
        }
        if self.length <= 0.0 {
            return Err(PathError::InvalidSegment {
                index,
                reason: format!("length {} is not positive", self.length),
            });
        }
        Ok(())
    }

    /// Heading at arc length `u` from the segment start, rad (unwrapped).
    pub fn theta_at(&self, u: f64) -> f64 {
        self.theta0 + u * (self.kappa0 + 0.5 * self.dkappa * u)
    }

    /// Curvature at arc length `u`, 1/m.
    pub fn curvature_at(&self, u: f64) -> f64 {
        self.kappa0 + self.dkappa * u
    }

    /// Curvature at the end, 1/m.
    pub fn kappa1(&self) -> f64 {
        self.curvature_at(self.length)
    }

    /// Heading at the end, rad (unwrapped).
    pub fn theta1(&self) -> f64 {
        self.theta_at(self.length)
    }

    /// Position at arc length `u` (any real `u`; the clothoid extends beyond its ends).
    pub fn point_at(&self, u: f64) -> Point2 {
        let (cx, cy) = generalized_fresnel_0(self.dkappa * u * u, self.kappa0 * u, self.theta0);
        Point2::new(self.x0 + u * cx, self.y0 + u * cy)
    }

    /// Pose at arc length `u` (heading wrapped into (−π, π]).
    pub fn pose_at(&self, u: f64) -> Pose2 {
        Pose2::from_point(self.point_at(u), self.theta_at(u))
    }

    /// The start point.
    pub fn start_point(&self) -> Point2 {
        Point2::new(self.x0, self.y0)
    }

    /// The end point.
    pub fn end_point(&self) -> Point2 {
        self.point_at(self.length)
    }

    /// Max |κ| over `u ∈ [u0, u1]` (curvature is linear, so it is at an end), 1/m.
    pub fn max_abs_curvature(&self, u0: f64, u1: f64) -> f64 {
        self.curvature_at(u0).abs().max(self.curvature_at(u1).abs())
    }
}
