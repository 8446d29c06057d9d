use crate::{MessageError, Pose2, Timestamp, Twist};
use serde::{Deserialize, Serialize};

/// Wheel odometry: the robot's pose in the drifting odometry frame and its velocity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// When the pose was measured.
    pub stamp: Timestamp,
    /// `odom_from_robot`.
    pub pose: Pose2,
    /// Body-frame velocity.
    pub twist: Twist,
    /// Covariance of (x, y, θ), row-major, m² / m·rad / rad².
    pub pose_covariance: [[f64; 3]; 3],
    /// Covariance of (v, ω), row-major.
    pub twist_covariance: [[f64; 2]; 2],
}

impl Odometry {
    /// An odometry message with zero covariances.
    pub fn new(stamp: Timestamp, pose: Pose2, twist: Twist) -> Self {
        Self {
            stamp,
            pose,
            twist,
            pose_covariance: [[0.0; 3]; 3],
            twist_covariance: [[0.0; 2]; 2],
        }
    }

    /// Checks that the pose and twist are finite.
    pub fn validate(&self) -> Result<(), MessageError> {
        if !self.pose.is_finite() {
            return Err(MessageError::invalid(
                "Odometry",
                "pose",
                format!("{:?}", self.pose),
                "must be finite",
            ));
        }
        if !self.twist.is_finite() {
            return Err(MessageError::invalid(
                "Odometry",
                "twist",
                format!("{:?}", self.twist),
                "must be finite",
            ));
        }
        Ok(())
    }
}
