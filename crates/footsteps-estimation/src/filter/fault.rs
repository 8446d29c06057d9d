//! The fault monitor: the estimate is too uncertain for too long, the robot must stop.

use footsteps_core::Timestamp;
use nalgebra::Matrix2;
use serde::{Deserialize, Serialize};

/// When the position uncertainty counts as a fault.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FaultParams {
    /// Largest allowed position standard deviation (m), along the worst direction (the
    /// square root of the largest eigenvalue of the position covariance). Default 0.5 m:
    /// beyond it the leader's footsteps are no longer usable as a path.
    pub max_position_sigma_m: f64,
    /// How long (s) the bound may be exceeded before the fault is raised. Default 1.0 s,
    /// which tolerates a short sensor dropout (at 1.2 m/s a CV prediction grows past
    /// 0.5 m only after a few seconds without measurements).
    pub max_duration_s: f64,
}

impl Default for FaultParams {
    fn default() -> Self {
        Self {
            max_position_sigma_m: 0.5,
            max_duration_s: 1.0,
        }
    }
}

/// The square root of the largest eigenvalue of a 2×2 covariance (m): the standard
/// deviation along the worst direction. NaN in, NaN out.
pub fn max_position_sigma(covariance: &Matrix2<f64>) -> f64 {
    let (a, b, c) = (
        covariance[(0, 0)],
        0.5 * (covariance[(0, 1)] + covariance[(1, 0)]),
        covariance[(1, 1)],
    );
    let half_diff = 0.5 * (a - c);
    let lambda = 0.5 * (a + c) + (half_diff * half_diff + b * b).sqrt();
    // `f64::max` would turn NaN into 0 (no fault); keep it NaN.
    if lambda.is_nan() {
        f64::NAN
    } else {
        lambda.max(0.0).sqrt()
    }
}

/// Raises a latched fault once the position uncertainty has exceeded its bound
/// continuously for longer than the allowed time. Only [`FaultMonitor::clear`] (or a new
/// monitor) lowers it again: after a fault the system waits for re-initialisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultMonitor {
    params: FaultParams,
    exceeding_since: Option<Timestamp>,
    faulted_at: Option<Timestamp>,
}

impl FaultMonitor {
    /// A monitor with no fault.
    pub fn new(params: FaultParams) -> Self {
        Self {
            params,
            exceeding_since: None,
            faulted_at: None,
        }
    }

    /// Feeds the position covariance at `stamp`; returns whether the fault is raised.
    /// A non-finite covariance counts as exceeding the bound.
    pub fn observe(&mut self, stamp: Timestamp, position_covariance: &Matrix2<f64>) -> bool {
        let sigma = max_position_sigma(position_covariance);
        let exceeding = sigma.is_nan() || sigma > self.params.max_position_sigma_m;
        if !exceeding {
            self.exceeding_since = None;
        } else {
            let since = *self.exceeding_since.get_or_insert(stamp);
            if self.faulted_at.is_none() && stamp.secs_since(since) > self.params.max_duration_s {
                self.faulted_at = Some(stamp);
            }
        }
        self.is_faulted()
    }

    /// Whether the fault is raised.
    pub fn is_faulted(&self) -> bool {
        self.faulted_at.is_some()
    }

    /// When the fault was raised.
    pub fn faulted_at(&self) -> Option<Timestamp> {
        self.faulted_at
    }

    /// Since when the bound has been exceeded without interruption.
    pub fn exceeding_since(&self) -> Option<Timestamp> {
        self.exceeding_since
    }

    /// Lowers the fault and forgets the history (after re-initialisation).
    pub fn clear(&mut self) {
        self.exceeding_since = None;
        self.faulted_at = None;
    }

    /// The parameters in use.
    pub fn params(&self) -> &FaultParams {
        &self.params
    }
}
