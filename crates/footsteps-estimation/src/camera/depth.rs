//! The robust depth of a box: the median of the valid pixels in its centre region.

use super::{CameraError, CameraParams};
use footsteps_core::{BoxPx, DepthImage};
use serde::{Deserialize, Serialize};

/// The depth found behind a box.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoxDepth {
    /// The median depth (m).
    pub depth_m: f64,
    /// Valid depth pixels in the centre region.
    pub valid_pixels: usize,
    /// Pixels in the centre region.
    pub region_pixels: usize,
}

/// The index range of the pixels whose centres lie in `[lo, hi)`, clamped to `0..len`; at
/// least the pixel containing the middle when the interval is thinner than a pixel.
fn pixel_range(lo: f64, hi: f64, len: u32) -> std::ops::Range<u32> {
    let len_f = f64::from(len);
    let first = (lo - 0.5).ceil().clamp(0.0, len_f) as u32;
    let end = (hi - 0.5).ceil().clamp(0.0, len_f) as u32;
    if end > first {
        first..end
    } else {
        let mid = (0.5 * (lo + hi)).floor().clamp(0.0, len_f - 1.0) as u32;
        mid..mid + 1
    }
}

/// The median of the valid depths in the centre region of `bbox` (the middle
/// `centre_fraction` of the part of the box inside the image). Valid means finite,
/// positive and within `[min_depth_m, max_depth_m]`. The image size is not checked
/// against any intrinsics here (see [`super::CameraProjector::project_box`]), only against
/// its own data.
pub fn box_depth(
    depth: &DepthImage,
    bbox: &BoxPx,
    params: &CameraParams,
) -> Result<BoxDepth, CameraError> {
    if !bbox.is_valid() {
        return Err(CameraError::InvalidBox { bbox: *bbox });
    }
    let (w, h) = (depth.width_px, depth.height_px);
    let n = w as usize * h as usize;
    if depth.depth_m.len() != n {
        return Err(CameraError::DepthSizeMismatch {
            expected_width_px: w,
            expected_height_px: h,
            actual_width_px: w,
            actual_height_px: h,
            actual_pixels: depth.depth_m.len(),
        });
    }
    let visible = bbox.clipped(f64::from(w), f64::from(h));
    if visible.area() <= 0.0 || w == 0 || h == 0 {
        return Err(CameraError::BoxOutsideImage {
            bbox: *bbox,
            width_px: w,
            height_px: h,
        });
    }
    let (cu, cv) = visible.centre();
    let (hw, hh) = (
        0.5 * visible.w * params.centre_fraction,
        0.5 * visible.h * params.centre_fraction,
    );
    let us = pixel_range(cu - hw, cu + hw, w);
    let vs = pixel_range(cv - hh, cv + hh, h);
    let region_pixels = us.len() * vs.len();
    let (lo, hi) = (params.min_depth_m, params.max_depth_m);
    let mut values: Vec<f32> = Vec::with_capacity(region_pixels);
    for v in vs {
        let row = v as usize * w as usize;
        for u in us.clone() {
            let d = depth.depth_m[row + u as usize];
            if d.is_finite() && d > 0.0 && f64::from(d) >= lo && f64::from(d) <= hi {
                values.push(d);
            }
        }
    }
    if values.len() < params.min_valid_pixels {
        return Err(CameraError::NoValidDepth {
            bbox: *bbox,
            valid_pixels: values.len(),
            region_pixels,
            required: params.min_valid_pixels,
        });
    }
    Ok(BoxDepth {
        depth_m: median(&mut values),
        valid_pixels: values.len(),
        region_pixels,
    })
}

/// The median of finite values (the mean of the two middle ones for an even count).
fn median(values: &mut [f32]) -> f64 {
    let n = values.len();
    let k = n / 2;
    let (below, upper, _) = values.select_nth_unstable_by(k, f32::total_cmp);
    let upper = f64::from(*upper);
    if n % 2 == 1 {
        return upper;
    }
    let lower = below.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    0.5 * (f64::from(lower) + upper)
}
