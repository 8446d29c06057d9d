//! The unicycle extended Kalman filter (eq. 4): state [x, y, θ, v, ω], propagated along
//! the exact arc of constant turn rate and velocity (CTRV).

use super::gaussian::{repair_definite, symmetrise, update_position};
use super::{FilterError, check_dt, check_measurement};
use footsteps_core::wrap_angle;
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};
use serde::{Deserialize, Serialize};

/// A 5-vector [x, y, θ, v, ω].
pub type Vector5 = SVector<f64, 5>;
/// A 5×5 matrix.
pub type Matrix5 = SMatrix<f64, 5, 5>;

/// Below this turn rate (rad/s) the arc is replaced by its second-order expansion, whose
/// value and Jacobian stay finite as ω → 0.
const STRAIGHT_OMEGA: f64 = 1e-6;

/// Process noise of the unicycle model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct UnicycleParams {
    /// Standard deviation of the linear acceleration η_a (m/s²). Default 0.5 (the
    /// reference's σa). Raise it for leaders who stop and start often.
    pub sigma_accel: f64,
    /// Standard deviation of the angular acceleration η_ω (rad/s²). Default 1.5 (the
    /// reference's σω̇). Raise it for sharp, sudden turns.
    pub sigma_omega_dot: f64,
}

impl Default for UnicycleParams {
    fn default() -> Self {
        Self {
            sigma_accel: 0.5,
            sigma_omega_dot: 1.5,
        }
    }
}

/// A Gaussian over [x, y, θ, v, ω] (m, m, rad, m/s, rad/s) with the unicycle model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnicycleEkf {
    /// Mean [x, y, θ, v, ω]; θ is kept wrapped to (−π, π] and v ≥ 0 after every step.
    pub state: Vector5,
    /// Covariance of `state`.
    pub covariance: Matrix5,
    /// Process noise.
    pub params: UnicycleParams,
}

impl UnicycleEkf {
    /// A filter at a given mean and covariance.
    pub fn new(state: Vector5, covariance: Matrix5, params: UnicycleParams) -> Self {
        Self {
            state,
            covariance,
            params,
        }
    }

    /// The CTRV motion f(h) over `dt` and its Jacobian ∂f/∂h.
    pub fn motion(state: &Vector5, dt: f64) -> (Vector5, Matrix5) {
        let (x, y, th, v, w) = (state[0], state[1], state[2], state[3], state[4]);
        let mut f = Matrix5::identity();
        let mut next = *state;
        if w.abs() > STRAIGHT_OMEGA {
            let th1 = th + w * dt;
            let (s0, c0) = th.sin_cos();
            let (s1, c1) = th1.sin_cos();
            next[0] = x + v / w * (s1 - s0);
            next[1] = y + v / w * (c0 - c1);
            f[(0, 2)] = v / w * (c1 - c0);
            f[(0, 3)] = (s1 - s0) / w;
            f[(0, 4)] = v * dt * c1 / w - v * (s1 - s0) / (w * w);
            f[(1, 2)] = v / w * (s1 - s0);
            f[(1, 3)] = (c0 - c1) / w;
            f[(1, 4)] = v * dt * s1 / w - v * (c0 - c1) / (w * w);
        } else {
            // Second-order expansion in ω·dt of the arc above.
            let (s0, c0) = th.sin_cos();
            let half = 0.5 * dt * dt;
            next[0] = x + v * dt * c0 - v * w * half * s0;
            next[1] = y + v * dt * s0 + v * w * half * c0;
            f[(0, 2)] = -v * dt * s0 - v * w * half * c0;
            f[(0, 3)] = dt * c0 - w * half * s0;
            f[(0, 4)] = -v * half * s0;
            f[(1, 2)] = v * dt * c0 - v * w * half * s0;
            f[(1, 3)] = dt * s0 + w * half * c0;
            f[(1, 4)] = v * half * c0;
        }
        next[2] = wrap_angle(th + w * dt);
        f[(2, 4)] = dt;
        (next, f)
    }

    /// The process noise G·diag(σa², σω̇²)·Gᵀ of accelerations held constant over `dt`:
    /// they move v and ω by a·dt, θ by α·dt²/2 and the position by a·dt²/2 along θ.
    pub fn process_noise(state: &Vector5, dt: f64, params: &UnicycleParams) -> Matrix5 {
        let (s, c) = state[2].sin_cos();
        let half = 0.5 * dt * dt;
        let mut g = SMatrix::<f64, 5, 2>::zeros();
        g[(0, 0)] = half * c;
        g[(1, 0)] = half * s;
        g[(3, 0)] = dt;
        g[(2, 1)] = half;
        g[(4, 1)] = dt;
        let e = Matrix2::new(
            params.sigma_accel.powi(2),
            0.0,
            0.0,
            params.sigma_omega_dot.powi(2),
        );
        g * e * g.transpose()
    }

    /// Moves a state with v < 0 to its mirror (θ + π, −v), which describes the same
    /// motion: the EKF may converge to either, and the leader's heading must be the
    /// direction in which it walks. The covariance follows with the sign of the v row and
    /// column flipped.
    fn canonicalise(&mut self) {
        if self.state[3] < 0.0 {
            self.state[3] = -self.state[3];
            self.state[2] = wrap_angle(self.state[2] + std::f64::consts::PI);
            for k in 0..5 {
                if k != 3 {
                    self.covariance[(3, k)] = -self.covariance[(3, k)];
                    self.covariance[(k, 3)] = -self.covariance[(k, 3)];
                }
            }
        }
    }

    /// Propagates the Gaussian by `dt` seconds (dt > 0).
    pub fn predict(&mut self, dt: f64) -> Result<(), FilterError> {
        check_dt(dt)?;
        let (next, f) = Self::motion(&self.state, dt);
        let q = Self::process_noise(&self.state, dt, &self.params);
        self.state = next;
        // The process noise reaches θ and ω through one turn-acceleration term, so after
        // absurd input their block can round to singular.
        self.covariance = repair_definite(symmetrise(&(f * self.covariance * f.transpose() + q)));
        self.canonicalise();
        Ok(())
    }

    /// Corrects with a position measurement `z` of covariance `r`; returns the
    /// measurement's log-likelihood under the predicted Gaussian.
    pub fn update(&mut self, z: Vector2<f64>, r: Matrix2<f64>) -> Result<f64, FilterError> {
        check_measurement(&z, &r)?;
        let u = update_position(&self.state, &self.covariance, &z, &r)?;
        self.state = u.state;
        self.state[2] = wrap_angle(self.state[2]);
        self.covariance = repair_definite(u.covariance);
        self.canonicalise();
        Ok(u.log_likelihood)
    }
}
