//! The constant-velocity Kalman filter (eq. 3): state [x, y, vx, vy].

use super::gaussian::{symmetrise, update_position};
use super::{FilterError, check_dt, check_measurement};
use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};
use serde::{Deserialize, Serialize};

/// Process noise of the constant-velocity model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CvParams {
    /// Power spectral density of the white acceleration noise ν of eq. 3, per axis
    /// (m²/s³). Default 0.05 (the reference's q_cv): a walker changes speed by about
    /// √(q·t) m/s in t seconds. Raise it for jerky motion; lower it for smoother tracks.
    pub q: f64,
}

impl Default for CvParams {
    fn default() -> Self {
        Self { q: 0.05 }
    }
}

/// A Gaussian over [x, y, vx, vy] (m, m/s) with the constant-velocity motion model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CvKalman {
    /// Mean [x, y, vx, vy].
    pub state: Vector4<f64>,
    /// Covariance of `state`.
    pub covariance: Matrix4<f64>,
    /// Process noise.
    pub params: CvParams,
}

impl CvKalman {
    /// A filter at a given mean and covariance.
    pub fn new(state: Vector4<f64>, covariance: Matrix4<f64>, params: CvParams) -> Self {
        Self {
            state,
            covariance,
            params,
        }
    }

    /// The transition matrix A(dt) of eq. 3.
    pub fn transition(dt: f64) -> Matrix4<f64> {
        let mut a = Matrix4::identity();
        a[(0, 2)] = dt;
        a[(1, 3)] = dt;
        a
    }

    /// The discretised process noise of continuous white acceleration with density `q`:
    /// per axis q·[[dt³/3, dt²/2], [dt²/2, dt]].
    pub fn process_noise(dt: f64, q: f64) -> Matrix4<f64> {
        let (p, c, v) = (q * dt.powi(3) / 3.0, q * dt * dt / 2.0, q * dt);
        Matrix4::new(
            p, 0.0, c, 0.0, 0.0, p, 0.0, c, c, 0.0, v, 0.0, 0.0, c, 0.0, v,
        )
    }

    /// Propagates the Gaussian by `dt` seconds (dt > 0).
    pub fn predict(&mut self, dt: f64) -> Result<(), FilterError> {
        check_dt(dt)?;
        let a = Self::transition(dt);
        self.state = a * self.state;
        self.covariance = symmetrise(
            &(a * self.covariance * a.transpose() + Self::process_noise(dt, self.params.q)),
        );
        Ok(())
    }

    /// Corrects with a position measurement `z` of covariance `r`; returns the
    /// measurement's log-likelihood under the predicted Gaussian.
    pub fn update(&mut self, z: Vector2<f64>, r: Matrix2<f64>) -> Result<f64, FilterError> {
        check_measurement(&z, &r)?;
        let u = update_position(&self.state, &self.covariance, &z, &r)?;
        self.state = u.state;
        self.covariance = u.covariance;
        Ok(u.log_likelihood)
    }
}
