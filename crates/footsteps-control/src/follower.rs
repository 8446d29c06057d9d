//! The velocity-independent path-following law (§IV-B of the paper).
//!
//! # Kinematics in the Frenet frame
//! Let the robot (a unicycle, `ẋ = v cos θ`, `ẏ = v sin θ`, `θ̇ = ω`) be projected on the
//! path at arc length `s`, where the path has heading `θ_p(s)` and curvature `c(s)`. Call
//! `l` the signed lateral error (left positive) and `θ̃ = θ − θ_p(s)` the heading error.
//! Then
//!
//! ```text
//!   ṡ = v cos θ̃ / (1 − c l),     l̇ = v sin θ̃,     θ̃̇ = ω − c ṡ.
//! ```
//!
//! Time and speed disappear when the motion is described by the distance the robot has
//! driven, `σ` with `dσ = v dt`, and by the commanded **curvature** `κ = ω / v`:
//!
//! ```text
//!   dl/dσ = sin θ̃,     dθ̃/dσ = κ − c cos θ̃ / (1 − c l).
//! ```
//!
//! If `κ` is a function of the geometry alone (`l`, `θ̃`, `c(s)`), the traced path is a
//! solution of these equations in `σ`, whatever the speed profile `v(t) ≥ 0` is: this is
//! what *velocity independent* means. The wheel command is `ω = κ · v`, so the robot can
//! stop (`v = 0` gives `ω = 0`) and restart on the same curve without any jump, and no
//! division by `v` appears anywhere (the singularity of laws written for `ω` directly).
//!
//! # The law: an approach angle
//! The robot should meet the path at the *approach angle* `θ_a(l) = −atan(l / Δ)`: far from
//! the path it heads towards it at up to 90°, close to it it aligns with it; `Δ` (m) is the
//! distance over which it closes the gap. With the angle error `e = θ̃ − θ_a(l)`,
//!
//! ```text
//!   κ = c cos θ̃ / (1 − c l)  +  θ_a'(l) sin θ̃  −  k e,      θ_a'(l) = −Δ / (Δ² + l²),
//! ```
//!
//! gives `de/dσ = −k e`: the angle error decays as `e⁻ᵏᶱ` per metre driven.
//!
//! # Lyapunov argument
//! Take `V = ½ l² + (λ/2) e²` with `λ > 0`. Along the closed loop,
//!
//! ```text
//!   dV/dσ = l sin(θ_a + e) − λ k e²
//!         ≤ −l² / √(Δ² + l²) + |l| |e| − λ k e²,
//! ```
//!
//! using `l sin θ_a = −l² / √(Δ² + l²)` and `|sin(θ_a + e) − sin θ_a| ≤ |e|`. On any bounded
//! set `|l| ≤ L` the right side is a negative definite quadratic form in `(|l|, |e|)` as soon
//! as `4 λ k > √(Δ² + L²)`, so `V` decreases strictly per metre driven and `(l, e) → (0, 0)`:
//! the robot converges to the path and to its heading (`e = 0, l = 0 ⇒ θ̃ = 0`). Because
//! `e` decays by itself, `|l|` stays bounded by `|l₀| + |e₀| / k`, so `L` can always be
//! chosen from the initial condition. `V` does not change while `v = 0` and never grows
//! when driving resumes.
//!
//! # No singularity at 1 − c l = 0
//! The feed-forward term has `1 − c l` in its denominator, which vanishes when the robot
//! sits at the path's centre of curvature. The law uses `max(1 − c l, ε)`: exact inside the
//! tube `|l| < (1 − ε) / |c|` (with the defaults, within 0.75 of the turning radius), and
//! bounded outside it, where the supervisor has already stopped the robot for being off
//! the path. Finally `|κ|` is saturated at the robot's tightest curvature, which keeps the
//! command bounded for any input (the argument above holds wherever the saturation is
//! inactive, which includes a neighbourhood of the path).

use crate::error::ControlError;
use crate::frenet::{FrenetPath, FrenetState};
use footsteps_core::wrap_angle;

/// Gains of the path follower.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowerParams {
    /// Approach distance `Δ` (m), default 0.5. The lateral error closes over a few `Δ` of
    /// driving; smaller is tighter but turns harder (and saturates sooner) on a big error.
    pub approach_distance_m: f64,
    /// Heading-error gain `k` (1/m), default 3.0: the angle error decays as `e^(−k σ)` per
    /// metre driven. Keep `k · v · period` well below 1 (default: 0.15 at 1 m/s, 20 Hz).
    pub heading_gain_per_m: f64,
    /// Largest commanded curvature `|κ|` (1/m), default 3.0 (a 0.33 m turning radius).
    pub max_curvature_per_m: f64,
    /// Floor `ε` of the denominator `1 − c l`, default 0.25 (see the module docs).
    pub min_denominator: f64,
}

impl Default for FollowerParams {
    fn default() -> Self {
        Self {
            approach_distance_m: 0.5,
            heading_gain_per_m: 3.0,
            max_curvature_per_m: 3.0,
            min_denominator: 0.25,
        }
    }
}

impl FollowerParams {
    /// Checks every field (all finite and positive; `min_denominator` in (0, 1]).
    pub fn validate(&self) -> Result<(), ControlError> {
        let positive = [
            (
                "FollowerParams.approach_distance_m",
                self.approach_distance_m,
            ),
            ("FollowerParams.heading_gain_per_m", self.heading_gain_per_m),
            (
                "FollowerParams.max_curvature_per_m",
                self.max_curvature_per_m,
            ),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(ControlError::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        if !(self.min_denominator > 0.0 && self.min_denominator <= 1.0) {
            return Err(ControlError::InvalidParameter {
                field: "FollowerParams.min_denominator",
                value: self.min_denominator,
                reason: "must be in (0, 1]",
            });
        }
        Ok(())
    }
}

/// The path-following law: Frenet state in, curvature command `κ = ω / v` out.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathFollower {
    /// The gains.
    pub params: FollowerParams,
}

impl PathFollower {
    /// A follower with the given gains.
    pub fn new(params: FollowerParams) -> Self {
        Self { params }
    }

    /// The approach angle `θ_a(l)` (rad) the robot should have relative to the path.
    pub fn approach_angle(&self, lateral_m: f64) -> f64 {
        -(lateral_m / self.params.approach_distance_m).atan()
    }

    /// The commanded curvature (1/m) for a robot at `state`: a function of the geometry
    /// only, saturated to `±max_curvature_per_m`. Non-finite input gives 0.
    pub fn curvature(&self, state: &FrenetState) -> f64 {
        let FollowerParams {
            approach_distance_m: d,
            heading_gain_per_m: k,
            max_curvature_per_m,
            min_denominator,
        } = self.params;
        let (l, th, c) = (state.lateral_m, state.heading_error_rad, state.curvature);
        let (sin_th, cos_th) = th.sin_cos();
        let feed_forward = c * cos_th / (1.0 - c * l).max(min_denominator);
        let approach_rate = -d / (d * d + l * l);
        let error = wrap_angle(th - self.approach_angle(l));
        let kappa = feed_forward + approach_rate * sin_th - k * error;
        if kappa.is_finite() {
            kappa.clamp(-max_curvature_per_m, max_curvature_per_m)
        } else {
            0.0
        }
    }
}

impl PathFollower {
    /// The curvature to hold over the coming control period, in which the robot drives
    /// about `step_m` metres (`v · period`): the law evaluated at the Frenet state
    /// predicted half a step ahead.
    ///
    /// A command held constant over a period lags the continuous law by half a step, a
    /// lag proportional to the speed that would make the traced path depend on it again.
    /// Evaluating at the midpoint of the step removes the first-order term, so the sampled
    /// loop traces the continuous (velocity-independent) solution to second order in the
    /// step length. With `step_m = 0` this is [`PathFollower::curvature`].
    pub fn curvature_over_step<P: FrenetPath + ?Sized>(
        &self,
        state: &FrenetState,
        path: &P,
        step_m: f64,
    ) -> f64 {
        let kappa = self.curvature(state);
        if !(step_m.is_finite() && step_m > 0.0) {
            return kappa;
        }
        let h = 0.5 * step_m;
        let (l, th, c) = (state.lateral_m, state.heading_error_rad, state.curvature);
        let (sin_th, cos_th) = th.sin_cos();
        let ds = h * cos_th / (1.0 - c * l).max(self.params.min_denominator);
        let s_mid = state.s + ds;
        let mid = FrenetState {
            s: s_mid,
            lateral_m: l + h * sin_th,
            heading_error_rad: wrap_angle(th + h * kappa - c * ds),
            curvature: path.curvature_at(s_mid),
        };
        self.curvature(&mid)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(l: f64, th: f64, c: f64) -> FrenetState {
        FrenetState {
            s: 0.0,
            lateral_m: l,
            heading_error_rad: th,
            curvature: c,
        }
    }

    #[test]
    fn on_the_path_the_command_is_the_path_curvature() {
        let f = PathFollower::default();
        assert_eq!(f.curvature(&state(0.0, 0.0, 0.0)), 0.0);
        assert!((f.curvature(&state(0.0, 0.0, -1.2)) + 1.2).abs() < 1e-12);
    }

    #[test]
    fn left_of_the_path_it_turns_right_and_vice_versa() {
        let f = PathFollower::default();
        assert!(f.curvature(&state(0.2, 0.0, 0.0)) < 0.0);
        assert!(f.curvature(&state(-0.2, 0.0, 0.0)) > 0.0);
        // Heading away to the left on the path: turn right.
        assert!(f.curvature(&state(0.0, 0.3, 0.0)) < 0.0);
    }

    #[test]
    fn angle_error_decays_exponentially_per_metre() {
        // Integrate dl/dσ, dθ̃/dσ on a straight path in small steps: e(σ) = e0 exp(−kσ).
        let f = PathFollower::default();
        let (mut l, mut th) = (0.1, 0.2);
        let e0 = th - f.approach_angle(l);
        let h = 1e-4;
        for _ in 0..5000 {
            let kappa = f.curvature(&state(l, th, 0.0));
            l += h * th.sin();
            th += h * kappa;
        }
        let e = th - f.approach_angle(l);
        let expected = e0 * (-f.params.heading_gain_per_m * 0.5).exp();
        assert!((e - expected).abs() < 1e-3 * e0.abs(), "{e} vs {expected}");
    }

    #[test]
    fn saturation_and_the_centre_of_curvature_give_bounded_commands() {
        let f = PathFollower::default();
        for (l, th, c) in [
            (1.0, 0.0, 1.0),
            (1.0 - 1e-15, 0.0, 1.0),
            (5.0, 3.0, 2.0),
            (f64::NAN, 0.0, 0.0),
        ] {
            let k = f.curvature(&state(l, th, c));
            assert!(
                k.is_finite() && k.abs() <= f.params.max_curvature_per_m,
                "{k}"
            );
        }
        assert!(
            FollowerParams {
                min_denominator: 0.0,
                ..Default::default()
            }
            .validate()
            .is_err()
        );
    }
}
