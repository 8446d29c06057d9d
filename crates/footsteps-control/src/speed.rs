//! The speed planner: how fast to drive along the path, from the distance to the point
//! where the robot must stop (the following distance behind the leader, an obstacle, the
//! end of a stored path) and from the curvature ahead.
//!
//! Every bound is a *braking profile*: a speed `v_b` required at arc length `s_b` ahead
//! becomes `√(v_b² + 2 a (s_b − s))` here, with `a` a fraction (`planning_margin`) of the
//! robot's deceleration, so the robot can always meet it without exceeding its limits.
//! The curvature bounds at `s_b` are the lateral acceleration `v² |c| ≤ a_lat`, the yaw
//! rate `v |c| ≤ ω_max`, and the yaw acceleration needed to follow a change of curvature
//! `Δc` over a distance `w`: `Δc v² / w ≤ α_max` (checked from one window behind the
//! robot, since a change just passed is still being caught up with).

use crate::error::ControlError;
use crate::frenet::FrenetPath;
use crate::limits::MotionLimits;

/// Parameters of the speed planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedParams {
    /// Arc-length distance (m) kept behind the leader's end of the path, default 1.5.
    pub follow_distance_m: f64,
    /// Gain (1/s) from the gap beyond the stop point to speed, default 1.5: in steady
    /// state behind a leader walking at `u` m/s, the robot trails by `u / gain` more than
    /// `follow_distance_m`. Larger keeps the distance tighter but brakes later.
    pub gap_gain_per_s: f64,
    /// Largest lateral acceleration `v² |c|` (m/s²), default 0.6: slows in sharp curves.
    pub lateral_accel_max: f64,
    /// Distance `w` (m) over which a change of curvature is followed, default 0.3.
    pub curvature_window_m: f64,
    /// Fraction of the deceleration, yaw-rate and yaw-acceleration limits used when
    /// planning, default 0.8; the rest is margin for feedback.
    pub planning_margin: f64,
    /// Spacing (m) of the curvature samples ahead, default 0.1.
    pub sample_step_m: f64,
    /// How far ahead (m) the curvature is examined, default 2.0; should exceed the braking
    /// distance `v_max² / (2 · margin · decel_max)` (0.9 m with the defaults).
    pub lookahead_m: f64,
}

impl Default for SpeedParams {
    fn default() -> Self {
        Self {
            follow_distance_m: 1.5,
            gap_gain_per_s: 1.5,
            lateral_accel_max: 0.6,
            curvature_window_m: 0.3,
            planning_margin: 0.8,
            sample_step_m: 0.1,
            lookahead_m: 2.0,
        }
    }
}

impl SpeedParams {
    /// Checks every field: `follow_distance_m` non-negative, `planning_margin` in (0, 1],
    /// the others finite and positive.
    pub fn validate(&self) -> Result<(), ControlError> {
        if !(self.follow_distance_m.is_finite() && self.follow_distance_m >= 0.0) {
            return Err(ControlError::InvalidParameter {
                field: "SpeedParams.follow_distance_m",
                value: self.follow_distance_m,
                reason: "must be finite and non-negative",
            });
        }
        if !(self.planning_margin > 0.0 && self.planning_margin <= 1.0) {
            return Err(ControlError::InvalidParameter {
                field: "SpeedParams.planning_margin",
                value: self.planning_margin,
                reason: "must be in (0, 1]",
            });
        }
        for (field, value) in [
            ("SpeedParams.gap_gain_per_s", self.gap_gain_per_s),
            ("SpeedParams.lateral_accel_max", self.lateral_accel_max),
            ("SpeedParams.curvature_window_m", self.curvature_window_m),
            ("SpeedParams.sample_step_m", self.sample_step_m),
            ("SpeedParams.lookahead_m", self.lookahead_m),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ControlError::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        Ok(())
    }
}

/// Which bound set the planned speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SpeedBound {
    /// The robot's top speed (or a cap given by the supervisor).
    Cap,
    /// Braking towards the stop point.
    Stop,
    /// The curvature ahead.
    Curvature,
}

/// The planner's answer for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedPlan {
    /// Wanted speed (m/s), in `[0, cap]`.
    pub v: f64,
    /// The bound that set it.
    pub bound: SpeedBound,
}

/// The speed planner (stateless; the acceleration limits are applied by
/// [`MotionLimits::shape`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpeedPlanner {
    /// Its parameters.
    pub params: SpeedParams,
}

impl SpeedPlanner {
    /// A planner with the given parameters.
    pub fn new(params: SpeedParams) -> Self {
        Self { params }
    }

    /// The speed (m/s) allowed at distance `gap_m` before a point where the robot must
    /// be at rest, for a control period of `dt` seconds: linear near the point (the
    /// following behaviour), the braking parabola farther away, and never more than would
    /// cross the point within one period.
    pub fn stop_speed(&self, gap_m: f64, limits: &MotionLimits, dt: f64) -> f64 {
        if gap_m.is_nan() || gap_m <= 0.0 {
            return 0.0;
        }
        let decel = self.params.planning_margin * limits.decel_max;
        let mut v = (self.params.gap_gain_per_s * gap_m).min((2.0 * decel * gap_m).sqrt());
        if dt > 0.0 {
            v = v.min(gap_m / dt);
        }
        v
    }

    /// The wanted speed for a robot at arc length `s` that must be at rest at `stop_s`,
    /// capped at `cap` (m/s, itself capped at `limits.v_max`).
    pub fn plan<P: FrenetPath + ?Sized>(
        &self,
        path: &P,
        s: f64,
        stop_s: f64,
        cap: f64,
        limits: &MotionLimits,
        dt: f64,
    ) -> SpeedPlan {
        let p = &self.params;
        let mut best = SpeedPlan {
            v: cap.min(limits.v_max).max(0.0),
            bound: SpeedBound::Cap,
        };
        let stop = self.stop_speed(stop_s - s, limits, dt);
        if stop < best.v {
            best = SpeedPlan {
                v: stop,
                bound: SpeedBound::Stop,
            };
        }
        let decel = p.planning_margin * limits.decel_max;
        let omega_max = p.planning_margin * limits.omega_max;
        let alpha_max = p.planning_margin * limits.alpha_max;
        let end = (s + p.lookahead_m).min(stop_s).min(path.length());
        // The curvature-change samples start one window behind the robot: a change it has
        // just passed is still being followed by the yaw rate.
        let mut ahead = -p.curvature_window_m;
        while s + ahead <= end + 1e-9 {
            let s_b = s + ahead;
            let mut v_b = f64::INFINITY;
            let dc = (path.curvature_at(s_b + p.curvature_window_m) - path.curvature_at(s_b)).abs();
            if dc > 1e-9 {
                v_b = v_b.min((alpha_max * p.curvature_window_m / dc).sqrt());
            }
            if ahead >= 0.0 {
                let c = path.curvature_at(s_b).abs();
                if c > 1e-9 {
                    v_b = v_b.min((p.lateral_accel_max / c).sqrt()).min(omega_max / c);
                }
            }
            if v_b.is_finite() {
                let v = (v_b * v_b + 2.0 * decel * ahead.max(0.0)).sqrt();
                if v < best.v {
                    best = SpeedPlan {
                        v,
                        bound: SpeedBound::Curvature,
                    };
                }
            }
            ahead += p.sample_step_m;
        }
        if !best.v.is_finite() {
            best.v = 0.0;
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::piecewise::PiecewisePath;
    use footsteps_core::Pose2;

    #[test]
    fn straight_path_cruises_at_the_cap_and_brakes_before_the_stop() {
        let path = PiecewisePath::line(Pose2::IDENTITY, 20.0).unwrap();
        let planner = SpeedPlanner::default();
        let lim = MotionLimits::default();
        let far = planner.plan(&path, 0.0, 15.0, 1.0, &lim, 0.05);
        assert_eq!((far.v, far.bound), (1.0, SpeedBound::Cap));
        let near = planner.plan(&path, 14.8, 15.0, 1.0, &lim, 0.05);
        assert_eq!(near.bound, SpeedBound::Stop);
        assert!((near.v - 0.3).abs() < 1e-12, "{near:?}");
        assert_eq!(planner.plan(&path, 15.1, 15.0, 1.0, &lim, 0.05).v, 0.0);
    }

    #[test]
    fn a_sharp_arc_ahead_slows_the_robot_in_time() {
        // Radius 0.5 m: a_lat 0.6 gives 0.55 m/s, ω_max·0.8 gives 0.6 m/s.
        let path =
            PiecewisePath::new(Pose2::IDENTITY, &[(0.0, 5.0), (-2.0, 1.0), (0.0, 5.0)]).unwrap();
        let planner = SpeedPlanner::default();
        let lim = MotionLimits::default();
        let on_arc = planner.plan(&path, 5.5, 100.0, 1.2, &lim, 0.05);
        assert!((on_arc.v - 0.3_f64.sqrt()).abs() < 1e-9, "{on_arc:?}");
        // Before the arc, the curvature-change bound (Δc = 2 over 0.3 m) applies in advance.
        let before = planner.plan(&path, 4.5, 100.0, 1.2, &lim, 0.05);
        assert_eq!(before.bound, SpeedBound::Curvature);
        assert!(before.v < 1.2 && before.v > on_arc.v);
    }
}
