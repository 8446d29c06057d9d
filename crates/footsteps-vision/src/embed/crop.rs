//! Cutting a person's box out of a frame for the embedder.

use footsteps_core::{BoxPx, RgbImage};

/// Why a box could not be cut out of a frame.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CropError {
    /// The box has a non-finite field or a non-positive size.
    #[error("invalid box {bbox}: fields must be finite and the size positive")]
    InvalidBox {
        /// The box given.
        bbox: BoxPx,
    },
    /// The box lies entirely outside the frame (or covers less than a pixel of it).
    #[error("box {bbox} is outside the {width_px}x{height_px} frame")]
    OutOfFrame {
        /// The box given.
        bbox: BoxPx,
        /// Frame width (px).
        width_px: u32,
        /// Frame height (px).
        height_px: u32,
    },
}

/// The part of `frame` inside `bbox`, clipped to the frame and rounded outward to whole
/// pixels. A box that is partly outside is cut to its inside part.
pub fn crop_box(frame: &RgbImage, bbox: BoxPx) -> Result<RgbImage, CropError> {
    if !bbox.is_valid() {
        return Err(CropError::InvalidBox { bbox });
    }
    let (w, h) = frame.dimensions();
    let c = bbox.clipped(f64::from(w), f64::from(h));
    // Pixel bounds: floor of the start, ceil of the end, inside the frame.
    let x0 = c.x.floor().max(0.0) as u32;
    let y0 = c.y.floor().max(0.0) as u32;
    let x1 = ((c.x + c.w).ceil() as u32).min(w);
    let y1 = ((c.y + c.h).ceil() as u32).min(h);
    if c.w < 1.0 || c.h < 1.0 || x1 <= x0 || y1 <= y0 {
        return Err(CropError::OutOfFrame {
            bbox,
            width_px: w,
            height_px: h,
        });
    }
    Ok(image::imageops::crop_imm(frame, x0, y0, x1 - x0, y1 - y0).to_image())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_refused_box_is_written_as_people_write_boxes() {
        let frame = RgbImage::new(20, 10);
        let err = crop_box(&frame, BoxPx::new(900.0, 2.0, 50.0, 100.0)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "box x 900 y 2 w 50 h 100 px is outside the 20x10 frame"
        );
    }

    #[test]
    fn crops_are_clipped_and_bad_boxes_refused() {
        let frame = RgbImage::from_fn(20, 10, |x, y| image::Rgb([x as u8, y as u8, 0]));
        let c = crop_box(&frame, BoxPx::new(15.0, 2.5, 10.0, 3.0)).unwrap();
        assert_eq!(c.dimensions(), (5, 4));
        assert_eq!(c.get_pixel(0, 0).0, [15, 2, 0]);
        assert!(matches!(
            crop_box(&frame, BoxPx::new(30.0, 0.0, 5.0, 5.0)),
            Err(CropError::OutOfFrame { .. })
        ));
        assert!(matches!(
            crop_box(&frame, BoxPx::new(0.0, 0.0, 0.0, 5.0)),
            Err(CropError::InvalidBox { .. })
        ));
        assert!(matches!(
            crop_box(&frame, BoxPx::new(f64::NAN, 0.0, 3.0, 5.0)),
            Err(CropError::InvalidBox { .. })
        ));
    }
}
