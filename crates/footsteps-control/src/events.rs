//! What the supervisor reports: its motion states, and an event with a reason for every
//! change of state, of the alarm, or a rejected input (for logs and for a notification
//! device such as the paper's buzzer).

use crate::people::{PersonConflict, TrackProblem};
use footsteps_core::Timestamp;
use serde::{Deserialize, Serialize};

/// What the supervisor lets the robot do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum MotionState {
    /// Stopped: no valid path ahead (none yet, unusable, or the robot is off it).
    Idle,
    /// Driving along the path.
    Following,
    /// An obstacle is in the corridor ahead, or a person constrains the planned motion:
    /// driving slowly or braking, ready to stop before them.
    Slowing,
    /// Stopped in front of an obstacle or for a person (or without fresh LIDAR data, or
    /// for a track that cannot be used), waiting for the way to clear.
    Blocked,
    /// Stopped at the following distance behind the leader, waiting for the leader to walk on.
    Holding,
    /// Stopped at the end of a stored path (teach and repeat).
    Arrived,
    /// Stopped because the estimator reported a fault; waits for its re-initialisation.
    Fault,
    /// Turning on the spot: to face where a lost leader was last seen (the camera, which
    /// re-acquisition needs, sees a cone ahead only), or back onto the path's heading
    /// before driving on.
    Turning,
}

impl MotionState {
    /// The state's name in reports and logs (snake case, e.g. `holding`).
    pub fn name(&self) -> &'static str {
        match self {
            MotionState::Idle => "idle",
            MotionState::Following => "following",
            MotionState::Slowing => "slowing",
            MotionState::Blocked => "blocked",
            MotionState::Holding => "holding",
            MotionState::Arrived => "arrived",
            MotionState::Fault => "fault",
            MotionState::Turning => "turning",
        }
    }
}

/// Why something happened.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Reason {
    /// A usable path is available and the robot is on it.
    PathAvailable,
    /// No path was given, or it is empty.
    NoPath,
    /// The path could not project the robot's pose (non-finite values).
    PathUnusable,
    /// The robot's pose is not finite.
    InvalidPose,
    /// The robot is too far from the path to follow it safely.
    OffPath {
        /// Lateral error (m).
        lateral_m: f64,
        /// Heading error (rad).
        heading_error_rad: f64,
    },
    /// LIDAR points are inside the corridor ahead.
    ObstacleAhead {
        /// Arc-length distance from the robot to the obstacle (m).
        distance_m: f64,
        /// Time to collision (s) along the planned motion were the robot not to stop
        /// for it, `None` beyond the prediction horizon.
        ttc_s: Option<f64>,
    },
    /// The robot has stopped in front of an obstacle.
    StoppedForObstacle {
        /// Arc-length distance from the robot to the obstacle (m).
        distance_m: f64,
    },
    /// The corridor has been clear long enough.
    ObstacleCleared,
    /// No LIDAR scan for longer than the timeout: the way ahead is unknown.
    NoScan {
        /// Seconds since the last scan (since the first step if none ever came).
        age_s: f64,
    },
    /// LIDAR scans arrive again.
    ScanResumed,
    /// The robot reached the following distance behind the leader.
    ReachedFollowDistance,
    /// The leader walked on: the path grew beyond the following distance again.
    LeaderMovedOn,
    /// The end of the stored path was reached.
    EndOfPath,
    /// The stored path grew beyond the robot again.
    PathExtended,
    /// The estimator reported a fault.
    EstimatorFault,
    /// The estimator is healthy again after a fault.
    EstimatorRecovered,
    /// The leader is farther along the path than the alarm distance.
    LeaderTooFar {
        /// Arc-length distance from the robot to the path's end (m).
        distance_m: f64,
    },
    /// The estimator has lost the leader.
    LeaderLost,
    /// The robot turns to face where the lost leader was last seen.
    LookingForLeader,
    /// The robot turns back onto the path's heading before driving on.
    AligningWithPath,
    /// The leader has been out of sight for a while (the estimator still coasts).
    LeaderHidden {
        /// How long the leader has been out of sight (s).
        hidden_s: f64,
    },
    /// The leader is tracked and near enough again.
    LeaderBack {
        /// Arc-length distance from the robot to the path's end (m).
        distance_m: f64,
    },
    /// A person constrains the robot's planned motion: it slows (or brakes toward a stop
    /// point before them) to keep the protective separation and the time to collision.
    SlowForPerson(PersonConflict),
    /// The robot brakes now or stands for a person: the separation cannot be kept by a
    /// later stop, or a collision is within `ttc_stop_s`, or they stand in its way.
    StopForPerson(PersonConflict),
    /// Nobody has constrained the planned motion for `person_clear_s`: the robot drives on.
    PersonCleared,
    /// The robot has stood for a person in its way for `person_alarm_after_s` or longer.
    PersonInTheWay {
        /// The person's track id.
        id: u64,
        /// How long the robot has stood for them (s).
        waited_s: f64,
    },
    /// A track could not be used (the worst case: the robot stops).
    InvalidPersonTrack {
        /// The track's id.
        id: u64,
        /// What is wrong with it.
        problem: TrackProblem,
    },
    /// A step's timestamp was not after the previous one; the step was skipped.
    TimeNotIncreasing {
        /// Previous step's time (ns).
        previous_nanos: i64,
        /// This step's time (ns).
        now_nanos: i64,
    },
}

impl Reason {
    /// The reason's name in reports and logs (snake case, e.g. `slow_for_person`).
    pub fn name(&self) -> &'static str {
        match self {
            Reason::PathAvailable => "path_available",
            Reason::NoPath => "no_path",
            Reason::PathUnusable => "path_unusable",
            Reason::InvalidPose => "invalid_pose",
            Reason::OffPath { .. } => "off_path",
            Reason::ObstacleAhead { .. } => "obstacle_ahead",
            Reason::StoppedForObstacle { .. } => "stopped_for_obstacle",
            Reason::ObstacleCleared => "obstacle_cleared",
            Reason::NoScan { .. } => "no_scan",
            Reason::ScanResumed => "scan_resumed",
            Reason::ReachedFollowDistance => "reached_follow_distance",
            Reason::LeaderMovedOn => "leader_moved_on",
            Reason::EndOfPath => "end_of_path",
            Reason::PathExtended => "path_extended",
            Reason::EstimatorFault => "estimator_fault",
            Reason::EstimatorRecovered => "estimator_recovered",
            Reason::LeaderTooFar { .. } => "leader_too_far",
            Reason::LeaderLost => "leader_lost",
            Reason::LookingForLeader => "looking_for_leader",
            Reason::AligningWithPath => "aligning_with_path",
            Reason::LeaderHidden { .. } => "leader_hidden",
            Reason::LeaderBack { .. } => "leader_back",
            Reason::SlowForPerson(_) => "slow_for_person",
            Reason::StopForPerson(_) => "stop_for_person",
            Reason::PersonCleared => "person_cleared",
            Reason::PersonInTheWay { .. } => "person_in_the_way",
            Reason::InvalidPersonTrack { .. } => "invalid_person_track",
            Reason::TimeNotIncreasing { .. } => "time_not_increasing",
        }
    }

    /// The person a reason is about, if any.
    pub fn person(&self) -> Option<u64> {
        match self {
            Reason::SlowForPerson(c) | Reason::StopForPerson(c) => Some(c.id),
            Reason::PersonInTheWay { id, .. } | Reason::InvalidPersonTrack { id, .. } => Some(*id),
            _ => None,
        }
    }
}

impl std::fmt::Display for Reason {
    /// The name, then the numbers behind it with their units (`obstacle_ahead: 1.20 m
    /// ahead, collision in 2.4 s`): what a person reading an event log needs.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = self.name();
        let ttc = |ttc_s: &Option<f64>| {
            ttc_s.map_or_else(
                || "no collision within the horizon".to_string(),
                |t| format!("collision in {t:.1} s"),
            )
        };
        match self {
            Reason::OffPath {
                lateral_m,
                heading_error_rad,
            } => write!(
                f,
                "{name}: {lateral_m:.2} m to the side, heading off by {:.0}°",
                heading_error_rad.to_degrees()
            ),
            Reason::ObstacleAhead { distance_m, ttc_s } => {
                write!(f, "{name}: {distance_m:.2} m ahead, {}", ttc(ttc_s))
            }
            Reason::StoppedForObstacle { distance_m } => {
                write!(f, "{name}: {distance_m:.2} m ahead")
            }
            Reason::NoScan { age_s } => write!(f, "{name}: none for {age_s:.2} s"),
            Reason::LeaderTooFar { distance_m } | Reason::LeaderBack { distance_m } => {
                write!(f, "{name}: {distance_m:.2} m along the path")
            }
            Reason::LeaderHidden { hidden_s } => {
                write!(f, "{name}: out of sight for {hidden_s:.1} s")
            }
            Reason::SlowForPerson(c) | Reason::StopForPerson(c) => write!(
                f,
                "{name}: person {}{} at {:.2} m (protective separation {:.2} m), {}",
                c.id,
                if c.is_leader { " (the leader)" } else { "" },
                c.separation_m,
                c.protective_m,
                ttc(&c.ttc_s)
            ),
            Reason::PersonInTheWay { id, waited_s } => {
                write!(f, "{name}: person {id}, waited {waited_s:.1} s")
            }
            Reason::InvalidPersonTrack { id, problem } => {
                write!(f, "{name}: person {id}, {problem}")
            }
            Reason::TimeNotIncreasing {
                previous_nanos,
                now_nanos,
            } => write!(
                f,
                "{name}: {:.3} s after {:.3} s",
                *now_nanos as f64 * 1e-9,
                *previous_nanos as f64 * 1e-9
            ),
            _ => f.write_str(name),
        }
    }
}

/// What changed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum EventKind {
    /// The motion state changed, or the decision behind it did (a different reason about
    /// people, or a different person: then `from == to`).
    State {
        /// The state before.
        from: MotionState,
        /// The state after.
        to: MotionState,
    },
    /// The alarm (call the leader back) was switched on.
    AlarmOn,
    /// The alarm was switched off.
    AlarmOff,
    /// An input was rejected; the previous command was repeated.
    InputRejected,
}

/// One thing that happened in a step, with its time and reason.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Time of the step that produced it.
    pub stamp: Timestamp,
    /// What changed.
    pub kind: EventKind,
    /// Why.
    pub reason: Reason,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reasons_read_as_people_write_them_not_as_rust_debug_text() {
        let cases = [
            (
                Reason::ObstacleAhead {
                    distance_m: 1.2,
                    ttc_s: Some(2.44),
                },
                "obstacle_ahead: 1.20 m ahead, collision in 2.4 s",
            ),
            (
                Reason::ObstacleAhead {
                    distance_m: 3.0,
                    ttc_s: None,
                },
                "obstacle_ahead: 3.00 m ahead, no collision within the horizon",
            ),
            (
                Reason::StopForPerson(PersonConflict {
                    id: 7,
                    is_leader: false,
                    ttc_s: Some(0.8),
                    separation_m: 0.45,
                    protective_m: 0.6,
                }),
                "stop_for_person: person 7 at 0.45 m (protective separation 0.60 m), collision in 0.8 s",
            ),
            (
                Reason::InvalidPersonTrack {
                    id: 3,
                    problem: TrackProblem::Stale { age_s: 0.75 },
                },
                "invalid_person_track: person 3, stale (0.75 s old)",
            ),
            (Reason::LeaderLost, "leader_lost"),
        ];
        for (reason, text) in cases {
            assert_eq!(reason.to_string(), text);
        }
    }

    #[test]
    fn motion_states_have_snake_case_names() {
        assert_eq!(MotionState::Holding.name(), "holding");
        assert_eq!(MotionState::Turning.name(), "turning");
    }
}
