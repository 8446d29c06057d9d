//! The geometry between the camera image and the LIDAR plane.

use footsteps_core::{BoxPx, CameraIntrinsics, Isometry3, Point2, Point3};
use footsteps_estimation::people::CameraDetection;
use footsteps_vision::identify::{BoxSource, LeaderEstimate as VisionEstimate};

/// The leader's body centre in ⟨L⟩ from a camera box and its depth along the optical
/// axis: the box centre is unprojected at that depth and carried by `lidar_from_camera`.
/// `None` when the depth or the box is not usable.
pub fn box_to_lidar(
    bbox: &BoxPx,
    depth_m: f64,
    intrinsics: &CameraIntrinsics,
    lidar_from_camera: &Isometry3,
) -> Option<Point2> {
    if !(bbox.is_valid() && depth_m.is_finite() && depth_m > 0.0) {
        return None;
    }
    let (u, v) = bbox.centre();
    let p = lidar_from_camera.transform_point(intrinsics.unproject(u, v, depth_m));
    let point = Point2::new(p.x, p.y);
    point.is_finite().then_some(point)
}

/// Where a leader standing at `point_in_lidar` appears in the image: the pixel of its body
/// centre, `body_centre_height_m` above the LIDAR's scan plane. `None` behind the camera or
/// outside the image.
pub fn lidar_to_pixel(
    point_in_lidar: Point2,
    body_centre_height_m: f64,
    intrinsics: &CameraIntrinsics,
    lidar_from_camera: &Isometry3,
) -> Option<(f64, f64)> {
    let in_camera = lidar_from_camera.inverse().transform_point(Point3::new(
        point_in_lidar.x,
        point_in_lidar.y,
        body_centre_height_m,
    ));
    let (u, v) = intrinsics.project(in_camera)?;
    let inside = (0.0..intrinsics.width_px as f64).contains(&u)
        && (0.0..intrinsics.height_px as f64).contains(&v);
    inside.then_some((u, v))
}

/// The people of a detection step as the people tracker takes them: every box with a
/// depth at its body centre in ⟨L⟩ (`body_offset_m` past the depth), with the recogniser's
/// leader probability where it judged the box by appearance, and the claim on the box the
/// vision stage chose (`chosen`; its bootstrap box claims without a probability).
pub fn judged_detections(
    boxes: &[(BoxPx, f64)],
    judged: &VisionEstimate,
    chosen: Option<BoxPx>,
    body_offset_m: f64,
    intrinsics: &CameraIntrinsics,
    lidar_from_camera: &Isometry3,
) -> Vec<CameraDetection> {
    boxes
        .iter()
        .filter_map(|(bbox, depth_m)| {
            let position_in_lidar =
                box_to_lidar(bbox, depth_m + body_offset_m, intrinsics, lidar_from_camera)?;
            let claims_leader = chosen == Some(*bbox);
            let leader_probability = match judged.leader.filter(|l| l.bbox == *bbox) {
                Some(l) if l.source != BoxSource::Bootstrap => Some(l.confidence),
                Some(_) => None,
                None => judged
                    .candidates
                    .iter()
                    .find(|c| c.bbox == *bbox)
                    .and_then(|c| c.leader_probability),
            };
            Some(CameraDetection {
                position_in_lidar,
                leader_probability,
                claims_leader,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_and_its_depth_round_trip_through_the_lidar_frame() {
        let k = CameraIntrinsics::from_hfov(640, 480, 69f64.to_radians());
        let lidar_from_camera = Isometry3::forward_camera([0.05, 0.0, 0.4], 0.0);
        let person = Point2::new(2.5, -0.4);
        let height = 0.5;
        let (u, v) = lidar_to_pixel(person, height, &k, &lidar_from_camera).unwrap();
        let bbox = BoxPx::new(u - 20.0, v - 60.0, 40.0, 120.0);
        let depth = 2.5 - 0.05; // Along the optical axis, which points along ⟨L⟩'s x.
        let back = box_to_lidar(&bbox, depth, &k, &lidar_from_camera).unwrap();
        assert!(back.distance(person) < 1e-9, "{back:?}");
        assert!(lidar_to_pixel(Point2::new(-2.0, 0.0), height, &k, &lidar_from_camera).is_none());
        assert!(box_to_lidar(&bbox, f64::NAN, &k, &lidar_from_camera).is_none());
    }
}
