//! Camera 3D position (§III-B): a person's image box and the aligned depth image give
//! the person's centre in the camera's optical frame ⟨C⟩ and, through the calibrated
//! extrinsic ^L T_C (`lidar_from_camera`), in the LIDAR frame ⟨L⟩.
//!
//! ```text
//!   box [x, y, w, h] ──▶ centre region (the middle `centre_fraction` of the box)
//!        │                    │ median of the valid depth pixels (robust to the
//!        │                    ▼ background seen around the body and to holes)
//!        └── centre (u, v) ── z ──▶ pinhole: ((u − cx) z / fx, (v − cy) z / fy, z) in ⟨C⟩
//!                                    ──▶ lidar_from_camera ──▶ point in ⟨L⟩
//! ```
//!
//! The box centre is projected even when part of the box lies outside the image (a
//! person at the border): the depth is then taken from the visible part. A box entirely
//! outside the image, an empty or non-finite box, a depth image whose size disagrees
//! with the intrinsics, or a centre region without valid depth are typed errors.
//!
//! ```
//! use footsteps_core::{BoxPx, CameraIntrinsics, DepthImage, Isometry3};
//! use footsteps_estimation::camera::{CameraParams, CameraProjector};
//!
//! let k = CameraIntrinsics::from_hfov(64, 48, 1.2);
//! // The camera 0.3 m above the LIDAR, looking forward; everything 2 m away.
//! let extrinsic = Isometry3::forward_camera([0.0, 0.0, 0.3], 0.0);
//! let projector = CameraProjector::new(k, extrinsic, CameraParams::default())?;
//! let depth = DepthImage { width_px: 64, height_px: 48, depth_m: vec![2.0; 64 * 48] };
//! let p = projector.project_box(&BoxPx::new(22.0, 14.0, 20.0, 20.0), &depth)?;
//! assert!((p.point_in_lidar.x - 2.0).abs() < 1e-9); // forward
//! assert!((p.point_in_lidar.z - 0.3).abs() < 1e-9); // the box is centred on the axis
//! # Ok::<(), footsteps_estimation::camera::CameraError>(())
//! ```

mod depth;
#[cfg(test)]
mod tests;

pub use depth::{BoxDepth, box_depth};

use footsteps_core::{
    BoxPx, CameraIntrinsics, DepthImage, Isometry3, MessageError, PersonObservation, Point2, Point3,
};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a box could not be placed in 3D.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CameraError {
    /// The camera intrinsics are unusable.
    #[error("invalid camera intrinsics: {0}")]
    InvalidIntrinsics(MessageError),
    /// The depth image's size disagrees with the intrinsics or with its own data.
    #[error(
        "depth image is {actual_width_px}x{actual_height_px} with {actual_pixels} values, expected {expected_width_px}x{expected_height_px}"
    )]
    DepthSizeMismatch {
        /// Width the intrinsics require (px).
        expected_width_px: u32,
        /// Height the intrinsics require (px).
        expected_height_px: u32,
        /// The image's declared width (px).
        actual_width_px: u32,
        /// The image's declared height (px).
        actual_height_px: u32,
        /// Number of depth values actually present.
        actual_pixels: usize,
    },
    /// The box is empty or has non-finite fields.
    #[error("invalid box {bbox:?}: needs finite fields and positive size")]
    InvalidBox {
        /// The box.
        bbox: BoxPx,
    },
    /// The box does not overlap the image.
    #[error("box {bbox:?} lies outside the {width_px}x{height_px} image")]
    BoxOutsideImage {
        /// The box.
        bbox: BoxPx,
        /// Image width (px).
        width_px: u32,
        /// Image height (px).
        height_px: u32,
    },
    /// Too few valid depth pixels in the box's centre region.
    #[error(
        "box {bbox:?}: only {valid_pixels} of {region_pixels} centre pixels hold valid depth (need {required})"
    )]
    NoValidDepth {
        /// The box.
        bbox: BoxPx,
        /// Valid pixels found.
        valid_pixels: usize,
        /// Pixels examined.
        region_pixels: usize,
        /// Pixels required.
        required: usize,
    },
    /// An observation without depth.
    #[error("the observation carries no depth")]
    MissingDepth,
    /// A depth value that is non-finite, non-positive or outside the accepted range.
    #[error("depth {depth_m} m outside the accepted range [{min_m}, {max_m}] m")]
    InvalidDepth {
        /// The depth (m).
        depth_m: f64,
        /// Smallest accepted (m).
        min_m: f64,
        /// Largest accepted (m).
        max_m: f64,
    },
    /// A projection parameter is outside its domain.
    #[error("invalid camera parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// The field of [`CameraParams`].
        field: &'static str,
        /// Its value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
}

/// Tuning of the box-to-3D projection.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CameraParams {
    /// Fraction of the box width and height, centred, whose depth pixels are used.
    /// Default 0.5: a person's box holds background at the sides (between arms and legs,
    /// beside the head); its middle half is mostly torso. Lower it for loose boxes.
    pub centre_fraction: f64,
    /// Fewest valid depth pixels required in the centre region. Default 5.
    pub min_valid_pixels: usize,
    /// Nearest accepted depth (m). Default 0.2 m (a RealSense D435 sees from ~0.2 m).
    pub min_depth_m: f64,
    /// Farthest accepted depth (m). Default 10 m (beyond, stereo depth is too noisy).
    pub max_depth_m: f64,
}

impl Default for CameraParams {
    fn default() -> Self {
        Self {
            centre_fraction: 0.5,
            min_valid_pixels: 5,
            min_depth_m: 0.2,
            max_depth_m: 10.0,
        }
    }
}

impl CameraParams {
    /// Checks every field's domain, naming the first offending field.
    pub fn validate(&self) -> Result<(), CameraError> {
        if !(self.centre_fraction > 0.0 && self.centre_fraction <= 1.0) {
            return Err(CameraError::InvalidParameter {
                field: "centre_fraction",
                value: self.centre_fraction,
                reason: "must lie in (0, 1]",
            });
        }
        if self.min_valid_pixels == 0 {
            return Err(CameraError::InvalidParameter {
                field: "min_valid_pixels",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if !(self.min_depth_m.is_finite() && self.min_depth_m >= 0.0) {
            return Err(CameraError::InvalidParameter {
                field: "min_depth_m",
                value: self.min_depth_m,
                reason: "must be finite and non-negative",
            });
        }
        if !(self.max_depth_m.is_finite() && self.max_depth_m > self.min_depth_m) {
            return Err(CameraError::InvalidParameter {
                field: "max_depth_m",
                value: self.max_depth_m,
                reason: "must be finite and exceed min_depth_m",
            });
        }
        Ok(())
    }
}

/// A person's centre from the camera.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraPoint {
    /// The centre in the optical frame ⟨C⟩ (m).
    pub point_in_camera: Point3,
    /// The centre in the LIDAR frame ⟨L⟩ (m); z is its height over the scan plane.
    pub point_in_lidar: Point3,
    /// The depth used (m, along the optical axis).
    pub depth_m: f64,
    /// Valid depth pixels behind the estimate (0 when the depth came with the observation).
    pub valid_pixels: usize,
}

impl CameraPoint {
    /// The centre projected onto the scan plane of ⟨L⟩ (m), to compare with clusters.
    pub fn position_in_lidar(&self) -> Point2 {
        Point2::new(self.point_in_lidar.x, self.point_in_lidar.y)
    }
}

/// Places image boxes in 3D with fixed intrinsics and extrinsic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraProjector {
    intrinsics: CameraIntrinsics,
    lidar_from_camera: Isometry3,
    params: CameraParams,
}

impl CameraProjector {
    /// A projector with checked intrinsics and parameters.
    pub fn new(
        intrinsics: CameraIntrinsics,
        lidar_from_camera: Isometry3,
        params: CameraParams,
    ) -> Result<Self, CameraError> {
        intrinsics
            .validate()
            .map_err(CameraError::InvalidIntrinsics)?;
        params.validate()?;
        Ok(Self {
            intrinsics,
            lidar_from_camera,
            params,
        })
    }

    /// The intrinsics in use.
    pub fn intrinsics(&self) -> &CameraIntrinsics {
        &self.intrinsics
    }

    /// The extrinsic ^L T_C in use.
    pub fn lidar_from_camera(&self) -> &Isometry3 {
        &self.lidar_from_camera
    }

    /// The parameters in use.
    pub fn params(&self) -> &CameraParams {
        &self.params
    }

    /// The box's centre in ⟨C⟩ and ⟨L⟩, with the robust depth from `depth`.
    pub fn project_box(
        &self,
        bbox: &BoxPx,
        depth: &DepthImage,
    ) -> Result<CameraPoint, CameraError> {
        self.check_depth_size(depth)?;
        let d = box_depth(depth, bbox, &self.params)?;
        let mut p = self.box_at_depth(bbox, d.depth_m)?;
        p.valid_pixels = d.valid_pixels;
        Ok(p)
    }

    /// The observation's centre, from the depth it already carries.
    pub fn project_observation(
        &self,
        observation: &PersonObservation,
    ) -> Result<CameraPoint, CameraError> {
        let depth_m = observation.depth_m.ok_or(CameraError::MissingDepth)?;
        self.box_at_depth(&observation.bbox, depth_m)
    }

    /// The box's centre placed at a given depth (m, along the optical axis).
    pub fn box_at_depth(&self, bbox: &BoxPx, depth_m: f64) -> Result<CameraPoint, CameraError> {
        if !bbox.is_valid() {
            return Err(CameraError::InvalidBox { bbox: *bbox });
        }
        let (w, h) = (self.intrinsics.width_px, self.intrinsics.height_px);
        if bbox.clipped(f64::from(w), f64::from(h)).area() <= 0.0 {
            return Err(CameraError::BoxOutsideImage {
                bbox: *bbox,
                width_px: w,
                height_px: h,
            });
        }
        let (min_m, max_m) = (self.params.min_depth_m, self.params.max_depth_m);
        if !(depth_m >= min_m && depth_m <= max_m) {
            return Err(CameraError::InvalidDepth {
                depth_m,
                min_m,
                max_m,
            });
        }
        let (u, v) = bbox.centre();
        let point_in_camera = self.intrinsics.unproject(u, v, depth_m);
        let point_in_lidar = self.lidar_from_camera.transform_point(point_in_camera);
        Ok(CameraPoint {
            point_in_camera,
            point_in_lidar,
            depth_m,
            valid_pixels: 0,
        })
    }

    fn check_depth_size(&self, depth: &DepthImage) -> Result<(), CameraError> {
        let (w, h) = (self.intrinsics.width_px, self.intrinsics.height_px);
        let n = depth.width_px as usize * depth.height_px as usize;
        if depth.width_px != w || depth.height_px != h || depth.depth_m.len() != n {
            return Err(CameraError::DepthSizeMismatch {
                expected_width_px: w,
                expected_height_px: h,
                actual_width_px: depth.width_px,
                actual_height_px: depth.height_px,
                actual_pixels: depth.depth_m.len(),
            });
        }
        Ok(())
    }
}
