//! The controller's view of the clothoid splines that `footsteps-path` reconstructs.

use crate::frenet::FrenetPath;
use footsteps_core::{Point2, Pose2};
use footsteps_path::ClothoidPath;

impl FrenetPath for ClothoidPath {
    fn length(&self) -> f64 {
        ClothoidPath::length(self)
    }

    fn pose_at(&self, s: f64) -> Pose2 {
        ClothoidPath::pose_at(self, s)
    }

    fn curvature_at(&self, s: f64) -> f64 {
        ClothoidPath::curvature_at(self, s)
    }

    fn project(&self, point: Point2, s_hint: Option<f64>) -> Option<f64> {
        if !point.is_finite() {
            return None;
        }
        // The heading does not affect the closest point.
        let s = ClothoidPath::project(self, Pose2::from_point(point, 0.0), s_hint).s;
        s.is_finite().then_some(s)
    }
}
