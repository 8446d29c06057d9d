pub(crate) mod beams;
pub(crate) mod camera;
pub(crate) mod odometry;
pub(crate) mod person;
pub(crate) mod scan;
pub(crate) mod twist;

use crate::Timestamp;

/// Any sensor message a footsteps pipeline consumes, in one stream ordered by time.
#[derive(Debug, Clone)]
pub enum Message {
    /// A 2D LIDAR scan.
    Scan(scan::LaserScan),
    /// Wheel odometry.
    Odometry(odometry::Odometry),
    /// A raw RGB-D camera frame.
    Camera(camera::CameraFrame),
    /// People already detected in one camera frame (what a simulated camera emits).
    People(person::PersonObservations),
}

impl Message {
    /// The time the message's data is valid at.
    pub fn stamp(&self) -> Timestamp {
        match self {
            Message::Scan(m) => m.stamp,
            Message::Odometry(m) => m.stamp,
            Message::Camera(m) => m.stamp,
            Message::People(m) => m.stamp,
        }
    }
}
