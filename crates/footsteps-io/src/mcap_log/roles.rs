//! Reading a ROS 2 bag (MCAP) for replay: the topic of each sensor role, type-checked,
//! and the pairing of colour, depth and CameraInfo messages into camera frames.

use super::error::McapLogError;
use super::reader::{McapMessages, McapReader, McapRecord, Ros2Message};
use crate::ros2::msgs::nav_msgs::Odometry;
use crate::ros2::msgs::sensor_msgs::{CameraInfo, CompressedImage, Image, LaserScan};
use crate::ros2::msgs::tf2_msgs::TFMessage;
use crate::ros2::{Ros2Error, RosMessage, convert};
use footsteps_core::{CameraFrame, Timestamp};

/// The topic of each sensor role in a ROS 2 recording; `None` skips a role. Defaults
/// are the names the node subscribes to (RealSense naming for the camera).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ros2Topics {
    /// `sensor_msgs/msg/LaserScan`. Default `/scan`.
    pub scan: Option<String>,
    /// `nav_msgs/msg/Odometry`. Default `/odom`.
    pub odom: Option<String>,
    /// `tf2_msgs/msg/TFMessage`. Default `None` (`Some("/tf")` when the bag has it).
    pub tf: Option<String>,
    /// Static transforms. Default `None`.
    pub tf_static: Option<String>,
    /// `sensor_msgs/msg/Image` or `CompressedImage` colour. Default `/camera/color/image_raw`.
    pub image: Option<String>,
    /// `sensor_msgs/msg/Image` aligned depth. Default `/camera/aligned_depth_to_color/image_raw`.
    pub depth: Option<String>,
    /// `sensor_msgs/msg/CameraInfo` of the colour camera. Default `/camera/color/camera_info`.
    pub camera_info: Option<String>,
}

impl Default for Ros2Topics {
    fn default() -> Self {
        Self {
            scan: Some("/scan".into()),
            odom: Some("/odom".into()),
            tf: None,
            tf_static: None,
            image: Some("/camera/color/image_raw".into()),
            depth: Some("/camera/aligned_depth_to_color/image_raw".into()),
            camera_info: Some("/camera/color/camera_info".into()),
        }
    }
}

impl Ros2Topics {
    /// A copy without the topics the file lacks (for optional roles).
    pub fn present_in(&self, reader: &McapReader) -> Self {
        let topics = reader.topics();
        let keep = |t: &Option<String>| t.clone().filter(|t| topics.contains(t));
        Self {
            scan: keep(&self.scan),
            odom: keep(&self.odom),
            tf: keep(&self.tf),
            tf_static: keep(&self.tf_static),
            image: keep(&self.image),
            depth: keep(&self.depth),
            camera_info: keep(&self.camera_info),
        }
    }

    fn roles(&self) -> [(&Option<String>, &'static [&'static str]); 7] {
        [
            (&self.scan, &[LaserScan::TYPE_NAME]),
            (&self.odom, &[Odometry::TYPE_NAME]),
            (&self.tf, &[TFMessage::TYPE_NAME]),
            (&self.tf_static, &[TFMessage::TYPE_NAME]),
            (&self.image, &[Image::TYPE_NAME, CompressedImage::TYPE_NAME]),
            (&self.depth, &[Image::TYPE_NAME]),
            (&self.camera_info, &[CameraInfo::TYPE_NAME]),
        ]
    }
}

impl McapReader {
    /// The messages of the configured roles in log-time order, after checking that each
    /// topic exists and carries a type its role accepts.
    pub fn sensor_messages(&self, topics: &Ros2Topics) -> Result<McapMessages<'_>, McapLogError> {
        let mut selected: Vec<&str> = Vec::new();
        for (topic, accepted) in topics.roles() {
            let Some(topic) = topic else { continue };
            for c in self.channels().iter().filter(|c| &c.topic == topic) {
                if !accepted.contains(&c.schema_name.as_str()) {
                    return Err(McapLogError::WrongType {
                        path: self.path().to_owned(),
                        topic: topic.clone(),
                        expected: accepted.join(" or "),
                        found: c.schema_name.clone(),
                    });
                }
            }
            selected.push(topic);
        }
        self.messages(&selected)
    }
}

/// Pairs colour and depth images with the latest CameraInfo into [`CameraFrame`]s.
///
/// Feed every record of the image, depth and info topics in time order; a frame comes
/// out when a colour and a depth image with stamps within `max_skew_s` of each other
/// have both arrived and a CameraInfo is known. Sizes are checked against the
/// CameraInfo (a mismatch is an error, not a crop).
#[derive(Debug, Clone)]
pub struct CameraSync {
    topics: Ros2Topics,
    /// Largest stamp difference (s) between colour and depth of one frame. Default use:
    /// 0.02 s, under one frame period at 30 Hz; aligned RealSense streams share stamps.
    pub max_skew_s: f64,
    info: Option<CameraInfo>,
    rgb: Option<(Timestamp, footsteps_core::RgbImage)>,
    depth: Option<(Timestamp, Image)>,
}

impl CameraSync {
    /// A synchroniser for the camera topics of `topics`.
    pub fn new(topics: &Ros2Topics, max_skew_s: f64) -> Self {
        Self {
            topics: topics.clone(),
            max_skew_s,
            info: None,
            rgb: None,
            depth: None,
        }
    }

    /// Takes one record; returns a frame when one is complete. Records of other topics
    /// are ignored.
    pub fn push(&mut self, record: &McapRecord) -> Result<Option<CameraFrame>, Ros2Error> {
        let is = |t: &Option<String>| t.as_deref() == Some(record.topic.as_str());
        match &record.message {
            Ros2Message::CameraInfo(info) if is(&self.topics.camera_info) => {
                self.info = Some(info.clone())
            }
            Ros2Message::Image(img) if is(&self.topics.image) => {
                self.rgb = Some((img.header.timestamp(), img.to_rgb()?));
            }
            Ros2Message::CompressedImage(img) if is(&self.topics.image) => {
                self.rgb = Some((img.header.timestamp(), img.to_rgb()?));
            }
            Ros2Message::Image(img) if is(&self.topics.depth) => {
                self.depth = Some((img.header.timestamp(), img.clone()))
            }
            _ => return Ok(None),
        }
        let (Some(info), Some((t_rgb, rgb)), Some((t_depth, depth))) =
            (&self.info, &self.rgb, &self.depth)
        else {
            return Ok(None);
        };
        if t_rgb.secs_since(*t_depth).abs() > self.max_skew_s {
            return Ok(None);
        }
        // The colour image is checked against the CameraInfo like the depth image.
        let mut rgb_msg = Image {
            width: rgb.width(),
            height: rgb.height(),
            ..Image::default()
        };
        rgb_msg.header.stamp = (*t_rgb).into();
        rgb_msg.encoding = "rgb8".into();
        rgb_msg.step = rgb.width() * 3;
        rgb_msg.data = rgb.as_raw().clone();
        let frame = convert::camera_frame(&rgb_msg, depth, info)?;
        self.rgb = None;
        self.depth = None;
        Ok(Some(frame))
    }
}
