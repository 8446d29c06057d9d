//! Decodes `testdata/io/ros2_python.mcap`, written by the Python `mcap-ros2-support`
//! encoder (`testdata/io/make_ros2_fixture.py`), and checks every value the script wrote.
#![allow(clippy::unwrap_used)]

use footsteps_io::mcap_log::{McapReader, Ros2Message};
use footsteps_io::ros2::convert::camera_frame;
use footsteps_io::ros2::msgs::geometry_msgs::{PoseStamped, PoseWithCovarianceStamped, Twist};
use footsteps_io::ros2::msgs::nav_msgs::{Odometry, Path};
use footsteps_io::ros2::msgs::sensor_msgs::{CameraInfo, CompressedImage, Image, LaserScan};
use footsteps_io::ros2::msgs::std_msgs::{BoolMsg, StringMsg};
use footsteps_io::ros2::msgs::tf2_msgs::TFMessage;
use footsteps_io::ros2::msgs::visualization_msgs::{Marker, MarkerArray};
use std::path::PathBuf;

fn reader() -> McapReader {
    McapReader::open(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../testdata/io/ros2_python.mcap"),
    )
    .unwrap()
}

fn one<T: footsteps_io::ros2::RosMessage + serde::de::DeserializeOwned>(
    r: &McapReader,
    topic: &str,
) -> T {
    let mut v = r.read::<T>(topic).unwrap();
    assert_eq!(v.len(), 1, "{topic}");
    v.remove(0).1
}

#[test]
fn scan_decodes_with_inf_and_nan_and_converts() {
    let r = reader();
    let scan: LaserScan = one(&r, "/scan");
    assert_eq!(scan.header.frame_id, "laser");
    assert_eq!(
        (scan.header.stamp.sec, scan.header.stamp.nanosec),
        (100, 250_000_000)
    );
    assert_eq!(scan.ranges[..3], [1.0, 2.5, f32::INFINITY]);
    assert!(scan.ranges[3].is_nan());
    assert_eq!(scan.ranges[4], 3.25);
    let core = scan.to_core().unwrap();
    assert_eq!(core.stamp.nanos(), 100_250_000_000);
    assert_eq!(core.valid_points().count(), 3);
    assert!((core.angle(4) - 1.5).abs() < 1e-6);
}

#[test]
fn odometry_pose_yaw_and_covariances() {
    let r = reader();
    let o: Odometry = one(&r, "/odom");
    assert_eq!(o.child_frame_id, "base_link");
    let core = o.to_core().unwrap();
    assert!((core.pose.x - 1.0).abs() < 1e-12 && (core.pose.y - 2.0).abs() < 1e-12);
    assert!((core.pose.theta - 0.5).abs() < 1e-12);
    assert_eq!(core.twist, footsteps_core::Twist::new(0.4, -0.2));
    assert_eq!(
        core.pose_covariance,
        [[0.01, 0.005, 0.0], [0.005, 0.02, 0.0], [0.0, 0.0, 0.03]]
    );
    assert_eq!(core.twist_covariance, [[0.04, 0.0], [0.0, 0.05]]);
}

#[test]
fn commands_poses_paths_strings() {
    let r = reader();
    let t: Twist = one(&r, "/cmd_vel");
    assert_eq!(t.to_core().unwrap(), footsteps_core::Twist::new(0.7, 0.3));
    let l: PoseWithCovarianceStamped = one(&r, "/footsteps/leader");
    let p = l.pose.pose.to_pose2().unwrap();
    assert!(
        (p.x - 3.0).abs() < 1e-12 && (p.y + 1.0).abs() < 1e-12 && (p.theta + 1.0).abs() < 1e-12
    );
    assert_eq!(
        (l.pose.covariance.0[0], l.pose.covariance.0[7]),
        (0.09, 0.16)
    );
    let path: Path = one(&r, "/footsteps/path");
    let poses = path.to_poses().unwrap();
    assert_eq!(poses.len(), 3);
    assert!(
        (poses[2].x - 2.0).abs() < 1e-12
            && (poses[2].y - 1.0).abs() < 1e-12
            && (poses[2].theta - 0.2).abs() < 1e-12
    );
    // The script left the orientation out: the schema default w = 1 is the identity.
    let robot: PoseStamped = one(&r, "/robot_pose");
    assert_eq!(robot.pose.orientation.w, 1.0);
    assert_eq!(
        robot.pose.to_pose2().unwrap(),
        footsteps_core::Pose2::new(-2.0, 4.0, 0.0)
    );
    assert_eq!(
        one::<StringMsg>(&r, "/footsteps/state").data,
        "following leader"
    );
    assert!(one::<BoolMsg>(&r, "/footsteps/alarm").data);
}

#[test]
fn camera_images_info_and_png_agree() {
    let r = reader();
    let rgb: Image = one(&r, "/camera/color/image_raw");
    let depth: Image = one(&r, "/camera/aligned_depth_to_color/image_raw");
    let info: CameraInfo = one(&r, "/camera/color/camera_info");
    let frame = camera_frame(&rgb, &depth, &info).unwrap();
    assert_eq!(frame.rgb.get_pixel(1, 0).0, [3, 4, 5]);
    assert_eq!(frame.depth.get(3, 2), Some(0.5 + 0.25 * 11.0));
    assert_eq!(
        (
            frame.intrinsics.fx,
            frame.intrinsics.fy,
            frame.intrinsics.cx,
            frame.intrinsics.cy
        ),
        (2.0, 2.5, 2.0, 1.5)
    );
    let png: CompressedImage = one(&r, "/camera/color/image_raw/compressed");
    assert_eq!(png.to_rgb().unwrap(), frame.rgb);
}

#[test]
fn markers_and_transforms() {
    let r = reader();
    let m: MarkerArray = one(&r, "/footsteps/boxes");
    assert_eq!(m.markers.len(), 1);
    let k = &m.markers[0];
    assert_eq!(
        (k.ns.as_str(), k.id, k.marker_type, k.text.as_str()),
        ("people", 7, Marker::LINE_STRIP, "leader")
    );
    assert_eq!(k.points[1].x, 0.5);
    let tf: TFMessage = one(&r, "/tf");
    assert_eq!(tf.transforms[0].child_frame_id, "base_link");
    assert!((tf.transforms[0].transform.rotation.yaw().unwrap() - 0.5).abs() < 1e-12);
}

#[test]
fn the_stream_yields_every_topic_in_time_order() {
    let r = reader();
    let records: Vec<_> = r.messages(&[]).unwrap().map(|m| m.unwrap()).collect();
    assert_eq!(records.len(), 14);
    assert!(records.windows(2).all(|w| w[0].log_time <= w[1].log_time));
    assert!(matches!(records[0].message, Ros2Message::LaserScan(_)));
    assert!(matches!(
        records.last().map(|m| &m.message),
        Some(Ros2Message::TFMessage(_))
    ));
}
