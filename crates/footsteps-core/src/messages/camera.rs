use crate::{MessageError, Point3, RgbImage, Timestamp};
use serde::{Deserialize, Serialize};

/// Pinhole intrinsics of a camera (no distortion: the D435 streams are rectified).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraIntrinsics {
    /// Image width (px).
    pub width_px: u32,
    /// Image height (px).
    pub height_px: u32,
    /// Focal length along u (px).
    pub fx: f64,
    /// Focal length along v (px).
    pub fy: f64,
    /// Principal point u (px).
    pub cx: f64,
    /// Principal point v (px).
    pub cy: f64,
}

impl CameraIntrinsics {
    /// Intrinsics of a centred camera with the given horizontal field of view (rad) and
    /// square pixels.
    pub fn from_hfov(width_px: u32, height_px: u32, hfov: f64) -> Self {
        let fx = 0.5 * width_px as f64 / (0.5 * hfov).tan();
        Self {
            width_px,
            height_px,
            fx,
            fy: fx,
            cx: 0.5 * width_px as f64,
            cy: 0.5 * height_px as f64,
        }
    }

    /// Projects a point in the optical frame to pixel coordinates (u, v); `None` behind
    /// the camera.
    pub fn project(&self, p: Point3) -> Option<(f64, f64)> {
        if p.z <= 0.0 {
            return None;
        }
        Some((self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy))
    }

    /// The optical-frame point at pixel (u, v) and depth `z` (m, along the optical axis).
    pub fn unproject(&self, u: f64, v: f64, z: f64) -> Point3 {
        Point3::new((u - self.cx) * z / self.fx, (v - self.cy) * z / self.fy, z)
    }

    /// Horizontal field of view (rad).
    pub fn hfov(&self) -> f64 {
        2.0 * (0.5 * self.width_px as f64 / self.fx).atan()
    }

    /// Checks that the focal lengths are positive and everything is finite.
    pub fn validate(&self) -> Result<(), MessageError> {
        let m = "CameraIntrinsics";
        for (field, value) in [("fx", self.fx), ("fy", self.fy)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(MessageError::invalid(
                    m,
                    field,
                    value,
                    "must be finite and positive",
                ));
            }
        }
        for (field, value) in [("cx", self.cx), ("cy", self.cy)] {
            if !value.is_finite() {
                return Err(MessageError::invalid(m, field, value, "must be finite"));
            }
        }
        if self.width_px == 0 || self.height_px == 0 {
            return Err(MessageError::invalid(
                m,
                "width_px/height_px",
                format!("{}x{}", self.width_px, self.height_px),
                "must be non-zero",
            ));
        }
        Ok(())
    }
}

/// A depth image aligned to the colour image, in metres; 0 or NaN marks no data.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthImage {
    /// Width (px).
    pub width_px: u32,
    /// Height (px).
    pub height_px: u32,
    /// Row-major depths along the optical axis (m).
    pub depth_m: Vec<f32>,
}

impl DepthImage {
    /// The depth at pixel (u, v), if the pixel exists and holds valid data.
    pub fn get(&self, u: u32, v: u32) -> Option<f32> {
        if u >= self.width_px || v >= self.height_px {
            return None;
        }
        let d = *self
            .depth_m
            .get((v as usize) * self.width_px as usize + u as usize)?;
        (d.is_finite() && d > 0.0).then_some(d)
    }
}

/// A raw RGB-D frame: colour, aligned depth and the intrinsics both share.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraFrame {
    /// Capture time.
    pub stamp: Timestamp,
    /// The colour image.
    pub rgb: RgbImage,
    /// The depth image, aligned pixel for pixel to `rgb`.
    pub depth: DepthImage,
    /// The colour camera's intrinsics.
    pub intrinsics: CameraIntrinsics,
}

impl CameraFrame {
    /// Checks that the images agree with each other and with the intrinsics.
    pub fn validate(&self) -> Result<(), MessageError> {
        self.intrinsics.validate()?;
        let expected = format!("{}x{}", self.intrinsics.width_px, self.intrinsics.height_px);
        let rgb = format!("{}x{}", self.rgb.width(), self.rgb.height());
        if rgb != expected {
            return Err(MessageError::SizeMismatch {
                message: "CameraFrame",
                field: "rgb",
                expected,
                actual: rgb,
            });
        }
        let depth = format!("{}x{}", self.depth.width_px, self.depth.height_px);
        if depth != expected {
            return Err(MessageError::SizeMismatch {
                message: "CameraFrame",
                field: "depth",
                expected,
                actual: depth,
            });
        }
        let n = self.depth.width_px as usize * self.depth.height_px as usize;
        if self.depth.depth_m.len() != n {
            return Err(MessageError::SizeMismatch {
                message: "CameraFrame",
                field: "depth.depth_m",
                expected: n.to_string(),
                actual: self.depth.depth_m.len().to_string(),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_and_unproject_are_inverse() {
        let k = CameraIntrinsics::from_hfov(640, 480, 69f64.to_radians());
        assert!((k.hfov() - 69f64.to_radians()).abs() < 1e-12);
        let p = k.unproject(100.0, 400.0, 2.5);
        let (u, v) = k.project(p).unwrap();
        assert!((u - 100.0).abs() < 1e-9 && (v - 400.0).abs() < 1e-9);
        assert!(k.project(Point3::new(0.0, 0.0, -1.0)).is_none());
    }

    #[test]
    fn wrong_depth_size_is_reported() {
        let k = CameraIntrinsics::from_hfov(4, 3, 1.0);
        let frame = CameraFrame {
            stamp: Timestamp::ZERO,
            rgb: RgbImage::new(4, 3),
            depth: DepthImage {
                width_px: 4,
                height_px: 2,
                depth_m: vec![1.0; 8],
            },
            intrinsics: k,
        };
        let err = frame.validate().unwrap_err().to_string();
        assert!(
            err.contains("depth") && err.contains("4x3") && err.contains("4x2"),
            "{err}"
        );
    }
}
