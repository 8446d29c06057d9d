use serde::{Deserialize, Serialize};

/// A point in 3D (m), used only between the camera's optical frame and the LIDAR plane.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point3 {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// z (m).
    pub z: f64,
}

impl Point3 {
    /// A point from its coordinates.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self { x, y, z }
    }
}

/// A rigid transform in 3D: `p_a = rotation · p_b + translation` for `a_from_b`.
///
/// Used for the calibrated camera extrinsic ^L T_C (`lidar_from_camera`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Isometry3 {
    /// Row-major rotation matrix (orthonormal, det = +1).
    pub rotation: [[f64; 3]; 3],
    /// Translation (m).
    pub translation: [f64; 3],
}

impl Isometry3 {
    /// The identity.
    pub const IDENTITY: Self = Self {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    /// From a translation and roll/pitch/yaw (rad, applied as R = Rz(yaw)·Ry(pitch)·Rx(roll)).
    pub fn from_translation_rpy(translation: [f64; 3], roll: f64, pitch: f64, yaw: f64) -> Self {
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        let (sy, cy) = yaw.sin_cos();
        let rotation = [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ];
        Self {
            rotation,
            translation,
        }
    }

    /// `lidar_from_camera` for a forward-looking camera whose optical frame (x right,
    /// y down, z forward) sits at `translation` in a LIDAR frame (x forward, y left, z up),
    /// pitched down by `pitch_down` radians.
    pub fn forward_camera(translation: [f64; 3], pitch_down: f64) -> Self {
        // Columns are the optical axes expressed in the LIDAR frame.
        let optical = Self {
            rotation: [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]],
            translation: [0.0; 3],
        };
        let tilt = Self::from_translation_rpy(translation, 0.0, pitch_down, 0.0);
        tilt.compose(&optical)
    }

    /// Applies the transform to a point.
    pub fn transform_point(&self, p: Point3) -> Point3 {
        let r = &self.rotation;
        let t = &self.translation;
        Point3 {
            x: r[0][0] * p.x + r[0][1] * p.y + r[0][2] * p.z + t[0],
            y: r[1][0] * p.x + r[1][1] * p.y + r[1][2] * p.z + t[1],
            z: r[2][0] * p.x + r[2][1] * p.y + r[2][2] * p.z + t[2],
        }
    }

    /// Composition: `a_from_b.compose(b_from_c) == a_from_c`.
    pub fn compose(&self, other: &Self) -> Self {
        let mut rotation = [[0.0; 3]; 3];
        for (i, row) in rotation.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                *cell = (0..3)
                    .map(|k| self.rotation[i][k] * other.rotation[k][j])
                    .sum();
            }
        }
        let t = self.transform_point(Point3::new(
            other.translation[0],
            other.translation[1],
            other.translation[2],
        ));
        Self {
            rotation,
            translation: [t.x, t.y, t.z],
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Self {
        let mut rotation = [[0.0; 3]; 3];
        for (i, row) in rotation.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                *cell = self.rotation[j][i];
            }
        }
        let t = &self.translation;
        let translation = [
            -(rotation[0][0] * t[0] + rotation[0][1] * t[1] + rotation[0][2] * t[2]),
            -(rotation[1][0] * t[0] + rotation[1][1] * t[1] + rotation[1][2] * t[2]),
            -(rotation[2][0] * t[0] + rotation[2][1] * t[1] + rotation[2][2] * t[2]),
        ];
        Self {
            rotation,
            translation,
        }
    }
}
