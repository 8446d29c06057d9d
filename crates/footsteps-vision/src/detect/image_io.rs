//! Reading images from disk as RGB, whatever their colour type.

use std::path::{Path, PathBuf};

use footsteps_core::RgbImage;
use image::DynamicImage;

/// Errors of [`load_rgb`].
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The file could not be opened or decoded (missing, truncated, not an image).
    #[error("cannot read image {}: {reason}", path.display())]
    Unreadable {
        /// The offending file.
        path: PathBuf,
        /// What the decoder said.
        reason: String,
    },
    /// The image decoded to zero pixels.
    #[error("image {} is empty ({width_px}x{height_px})", path.display())]
    Empty {
        /// The offending file.
        path: PathBuf,
        /// Width (px).
        width_px: u32,
        /// Height (px).
        height_px: u32,
    },
}

/// Converts any decoded image to 8-bit RGB: grey is replicated to three channels, alpha
/// is dropped (the networks were trained on opaque photos), 16-bit is rounded to 8 bits.
pub fn to_rgb(image: DynamicImage) -> RgbImage {
    match image {
        DynamicImage::ImageRgb8(rgb) => rgb,
        other => other.to_rgb8(),
    }
}

/// Reads an image file (PNG, JPEG or PNM, detected from its content) as 8-bit RGB.
pub fn load_rgb(path: &Path) -> Result<RgbImage, ImageError> {
    let unreadable = |reason: String| ImageError::Unreadable {
        path: path.to_path_buf(),
        reason,
    };
    let reader = image::ImageReader::open(path)
        .map_err(|e| unreadable(e.to_string()))?
        .with_guessed_format()
        .map_err(|e| unreadable(e.to_string()))?;
    let image = reader.decode().map_err(|e| unreadable(e.to_string()))?;
    let rgb = to_rgb(image);
    if rgb.width() == 0 || rgb.height() == 0 {
        return Err(ImageError::Empty {
            path: path.to_path_buf(),
            width_px: rgb.width(),
            height_px: rgb.height(),
        });
    }
    Ok(rgb)
}
