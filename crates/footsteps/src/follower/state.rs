//! The pipeline's state and its events.

use footsteps_control::{Event as ControlEvent, MotionState};
use footsteps_core::Timestamp;
use footsteps_estimation::fusion::FusionState;
use serde::Serialize;

/// What the whole system is doing, for operators and reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FollowerState {
    /// The leader stands in front of the robot; the system learns who it is.
    Bootstrap,
    /// Following the leader's footsteps, camera and LIDAR agreeing (or camera only).
    Following,
    /// Following with the LIDAR alone (the leader is out of the camera cone).
    LidarOnly,
    /// The leader is lost; the robot holds.
    Lost,
    /// Something blocks the path: the robot slows or stops.
    ObstacleStop,
    /// The leader is too far along the path: the alarm calls them back.
    Alarm,
    /// The estimate is too uncertain: the robot stops and waits.
    Fault,
}

impl FollowerState {
    /// Every state, in the order above (reports list each, those never entered with 0 s).
    pub const ALL: [FollowerState; 7] = [
        Self::Bootstrap,
        Self::Following,
        Self::LidarOnly,
        Self::Lost,
        Self::ObstacleStop,
        Self::Alarm,
        Self::Fault,
    ];

    /// Combines the estimator's and the controller's states; the most safety-relevant wins.
    pub fn derive(fusion: FusionState, motion: MotionState, alarm: bool) -> Self {
        if motion == MotionState::Fault {
            return Self::Fault;
        }
        if fusion == FusionState::Confirming {
            return Self::Bootstrap;
        }
        if matches!(motion, MotionState::Blocked | MotionState::Slowing) {
            return Self::ObstacleStop;
        }
        if alarm {
            return Self::Alarm;
        }
        match fusion {
            FusionState::Lost => Self::Lost,
            FusionState::LidarOnly => Self::LidarOnly,
            _ => Self::Following,
        }
    }

    /// Snake-case name, as in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bootstrap => "bootstrap",
            Self::Following => "following",
            Self::LidarOnly => "lidar_only",
            Self::Lost => "lost",
            Self::ObstacleStop => "obstacle_stop",
            Self::Alarm => "alarm",
            Self::Fault => "fault",
        }
    }
}

/// Something that changed in the pipeline.
#[derive(Debug, Clone, PartialEq)]
pub enum FollowerEvent {
    /// The pipeline state changed.
    State {
        /// When.
        stamp: Timestamp,
        /// Before.
        from: FollowerState,
        /// After.
        to: FollowerState,
    },
    /// The paper's fusion state of the leader changed.
    Fusion {
        /// When.
        stamp: Timestamp,
        /// Before.
        from: FusionState,
        /// After.
        to: FusionState,
    },
    /// The safety supervisor reported a change (with its reason).
    Control(ControlEvent),
}
