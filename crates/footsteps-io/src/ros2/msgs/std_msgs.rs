//! `std_msgs`: header, strings, booleans, colours.

use super::builtin_interfaces::Time;
use super::ros_message;
use footsteps_core::Timestamp;
use serde::{Deserialize, Serialize};

/// `std_msgs/Header`: when and in which frame the data holds (ROS 2 has no `seq`).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Header {
    /// Time stamp.
    pub stamp: Time,
    /// Frame name.
    pub frame_id: String,
}
ros_message!(Header, "std_msgs/msg/Header");

impl Header {
    /// A header from a footsteps time stamp and a frame name.
    pub fn new(stamp: Timestamp, frame_id: &str) -> Self {
        Self {
            stamp: stamp.into(),
            frame_id: frame_id.to_owned(),
        }
    }

    /// The stamp as a footsteps time stamp.
    pub fn timestamp(&self) -> Timestamp {
        self.stamp.into()
    }
}

/// `std_msgs/String`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}
ros_message!(StringMsg, "std_msgs/msg/String");

/// `std_msgs/Bool`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct BoolMsg {
    /// The value.
    pub data: bool,
}
ros_message!(BoolMsg, "std_msgs/msg/Bool");

/// `std_msgs/ColorRGBA`, components in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ColorRGBA {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Opacity.
    pub a: f32,
}
ros_message!(ColorRGBA, "std_msgs/msg/ColorRGBA");

impl ColorRGBA {
    /// A colour from its components.
    pub const fn new(r: f32, g: f32, b: f32, a: f32) -> Self {
        Self { r, g, b, a }
    }
}
