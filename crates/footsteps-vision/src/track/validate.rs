//! Input checks shared by the trackers.

use footsteps_core::{BoxPx, RgbImage};

use super::TrackError;

/// Smallest box side, after clipping to the image, that a tracker accepts (px).
pub const MIN_BOX_SIDE_PX: f64 = 4.0;

/// Checks an initial box against the frame: finite, positive, and at least
/// [`MIN_BOX_SIDE_PX`] on each side once clipped to the image. Returns the clipped box.
pub fn check_init(frame: &RgbImage, bbox: BoxPx) -> Result<BoxPx, TrackError> {
    let (w, h) = frame.dimensions();
    let err = |reason| TrackError::InvalidBox {
        bbox,
        width_px: w,
        height_px: h,
        reason,
    };
    if w == 0 || h == 0 {
        return Err(err("the image is empty"));
    }
    if ![bbox.x, bbox.y, bbox.w, bbox.h]
        .iter()
        .all(|v| v.is_finite())
    {
        return Err(err("a coordinate is not finite"));
    }
    if bbox.w <= 0.0 || bbox.h <= 0.0 {
        return Err(err("the box has zero or negative size"));
    }
    let clipped = bbox.clipped(w as f64, h as f64);
    if clipped.w <= 0.0 || clipped.h <= 0.0 {
        return Err(err("the box lies outside the image"));
    }
    if clipped.w < MIN_BOX_SIDE_PX || clipped.h < MIN_BOX_SIDE_PX {
        return Err(err(
            "the box is smaller than 4 px on a side inside the image",
        ));
    }
    Ok(clipped)
}

/// Checks that `frame` has the size `expected` the tracker was initialised with.
pub fn check_frame(frame: &RgbImage, expected: Option<(u32, u32)>) -> Result<(), TrackError> {
    let (expected_w, expected_h) = expected.ok_or(TrackError::NotInitialised)?;
    let (actual_w, actual_h) = frame.dimensions();
    if (actual_w, actual_h) != (expected_w, expected_h) {
        return Err(TrackError::FrameSizeChanged {
            expected_w,
            expected_h,
            actual_w,
            actual_h,
        });
    }
    Ok(())
}
