use crate::{RgbImage, Timestamp};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// An axis-aligned image box in pixels: top-left corner and size.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BoxPx {
    /// Left edge (px).
    pub x: f64,
    /// Top edge (px).
    pub y: f64,
    /// Width (px).
    pub w: f64,
    /// Height (px).
    pub h: f64,
}

impl std::fmt::Display for BoxPx {
    /// `x 900 y 120 w 80 h 240 px`, as people write a box.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "x {} y {} w {} h {} px", self.x, self.y, self.w, self.h)
    }
}

impl BoxPx {
    /// A box from its top-left corner and size.
    pub const fn new(x: f64, y: f64, w: f64, h: f64) -> Self {
        Self { x, y, w, h }
    }

    /// The centre (u, v) in pixels.
    pub fn centre(&self) -> (f64, f64) {
        (self.x + 0.5 * self.w, self.y + 0.5 * self.h)
    }

    /// Area in px².
    pub fn area(&self) -> f64 {
        self.w.max(0.0) * self.h.max(0.0)
    }

    /// Intersection over union with another box (0 when either is empty).
    pub fn iou(&self, other: &BoxPx) -> f64 {
        let ix = (self.x + self.w).min(other.x + other.w) - self.x.max(other.x);
        let iy = (self.y + self.h).min(other.y + other.h) - self.y.max(other.y);
        if ix <= 0.0 || iy <= 0.0 {
            return 0.0;
        }
        let inter = ix * iy;
        let union = self.area() + other.area() - inter;
        if union > 0.0 { inter / union } else { 0.0 }
    }

    /// The box clipped to a `width_px × height_px` image (may become empty).
    pub fn clipped(&self, width_px: f64, height_px: f64) -> BoxPx {
        let x0 = self.x.clamp(0.0, width_px);
        let y0 = self.y.clamp(0.0, height_px);
        let x1 = (self.x + self.w).clamp(0.0, width_px);
        let y1 = (self.y + self.h).clamp(0.0, height_px);
        BoxPx {
            x: x0,
            y: y0,
            w: (x1 - x0).max(0.0),
            h: (y1 - y0).max(0.0),
        }
    }

    /// All fields finite and the size positive.
    pub fn is_valid(&self) -> bool {
        self.x.is_finite()
            && self.y.is_finite()
            && self.w.is_finite()
            && self.h.is_finite()
            && self.w > 0.0
            && self.h > 0.0
    }
}

/// One person as a camera pipeline reports it: a box, the depth at the box and
/// optionally the image crop for appearance re-identification.
#[derive(Debug, Clone, PartialEq)]
pub struct PersonObservation {
    /// The person's box in the colour image.
    pub bbox: BoxPx,
    /// Depth of the person's body at the box centre (m), if the depth image had valid pixels.
    pub depth_m: Option<f64>,
    /// Detector confidence in [0, 1].
    pub score: f64,
    /// The colour crop of the box, shared because it travels through several stages.
    pub crop: Option<Arc<RgbImage>>,
}

/// All people observed in one camera frame, with the camera's intrinsics.
#[derive(Debug, Clone, PartialEq)]
pub struct PersonObservations {
    /// The frame's time.
    pub stamp: Timestamp,
    /// Intrinsics of the colour camera the boxes live in.
    pub intrinsics: crate::CameraIntrinsics,
    /// The observations, in no particular order.
    pub observations: Vec<PersonObservation>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iou_of_identical_disjoint_and_half_overlapping_boxes() {
        let a = BoxPx::new(0.0, 0.0, 10.0, 10.0);
        assert!((a.iou(&a) - 1.0).abs() < 1e-12);
        assert_eq!(a.iou(&BoxPx::new(20.0, 0.0, 10.0, 10.0)), 0.0);
        let half = BoxPx::new(5.0, 0.0, 10.0, 10.0);
        assert!((a.iou(&half) - 50.0 / 150.0).abs() < 1e-12);
    }

    #[test]
    fn clipping_keeps_the_inside_part() {
        let b = BoxPx::new(-5.0, 470.0, 20.0, 20.0).clipped(640.0, 480.0);
        assert_eq!(b, BoxPx::new(0.0, 470.0, 15.0, 10.0));
    }
}
