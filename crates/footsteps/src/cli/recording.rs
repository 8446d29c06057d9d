//! What a finished `--record` file tells its user.

use footsteps_io::mcap_log::RecordingSummary;
use std::path::Path;

/// The warning for `--record-images` when the recording holds no image (the run had no
/// camera frames: a LIDAR-only bag, a scenario without a camera), else `None`.
pub fn images_warning(
    record_images: bool,
    summary: &RecordingSummary,
    path: &Path,
) -> Option<String> {
    (record_images && summary.images == 0).then(|| {
        format!(
            "footsteps: warning: --record-images: {} holds no images, because the run had no camera frames",
            path.display()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn asking_for_images_of_a_run_without_a_camera_is_said() {
        let none = RecordingSummary {
            messages: 10,
            images: 0,
        };
        let some = RecordingSummary {
            messages: 10,
            images: 4,
        };
        let path = Path::new("run.mcap");
        assert!(images_warning(true, &none, path).is_some_and(|w| w.contains("run.mcap")));
        assert_eq!(images_warning(true, &some, path), None);
        assert_eq!(images_warning(false, &none, path), None);
    }
}
