//! The path interface the controller needs, and the Frenet-frame errors of a pose.

use footsteps_core::{Point2, Pose2, angle_diff};

/// A planar path parametrised by arc length `s ∈ [0, length]`, as the controller sees it.
///
/// Implemented by the clothoid spline of `footsteps-path` and by the exact analytic paths
/// of [`crate::PiecewisePath`] (lines and circle arcs) used in tests. Queries outside
/// `[0, length]` are clamped to the nearest end.
pub trait FrenetPath {
    /// Total arc length (m).
    fn length(&self) -> f64;

    /// Position and tangent heading at arc length `s` (clamped to the path).
    fn pose_at(&self, s: f64) -> Pose2;

    /// Signed curvature at arc length `s` (1/m), positive when the path turns left.
    fn curvature_at(&self, s: f64) -> f64;

    /// Arc length of the point of the path closest to `point`.
    ///
    /// `s_hint` is the previous answer for the same moving point: implementations search
    /// near it first, so that a path which comes back on itself is not projected onto the
    /// wrong pass. `None` when the path is empty or the input is not finite.
    fn project(&self, point: Point2, s_hint: Option<f64>) -> Option<f64>;
}

impl<T: FrenetPath + ?Sized> FrenetPath for &T {
    fn length(&self) -> f64 {
        (**self).length()
    }
    fn pose_at(&self, s: f64) -> Pose2 {
        (**self).pose_at(s)
    }
    fn curvature_at(&self, s: f64) -> f64 {
        (**self).curvature_at(s)
    }
    fn project(&self, point: Point2, s_hint: Option<f64>) -> Option<f64> {
        (**self).project(point, s_hint)
    }
}

/// A robot pose expressed in the Frenet frame of a path at its closest point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrenetState {
    /// Arc length of the closest point (m).
    pub s: f64,
    /// Signed lateral error (m): positive when the robot is to the left of the path.
    pub lateral_m: f64,
    /// Heading error θ̃ = θ_robot − θ_path(s) (rad), wrapped to (−π, π].
    pub heading_error_rad: f64,
    /// Path curvature c(s) at the closest point (1/m).
    pub curvature: f64,
}

impl FrenetState {
    /// The Frenet state of `world_from_robot` on `path`, or `None` when the path cannot
    /// project the pose (empty path, non-finite input or a non-finite answer).
    ///
    /// Beyond either end the path is extended by its end tangent: a robot behind the start
    /// gets a negative `s` (its true distance to the start along the tangent), one past the
    /// end an `s` above the length, so that distances along the path stay right there.
    pub fn of<P: FrenetPath + ?Sized>(
        path: &P,
        world_from_robot: Pose2,
        s_hint: Option<f64>,
    ) -> Option<Self> {
        if !world_from_robot.is_finite() {
            return None;
        }
        let mut s = path.project(world_from_robot.position(), s_hint)?;
        let on_path = path.pose_at(s);
        let offset = world_from_robot.position() - on_path.position();
        let along = on_path.heading().dot(offset);
        let length = path.length();
        if (s <= 0.0 && along < 0.0) || (s >= length && along > 0.0) {
            s += along;
        }
        let state = Self {
            s,
            lateral_m: on_path.heading().cross(offset),
            heading_error_rad: angle_diff(world_from_robot.theta, on_path.theta),
            curvature: path.curvature_at(s),
        };
        let finite = state.s.is_finite()
            && state.lateral_m.is_finite()
            && state.heading_error_rad.is_finite()
            && state.curvature.is_finite();
        finite.then_some(state)
    }
}

/// The pose at arc length `s`, with the path extended beyond its ends by its end tangents
/// (the same convention as [`FrenetState::of`]).
pub fn extended_pose_at<P: FrenetPath + ?Sized>(path: &P, s: f64) -> Pose2 {
    let length = path.length();
    let (base, beyond) = if s < 0.0 {
        (path.pose_at(0.0), s)
    } else if s > length {
        (path.pose_at(length), s - length)
    } else {
        return path.pose_at(s);
    };
    let position = base.position() + base.heading() * beyond;
    Pose2::new(position.x, position.y, base.theta)
}
