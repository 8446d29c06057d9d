//! CDR codec: exact bytes for simple messages, round trips of every type, and bad
//! payloads (truncated, wrong header, wrong type, sizes that disagree) as errors.
#![allow(clippy::unwrap_used)]

use footsteps_core::{
    CameraIntrinsics, DepthImage, LaserScan as CoreScan, Odometry as CoreOdom, Point2, Pose2,
    RgbImage, Timestamp, TrackedPerson, Twist as CoreTwist,
};
use footsteps_io::ros2::convert::camera_frame;
use footsteps_io::ros2::msgs::builtin_interfaces::Time;
use footsteps_io::ros2::msgs::geometry_msgs::{PoseWithCovarianceStamped, Twist};
use footsteps_io::ros2::msgs::nav_msgs::{Odometry, Path};
use footsteps_io::ros2::msgs::sensor_msgs::{CameraInfo, Image, LaserScan};
use footsteps_io::ros2::msgs::std_msgs::{BoolMsg, StringMsg};
use footsteps_io::ros2::msgs::visualization_msgs::{Marker, MarkerArray};
use footsteps_io::ros2::{self, Ros2Error, RosMessage};
use proptest::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

fn round_trip<T: RosMessage + Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(msg: &T) {
    let bytes = ros2::encode(msg).unwrap();
    assert_eq!(&bytes[..4], &[0, 1, 0, 0]);
    let back: T = ros2::decode(&bytes).unwrap();
    assert_eq!(&back, msg);
}

#[test]
fn string_and_twist_have_the_exact_cdr_bytes() {
    let bytes = ros2::encode(&StringMsg { data: "hi".into() }).unwrap();
    // Header, u32 length 3 (with the NUL), "hi", NUL.
    assert_eq!(bytes, [0, 1, 0, 0, 3, 0, 0, 0, b'h', b'i', 0]);
    let bytes = ros2::encode(&Twist::from_core(CoreTwist::new(1.0, -0.5))).unwrap();
    assert_eq!(bytes.len(), 4 + 48);
    assert_eq!(&bytes[4..12], &1.0f64.to_le_bytes());
    assert_eq!(&bytes[44..52], &(-0.5f64).to_le_bytes());
    // A bool then nothing: one byte of body.
    assert_eq!(
        ros2::encode(&BoolMsg { data: true }).unwrap(),
        [0, 1, 0, 0, 1]
    );
}

#[test]
fn big_endian_cdr_decodes_too() {
    let mut be = vec![0, 0, 0, 0];
    be.extend_from_slice(&3u32.to_be_bytes());
    be.extend_from_slice(b"ok\0");
    let s: StringMsg = ros2::decode(&be).unwrap();
    assert_eq!(s.data, "ok");
}

#[test]
fn time_splits_negative_and_positive_nanoseconds() {
    let t = Time::from(Timestamp::from_nanos(-1));
    assert_eq!((t.sec, t.nanosec), (-1, 999_999_999));
    assert_eq!(Timestamp::from(t).nanos(), -1);
    let t = Time::from(Timestamp::from_nanos(1_403_024_474_411_337_448));
    assert_eq!((t.sec, t.nanosec), (1_403_024_474, 411_337_448));
}

fn sample_scan(ranges: Vec<f32>) -> CoreScan {
    CoreScan {
        stamp: Timestamp::from_nanos(12_345),
        angle_min: -2.0,
        angle_increment: 0.01,
        range_min: 0.05,
        range_max: 30.0,
        ranges,
    }
}

#[test]
fn every_type_round_trips() {
    let scan = LaserScan::from_core(&sample_scan(vec![1.0, 2.0, f32::INFINITY]), "laser");
    round_trip(&scan);
    let mut odom = CoreOdom::new(
        Timestamp::from_nanos(99),
        Pose2::new(1.0, -2.0, 3.0),
        CoreTwist::new(0.3, 0.1),
    );
    odom.pose_covariance[1][2] = 0.25;
    round_trip(&Odometry::from_core(&odom, "odom", "base_link"));
    round_trip(&Path::from_poses(
        Timestamp::ZERO,
        "world",
        &[Pose2::new(0.0, 0.0, 0.0), Pose2::new(1.0, 1.0, 0.5)],
    ));
    round_trip(&PoseWithCovarianceStamped::from_position(
        Timestamp::from_nanos(5),
        "world",
        footsteps_core::Point2::new(1.0, 2.0),
        0.3,
        &[[0.1, 0.01], [0.01, 0.2]],
    ));
    let k = CameraIntrinsics::from_hfov(8, 6, 1.2);
    round_trip(&CameraInfo::from_intrinsics(Timestamp::ZERO, "camera", &k));
    round_trip(&Image::from_rgb(
        Timestamp::ZERO,
        "camera",
        &RgbImage::from_fn(8, 6, |x, y| image::Rgb([x as u8, y as u8, 7])),
    ));
    let people = footsteps_core::PersonObservations {
        stamp: Timestamp::from_nanos(1),
        intrinsics: k,
        observations: vec![footsteps_core::PersonObservation {
            bbox: footsteps_core::BoxPx::new(1.0, 1.0, 3.0, 4.0),
            depth_m: Some(2.0),
            score: 0.9,
            crop: None,
        }],
    };
    let markers = MarkerArray::from_person_boxes(&people, "camera", Some(0));
    assert_eq!(markers.markers.len(), 2);
    // The box is drawn at the person's depth.
    assert!(
        markers.markers[1]
            .points
            .iter()
            .all(|p| (p.z - 2.0).abs() < 1e-12)
    );
    round_trip(&markers);
}

#[test]
fn tracked_people_are_a_cylinder_an_arrow_and_a_label_each() {
    let person = |id: u64, is_leader: bool, confirmed: bool| TrackedPerson {
        id,
        stamp: Timestamp::from_secs_f64(3.0),
        position: Point2::new(2.0, -1.0),
        velocity: Point2::new(0.5, 0.0),
        position_covariance: [[0.01, 0.0], [0.0, 0.01]],
        velocity_covariance: [[0.04, 0.0], [0.0, 0.04]],
        confirmed,
        leader_probability: if is_leader { 0.9 } else { 0.1 },
        is_leader,
    };
    let people = [person(4, true, true), person(7, false, false)];
    let markers = MarkerArray::from_tracked_people(Timestamp::from_secs_f64(3.0), "map", &people);
    let m = &markers.markers;
    assert_eq!(m.len(), 1 + 3 * people.len());
    assert_eq!(m[0].action, Marker::DELETEALL);
    assert_eq!(
        m[1..].iter().map(|k| k.id).collect::<Vec<_>>(),
        [12, 13, 14, 21, 22, 23]
    );
    assert_eq!(m[1].marker_type, Marker::CYLINDER);
    assert!((m[1].pose.position.x - 2.0).abs() < 1e-12);
    // The velocity arrow reaches where they will be in a second.
    assert!((m[2].points[1].x - 2.5).abs() < 1e-12);
    assert_eq!(m[3].text, "4 (0.90)");
    // The leader stands out; a tentative track is faint.
    assert!(m[1].color.r > m[4].color.r && m[4].color.a < m[1].color.a);
    round_trip(&markers);
}

#[test]
fn odometry_converts_back_to_the_same_core_values() {
    let mut odom = CoreOdom::new(
        Timestamp::from_nanos(-7),
        Pose2::new(1.0, -2.0, -3.0),
        CoreTwist::new(0.3, 0.1),
    );
    odom.pose_covariance = [[1.0, 2.0, 3.0], [2.0, 5.0, 6.0], [3.0, 6.0, 9.0]];
    odom.twist_covariance = [[0.1, 0.2], [0.2, 0.4]];
    let back = Odometry::from_core(&odom, "odom", "base_link")
        .to_core()
        .unwrap();
    assert_eq!(back.stamp, odom.stamp);
    assert!((back.pose.theta - odom.pose.theta).abs() < 1e-12);
    assert_eq!(back.pose_covariance, odom.pose_covariance);
    assert_eq!(back.twist_covariance, odom.twist_covariance);
}

#[test]
fn bad_headers_short_payloads_and_wrong_types_are_errors() {
    let err = ros2::decode::<StringMsg>(&[0, 1]).unwrap_err();
    assert!(
        matches!(
            err,
            Ros2Error::Encapsulation {
                type_name: "std_msgs/msg/String",
                ..
            }
        ),
        "{err}"
    );
    let err = ros2::decode::<StringMsg>(&[0, 7, 0, 0, 1, 0, 0, 0, 0]).unwrap_err();
    assert!(err.to_string().contains("00, 07"), "{err}");
    let twist = ros2::encode(&Twist::default()).unwrap();
    // A Twist read as a String: a length of 0 then 44 unexplained bytes.
    let err = ros2::decode::<StringMsg>(&twist).unwrap_err();
    assert!(
        matches!(
            err,
            Ros2Error::TrailingBytes { .. } | Ros2Error::Decode { .. }
        ),
        "{err}"
    );
    // A scan cut anywhere is an error, never a panic.
    let scan = ros2::encode(&LaserScan::from_core(&sample_scan(vec![1.0; 10]), "laser")).unwrap();
    for cut in 0..scan.len() {
        assert!(
            ros2::decode::<LaserScan>(&scan[..cut]).is_err(),
            "cut at {cut} decoded"
        );
    }
    // A huge sequence length is rejected without allocating it.
    let mut huge = vec![0, 1, 0, 0];
    huge.extend_from_slice(&0u32.to_le_bytes()); // stamp.sec
    huge.extend_from_slice(&0u32.to_le_bytes()); // stamp.nanosec
    huge.extend_from_slice(&1u32.to_le_bytes()); // frame_id: "" (NUL only)
    huge.extend_from_slice(&[0, 0, 0, 0]);
    huge.extend_from_slice(&u32::MAX.to_le_bytes()); // poses: 4 billion
    assert!(ros2::decode::<Path>(&huge).is_err());
}

#[test]
fn image_that_disagrees_with_its_camera_info_is_refused() {
    let k = CameraIntrinsics::from_hfov(8, 6, 1.2);
    let info = CameraInfo::from_intrinsics(Timestamp::ZERO, "camera", &k);
    let rgb = Image::from_rgb(Timestamp::ZERO, "camera", &RgbImage::new(8, 6));
    let depth_ok = Image::from_depth(
        Timestamp::ZERO,
        "camera",
        &DepthImage {
            width_px: 8,
            height_px: 6,
            depth_m: vec![1.0; 48],
        },
    );
    assert!(camera_frame(&rgb, &depth_ok, &info).is_ok());
    let small = Image::from_depth(
        Timestamp::ZERO,
        "camera",
        &DepthImage {
            width_px: 4,
            height_px: 3,
            depth_m: vec![1.0; 12],
        },
    );
    let err = camera_frame(&rgb, &small, &info).unwrap_err().to_string();
    assert!(
        err.contains("4x3") && err.contains("8x6") && err.contains("depth"),
        "{err}"
    );
    // Too few bytes for the declared size.
    let mut short = rgb.clone();
    short.data.truncate(10);
    let err = short.to_rgb().unwrap_err().to_string();
    assert!(err.contains("data") && err.contains("10 bytes"), "{err}");
    let mut odd = rgb.clone();
    odd.encoding = "yuv422".into();
    assert!(odd.to_rgb().unwrap_err().to_string().contains("yuv422"));
    let mut bad_k = info.clone();
    bad_k.k[0] = 0.0;
    assert!(
        camera_frame(&rgb, &depth_ok, &bad_k)
            .unwrap_err()
            .to_string()
            .contains("fx")
    );
}

#[test]
fn schemas_name_the_types_and_nest_their_dependencies() {
    assert_eq!(LaserScan::TYPE_NAME, "sensor_msgs/msg/LaserScan");
    let s = MarkerArray::schema_text();
    assert!(s.starts_with("visualization_msgs/Marker[] markers\n"));
    for dep in [
        "visualization_msgs/Marker",
        "sensor_msgs/CompressedImage",
        "visualization_msgs/MeshFile",
        "builtin_interfaces/Duration",
    ] {
        assert!(
            s.contains(&format!("{}\nMSG: {dep}\n", ros2::SEPARATOR)),
            "{dep} missing"
        );
    }
    assert_eq!(StringMsg::schema_text(), "string data\n");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), ..ProptestConfig::default() })]

    #[test]
    fn scans_round_trip_bit_for_bit(ranges in prop::collection::vec(prop::num::f32::ANY, 0..200), sec in -1_000_000i64..2_000_000_000, frame in "[a-z_]{0,12}") {
        let core = CoreScan { stamp: Timestamp::from_nanos(sec * 1_000_000_007), ..sample_scan(ranges.clone()) };
        let msg = LaserScan::from_core(&core, &frame);
        let back: LaserScan = ros2::decode(&ros2::encode(&msg).unwrap()).unwrap();
        prop_assert_eq!(back.header, msg.header);
        prop_assert_eq!(back.ranges.iter().map(|r| r.to_bits()).collect::<Vec<_>>(), ranges.iter().map(|r| r.to_bits()).collect::<Vec<_>>());
    }

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let mut payload = vec![0, 1, 0, 0];
        payload.extend_from_slice(&bytes);
        let _ = ros2::decode::<LaserScan>(&payload);
        let _ = ros2::decode::<Odometry>(&payload);
        let _ = ros2::decode::<MarkerArray>(&payload);
        let _ = ros2::decode::<CameraInfo>(&payload);
        let _ = ros2::decode::<Path>(&payload);
        if let Ok(img) = ros2::decode::<Image>(&payload) {
            let _ = img.to_rgb();
            let _ = img.to_depth();
        }
    }
}

#[test]
fn fuzz_regression_huge_image_header_does_not_allocate() {
    // Found by the smoke fuzzer: a 32FC1 header claiming 2^31 pixels over 16 bytes of
    // data made `to_depth` reserve 8 GiB before checking the size.
    let img = Image {
        width: 1 << 16,
        height: 1 << 15,
        step: 1 << 18,
        encoding: "32FC1".into(),
        data: vec![0; 16],
        ..Image::default()
    };
    let err = img.to_depth().unwrap_err().to_string();
    assert!(err.contains("16 bytes"), "{err}");
    let mut mono = img.clone();
    mono.encoding = "mono8".into();
    assert!(mono.to_rgb().is_err());
}
