//! The robot's motion limits, and the command shaper that honours them while keeping the
//! commanded curvature, so that limits slow the robot down instead of bending its path.

use crate::error::ControlError;
use footsteps_core::Twist;

/// Limits on the unicycle's speeds and accelerations. The commanded sequence respects every
/// one of them, given the time between commands, except in an emergency stop (see
/// [`crate::Supervisor`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionLimits {
    /// Largest forward speed (m/s), default 1.2. The robot never reverses.
    pub v_max: f64,
    /// Largest yaw rate magnitude (rad/s), default 1.5.
    pub omega_max: f64,
    /// Largest forward acceleration (m/s²), default 0.8.
    pub accel_max: f64,
    /// Largest braking deceleration in normal driving (m/s², positive), default 1.0.
    pub decel_max: f64,
    /// Largest yaw acceleration magnitude (rad/s²), default 3.0.
    pub alpha_max: f64,
}

impl Default for MotionLimits {
    fn default() -> Self {
        Self {
            v_max: 1.2,
            omega_max: 1.5,
            accel_max: 0.8,
            decel_max: 1.0,
            alpha_max: 3.0,
        }
    }
}

impl MotionLimits {
    /// Checks that every limit is finite and positive.
    pub fn validate(&self) -> Result<(), ControlError> {
        for (field, value) in [
            ("MotionLimits.v_max", self.v_max),
            ("MotionLimits.omega_max", self.omega_max),
            ("MotionLimits.accel_max", self.accel_max),
            ("MotionLimits.decel_max", self.decel_max),
            ("MotionLimits.alpha_max", self.alpha_max),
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

    /// Whether `next` may follow `previous` after `dt` seconds (with a relative slack of
    /// `1e-9` for rounding).
    pub fn admits(&self, previous: Twist, next: Twist, dt: f64) -> bool {
        let tol = 1e-9;
        let dv = next.v - previous.v;
        let dw = next.omega - previous.omega;
        next.v >= -tol
            && next.v <= self.v_max + tol
            && next.omega.abs() <= self.omega_max + tol
            && dv <= self.accel_max * dt + tol
            && -dv <= self.decel_max * dt + tol
            && dw.abs() <= self.alpha_max * dt + tol
    }

    /// The command closest to "curvature `kappa` at speed `v_wanted`" that may follow
    /// `previous` after `dt` seconds.
    ///
    /// The speed is chosen as the largest `v ≤ v_wanted` in the reachable speed interval
    /// for which `ω = κ·v` is a reachable yaw rate; so whenever possible the robot drives the
    /// exact curvature and the limits only cost speed. When no such `v` exists (a curvature
    /// reversal faster than the yaw acceleration allows), the robot brakes as hard as allowed
    /// and the yaw rate is clamped to its reachable interval, which bends the path slightly but never breaks a limit.
    /// If `previous` itself breaks the limits (e.g. a measured twist), the result is
    /// pulled back within them as fast as the accelerations allow.
    pub fn shape(&self, kappa: f64, v_wanted: f64, previous: Twist, dt: f64) -> Twist {
        let dt = if dt.is_finite() { dt.max(0.0) } else { 0.0 };
        let kappa = if kappa.is_finite() { kappa } else { 0.0 };
        let v_wanted = if v_wanted.is_finite() { v_wanted } else { 0.0 };
        // Reachable speeds, intersected with [0, v_max]; if the previous speed is outside,
        // the reachable interval is moved towards the legal one.
        let v_lo = (previous.v - self.decel_max * dt).clamp(0.0, self.v_max);
        let v_hi = (previous.v + self.accel_max * dt)
            .clamp(0.0, self.v_max)
            .max(v_lo);
        let w_lo = (previous.omega - self.alpha_max * dt).clamp(-self.omega_max, self.omega_max);
        let w_hi = (previous.omega + self.alpha_max * dt)
            .clamp(-self.omega_max, self.omega_max)
            .max(w_lo);
        let mut lo = v_lo;
        let mut hi = v_hi.min(v_wanted.max(v_lo));
        // Speeds for which κ·v lies in [w_lo, w_hi].
        if kappa.abs() > 1e-12 {
            let (a, b) = (w_lo / kappa, w_hi / kappa);
            lo = lo.max(a.min(b));
            hi = hi.min(a.max(b));
        } else if w_lo > 0.0 || w_hi < 0.0 {
            // ω = 0 is not reachable: no speed keeps the curvature.
            hi = lo - 1.0;
        }
        let v = if lo <= hi {
            hi
        } else {
            // The curvature cannot be kept: brake as hard as allowed, so that the least
            // distance is driven on the wrong curvature.
            v_lo
        };
        let v = v.clamp(v_lo, v_hi);
        let omega = (kappa * v).clamp(w_lo, w_hi);
        Twist::new(v, omega)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_cost_speed_not_curvature() {
        let lim = MotionLimits::default();
        // From rest, a tight curve: v rises by accel·dt and ω = κ v exactly.
        let t = lim.shape(2.0, 1.0, Twist::ZERO, 0.05);
        assert!(
            (t.v - 0.04).abs() < 1e-12 && (t.omega - 0.08).abs() < 1e-12,
            "{t:?}"
        );
        // A curvature step larger than the yaw acceleration allows at this speed: slow down.
        let prev = Twist::new(0.2, 0.0);
        let t = lim.shape(1.0, 1.0, prev, 0.05);
        assert!(lim.admits(prev, t, 0.05));
        assert!(
            (t.omega - t.v).abs() < 1e-12 && (t.v - 0.15).abs() < 1e-12,
            "{t:?}"
        );
        // A curvature reversal beyond the yaw acceleration: ω is clamped, limits hold.
        let prev = Twist::new(1.0, 1.0);
        let t = lim.shape(-1.0, 1.0, prev, 0.05);
        assert!(lim.admits(prev, t, 0.05), "{t:?}");
    }

    #[test]
    fn out_of_limit_previous_commands_are_pulled_back() {
        let lim = MotionLimits::default();
        let prev = Twist::new(3.0, 4.0);
        let t = lim.shape(0.0, 3.0, prev, 0.05);
        assert!(t.v <= lim.v_max && t.omega.abs() <= lim.omega_max);
    }
}
