//! The bodies of the fuzz targets, shared by the libFuzzer binaries and the stable
//! `smoke` runner. Each takes arbitrary bytes and must return without panicking;
//! errors are the expected outcome for most inputs.

use footsteps_core::Timestamp;
use footsteps_io::mcap_log::{McapReader, Ros2Message};
use footsteps_io::ros1::{Bag, Ros1Topics, msgs};
use footsteps_io::ros2::{self, convert, msgs as m};

/// Exercises the conversions a decoded message feeds into.
fn convert_message(msg: &Ros2Message) {
    match msg {
        Ros2Message::LaserScan(s) => drop(s.to_core()),
        Ros2Message::Odometry(o) => drop(o.to_core()),
        Ros2Message::Image(i) => {
            drop(i.to_rgb());
            drop(i.to_depth());
        }
        Ros2Message::CompressedImage(c) => drop(c.to_rgb()),
        Ros2Message::CameraInfo(c) => drop(c.to_intrinsics()),
        Ros2Message::Twist(t) => drop(t.to_core()),
        Ros2Message::PoseStamped(p) => drop(p.pose.to_pose2()),
        Ros2Message::PoseWithCovarianceStamped(p) => drop(p.pose.pose.to_pose2()),
        Ros2Message::Path(p) => drop(p.to_poses()),
        _ => {}
    }
}

/// An MCAP file: container parsing, then every known message decoded and converted.
pub fn mcap(data: &[u8]) {
    let Ok(reader) = McapReader::from_bytes("fuzz.mcap".into(), data) else {
        return;
    };
    let Ok(messages) = reader.messages(&[]) else {
        return;
    };
    for record in messages.flatten() {
        convert_message(&record.message);
    }
}

/// One CDR payload; the first byte picks the message type.
pub fn cdr(data: &[u8]) {
    let Some((&which, payload)) = data.split_first() else {
        return;
    };
    match which % 12 {
        0 => drop(ros2::decode::<m::sensor_msgs::LaserScan>(payload).map(|s| s.to_core())),
        1 => drop(ros2::decode::<m::nav_msgs::Odometry>(payload).map(|o| o.to_core())),
        2 => {
            if let Ok(i) = ros2::decode::<m::sensor_msgs::Image>(payload) {
                drop(i.to_rgb());
                drop(i.to_depth());
            }
        }
        3 => drop(ros2::decode::<m::sensor_msgs::CompressedImage>(payload).map(|c| c.to_rgb())),
        4 => drop(ros2::decode::<m::sensor_msgs::CameraInfo>(payload).map(|c| c.to_intrinsics())),
        5 => drop(ros2::decode::<m::geometry_msgs::Twist>(payload).map(|t| t.to_core())),
        6 => drop(ros2::decode::<m::geometry_msgs::PoseWithCovarianceStamped>(
            payload,
        )),
        7 => drop(ros2::decode::<m::nav_msgs::Path>(payload).map(|p| p.to_poses())),
        8 => drop(ros2::decode::<m::visualization_msgs::MarkerArray>(payload)),
        9 => drop(ros2::decode::<m::std_msgs::StringMsg>(payload)),
        10 => drop(ros2::decode::<m::tf2_msgs::TFMessage>(payload)),
        _ => {
            // An image triple: the sizes must be checked against each other.
            let third = payload.len() / 3;
            let (a, rest) = payload.split_at(third);
            let (b, c) = rest.split_at(third);
            if let (Ok(rgb), Ok(depth), Ok(info)) = (
                ros2::decode::<m::sensor_msgs::Image>(a),
                ros2::decode::<m::sensor_msgs::Image>(b),
                ros2::decode::<m::sensor_msgs::CameraInfo>(c),
            ) {
                drop(convert::camera_frame(&rgb, &depth, &info));
            }
        }
    }
}

/// One ROS 1 serialised message; the first byte picks the type.
pub fn ros1_message(data: &[u8]) {
    let Some((&which, payload)) = data.split_first() else {
        return;
    };
    match which % 7 {
        0 => drop(msgs::decode_laser_scan(payload)),
        1 => drop(msgs::decode_odometry(payload)),
        2 => drop(msgs::decode_tf_message(payload)),
        3 => drop(msgs::decode_occupancy_grid(payload)),
        4 => drop(msgs::decode_leg_tracker_person(payload, Timestamp::ZERO)),
        5 => drop(msgs::decode_leg_tracker_person_array(payload)),
        _ => drop(msgs::decode_people_msgs_people(payload)),
    }
}

/// A whole ROS 1 bag (written to `path` first: the reader maps files).
pub fn ros1_bag(data: &[u8], path: &std::path::Path) {
    if std::fs::write(path, data).is_err() {
        return;
    }
    let Ok(bag) = Bag::open(path) else { return };
    let topics = Ros1Topics::laser_dataset().present_in(&bag);
    if let Ok(messages) = bag.messages(&topics) {
        messages.for_each(drop);
    }
}
