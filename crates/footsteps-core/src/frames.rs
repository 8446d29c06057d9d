use serde::{Deserialize, Serialize};

/// The coordinate frames of the paper (§II). A name tells in which frame a point lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Frame {
    /// ⟨W⟩: the fixed world (map) frame, x/y on the floor.
    World,
    /// The odometry frame: fixed, but drifts against ⟨W⟩ with wheel slip.
    Odom,
    /// ⟨R⟩: the robot base, x forward, y left, origin between the wheels.
    Robot,
    /// ⟨L⟩: the 2D LIDAR, x forward, y left, in the scan plane.
    Lidar,
    /// ⟨C⟩: the camera's optical frame, x right, y down, z along the optical axis.
    Camera,
}
