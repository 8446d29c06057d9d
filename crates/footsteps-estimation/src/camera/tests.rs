#![allow(clippy::unwrap_used)]

use super::*;
use footsteps_core::PersonObservation;

const W: u32 = 640;
const H: u32 = 480;

fn intrinsics() -> CameraIntrinsics {
    CameraIntrinsics::from_hfov(W, H, 69f64.to_radians())
}

/// The camera 0.1 m ahead of the LIDAR and 0.3 m above it, looking forward.
fn extrinsic() -> Isometry3 {
    Isometry3::forward_camera([0.1, 0.0, 0.3], 0.0)
}

fn projector() -> CameraProjector {
    CameraProjector::new(intrinsics(), extrinsic(), CameraParams::default()).unwrap()
}

/// A depth image of a wall at `background_m` with a person-shaped rectangle of pixels
/// at `person_m` covering `person` (u0, v0, u1, v1).
fn scene(background_m: f32, person_m: f32, person: (u32, u32, u32, u32)) -> DepthImage {
    let mut depth_m = vec![background_m; (W * H) as usize];
    for v in person.1..person.3 {
        for u in person.0..person.2 {
            depth_m[(v * W + u) as usize] = person_m;
        }
    }
    DepthImage {
        width_px: W,
        height_px: H,
        depth_m,
    }
}

#[test]
fn a_person_in_front_of_a_wall_gets_the_person_depth() {
    // The person covers the middle 60 % of the box's width: the box's side strips, and the
    // space between the legs, show the wall 4 m further back.
    let depth = scene(6.0, 2.5, (300, 100, 360, 400));
    let bbox = BoxPx::new(280.0, 90.0, 100.0, 320.0);
    let p = projector().project_box(&bbox, &depth).unwrap();
    assert_eq!(p.depth_m, 2.5);
    assert!(p.valid_pixels > 1000);
    // The box centre (330, 250) lies 10 px right and 10 px below the principal point.
    let k = intrinsics();
    let expected_in_camera = k.unproject(330.0, 250.0, 2.5);
    assert!((p.point_in_camera.x - expected_in_camera.x).abs() < 1e-12);
    // In ⟨L⟩: forward = depth + 0.1 m, left = −x_C, up = 0.3 − y_C.
    let q = p.point_in_lidar;
    assert!(
        (q.x - 2.6).abs() < 1e-9
            && (q.y + expected_in_camera.x).abs() < 1e-9
            && (q.z - (0.3 - expected_in_camera.y)).abs() < 1e-9,
        "{q:?}"
    );
    assert!((p.position_in_lidar().x - 2.6).abs() < 1e-9);
    // Re-projecting the camera point lands on the box centre.
    let (u, v) = k.project(p.point_in_camera).unwrap();
    assert!((u - 330.0).abs() < 1e-9 && (v - 250.0).abs() < 1e-9);
    // The whole box's median would be the wall: the centre region is what saves it.
    let whole = CameraParams {
        centre_fraction: 1.0,
        ..CameraParams::default()
    };
    let loose = BoxPx::new(240.0, 90.0, 180.0, 320.0);
    assert_eq!(box_depth(&depth, &loose, &whole).unwrap().depth_m, 6.0);
    assert_eq!(
        box_depth(&depth, &loose, &CameraParams::default())
            .unwrap()
            .depth_m,
        2.5
    );
}

#[test]
fn holes_and_junk_depths_are_ignored() {
    let mut depth = scene(6.0, 2.5, (300, 100, 360, 400));
    // Every other pixel of the person is a hole (0, NaN) or junk (inf, beyond range, negative).
    let junk = [0.0, f32::NAN, f32::INFINITY, 50.0, -1.0];
    for (i, d) in depth
        .depth_m
        .iter_mut()
        .enumerate()
        .filter(|(i, _)| i % 2 == 0)
    {
        *d = junk[(i / 2) % junk.len()];
    }
    let bbox = BoxPx::new(300.0, 100.0, 60.0, 300.0);
    let d = box_depth(&depth, &bbox, &CameraParams::default()).unwrap();
    assert_eq!(d.depth_m, 2.5);
    assert_eq!(d.valid_pixels * 2, d.region_pixels);
}

#[test]
fn the_median_of_an_even_count_is_the_mean_of_the_middle_two() {
    let depth = DepthImage {
        width_px: 2,
        height_px: 1,
        depth_m: vec![1.0, 3.0],
    };
    let params = CameraParams {
        centre_fraction: 1.0,
        min_valid_pixels: 1,
        ..CameraParams::default()
    };
    assert_eq!(
        box_depth(&depth, &BoxPx::new(0.0, 0.0, 2.0, 1.0), &params)
            .unwrap()
            .depth_m,
        2.0
    );
}

#[test]
fn depth_images_of_the_wrong_size_are_refused() {
    let bbox = BoxPx::new(300.0, 100.0, 60.0, 300.0);
    let small = DepthImage {
        width_px: 320,
        height_px: 240,
        depth_m: vec![2.0; 320 * 240],
    };
    let err = projector().project_box(&bbox, &small).unwrap_err();
    assert!(
        matches!(
            err,
            CameraError::DepthSizeMismatch {
                actual_width_px: 320,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("640x480"), "{err}");
    let truncated = DepthImage {
        width_px: W,
        height_px: H,
        depth_m: vec![2.0; 1000],
    };
    assert!(matches!(
        projector().project_box(&bbox, &truncated),
        Err(CameraError::DepthSizeMismatch {
            actual_pixels: 1000,
            ..
        })
    ));
    assert!(matches!(
        box_depth(&truncated, &bbox, &CameraParams::default()),
        Err(CameraError::DepthSizeMismatch { .. })
    ));
}

#[test]
fn empty_non_finite_and_outside_boxes_are_refused() {
    let depth = scene(6.0, 2.5, (300, 100, 360, 400));
    let p = projector();
    for bad in [
        BoxPx::new(300.0, 100.0, 0.0, 50.0),
        BoxPx::new(300.0, 100.0, 20.0, -5.0),
        BoxPx::new(f64::NAN, 0.0, 10.0, 10.0),
    ] {
        assert!(
            matches!(
                p.project_box(&bad, &depth),
                Err(CameraError::InvalidBox { .. })
            ),
            "{bad:?}"
        );
    }
    for outside in [
        BoxPx::new(700.0, 100.0, 50.0, 50.0),
        BoxPx::new(-80.0, 100.0, 50.0, 50.0),
        BoxPx::new(100.0, 480.0, 50.0, 50.0),
    ] {
        assert!(
            matches!(
                p.project_box(&outside, &depth),
                Err(CameraError::BoxOutsideImage { .. })
            ),
            "{outside:?}"
        );
    }
}

#[test]
fn a_box_cut_by_the_image_border_keeps_its_own_centre() {
    // A person at the left border: the box extends 40 px beyond the image.
    let depth = scene(6.0, 3.0, (0, 100, 40, 400));
    let bbox = BoxPx::new(-40.0, 100.0, 80.0, 300.0);
    let p = projector().project_box(&bbox, &depth).unwrap();
    assert_eq!(p.depth_m, 3.0);
    let expected = intrinsics().unproject(0.0, 250.0, 3.0);
    assert!((p.point_in_camera.x - expected.x).abs() < 1e-12);
}

#[test]
fn a_centre_without_valid_depth_is_an_error() {
    let mut depth = scene(6.0, 2.5, (300, 100, 360, 400));
    depth.depth_m.fill(f32::NAN);
    let err = projector()
        .project_box(&BoxPx::new(300.0, 100.0, 60.0, 300.0), &depth)
        .unwrap_err();
    assert!(
        matches!(
            err,
            CameraError::NoValidDepth {
                valid_pixels: 0,
                ..
            }
        ),
        "{err}"
    );
    // A tiny box still examines at least its middle pixel.
    let depth = scene(6.0, 2.5, (300, 100, 360, 400));
    let params = CameraParams {
        min_valid_pixels: 1,
        ..CameraParams::default()
    };
    let d = box_depth(&depth, &BoxPx::new(320.2, 200.2, 0.3, 0.3), &params).unwrap();
    assert_eq!((d.region_pixels, d.depth_m), (1, 2.5));
}

#[test]
fn observations_carrying_depth_are_placed_directly() {
    let bbox = BoxPx::new(280.0, 90.0, 100.0, 320.0);
    let depth = scene(6.0, 2.5, (300, 100, 360, 400));
    let from_image = projector().project_box(&bbox, &depth).unwrap();
    let obs = PersonObservation {
        bbox,
        depth_m: Some(2.5),
        score: 0.9,
        crop: None,
    };
    let from_obs = projector().project_observation(&obs).unwrap();
    assert_eq!(from_obs.point_in_lidar, from_image.point_in_lidar);
    assert_eq!(from_obs.valid_pixels, 0);
    let none = PersonObservation {
        depth_m: None,
        ..obs.clone()
    };
    assert_eq!(
        projector().project_observation(&none),
        Err(CameraError::MissingDepth)
    );
    for bad in [f64::NAN, -1.0, 0.0, 25.0] {
        let o = PersonObservation {
            depth_m: Some(bad),
            ..obs.clone()
        };
        assert!(
            matches!(
                projector().project_observation(&o),
                Err(CameraError::InvalidDepth { .. })
            ),
            "{bad}"
        );
    }
}

#[test]
fn a_pitched_camera_is_undone_by_the_extrinsic() {
    // Pitched 10° down: a point on the optical axis at 3 m lies 3·sin(10°) below the camera.
    let pitch = 10f64.to_radians();
    let p = CameraProjector::new(
        intrinsics(),
        Isometry3::forward_camera([0.0, 0.0, 1.0], pitch),
        CameraParams::default(),
    )
    .unwrap();
    let k = intrinsics();
    let q = p
        .box_at_depth(&BoxPx::new(k.cx - 10.0, k.cy - 10.0, 20.0, 20.0), 3.0)
        .unwrap()
        .point_in_lidar;
    assert!(
        (q.x - 3.0 * pitch.cos()).abs() < 1e-9
            && q.y.abs() < 1e-9
            && (q.z - (1.0 - 3.0 * pitch.sin())).abs() < 1e-9,
        "{q:?}"
    );
}

#[test]
fn bad_parameters_and_intrinsics_are_refused() {
    let bad = CameraParams {
        centre_fraction: 0.0,
        ..CameraParams::default()
    };
    assert!(
        CameraProjector::new(intrinsics(), extrinsic(), bad)
            .unwrap_err()
            .to_string()
            .contains("centre_fraction")
    );
    let bad = CameraParams {
        max_depth_m: 0.1,
        ..CameraParams::default()
    };
    assert!(
        CameraProjector::new(intrinsics(), extrinsic(), bad)
            .unwrap_err()
            .to_string()
            .contains("max_depth_m")
    );
    let mut k = intrinsics();
    k.fx = 0.0;
    assert!(matches!(
        CameraProjector::new(k, extrinsic(), CameraParams::default()),
        Err(CameraError::InvalidIntrinsics(_))
    ));
}
