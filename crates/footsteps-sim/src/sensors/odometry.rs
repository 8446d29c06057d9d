//! Wheel odometry with a systematic drift (speed scale error, yaw-rate bias) and random
//! slip, integrated in the odometry frame, which starts at the robot's initial pose and
//! drifts away from ⟨W⟩.
//!
//! The measured twist is `v·(1 + scale + slip) + n_v` and `ω·(1 + slip) + bias + n_ω`,
//! where `slip`, `n_v` and `n_ω` are drawn at each odometry tick and held until the next,
//! so the drift does not depend on the physics step. The defaults drift about 1–2 m
//! over a one-minute hallway run; set the drift terms to 0 for ideal odometry.

use crate::sensors::gaussian;
use footsteps_core::{Odometry, Pose2, Timestamp, Twist, unicycle_step_exact};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The odometry model's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OdometryParams {
    /// Whether odometry is published at all. Default true.
    pub enabled: bool,
    /// Messages per second (Hz). Default 50.
    pub rate_hz: f64,
    /// Systematic speed scale error (fraction; wheel radius miscalibration). Default 0.01.
    pub speed_scale_error: f64,
    /// Systematic yaw-rate bias (rad/s; wheel base miscalibration, gyro bias).
    /// Default 0.001. This dominates the lateral drift: ≈ ½·bias·v·t².
    pub yaw_rate_bias_rad_s: f64,
    /// Standard deviation of the white speed noise (m/s). Default 0.02.
    pub speed_noise_m_s: f64,
    /// Standard deviation of the white yaw-rate noise (rad/s). Default 0.02.
    pub yaw_rate_noise_rad_s: f64,
    /// Standard deviation of the multiplicative wheel slip (fraction). Default 0.03.
    pub slip_fraction: f64,
}

impl Default for OdometryParams {
    fn default() -> Self {
        Self {
            enabled: true,
            rate_hz: 50.0,
            speed_scale_error: 0.01,
            yaw_rate_bias_rad_s: 0.001,
            speed_noise_m_s: 0.02,
            yaw_rate_noise_rad_s: 0.02,
            slip_fraction: 0.03,
        }
    }
}

/// The odometry integrator.
#[derive(Debug, Clone)]
pub(crate) struct OdometryModel {
    pub(crate) params: OdometryParams,
    rng: ChaCha8Rng,
    /// `odom_from_robot` as the wheels believe it.
    pose: Pose2,
    slip: f64,
    noise: Twist,
    last_measured: Twist,
}

impl OdometryModel {
    pub(crate) fn new(params: OdometryParams, rng: ChaCha8Rng) -> Self {
        let mut model = Self {
            params,
            rng,
            pose: Pose2::IDENTITY,
            slip: 0.0,
            noise: Twist::ZERO,
            last_measured: Twist::ZERO,
        };
        model.redraw();
        model
    }

    fn redraw(&mut self) {
        let p = &self.params;
        self.slip = gaussian(&mut self.rng, p.slip_fraction);
        self.noise = Twist::new(
            gaussian(&mut self.rng, p.speed_noise_m_s),
            gaussian(&mut self.rng, p.yaw_rate_noise_rad_s),
        );
    }

    /// The twist the wheels report for the true `twist`.
    fn measure(&self, twist: Twist) -> Twist {
        let p = &self.params;
        Twist::new(
            twist.v * (1.0 + p.speed_scale_error + self.slip) + self.noise.v,
            twist.omega * (1.0 + self.slip) + p.yaw_rate_bias_rad_s + self.noise.omega,
        )
    }

    /// Integrates one physics step of the true `twist`.
    pub(crate) fn integrate(&mut self, twist: Twist, dt: f64) {
        let measured = self.measure(twist);
        self.last_measured = measured;
        self.pose = unicycle_step_exact(self.pose, measured, dt);
    }

    /// The pose the odometry believes (`odom_from_robot`).
    pub(crate) fn pose(&self) -> Pose2 {
        self.pose
    }

    /// Emits a message and draws the noise for the next period.
    pub(crate) fn message(&mut self, stamp: Timestamp) -> Odometry {
        let p = &self.params;
        let mut msg = Odometry::new(stamp, self.pose, self.last_measured);
        msg.twist_covariance = [
            [p.speed_noise_m_s.powi(2), 0.0],
            [0.0, p.yaw_rate_noise_rad_s.powi(2)],
        ];
        self.redraw();
        msg
    }
}
