//! The controller's view of the clothoid splines that `footsteps-path` reconstructs.
//!
//! Projection with a hint (every control step after the first) is a few Newton steps on
//! the arc length from the hint, `s ← s + t·(p − x(s)) / (1 − c(s) l)`: the robot moves a few
//! centimetres per period, so one or two steps of one pose evaluation each converge, where a
//! windowed search costs tens of evaluations. Without a hint, or when Newton does not settle
//! (far from the path, near a centre of curvature), the path crate's own search decides.

use crate::frenet::FrenetPath;
use footsteps_core::{Point2, Pose2};
use footsteps_path::ClothoidPath;

/// Newton steps before giving up on the local projection.
const NEWTON_STEPS: usize = 6;
/// Arc-length change (m) at which Newton has converged.
const NEWTON_TOLERANCE_M: f64 = 1e-7;
/// Largest distance (m) Newton may move from the hint; beyond, the global search decides.
const NEWTON_MAX_TRAVEL_M: f64 = 0.5;
/// Smallest `1 − c l` for a Newton step (nearer the centre of curvature it is unreliable).
const NEWTON_MIN_DENOMINATOR: f64 = 0.3;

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
        if let Some(s) = s_hint
            .filter(|h| h.is_finite())
            .and_then(|h| newton_projection(self, point, h))
        {
            return Some(s);
        }
        // The heading does not affect the closest point.
        let s = ClothoidPath::project(self, Pose2::from_point(point, 0.0), s_hint).s;
        s.is_finite().then_some(s)
    }
}

/// The local closest point by Newton's method from `s_hint`, or `None` when it does not
/// converge near the hint.
fn newton_projection(path: &ClothoidPath, point: Point2, s_hint: f64) -> Option<f64> {
    let length = ClothoidPath::length(path);
    let start = s_hint.clamp(0.0, length);
    let mut s = start;
    for _ in 0..NEWTON_STEPS {
        let on_path = ClothoidPath::pose_at(path, s);
        let offset = point - on_path.position();
        let tangent = on_path.heading();
        let denominator = 1.0 - ClothoidPath::curvature_at(path, s) * tangent.cross(offset);
        if denominator.is_nan() || denominator < NEWTON_MIN_DENOMINATOR {
            return None;
        }
        let next = (s + tangent.dot(offset) / denominator).clamp(0.0, length);
        let converged = (next - s).abs() <= NEWTON_TOLERANCE_M;
        s = next;
        if (s - start).abs() > NEWTON_MAX_TRAVEL_M {
            return None;
        }
        if converged {
            return Some(s);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use footsteps_path::{SplineEnds, SplineParams, fit_spline};

    #[test]
    fn newton_projection_agrees_with_the_path_crates_search() {
        let points: Vec<Point2> = (0..60)
            .map(|i| Point2::new(0.2 * i as f64, 0.8 * (0.35 * 0.2 * i as f64).sin()))
            .collect();
        let ends = SplineEnds::Clamped {
            theta_start: None,
            theta_end: None,
        };
        let path = fit_spline(&points, ends, &SplineParams::default())
            .unwrap()
            .path;
        for k in 0..200 {
            let s_true = 0.05 * k as f64 + 0.3;
            let pose = ClothoidPath::pose_at(&path, s_true);
            let lateral = 0.3 * ((k as f64) * 0.7).sin();
            let p = pose * Point2::new(0.0, lateral);
            let reference = ClothoidPath::project(&path, Pose2::from_point(p, 0.0), None).s;
            let local = FrenetPath::project(&path, p, Some(s_true - 0.03)).unwrap();
            assert!(
                (local - reference).abs() < 1e-6,
                "k {k}: {local} vs {reference}"
            );
        }
    }
}
