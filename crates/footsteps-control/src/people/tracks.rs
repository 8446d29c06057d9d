//! The tracks as safety takes them: checked (a track that is not usable stops the robot,
//! with the reason), predicted to the control step's time, and used to tell a person's
//! legs from obstacles in the scan.

use super::params::PeopleSafetyParams;
use footsteps_core::{Point2, Pose2, Timestamp, TrackedPerson};
use serde::{Deserialize, Serialize};

/// Why a track could not be used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum TrackProblem {
    /// A position, velocity, covariance or the leader probability is NaN or infinite.
    NotFinite,
    /// A covariance is not symmetric positive semi-definite.
    CovarianceNotPositive,
    /// The track is older than `max_track_age_s`.
    Stale {
        /// Its age at the control step (s).
        age_s: f64,
    },
    /// The track is stamped after the control step by more than `max_track_lead_s`.
    FromTheFuture {
        /// How far ahead (s).
        ahead_s: f64,
    },
}

impl std::fmt::Display for TrackProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TrackProblem::NotFinite => f.write_str("not finite"),
            TrackProblem::CovarianceNotPositive => {
                f.write_str("covariance not positive semi-definite")
            }
            TrackProblem::Stale { age_s } => write!(f, "stale ({age_s:.2} s old)"),
            TrackProblem::FromTheFuture { ahead_s } => {
                write!(f, "from the future ({ahead_s:.2} s ahead)")
            }
        }
    }
}

/// A usable track, predicted to the control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Predicted {
    /// The track's id.
    pub id: u64,
    /// Centre in ⟨W⟩ at the control step (m).
    pub position: Point2,
    /// Velocity in ⟨W⟩ (m/s).
    pub velocity: Point2,
    /// Largest position standard deviation at the control step (m).
    pub position_sigma_m: f64,
    /// Largest velocity standard deviation (m/s).
    pub velocity_sigma_m_s: f64,
    /// Whether it is the leader's track.
    pub is_leader: bool,
}

/// `now − then` in seconds without overflow, whatever the stamps.
fn secs_between(now: Timestamp, then: Timestamp) -> f64 {
    (i128::from(now.nanos()) - i128::from(then.nanos())) as f64 * 1e-9
}

/// Checks `track` for use at `stamp`.
pub(crate) fn check(
    params: &PeopleSafetyParams,
    stamp: Timestamp,
    track: &TrackedPerson,
) -> Result<(), TrackProblem> {
    let finite = |c: &[[f64; 2]; 2]| c.iter().flatten().all(|v| v.is_finite());
    if !(track.position.is_finite()
        && track.velocity.is_finite()
        && track.leader_probability.is_finite()
        && finite(&track.position_covariance)
        && finite(&track.velocity_covariance))
    {
        return Err(TrackProblem::NotFinite);
    }
    if !track.is_well_formed() {
        return Err(TrackProblem::CovarianceNotPositive);
    }
    let age_s = secs_between(stamp, track.stamp);
    if age_s > params.max_track_age_s {
        return Err(TrackProblem::Stale { age_s });
    }
    if -age_s > params.max_track_lead_s {
        return Err(TrackProblem::FromTheFuture { ahead_s: -age_s });
    }
    Ok(())
}

/// `track` (already checked) predicted at constant velocity to `stamp`.
pub(crate) fn predict(stamp: Timestamp, track: &TrackedPerson) -> Predicted {
    let age_s = secs_between(stamp, track.stamp).max(0.0);
    let velocity_sigma_m_s = track.velocity_sigma_max_m_s();
    Predicted {
        id: track.id,
        position: track.position + track.velocity * age_s,
        velocity: track.velocity,
        position_sigma_m: track.position_sigma_max_m() + velocity_sigma_m_s * age_s,
        velocity_sigma_m_s,
        is_leader: track.is_leader,
    }
}

/// Copies into `out` the points of `points_in_robot` that no person in `people_in_robot`
/// (centres in the robot frame) explains: those farther than `radius_m` from every one.
pub(crate) fn unexplained_points(
    points_in_robot: &[Point2],
    people_in_robot: &[Point2],
    radius_m: f64,
    out: &mut Vec<Point2>,
) {
    out.clear();
    let r2 = radius_m * radius_m;
    out.extend(points_in_robot.iter().filter(|p| {
        people_in_robot
            .iter()
            .all(|c| (**p - *c).norm_squared() > r2)
    }));
}

/// The centres of the people in `predicted` within `reach_m` of the robot, in its frame.
pub(crate) fn people_near_robot(
    predicted: &[Predicted],
    world_from_robot: Pose2,
    reach_m: f64,
    out: &mut Vec<Point2>,
) {
    out.clear();
    let robot_from_world = world_from_robot.inverse();
    let reach2 = reach_m * reach_m;
    out.extend(
        predicted
            .iter()
            .map(|p| robot_from_world * p.position)
            .filter(|c| c.norm_squared() <= reach2),
    );
}
