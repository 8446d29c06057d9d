//! Sensor models: where they are mounted, what they see and how they err.
//!
//! Every model is a plain struct with its own seeded RNG stream, sampled by the simulator
//! at the physics tick at or after each due time (so rates are exact on average and every
//! message is consistent with the ground truth at its stamp).

pub mod camera;
pub mod lidar;
mod noise;
pub mod odometry;
pub mod render;

pub use camera::{CameraParams, CameraTruth, ObservationLabel, ObservationSource};
pub use lidar::LidarParams;
pub use odometry::OdometryParams;
pub use render::{CameraOutput, RenderParams};

use footsteps_core::{Isometry3, Point2, Point3, Pose2};
use serde::{Deserialize, Serialize};

/// Where the sensors sit on the robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensorMounts {
    /// The LIDAR's pose in ⟨R⟩ (its scan plane is horizontal).
    pub robot_from_lidar: Pose2,
    /// Height of the LIDAR's scan plane above the floor (m): legs are cut at this height.
    pub lidar_height_m: f64,
    /// The calibrated camera extrinsic ^L T_C: the camera's optical frame in ⟨L⟩
    /// (built with [`Isometry3::forward_camera`]).
    pub lidar_from_camera: Isometry3,
}

impl Default for SensorMounts {
    fn default() -> Self {
        Self {
            robot_from_lidar: Pose2::new(0.15, 0.0, 0.0),
            lidar_height_m: 0.3,
            lidar_from_camera: Isometry3::forward_camera([0.05, 0.0, 0.7], 0.0),
        }
    }
}

impl SensorMounts {
    /// The camera's optical centre in ⟨L⟩.
    pub fn camera_in_lidar(&self) -> Point3 {
        let t = self.lidar_from_camera.translation;
        Point3::new(t[0], t[1], t[2])
    }

    /// The camera's optical centre projected onto the floor, in ⟨W⟩.
    pub(crate) fn camera_in_world(&self, world_from_robot: Pose2) -> Point2 {
        let c = self.camera_in_lidar();
        world_from_robot * self.robot_from_lidar * Point2::new(c.x, c.y)
    }
}

/// Parameters of all the sensors of a scenario.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SensorParams {
    /// Mount poses.
    pub mounts: SensorMounts,
    /// The 2D LIDAR.
    pub lidar: LidarParams,
    /// The RGB-D camera with its person detector.
    pub camera: CameraParams,
    /// Wheel odometry.
    pub odometry: OdometryParams,
}

/// A normal sample with standard deviation `sigma` (0 when `sigma` is 0).
#[inline]
pub(crate) fn gaussian(rng: &mut impl rand::Rng, sigma: f64) -> f64 {
    use rand_distr::Distribution;
    if sigma <= 0.0 {
        return 0.0;
    }
    let z: f64 = rand_distr::StandardNormal.sample(rng);
    z * sigma
}
