//! Map localisation (§III-D): the robot pose in the world ⟨W⟩ from wheel odometry fused
//! with the LIDAR against a prior map.
//!
//! Each scan, the pose is first *predicted* by composing the previous estimate with the
//! odometry increment since the last scan (`odom_prev.between(odom_now)`, eq. 1's motion
//! as the encoders measured it), then *corrected* by aligning the scan to the map:
//!
//! ```text
//!   OccupancyGrid ──(exact EDT, once)──▶ SignedDistanceField
//!   world_from_robot⁻ = world_from_robot · odom_prev⁻¹ · odom_now        (prediction)
//!   world_from_robot  = argmin Σ ρ(sdf(world_from_robot · robot_from_lidar · pᵢ))²/σ²
//!                              + ‖offset from the prediction‖²_prior      (Gauss–Newton)
//! ```
//!
//! The signed distance field is zero on the walls' surfaces, so a return that lies on a
//! wall costs nothing; Gauss–Newton converges in a handful of iterations from an
//! odometry prediction a few centimetres off. The prior term holds directions the map
//! cannot observe (along a featureless corridor) at the odometry prediction, so the
//! estimate degrades to dead reckoning there instead of diverging. A match is accepted
//! only if enough returns end on walls ([`LocalizerParams::min_inlier_fraction`]) and the
//! correction is plausible; otherwise the prediction stands and the update says why.
//!
//! Everything is deterministic: no random sampling, the same inputs give the same bits.

mod field;
mod matcher;

pub use field::SignedDistanceField;

use footsteps_core::{
    BeamDirections, LaserScan, MessageError, OccupancyGrid, Point2, Pose2, Timestamp,
};
use matcher::{MatchSettings, align};
use std::sync::Arc;
use thiserror::Error;

/// Why a localisation call failed; the localiser's state is unchanged after an error.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LocalizationError {
    /// A parameter is outside its domain.
    #[error("localisation parameter `{name}` has invalid value {value}")]
    InvalidParameter {
        /// The parameter's field name in [`LocalizerParams`].
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The prior map cannot be matched against.
    #[error("invalid map: {reason}")]
    InvalidMap {
        /// What is wrong with it.
        reason: String,
    },
    /// The scan's header is broken (non-finite angles, bad range limits).
    #[error("invalid scan: {0}")]
    InvalidScan(#[from] MessageError),
    /// An odometry pose or an initial pose is NaN or infinite.
    #[error("non-finite {what} pose {pose:?}")]
    NonFinitePose {
        /// Which pose: `odometry` or `initial`.
        what: &'static str,
        /// The offending pose.
        pose: Pose2,
    },
    /// A scan or odometry stamp is older than the last one processed.
    #[error("timestamp went backwards: {current} after {previous}")]
    TimeWentBackwards {
        /// The last stamp processed.
        previous: Timestamp,
        /// The stamp offered now.
        current: Timestamp,
    },
}

/// Parameters of [`MapLocalizer`]. The defaults suit a 5 cm map and a 2D LIDAR with
/// centimetre noise.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalizerParams {
    /// Clamp of the distance field (m), default 0.5. Bounds the basin of convergence:
    /// raise it if odometry errors between scans exceed ~a third of it.
    pub max_distance_m: f64,
    /// Standard deviation of a return about the wall surface (m), default 0.03: the
    /// LIDAR's range noise plus the map's rasterisation error (≈ resolution / 3).
    pub hit_sigma_m: f64,
    /// Returns farther than this from any wall (m) are ignored as unmapped objects,
    /// default 0.3. Must be below `max_distance_m`.
    pub outlier_distance_m: f64,
    /// A return within this distance of a wall (m) counts as an inlier, default 0.1.
    pub inlier_distance_m: f64,
    /// Minimum inlier fraction for a match to be accepted, default 0.3. Raise it in maps
    /// with many look-alike places, lower it in crowds.
    pub min_inlier_fraction: f64,
    /// Minimum number of valid returns to attempt a match, default 20.
    pub min_points: usize,
    /// Use every n-th valid return, default 1 (all). 2–4 trade accuracy for speed.
    pub beam_stride: usize,
    /// Gauss–Newton iteration cap, default 15.
    pub max_iterations: usize,
    /// Stop when a step is below this (m and rad), default 1e-4.
    pub converged_step: f64,
    /// Prediction standard deviation (m) before any motion, default 0.05: the weight of
    /// odometry against the scan in directions the map constrains weakly.
    pub prior_sigma_xy_m: f64,
    /// Prediction heading standard deviation (rad) before any motion, default 0.03.
    pub prior_sigma_theta_rad: f64,
    /// Growth of the position standard deviation per metre driven, default 0.05.
    pub odometry_xy_noise_per_m: f64,
    /// Growth of the heading standard deviation per radian turned, default 0.05.
    pub odometry_theta_noise_per_rad: f64,
    /// Largest accepted correction of the prediction (m), default 0.3; a larger jump is
    /// taken for a false minimum and rejected.
    pub max_correction_m: f64,
    /// Largest accepted heading correction (rad), default 0.15.
    pub max_correction_rad: f64,
}

impl Default for LocalizerParams {
    fn default() -> Self {
        Self {
            max_distance_m: 0.5,
            hit_sigma_m: 0.03,
            outlier_distance_m: 0.3,
            inlier_distance_m: 0.1,
            min_inlier_fraction: 0.3,
            min_points: 20,
            beam_stride: 1,
            max_iterations: 15,
            converged_step: 1e-4,
            prior_sigma_xy_m: 0.05,
            prior_sigma_theta_rad: 0.03,
            odometry_xy_noise_per_m: 0.05,
            odometry_theta_noise_per_rad: 0.05,
            max_correction_m: 0.3,
            max_correction_rad: 0.15,
        }
    }
}

impl LocalizerParams {
    /// Checks every field's domain.
    pub fn validate(&self) -> Result<(), LocalizationError> {
        let positive = [
            ("max_distance_m", self.max_distance_m),
            ("hit_sigma_m", self.hit_sigma_m),
            ("outlier_distance_m", self.outlier_distance_m),
            ("inlier_distance_m", self.inlier_distance_m),
            ("converged_step", self.converged_step),
            ("prior_sigma_xy_m", self.prior_sigma_xy_m),
            ("prior_sigma_theta_rad", self.prior_sigma_theta_rad),
            ("max_correction_m", self.max_correction_m),
            ("max_correction_rad", self.max_correction_rad),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(LocalizationError::InvalidParameter { name, value });
            }
        }
        for (name, value) in [
            ("odometry_xy_noise_per_m", self.odometry_xy_noise_per_m),
            (
                "odometry_theta_noise_per_rad",
                self.odometry_theta_noise_per_rad,
            ),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(LocalizationError::InvalidParameter { name, value });
            }
        }
        if !(0.0..=1.0).contains(&self.min_inlier_fraction) {
            return Err(LocalizationError::InvalidParameter {
                name: "min_inlier_fraction",
                value: self.min_inlier_fraction,
            });
        }
        if self.outlier_distance_m >= self.max_distance_m {
            return Err(LocalizationError::InvalidParameter {
                name: "outlier_distance_m",
                value: self.outlier_distance_m,
            });
        }
        if self.beam_stride == 0 {
            return Err(LocalizationError::InvalidParameter {
                name: "beam_stride",
                value: 0.0,
            });
        }
        if self.max_iterations == 0 {
            return Err(LocalizationError::InvalidParameter {
                name: "max_iterations",
                value: 0.0,
            });
        }
        Ok(())
    }
}

/// Whether a scan corrected the pose, and if not, why the odometry prediction stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LocalizationStatus {
    /// The scan was aligned to the map and the pose corrected.
    Matched,
    /// Fewer valid returns than [`LocalizerParams::min_points`] (an empty or all-NaN
    /// scan): the prediction stands.
    TooFewPoints {
        /// Valid returns in the scan.
        count: usize,
    },
    /// Too few returns ended on walls after alignment: the prediction stands.
    PoorMatch {
        /// The inlier fraction reached.
        inlier_fraction: f64,
    },
    /// The alignment moved the pose farther than plausible: the prediction stands.
    CorrectionTooLarge {
        /// The rejected correction's length (m).
        distance_m: f64,
        /// The rejected heading correction (rad).
        angle_rad: f64,
    },
}

/// The result of one [`MapLocalizer::update`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalizationUpdate {
    /// The scan's stamp.
    pub stamp: Timestamp,
    /// The estimate after this scan.
    pub world_from_robot: Pose2,
    /// The odometry-only prediction the scan started from.
    pub predicted_world_from_robot: Pose2,
    /// Whether the scan corrected the prediction.
    pub status: LocalizationStatus,
    /// Fraction of the returns used that lie within `inlier_distance_m` of a wall.
    pub inlier_fraction: f64,
    /// RMS distance of the non-outlier returns to the walls (m); NaN when none.
    pub rms_residual_m: f64,
    /// Gauss–Newton iterations run (0 when no match was attempted).
    pub iterations: usize,
}

/// Counters over a run, for reports.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LocalizationStats {
    /// Scans that corrected the pose.
    pub matched: u64,
    /// Scans whose match was rejected or not attempted.
    pub odometry_only: u64,
}

/// Robot pose in ⟨W⟩ by odometry prediction and scan-to-map correction; see the module
/// docs.
#[derive(Debug, Clone)]
pub struct MapLocalizer {
    /// Shared: the tracker clones its localiser on every scan to commit only a whole
    /// step, and copying the field (hundreds of kB) was a tenth of the scan's time.
    field: Arc<SignedDistanceField>,
    params: LocalizerParams,
    robot_from_lidar: Pose2,
    world_from_robot: Pose2,
    /// The last odometry pose consumed (`odom_from_robot`) and its stamp.
    last_odom: Option<(Timestamp, Pose2)>,
    stats: LocalizationStats,
    points_in_robot: Vec<Point2>,
    beams: BeamDirections,
}

impl MapLocalizer {
    /// A localiser on `map`, with the LIDAR mounted at `robot_from_lidar`, starting at
    /// `initial_world_from_robot` (from the operator or a known start).
    pub fn new(
        map: &OccupancyGrid,
        robot_from_lidar: Pose2,
        initial_world_from_robot: Pose2,
        params: LocalizerParams,
    ) -> Result<Self, LocalizationError> {
        params.validate()?;
        for (what, pose) in [
            ("initial", initial_world_from_robot),
            ("robot_from_lidar", robot_from_lidar),
        ] {
            if !pose.is_finite() {
                return Err(LocalizationError::NonFinitePose { what, pose });
            }
        }
        let field = Arc::new(SignedDistanceField::from_grid(map, params.max_distance_m)?);
        Ok(Self {
            field,
            params,
            robot_from_lidar,
            world_from_robot: initial_world_from_robot,
            last_odom: None,
            stats: LocalizationStats::default(),
            points_in_robot: Vec::new(),
            beams: BeamDirections::new(),
        })
    }

    /// The current estimate.
    pub fn world_from_robot(&self) -> Pose2 {
        self.world_from_robot
    }

    /// The map as a distance field (for plots and diagnostics).
    pub fn field(&self) -> &SignedDistanceField {
        &self.field
    }

    /// The parameters in use.
    pub fn params(&self) -> &LocalizerParams {
        &self.params
    }

    /// Counters since construction.
    pub fn stats(&self) -> LocalizationStats {
        self.stats
    }

    /// Re-initialises the pose (e.g. an operator's "you are here"); the next odometry
    /// pose starts a new increment chain.
    pub fn reset(&mut self, world_from_robot: Pose2) -> Result<(), LocalizationError> {
        if !world_from_robot.is_finite() {
            return Err(LocalizationError::NonFinitePose {
                what: "initial",
                pose: world_from_robot,
            });
        }
        self.world_from_robot = world_from_robot;
        self.last_odom = None;
        Ok(())
    }

    /// Dead-reckons to `odom_from_robot` measured at `stamp`, without a scan; returns the
    /// predicted pose. The first call only anchors the odometry chain.
    pub fn predict(
        &mut self,
        stamp: Timestamp,
        odom_from_robot: Pose2,
    ) -> Result<Pose2, LocalizationError> {
        let (predicted, _) = self.prediction(stamp, odom_from_robot)?;
        self.world_from_robot = predicted;
        self.last_odom = Some((stamp, odom_from_robot));
        Ok(predicted)
    }

    /// One scan: predicts with the odometry pose at the scan's time (`odom_from_robot`,
    /// interpolated by the caller to `scan.stamp`), then aligns the scan to the map.
    ///
    /// Beam counts may change from scan to scan (each scan is used on its own). Empty or
    /// all-invalid scans are not errors: the prediction stands and the status says
    /// [`LocalizationStatus::TooFewPoints`]. Errors (bad header, non-finite odometry,
    /// time going backwards) leave the state untouched.
    pub fn update(
        &mut self,
        odom_from_robot: Pose2,
        scan: &LaserScan,
    ) -> Result<LocalizationUpdate, LocalizationError> {
        scan.validate()?;
        let (predicted, moved) = self.prediction(scan.stamp, odom_from_robot)?;
        self.last_odom = Some((scan.stamp, odom_from_robot));
        let p = &self.params;
        self.points_in_robot.clear();
        let robot_from_lidar = self.robot_from_lidar.to_transform();
        self.points_in_robot.extend(
            self.beams
                .valid_points(scan)
                .step_by(p.beam_stride)
                .map(|(_, point_in_lidar)| robot_from_lidar.transform_point(point_in_lidar)),
        );
        let mut update = LocalizationUpdate {
            stamp: scan.stamp,
            world_from_robot: predicted,
            predicted_world_from_robot: predicted,
            status: LocalizationStatus::TooFewPoints {
                count: self.points_in_robot.len(),
            },
            inlier_fraction: 0.0,
            rms_residual_m: f64::NAN,
            iterations: 0,
        };
        if self.points_in_robot.len() < p.min_points {
            self.world_from_robot = predicted;
            self.stats.odometry_only += 1;
            return Ok(update);
        }
        let settings = MatchSettings {
            max_iterations: p.max_iterations,
            hit_sigma_m: p.hit_sigma_m,
            outlier_distance_m: p.outlier_distance_m,
            inlier_distance_m: p.inlier_distance_m,
            converged_step_m: p.converged_step,
            prior_sigma: [
                p.prior_sigma_xy_m + p.odometry_xy_noise_per_m * moved.0,
                p.prior_sigma_xy_m + p.odometry_xy_noise_per_m * moved.0,
                p.prior_sigma_theta_rad + p.odometry_theta_noise_per_rad * moved.1,
            ],
        };
        let result = align(&self.field, &self.points_in_robot, predicted, &settings);
        update.iterations = result.iterations;
        update.inlier_fraction = result.inlier_fraction;
        update.rms_residual_m = result.rms_residual_m;
        let correction = predicted.between(result.world_from_robot);
        let (distance_m, angle_rad) = (correction.position().norm(), correction.theta.abs());
        update.status = if !result.world_from_robot.is_finite()
            || result.inlier_fraction < p.min_inlier_fraction
        {
            LocalizationStatus::PoorMatch {
                inlier_fraction: result.inlier_fraction,
            }
        } else if distance_m > p.max_correction_m || angle_rad > p.max_correction_rad {
            LocalizationStatus::CorrectionTooLarge {
                distance_m,
                angle_rad,
            }
        } else {
            LocalizationStatus::Matched
        };
        if update.status == LocalizationStatus::Matched {
            update.world_from_robot = result.world_from_robot;
            self.stats.matched += 1;
        } else {
            self.stats.odometry_only += 1;
        }
        self.world_from_robot = update.world_from_robot;
        Ok(update)
    }

    /// The odometry prediction at `stamp` and the motion since the last odometry pose
    /// (metres driven, radians turned), without changing the state.
    fn prediction(
        &self,
        stamp: Timestamp,
        odom_from_robot: Pose2,
    ) -> Result<(Pose2, (f64, f64)), LocalizationError> {
        if !odom_from_robot.is_finite() {
            return Err(LocalizationError::NonFinitePose {
                what: "odometry",
                pose: odom_from_robot,
            });
        }
        match self.last_odom {
            None => Ok((self.world_from_robot, (0.0, 0.0))),
            Some((previous, _)) if stamp < previous => Err(LocalizationError::TimeWentBackwards {
                previous,
                current: stamp,
            }),
            Some((_, last)) => {
                let delta = last.between(odom_from_robot);
                Ok((
                    self.world_from_robot * delta,
                    (delta.position().norm(), delta.theta.abs()),
                ))
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;
