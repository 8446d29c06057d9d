//! Bad input gives clear errors: unreadable and truncated images, folders without images,
//! zero-size and out-of-frame boxes, grey and RGBA images (converted).

#![allow(clippy::unwrap_used)]

mod common;

use footsteps_core::{BoxPx, RgbImage};
use footsteps_vision::detect::{ImageDirError, ImageError, image_files_in, load_rgb};
use footsteps_vision::embed::{CropError, crop_box};

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "footsteps-vision-bad-{name}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn missing_garbage_and_truncated_images_are_errors_naming_the_file() {
    let dir = scratch("images");
    let missing = dir.join("missing.jpg");
    let err = load_rgb(&missing).unwrap_err();
    assert!(
        matches!(err, ImageError::Unreadable { .. }) && err.to_string().contains("missing.jpg"),
        "{err}"
    );
    let garbage = dir.join("garbage.png");
    std::fs::write(&garbage, b"this is not an image").unwrap();
    let err = load_rgb(&garbage).unwrap_err();
    assert!(err.to_string().contains("garbage.png"), "{err}");
    // The first half of a real JPEG.
    let bytes = std::fs::read(common::testdata("tennis/00000.jpg")).unwrap();
    let truncated = dir.join("truncated.jpg");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let err = load_rgb(&truncated).unwrap_err();
    assert!(err.to_string().contains("truncated.jpg"), "{err}");
    let bytes = std::fs::read(common::testdata("ssd/astronaut.png")).unwrap();
    let truncated = dir.join("truncated.png");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let err = load_rgb(&truncated).unwrap_err();
    assert!(err.to_string().contains("truncated.png"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn grey_and_rgba_images_are_converted_to_rgb() {
    let dir = scratch("colour");
    let grey = dir.join("grey.png");
    image::GrayImage::from_pixel(4, 3, image::Luma([90]))
        .save(&grey)
        .unwrap();
    let rgba = dir.join("rgba.png");
    image::RgbaImage::from_pixel(4, 3, image::Rgba([10, 20, 30, 0]))
        .save(&rgba)
        .unwrap();
    assert_eq!(load_rgb(&grey).unwrap().get_pixel(1, 1).0, [90, 90, 90]);
    assert_eq!(load_rgb(&rgba).unwrap().get_pixel(3, 2).0, [10, 20, 30]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_folder_without_images_is_an_error() {
    let dir = scratch("empty");
    std::fs::write(dir.join("notes.txt"), b"no images here").unwrap();
    let err = image_files_in(&dir).unwrap_err();
    assert!(
        matches!(err, ImageDirError::NoImages { .. }) && err.to_string().contains("no images"),
        "{err}"
    );
    assert!(matches!(
        image_files_in(&dir.join("nope")),
        Err(ImageDirError::Unlistable { .. })
    ));
    std::fs::remove_dir_all(&dir).ok();
    // Frames come sorted by name.
    let files = image_files_in(&common::testdata("tennis")).unwrap();
    assert_eq!(files.len(), 12);
    assert!(files.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn zero_size_non_finite_and_out_of_frame_boxes_are_refused() {
    let frame = RgbImage::new(64, 48);
    for bad in [
        BoxPx::new(1.0, 1.0, 0.0, 5.0),
        BoxPx::new(1.0, 1.0, 5.0, -2.0),
        BoxPx::new(f64::INFINITY, 1.0, 5.0, 5.0),
    ] {
        assert!(
            matches!(crop_box(&frame, bad), Err(CropError::InvalidBox { .. })),
            "{bad:?}"
        );
    }
    for outside in [
        BoxPx::new(64.0, 0.0, 10.0, 10.0),
        BoxPx::new(-20.0, 0.0, 10.0, 10.0),
        BoxPx::new(0.0, 47.5, 10.0, 10.0),
    ] {
        let err = crop_box(&frame, outside).unwrap_err();
        assert!(
            matches!(err, CropError::OutOfFrame { .. }) && err.to_string().contains("64x48"),
            "{err}"
        );
    }
    // Partly outside: cut to the inside part.
    assert_eq!(
        crop_box(&frame, BoxPx::new(60.0, -5.0, 10.0, 10.0))
            .unwrap()
            .dimensions(),
        (4, 5)
    );
}
