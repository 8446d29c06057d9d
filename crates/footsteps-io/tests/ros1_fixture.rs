//! The ROS 1 reader on real data: a 5.5 s excerpt of the `general_tracking_moving_1` bag
//! (committed in `testdata/io/`), and the full bag when `FOOTSTEPS_ROS1_BAG` points at it.
#![allow(clippy::unwrap_used)]

use footsteps_core::{Pose2, Timestamp};
use footsteps_io::ros1::{Bag, BagMessage, BagWriter, MapMsg, Ros1Topics, TfParams, msgs};
use std::path::PathBuf;

fn fixture() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/io/tracking_moving_1_excerpt.bag")
}

/// Seconds after the real bag's first record where the excerpt starts and ends: the
/// annotated people tracks begin 18.07 s in.
const EXCERPT_S: (f64, f64) = (17.5, 23.0);

/// Writes the committed excerpt from the full bag:
/// `FOOTSTEPS_ROS1_BAG=/tmp/general_tracking_moving_1.bag cargo test -p footsteps-io
/// --test ros1_fixture -- --ignored make_excerpt`.
#[test]
#[ignore]
fn make_excerpt() {
    let source =
        std::env::var("FOOTSTEPS_ROS1_BAG").expect("set FOOTSTEPS_ROS1_BAG to the full bag");
    let bag = Bag::open(&source).unwrap();
    let (t0, _) = bag.time_range().unwrap();
    let (from, to) = (t0.add_secs(EXCERPT_S.0), t0.add_secs(EXCERPT_S.1));
    let mut writer = BagWriter::new(fixture());
    for c in bag.connections() {
        if [
            "/scan",
            "/odom",
            "/tf",
            "/ground_truth_people_tracks",
            "/map",
        ]
        .contains(&c.topic.as_str())
        {
            writer.add_connection(c.clone());
        }
    }
    // The 1984² map is cropped to its known area (4 MB -> 0.1 MB) and stamped at the start.
    let map_conn = bag
        .connections()
        .iter()
        .find(|c| c.topic == "/map")
        .unwrap()
        .id;
    let map = bag.raw_messages(&["/map"]).unwrap().remove(0);
    let full = msgs::decode_occupancy_grid(&map.data).unwrap();
    let g = &full.grid;
    let (x0, x1, y0, y1) = (823u32, 1182u32, 825u32, 1173u32);
    let mut cells = Vec::new();
    for iy in y0..y1 {
        for ix in x0..x1 {
            cells.push(g.value(ix, iy));
        }
    }
    let origin =
        g.world_from_grid * Pose2::new(x0 as f64 * g.resolution_m, y0 as f64 * g.resolution_m, 0.0);
    let cropped =
        footsteps_core::OccupancyGrid::new(g.resolution_m, origin, x1 - x0, y1 - y0, cells)
            .unwrap();
    let map_msg = MapMsg {
        stamp: full.stamp,
        frame_id: full.frame_id.clone(),
        grid: cropped,
    };
    writer
        .write(map_conn, from, &msgs::encode_occupancy_grid(0, &map_msg))
        .unwrap();
    for m in bag
        .raw_messages(&["/scan", "/odom", "/tf", "/ground_truth_people_tracks"])
        .unwrap()
    {
        if m.time >= from && m.time < to {
            writer.write(m.conn_id, m.time, &m.data).unwrap();
        }
    }
    writer.finish().unwrap();
}

#[test]
fn excerpt_yields_every_role_in_time_order() {
    let bag = Bag::open(fixture()).unwrap();
    let topics: Vec<String> = bag.topics().into_iter().map(|(t, _)| t).collect();
    assert_eq!(
        topics,
        [
            "/ground_truth_people_tracks",
            "/map",
            "/odom",
            "/scan",
            "/tf"
        ]
    );
    let mut last = Timestamp::from_nanos(i64::MIN);
    let (mut scans, mut odoms, mut tfs, mut people, mut maps) = (0, 0, 0, 0, 0);
    for record in bag.messages(&Ros1Topics::laser_dataset()).unwrap() {
        let record = record.unwrap();
        assert!(
            record.time >= last,
            "records out of order at {}",
            record.time
        );
        last = record.time;
        match record.message {
            BagMessage::Scan(s) => {
                scans += 1;
                assert_eq!(s.frame_id, "left_laser");
                assert_eq!(s.scan.len(), 768);
                assert!((s.scan.angle_min + 2.356_194).abs() < 1e-5);
                assert!((s.scan.angle(767) - 2.356_194).abs() < 1e-2);
                assert_eq!(s.scan.range_max, 11.0);
                assert!(s.scan.valid_points().count() > 100);
            }
            BagMessage::Odometry(o) => {
                odoms += 1;
                assert_eq!(
                    (o.frame_id.as_str(), o.child_frame_id.as_str()),
                    ("/odom", "/base_link")
                );
                assert!(o.odometry.pose.is_finite());
            }
            BagMessage::Tf(t) => tfs += t.len(),
            BagMessage::People(p) => {
                people += 1;
                assert_eq!(p.frame_id, None);
                assert_eq!(p.stamp, record.time);
                // The leader is track 1, 1 to 6 m from the left laser.
                assert!(p.people.iter().all(|q| q.position.norm() < 8.0));
            }
            BagMessage::Map(m) => {
                maps += 1;
                assert_eq!((m.grid.width, m.grid.height), (359, 348));
                assert!((m.grid.resolution_m - 0.05).abs() < 1e-6);
            }
            BagMessage::TfStatic(_) => unreachable!("no tf_static topic was asked for"),
        }
    }
    // 5.5 s at 7.5 Hz scans and 100 Hz odometry.
    assert!((38..=44).contains(&scans), "{scans} scans");
    assert!((500..=600).contains(&odoms), "{odoms} odometry messages");
    assert!(
        tfs > 1000 && people >= 10 && maps == 1,
        "{tfs} transforms, {people} people messages"
    );
}

#[test]
fn laser_pose_in_odom_is_odometry_times_the_mounting() {
    let bag = Bag::open(fixture()).unwrap();
    let tf = bag
        .tf_buffer(&Ros1Topics::default(), TfParams::default())
        .unwrap();
    assert_eq!(tf.parent_of("left_laser"), Some("base_link"));
    let odom_only = Ros1Topics {
        odom: Some("/odom".into()),
        ..Ros1Topics::none()
    };
    let odom = bag.messages(&odom_only).unwrap().nth(200).unwrap().unwrap();
    let BagMessage::Odometry(o) = odom.message else {
        panic!("not odometry")
    };
    let t = o.odometry.stamp;
    let odom_from_laser = tf.lookup_pose2("odom", "left_laser", t).unwrap();
    // base_link -> left_laser as recorded: (0.850326, 0.235214), yaw 2·atan2(0.359194, 0.933263).
    let mount = Pose2::new(
        0.850_326,
        0.235_214,
        2.0 * 0.359_193_894_f64.atan2(0.933_262_957),
    );
    let expected = o.odometry.pose * mount;
    assert!(
        odom_from_laser.position().distance(expected.position()) < 1e-3,
        "{odom_from_laser:?} vs {expected:?}"
    );
    assert!(footsteps_core::angle_diff(odom_from_laser.theta, expected.theta).abs() < 1e-3);
}

#[test]
fn full_bag_when_available() {
    let Ok(path) = std::env::var("FOOTSTEPS_ROS1_BAG") else {
        eprintln!("FOOTSTEPS_ROS1_BAG not set: skipping the full-bag check");
        return;
    };
    let bag = Bag::open(path).unwrap();
    let mut counts = [0usize; 3];
    for record in bag.messages(&Ros1Topics::laser_dataset()).unwrap() {
        match record.unwrap().message {
            BagMessage::Scan(_) => counts[0] += 1,
            BagMessage::Odometry(_) => counts[1] += 1,
            BagMessage::People(_) => counts[2] += 1,
            _ => {}
        }
    }
    assert_eq!(counts, [873, 11561, 153]);
}
