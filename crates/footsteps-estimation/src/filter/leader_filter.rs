//! [`LeaderFilter`]: one model alone, or GPB1 / IMM of both, driven by timestamps.

use super::convert::{cv_to_unicycle, mix_cv, mix_unicycle, unicycle_to_cv};
use super::{
    CvKalman, CvParams, FaultMonitor, FaultParams, FilterError, UnicycleEkf, UnicycleParams,
    Vector5, check_measurement, max_position_sigma,
};
use crate::filter::unicycle::Matrix5;
use footsteps_core::{Point2, Timestamp};
use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};
use serde::{Deserialize, Serialize};

/// Which estimator [`LeaderFilter`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FilterMethod {
    /// The constant-velocity KF alone.
    ConstantVelocity,
    /// The unicycle EKF alone.
    Unicycle,
    /// First-order generalised pseudo-Bayesian estimator of both models (the paper's).
    #[default]
    Gpb1,
    /// Interacting multiple models of both.
    Imm,
}

/// Parameters of [`LeaderFilter`]. The defaults are the reference's (anchors §3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LeaderFilterParams {
    /// The estimator. Default [`FilterMethod::Gpb1`].
    pub method: FilterMethod,
    /// The constant-velocity model's noise (default q = 0.05 m²/s³).
    pub cv: CvParams,
    /// The unicycle model's noise (default σa = 0.5 m/s², σω̇ = 1.5 rad/s²).
    pub unicycle: UnicycleParams,
    /// Standard deviation (m) of each coordinate of a position measurement given without
    /// its own covariance: R = σ² I. Default 0.05 m.
    pub measurement_sigma_m: f64,
    /// Probability that the leader keeps its motion model from one step to the next.
    /// Default 0.95. Lower values switch models faster but blur the probabilities.
    pub p_stay: f64,
    /// Initial probability of the CV model (μ0 = (p, 1 − p)). Default 0.5.
    pub initial_cv_probability: f64,
    /// Standard deviation (rad/s) of the turn rate ω at initialisation (ω starts at 0).
    /// Default 0.5 rad/s, a walker's typical turn rate.
    pub initial_omega_sigma: f64,
    /// Longest gap (s) between the two measurements whose difference initialises the
    /// velocity. Default 1.0 s; after a longer gap initialisation restarts from the newer
    /// measurement (the difference would average over unknown motion).
    pub max_init_gap_s: f64,
    /// Whether the two-point initialisation includes the position–velocity cross-covariance
    /// R/dt that differencing implies. Default false, as the reference does (its CV RMSE on
    /// the walk, 0.0342 m, is reproduced only so); true is the exact covariance of the
    /// differencing and gives 0.0341 m there.
    pub init_cross_covariance: bool,
    /// When the uncertainty counts as a fault.
    pub fault: FaultParams,
}

impl Default for LeaderFilterParams {
    fn default() -> Self {
        Self {
            method: FilterMethod::default(),
            cv: CvParams::default(),
            unicycle: UnicycleParams::default(),
            measurement_sigma_m: 0.05,
            p_stay: 0.95,
            initial_cv_probability: 0.5,
            initial_omega_sigma: 0.5,
            max_init_gap_s: 1.0,
            init_cross_covariance: false,
            fault: FaultParams::default(),
        }
    }
}

impl LeaderFilterParams {
    /// Checks every field's domain, naming the first offending field.
    pub fn validate(&self) -> Result<(), FilterError> {
        let positive = [
            ("cv.q", self.cv.q),
            ("unicycle.sigma_accel", self.unicycle.sigma_accel),
            ("unicycle.sigma_omega_dot", self.unicycle.sigma_omega_dot),
            ("measurement_sigma_m", self.measurement_sigma_m),
            ("initial_omega_sigma", self.initial_omega_sigma),
            ("max_init_gap_s", self.max_init_gap_s),
            (
                "fault.max_position_sigma_m",
                self.fault.max_position_sigma_m,
            ),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(FilterError::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        for (field, value) in [
            ("p_stay", self.p_stay),
            ("initial_cv_probability", self.initial_cv_probability),
        ] {
            if !(value > 0.0 && value < 1.0) {
                return Err(FilterError::InvalidParameter {
                    field,
                    value,
                    reason: "must lie strictly between 0 and 1",
                });
            }
        }
        if !(self.fault.max_duration_s.is_finite() && self.fault.max_duration_s >= 0.0) {
            return Err(FilterError::InvalidParameter {
                field: "fault.max_duration_s",
                value: self.fault.max_duration_s,
                reason: "must be finite and non-negative",
            });
        }
        Ok(())
    }
}

/// The probabilities of the two motion models (sum to 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModelProbabilities {
    /// Probability of the constant-velocity model.
    pub cv: f64,
    /// Probability of the unicycle model.
    pub unicycle: f64,
}

/// The filter's output after a step, in CV space and in the frame of the measurements.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LeaderEstimate {
    /// Time of the estimate.
    pub stamp: Timestamp,
    /// Fused position (m).
    pub position: Point2,
    /// Fused velocity (m/s).
    pub velocity: Point2,
    /// Covariance of [x, y, vx, vy] (the model-mixture's spread included).
    pub covariance: Matrix4<f64>,
    /// Model probabilities after the step.
    pub model_probabilities: ModelProbabilities,
    /// The CV model's own position, when it runs.
    pub cv_position: Option<Point2>,
    /// The unicycle model's own position, when it runs.
    pub unicycle_position: Option<Point2>,
    /// The unicycle model's turn rate ω (rad/s), when it runs.
    pub unicycle_omega: Option<f64>,
    /// Standard deviation of the position along its worst direction (m).
    pub position_sigma_m: f64,
    /// Whether the fault is raised (latched until [`LeaderFilter::reset`]).
    pub fault: bool,
    /// Whether this step used a measurement (false for prediction-only steps).
    pub measured: bool,
}

impl LeaderEstimate {
    /// The 2×2 position covariance (m²).
    pub fn position_covariance(&self) -> Matrix2<f64> {
        self.covariance.fixed_view::<2, 2>(0, 0).into_owned()
    }

    /// Speed (m/s).
    pub fn speed(&self) -> f64 {
        self.velocity.norm()
    }

    /// Direction of motion (rad).
    pub fn heading(&self) -> f64 {
        self.velocity.angle()
    }

    /// [x, y, vx, vy].
    pub fn state(&self) -> Vector4<f64> {
        Vector4::new(
            self.position.x,
            self.position.y,
            self.velocity.x,
            self.velocity.y,
        )
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Models {
    stamp: Timestamp,
    cv: CvKalman,
    uni: UnicycleEkf,
    /// [μ_cv, μ_unicycle].
    mu: [f64; 2],
}

// One filter holds one phase; boxing the large variant would allocate on every step.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Empty,
    OneMeasurement {
        stamp: Timestamp,
        z: Vector2<f64>,
        r: Matrix2<f64>,
    },
    Tracking(Models),
}

/// A leader tracker: feeds timestamped position measurements (or none, during dropouts)
/// to one model or to a GPB1 / IMM pair and reports the fused estimate with a fault flag.
///
/// The first measurement is only stored; the second initialises position and velocity by
/// two-point differencing, and every later call is one predict(+update) step.
#[derive(Debug, Clone, PartialEq)]
pub struct LeaderFilter {
    params: LeaderFilterParams,
    phase: Phase,
    fault: FaultMonitor,
    last: Option<LeaderEstimate>,
}

impl LeaderFilter {
    /// A filter with checked parameters, waiting for its first measurement.
    pub fn new(params: LeaderFilterParams) -> Result<Self, FilterError> {
        params.validate()?;
        Ok(Self {
            params,
            phase: Phase::Empty,
            fault: FaultMonitor::new(params.fault),
            last: None,
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &LeaderFilterParams {
        &self.params
    }

    /// Forgets everything (estimate, model probabilities, fault): back to waiting.
    pub fn reset(&mut self) {
        self.phase = Phase::Empty;
        self.fault.clear();
        self.last = None;
    }

    /// Whether position and velocity are initialised.
    pub fn is_initialised(&self) -> bool {
        matches!(self.phase, Phase::Tracking(_))
    }

    /// The latest estimate, if initialised.
    pub fn estimate(&self) -> Option<&LeaderEstimate> {
        self.last.as_ref()
    }

    /// The two models' own Gaussians and probabilities [μ_cv, μ_unicycle] after the last
    /// step, if initialised (a model the method does not run keeps its initial state).
    pub fn model_states(&self) -> Option<(&CvKalman, &UnicycleEkf, [f64; 2])> {
        match &self.phase {
            Phase::Tracking(m) => Some((&m.cv, &m.uni, m.mu)),
            _ => None,
        }
    }

    /// Whether the fault is raised.
    pub fn is_faulted(&self) -> bool {
        self.fault.is_faulted()
    }

    /// The default measurement covariance σ² I.
    pub fn default_measurement_covariance(&self) -> Matrix2<f64> {
        Matrix2::identity() * self.params.measurement_sigma_m.powi(2)
    }

    /// One step with a position measurement of the default covariance. `Ok(None)` while
    /// initialising (the first measurement, or a restart after a long gap).
    pub fn update(
        &mut self,
        stamp: Timestamp,
        position: Point2,
    ) -> Result<Option<LeaderEstimate>, FilterError> {
        let r = self.default_measurement_covariance();
        self.update_with_covariance(stamp, position, r)
    }

    /// One step with a position measurement of covariance `r` (m²).
    pub fn update_with_covariance(
        &mut self,
        stamp: Timestamp,
        position: Point2,
        r: Matrix2<f64>,
    ) -> Result<Option<LeaderEstimate>, FilterError> {
        let z = Vector2::new(position.x, position.y);
        check_measurement(&z, &r)?;
        self.step(stamp, Some((z, r)))
    }

    /// A prediction-only step to `stamp` (no measurement, e.g. a dropout). `Ok(None)`
    /// before initialisation.
    pub fn predict(&mut self, stamp: Timestamp) -> Result<Option<LeaderEstimate>, FilterError> {
        self.step(stamp, None)
    }

    /// What a prediction to `stamp` would give, without changing the filter (e.g. the
    /// prior offered to the vision gate).
    pub fn peek(&self, stamp: Timestamp) -> Result<Option<LeaderEstimate>, FilterError> {
        self.clone().predict(stamp)
    }

    /// Starts tracking at a known state: position, velocity and their covariance (CV
    /// space). The unicycle model gets the converted state with ω = 0.
    pub fn initialise(
        &mut self,
        stamp: Timestamp,
        position: Point2,
        velocity: Point2,
        covariance: Matrix4<f64>,
    ) -> Result<LeaderEstimate, FilterError> {
        let x = Vector4::new(position.x, position.y, velocity.x, velocity.y);
        if !x.iter().chain(covariance.iter()).all(|v| v.is_finite()) {
            return Err(FilterError::InvalidInitialState {
                reason: "state and covariance must be finite",
            });
        }
        let symmetric = (covariance - covariance.transpose()).abs().max()
            <= 1e-12 * (1.0 + covariance.abs().max());
        if !symmetric || covariance.cholesky().is_none() {
            return Err(FilterError::InvalidInitialState {
                reason: "covariance must be symmetric positive definite",
            });
        }
        let models = self.models_from(stamp, x, covariance);
        self.fault.clear();
        Ok(self.commit(models, true))
    }

    fn models_from(&self, stamp: Timestamp, x: Vector4<f64>, p: Matrix4<f64>) -> Models {
        let mut prior_p = Matrix5::zeros();
        prior_p[(4, 4)] = self.params.initial_omega_sigma.powi(2);
        let (xu, pu) = cv_to_unicycle(&x, &p, &Vector5::zeros(), &prior_p);
        let p0 = self.params.initial_cv_probability;
        let mu = match self.params.method {
            FilterMethod::ConstantVelocity => [1.0, 0.0],
            FilterMethod::Unicycle => [0.0, 1.0],
            FilterMethod::Gpb1 | FilterMethod::Imm => [p0, 1.0 - p0],
        };
        Models {
            stamp,
            cv: CvKalman::new(x, p, self.params.cv),
            uni: UnicycleEkf::new(xu, pu, self.params.unicycle),
            mu,
        }
    }

    fn step(
        &mut self,
        stamp: Timestamp,
        measurement: Option<(Vector2<f64>, Matrix2<f64>)>,
    ) -> Result<Option<LeaderEstimate>, FilterError> {
        match self.phase {
            Phase::Empty => {
                if let Some((z, r)) = measurement {
                    self.phase = Phase::OneMeasurement { stamp, z, r };
                }
                Ok(None)
            }
            Phase::OneMeasurement {
                stamp: t0,
                z: z0,
                r: r0,
            } => {
                let Some((z1, r1)) = measurement else {
                    if stamp <= t0 {
                        return Err(FilterError::TimeNotIncreasing { stamp, last: t0 });
                    }
                    return Ok(None);
                };
                let dt = stamp.secs_since(t0);
                if dt <= 0.0 {
                    return Err(FilterError::TimeNotIncreasing { stamp, last: t0 });
                }
                if dt > self.params.max_init_gap_s {
                    self.phase = Phase::OneMeasurement {
                        stamp,
                        z: z1,
                        r: r1,
                    };
                    return Ok(None);
                }
                let (x, p) =
                    two_point_init(&z0, &r0, &z1, &r1, dt, self.params.init_cross_covariance);
                let models = self.models_from(stamp, x, p);
                Ok(Some(self.commit(models, true)))
            }
            Phase::Tracking(models) => {
                if stamp <= models.stamp {
                    return Err(FilterError::TimeNotIncreasing {
                        stamp,
                        last: models.stamp,
                    });
                }
                let dt = stamp.secs_since(models.stamp);
                let next = self.cycle(&models, stamp, dt, measurement)?;
                Ok(Some(self.commit(next, measurement.is_some())))
            }
        }
    }

    /// One predict(+update) of the configured estimator, on copies.
    fn cycle(
        &self,
        m: &Models,
        stamp: Timestamp,
        dt: f64,
        measurement: Option<(Vector2<f64>, Matrix2<f64>)>,
    ) -> Result<Models, FilterError> {
        let p = self.params.p_stay;
        let both = matches!(self.params.method, FilterMethod::Gpb1 | FilterMethod::Imm);
        // Predicted model probabilities c_j = Σᵢ p_ij μᵢ.
        let c = if both {
            [
                p * m.mu[0] + (1.0 - p) * m.mu[1],
                (1.0 - p) * m.mu[0] + p * m.mu[1],
            ]
        } else {
            m.mu
        };
        let mut cv = m.cv;
        let mut uni = m.uni;
        if both {
            // Mixing weights w[i][j] of model i into the start of model j.
            let w = match self.params.method {
                FilterMethod::Imm => [
                    [p * m.mu[0] / c[0], (1.0 - p) * m.mu[0] / c[1]],
                    [(1.0 - p) * m.mu[1] / c[0], p * m.mu[1] / c[1]],
                ],
                _ => [[m.mu[0], m.mu[0]], [m.mu[1], m.mu[1]]],
            };
            let (ux, up) = unicycle_to_cv(&m.uni.state, &m.uni.covariance);
            let (x0, p0) = mix_cv(&[(w[0][0], m.cv.state, m.cv.covariance), (w[1][0], ux, up)]);
            let (cx, cp) = cv_to_unicycle(
                &m.cv.state,
                &m.cv.covariance,
                &m.uni.state,
                &m.uni.covariance,
            );
            // The unicycle start is mixed in its own space (heading and speed keep their
            // correlations); for GPB1 it is the same mixture as the CV start, only in other
            // coordinates.
            let (x1, p1) =
                mix_unicycle(&[(w[1][1], m.uni.state, m.uni.covariance), (w[0][1], cx, cp)]);
            cv.state = x0;
            cv.covariance = p0;
            uni.state = x1;
            uni.covariance = p1;
        }
        let run_cv = self.params.method != FilterMethod::Unicycle;
        let run_uni = self.params.method != FilterMethod::ConstantVelocity;
        if run_cv {
            cv.predict(dt)?;
        }
        if run_uni {
            uni.predict(dt)?;
        }
        let mut mu = c;
        if let Some((z, r)) = measurement {
            let ll_cv = if run_cv { cv.update(z, r)? } else { 0.0 };
            let ll_uni = if run_uni { uni.update(z, r)? } else { 0.0 };
            if both {
                // μⱼ ∝ Λⱼ cⱼ, in logs so that far outliers do not underflow both to 0.
                let a = ll_cv + c[0].ln();
                let b = ll_uni + c[1].ln();
                let top = a.max(b);
                let (ea, eb) = ((a - top).exp(), (b - top).exp());
                mu = [ea / (ea + eb), eb / (ea + eb)];
            }
        }
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if run_cv && !(finite(cv.state.as_slice()) && finite(cv.covariance.as_slice())) {
            return Err(FilterError::NonFiniteState {
                model: "constant-velocity",
            });
        }
        if run_uni && !(finite(uni.state.as_slice()) && finite(uni.covariance.as_slice())) {
            return Err(FilterError::NonFiniteState { model: "unicycle" });
        }
        if !finite(&mu) {
            return Err(FilterError::NonFiniteState {
                model: "model-probability",
            });
        }
        Ok(Models { stamp, cv, uni, mu })
    }

    /// Stores the new models, fuses them into the estimate and runs the fault monitor.
    fn commit(&mut self, m: Models, measured: bool) -> LeaderEstimate {
        let (ux, up) = unicycle_to_cv(&m.uni.state, &m.uni.covariance);
        let (x, p) = match self.params.method {
            FilterMethod::ConstantVelocity => (m.cv.state, m.cv.covariance),
            FilterMethod::Unicycle => (ux, up),
            FilterMethod::Gpb1 | FilterMethod::Imm => {
                mix_cv(&[(m.mu[0], m.cv.state, m.cv.covariance), (m.mu[1], ux, up)])
            }
        };
        let pos_cov = p.fixed_view::<2, 2>(0, 0).into_owned();
        let fault = self.fault.observe(m.stamp, &pos_cov);
        let run_cv = self.params.method != FilterMethod::Unicycle;
        let run_uni = self.params.method != FilterMethod::ConstantVelocity;
        let estimate = LeaderEstimate {
            stamp: m.stamp,
            position: Point2::new(x[0], x[1]),
            velocity: Point2::new(x[2], x[3]),
            covariance: p,
            model_probabilities: ModelProbabilities {
                cv: m.mu[0],
                unicycle: m.mu[1],
            },
            cv_position: run_cv.then(|| Point2::new(m.cv.state[0], m.cv.state[1])),
            unicycle_position: run_uni.then(|| Point2::new(m.uni.state[0], m.uni.state[1])),
            unicycle_omega: run_uni.then_some(m.uni.state[4]),
            position_sigma_m: max_position_sigma(&pos_cov),
            fault,
            measured,
        };
        self.phase = Phase::Tracking(m);
        self.last = Some(estimate);
        estimate
    }
}

/// Two-point differencing: position from the newer measurement, velocity from the
/// difference; covariance diag(R₁, (R₀ + R₁)/dt²), plus the cross term R₁/dt when asked.
fn two_point_init(
    z0: &Vector2<f64>,
    r0: &Matrix2<f64>,
    z1: &Vector2<f64>,
    r1: &Matrix2<f64>,
    dt: f64,
    cross_covariance: bool,
) -> (Vector4<f64>, Matrix4<f64>) {
    let v = (z1 - z0) / dt;
    let x = Vector4::new(z1[0], z1[1], v[0], v[1]);
    let mut p = Matrix4::zeros();
    p.fixed_view_mut::<2, 2>(0, 0).copy_from(r1);
    if cross_covariance {
        p.fixed_view_mut::<2, 2>(0, 2).copy_from(&(r1 / dt));
        p.fixed_view_mut::<2, 2>(2, 0).copy_from(&(r1 / dt));
    }
    p.fixed_view_mut::<2, 2>(2, 2)
        .copy_from(&((r0 + r1) / (dt * dt)));
    (x, p)
}
