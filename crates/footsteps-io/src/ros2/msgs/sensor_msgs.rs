//! `sensor_msgs`: laser scans, images and camera calibration.

use super::ros_message;
use super::std_msgs::Header;
use serde::{Deserialize, Serialize};

/// `sensor_msgs/LaserScan`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LaserScan {
    /// Stamp (first beam) and LIDAR frame.
    pub header: Header,
    /// Angle of the first beam (rad).
    pub angle_min: f32,
    /// Angle of the last beam (rad).
    pub angle_max: f32,
    /// Angle between beams (rad).
    pub angle_increment: f32,
    /// Time between beams (s).
    pub time_increment: f32,
    /// Time between scans (s).
    pub scan_time: f32,
    /// Minimum valid range (m).
    pub range_min: f32,
    /// Maximum valid range (m).
    pub range_max: f32,
    /// Ranges (m).
    pub ranges: Vec<f32>,
    /// Intensities (device units), empty if none.
    pub intensities: Vec<f32>,
}
ros_message!(LaserScan, "sensor_msgs/msg/LaserScan");

/// `sensor_msgs/Image`: raw pixels, `step` bytes per row.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Image {
    /// Stamp and camera frame.
    pub header: Header,
    /// Rows.
    pub height: u32,
    /// Columns.
    pub width: u32,
    /// Pixel encoding, e.g. `rgb8`, `bgr8`, `mono8`, `16UC1` (depth in mm), `32FC1` (depth in m).
    pub encoding: String,
    /// 1 if multi-byte pixels are big-endian.
    pub is_bigendian: u8,
    /// Row length in bytes.
    pub step: u32,
    /// `step × height` bytes.
    pub data: Vec<u8>,
}
ros_message!(Image, "sensor_msgs/msg/Image");

/// `sensor_msgs/CompressedImage`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Stamp and camera frame.
    pub header: Header,
    /// `jpeg` or `png`.
    pub format: String,
    /// The compressed bytes.
    pub data: Vec<u8>,
}
ros_message!(CompressedImage, "sensor_msgs/msg/CompressedImage");

/// `sensor_msgs/RegionOfInterest`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct RegionOfInterest {
    /// Left edge (px).
    pub x_offset: u32,
    /// Top edge (px).
    pub y_offset: u32,
    /// Height (px).
    pub height: u32,
    /// Width (px).
    pub width: u32,
    /// Whether the ROI is to be rectified.
    pub do_rectify: bool,
}
ros_message!(RegionOfInterest, "sensor_msgs/msg/RegionOfInterest");

/// `sensor_msgs/CameraInfo`: calibration of one camera.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CameraInfo {
    /// Stamp and camera frame.
    pub header: Header,
    /// Image rows.
    pub height: u32,
    /// Image columns.
    pub width: u32,
    /// `plumb_bob`, `rational_polynomial`, ... (empty when uncalibrated).
    pub distortion_model: String,
    /// Distortion coefficients.
    pub d: Vec<f64>,
    /// Row-major 3×3 intrinsic matrix [fx 0 cx; 0 fy cy; 0 0 1].
    pub k: [f64; 9],
    /// Row-major 3×3 rectification rotation.
    pub r: [f64; 9],
    /// Row-major 3×4 projection matrix.
    pub p: [f64; 12],
    /// Horizontal binning.
    pub binning_x: u32,
    /// Vertical binning.
    pub binning_y: u32,
    /// Region of interest.
    pub roi: RegionOfInterest,
}
ros_message!(CameraInfo, "sensor_msgs/msg/CameraInfo");
