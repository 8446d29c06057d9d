//! `tf2_msgs`: transform trees.

use super::geometry_msgs::TransformStamped;
use super::ros_message;
use serde::{Deserialize, Serialize};

/// `tf2_msgs/TFMessage`, the payload of `/tf` and `/tf_static`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TFMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}
ros_message!(TFMessage, "tf2_msgs/msg/TFMessage");
