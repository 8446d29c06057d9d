//! `nav_msgs`: odometry and paths.

use super::geometry_msgs::{PoseStamped, PoseWithCovariance, TwistWithCovariance};
use super::ros_message;
use super::std_msgs::Header;
use serde::{Deserialize, Serialize};

/// `nav_msgs/Odometry`: pose in `header.frame_id`, twist in `child_frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and the fixed (odometry) frame.
    pub header: Header,
    /// The moving (robot) frame.
    pub child_frame_id: String,
    /// Pose of the child frame in the header frame.
    pub pose: PoseWithCovariance,
    /// Velocity in the child frame.
    pub twist: TwistWithCovariance,
}
ros_message!(Odometry, "nav_msgs/msg/Odometry");

/// `nav_msgs/Path`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Path {
    /// Stamp and frame of the path.
    pub header: Header,
    /// The poses along the path, in order.
    pub poses: Vec<PoseStamped>,
}
ros_message!(Path, "nav_msgs/msg/Path");
