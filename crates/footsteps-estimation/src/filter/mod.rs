//! Tracking filters (§III-D): where the leader is and how it moves, from noisy position
//! measurements at irregular times.
//!
//! Two motion models measure the same thing, the position (x, y):
//!
//! | model | state | motion | noise |
//! | --- | --- | --- | --- |
//! | [`CvKalman`] (eq. 3) | [x, y, vx, vy] | constant velocity, linear KF | white acceleration, density q |
//! | [`UnicycleEkf`] (eq. 4) | [x, y, θ, v, ω] | constant turn rate and velocity (CTRV arc), EKF | accelerations a, α with σa, σω̇ |
//!
//! [`LeaderFilter`] runs one of them alone or both as a multiple-model estimator
//! (Bar-Shalom): **GPB1** (the paper's choice) merges the two model posteriors into one
//! Gaussian after every step and restarts both models from it; **IMM** restarts each model
//! from its own mixture, weighted by the Markov switching probabilities. The two states
//! have different dimensions, so mixing converts explicitly ([`convert`]): unicycle → CV
//! by vx = v cos θ, vy = v sin θ with the Jacobian on the covariance; CV → unicycle by
//! θ = atan2(vy, vx), v = |v|, taking ω and its variance from the unicycle filter's own
//! prior; headings are averaged as wrapped differences. The output ([`LeaderEstimate`]) is
//! always in CV space: position, velocity, their covariance and the model probabilities.
//!
//! ```text
//!   μ, (x_cv, P_cv), (x_uni, P_uni) at t_{k−1}
//!     │ mix (GPB1: weights μᵢ; IMM: μᵢ|ⱼ = p_ij μᵢ / c_j), converting between spaces
//!     ▼
//!   predict each model by dt = t_k − t_{k−1}  ─── no measurement? stop here (μ ← Πᵀμ)
//!     ▼
//!   update with z, likelihoods Λⱼ → μⱼ ∝ Λⱼ Σᵢ p_ij μᵢ
//!     ▼
//!   fuse in CV space → LeaderEstimate, fault monitor
//! ```
//!
//! Times come from the measurements' timestamps (any spacing); a step with dt ≤ 0, a
//! non-finite measurement or a broken noise matrix is a [`FilterError`] and leaves the
//! filter unchanged. Steps without a measurement (sensor dropouts) only predict. The
//! [`FaultMonitor`] raises a latched fault when the position uncertainty stays above a
//! bound for longer than a set time.
//!
//! ```
//! use footsteps_core::{Point2, Timestamp};
//! use footsteps_estimation::filter::{LeaderFilter, LeaderFilterParams};
//!
//! let mut filter = LeaderFilter::new(LeaderFilterParams::default())?; // GPB1
//! let t0 = Timestamp::from_secs_f64(10.0);
//! // The first measurement only waits; the second initialises position and velocity.
//! assert!(filter.update(t0, Point2::new(0.0, 0.0))?.is_none());
//! let mut estimate = None;
//! for k in 1..40 {
//!     let t = t0.add_secs(0.05 * k as f64);
//!     estimate = filter.update(t, Point2::new(0.06 * k as f64, 0.0))?;
//! }
//! // A dropout: predict only.
//! let e = filter.predict(t0.add_secs(2.1))?.unwrap();
//! assert!(!e.measured && !e.fault);
//! assert!((e.velocity.x - 1.2).abs() < 0.05);
//! assert!(e.position_sigma_m > estimate.unwrap().position_sigma_m);
//! # Ok::<(), footsteps_estimation::filter::FilterError>(())
//! ```

pub mod convert;
mod cv;
mod fault;
mod gaussian;
mod leader_filter;
mod unicycle;

pub use cv::{CvKalman, CvParams};
pub use fault::{FaultMonitor, FaultParams, max_position_sigma};
pub use leader_filter::{
    FilterMethod, LeaderEstimate, LeaderFilter, LeaderFilterParams, ModelProbabilities,
};
pub use unicycle::{Matrix5, UnicycleEkf, UnicycleParams, Vector5};

use footsteps_core::Timestamp;
use nalgebra::{Matrix2, Vector2};
use thiserror::Error;

/// Why a filter step was refused. The filter is left as it was before the call.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FilterError {
    /// A prediction over a non-positive or non-finite time step.
    #[error("invalid time step dt = {dt_s} s: must be finite and positive")]
    InvalidTimeStep {
        /// The step (s).
        dt_s: f64,
    },
    /// A measurement or prediction at a time not after the filter's last one.
    #[error("timestamp {stamp} is not after the filter's last time {last}")]
    TimeNotIncreasing {
        /// The refused time.
        stamp: Timestamp,
        /// The filter's time.
        last: Timestamp,
    },
    /// A measurement with a NaN or infinite coordinate.
    #[error("non-finite measurement ({x}, {y})")]
    NonFiniteMeasurement {
        /// x (m).
        x: f64,
        /// y (m).
        y: f64,
    },
    /// A measurement covariance that is not finite, symmetric and positive definite.
    #[error(
        "invalid measurement covariance [[{r00}, {r01}], [{r10}, {r11}]]: must be finite, symmetric, positive definite"
    )]
    InvalidMeasurementNoise {
        /// R[0,0] (m²).
        r00: f64,
        /// R[0,1] (m²).
        r01: f64,
        /// R[1,0] (m²).
        r10: f64,
        /// R[1,1] (m²).
        r11: f64,
    },
    /// The innovation covariance lost positive definiteness (numerical breakdown).
    #[error("innovation covariance not positive definite (S00 = {s00}, S11 = {s11}, S01 = {s01})")]
    SingularInnovation {
        /// S[0,0].
        s00: f64,
        /// S[1,1].
        s11: f64,
        /// S[0,1].
        s01: f64,
    },
    /// A step produced a non-finite state; the filter keeps its previous state.
    #[error("the {model} model produced a non-finite state; reset the filter")]
    NonFiniteState {
        /// Which model.
        model: &'static str,
    },
    /// A state given to [`LeaderFilter::initialise`] that is unusable.
    #[error("invalid initial state: {reason}")]
    InvalidInitialState {
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A filter parameter is outside its domain.
    #[error("invalid filter parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// The field name.
        field: &'static str,
        /// Its value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
}

/// Refuses time steps that are not finite and positive.
pub(crate) fn check_dt(dt: f64) -> Result<(), FilterError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(FilterError::InvalidTimeStep { dt_s: dt })
    }
}

/// Refuses non-finite measurements and covariances that are not SPD.
pub(crate) fn check_measurement(z: &Vector2<f64>, r: &Matrix2<f64>) -> Result<(), FilterError> {
    if !(z[0].is_finite() && z[1].is_finite()) {
        return Err(FilterError::NonFiniteMeasurement { x: z[0], y: z[1] });
    }
    let bad = || FilterError::InvalidMeasurementNoise {
        r00: r[(0, 0)],
        r01: r[(0, 1)],
        r10: r[(1, 0)],
        r11: r[(1, 1)],
    };
    if !r.iter().all(|v| v.is_finite())
        || (r[(0, 1)] - r[(1, 0)]).abs() > 1e-12 * (1.0 + r[(0, 1)].abs())
    {
        return Err(bad());
    }
    if !(r[(0, 0)] > 0.0 && r[(0, 0)] * r[(1, 1)] - r[(0, 1)] * r[(1, 0)] > 0.0) {
        return Err(bad());
    }
    Ok(())
}
