//! The ROS 1 messages footsteps reads from bags, decoded by hand from their serialised
//! bytes (layouts from the connection records' `message_definition`), and encoders for
//! the same layouts (used to write fixtures and tests).

use super::error::WireError;
use super::geometry::{Quaternion, Transform3};
use super::wire::{WireReader, WireWriter};
use footsteps_core::{LaserScan, OccupancyGrid, Odometry, Point2, Pose2, Timestamp, Twist};

/// ROS type name of `sensor_msgs/LaserScan`.
pub const LASER_SCAN: &str = "sensor_msgs/LaserScan";
/// ROS type name of `nav_msgs/Odometry`.
pub const ODOMETRY: &str = "nav_msgs/Odometry";
/// ROS type name of `tf2_msgs/TFMessage`.
pub const TF_MESSAGE: &str = "tf2_msgs/TFMessage";
/// The pre-tf2 name of the same layout, `tf/tfMessage`.
pub const TF_MESSAGE_LEGACY: &str = "tf/tfMessage";
/// ROS type name of `nav_msgs/OccupancyGrid`.
pub const OCCUPANCY_GRID: &str = "nav_msgs/OccupancyGrid";
/// `leg_tracker/Person`: one person per message, `Pose pose, uint32 id`, no header.
pub const LEG_TRACKER_PERSON: &str = "leg_tracker/Person";
/// `leg_tracker/PersonArray`: `Header header, Person[] people`.
pub const LEG_TRACKER_PERSON_ARRAY: &str = "leg_tracker/PersonArray";
/// `people_msgs/People`: `Header header, people_msgs/Person[] people` (named people).
pub const PEOPLE_MSGS_PEOPLE: &str = "people_msgs/People";

/// `std_msgs/Header`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Header {
    /// Sequence number.
    pub seq: u32,
    /// Time the data is valid at.
    pub stamp: Timestamp,
    /// The frame the data is expressed in (as written: may start with `/`).
    pub frame_id: String,
}

/// A laser scan with the frame it was taken in.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanMsg {
    /// The scan's header frame (the LIDAR frame ⟨L⟩).
    pub frame_id: String,
    /// The scan; `stamp` is the header stamp.
    pub scan: LaserScan,
    /// Per-beam intensities (empty when the sensor gives none).
    pub intensities: Vec<f32>,
}

/// Wheel odometry with its frames.
#[derive(Debug, Clone, PartialEq)]
pub struct OdometryMsg {
    /// The fixed frame the pose lives in (e.g. `odom`).
    pub frame_id: String,
    /// The moving frame the pose places (e.g. `base_link`); the twist is in this frame.
    pub child_frame_id: String,
    /// The planar odometry: `pose` is `odom_from_robot`, yaw from the quaternion.
    pub odometry: Odometry,
}

/// One `geometry_msgs/TransformStamped`.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformStamped {
    /// When the transform holds.
    pub stamp: Timestamp,
    /// The parent frame (header `frame_id`).
    pub parent_frame: String,
    /// The child frame.
    pub child_frame: String,
    /// `parent_from_child`.
    pub transform: Transform3,
}

impl TransformStamped {
    /// The translation (m).
    pub fn translation(&self) -> [f64; 3] {
        self.transform.translation
    }

    /// The yaw of the rotation (rad).
    pub fn yaw(&self) -> f64 {
        self.transform.rotation.yaw()
    }
}

/// An occupancy grid with its frame.
#[derive(Debug, Clone, PartialEq)]
pub struct MapMsg {
    /// The header stamp.
    pub stamp: Timestamp,
    /// The frame the grid's origin is given in (e.g. `map`).
    pub frame_id: String,
    /// The grid (`world_from_grid` is the origin pose, yaw from its quaternion).
    pub grid: OccupancyGrid,
}

/// One tracked person from a ground-truth or tracker topic.
#[derive(Debug, Clone, PartialEq)]
pub struct PersonTrack {
    /// Track identity: the `id` of `leg_tracker`, or for `people_msgs` the person's name
    /// parsed as an integer (names that are not integers get a stable FNV-1a hash).
    pub id: u64,
    /// Position in the message's frame (m); z is dropped.
    pub position: Point2,
}

/// The people seen at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct PeopleMsg {
    /// The header stamp, or the bag record's time for header-less `leg_tracker/Person`.
    pub stamp: Timestamp,
    /// The header frame; `None` for `leg_tracker/Person`, which has no header (in the
    /// `general_tracking_moving_1` bag its positions are in the laser frame `left_laser`,
    /// as its companion `/visualization_marker` messages show).
    pub frame_id: Option<String>,
    /// The people.
    pub people: Vec<PersonTrack>,
}

/// Removes a leading `/` from a frame name: ROS 1 bags mix `/odom` and `odom`.
pub fn normalize_frame(frame: &str) -> &str {
    frame.trim_start_matches('/')
}

fn header(r: &mut WireReader<'_>) -> Result<Header, WireError> {
    Ok(Header {
        seq: r.u32("header.seq")?,
        stamp: r.time("header.stamp")?,
        frame_id: r.string("header.frame_id")?,
    })
}

fn write_header(w: &mut WireWriter, h: &Header) {
    w.u32(h.seq);
    w.time(h.stamp);
    w.string(&h.frame_id);
}

fn point(r: &mut WireReader<'_>, field: &'static str) -> Result<[f64; 3], WireError> {
    r.f64_fixed::<3>(field)
}

fn quaternion(r: &mut WireReader<'_>, field: &'static str) -> Result<Quaternion, WireError> {
    let [x, y, z, w] = r.f64_fixed::<4>(field)?;
    Ok(Quaternion { x, y, z, w })
}

fn write_quaternion(w: &mut WireWriter, q: &Quaternion) {
    for v in [q.x, q.y, q.z, q.w] {
        w.f64(v);
    }
}

/// The unit quaternion of an orientation field, rejecting zero or non-finite ones.
fn unit(q: Quaternion, field: &str) -> Result<Quaternion, WireError> {
    q.normalized()
        .ok_or_else(|| WireError::Invalid(format!("{field} quaternion {q:?} has no direction")))
}

/// Decodes `sensor_msgs/LaserScan`.
pub fn decode_laser_scan(data: &[u8]) -> Result<ScanMsg, WireError> {
    let mut r = WireReader::new(data);
    let h = header(&mut r)?;
    let angle_min = r.f32("angle_min")? as f64;
    let _angle_max = r.f32("angle_max")?;
    let angle_increment = r.f32("angle_increment")? as f64;
    let _time_increment = r.f32("time_increment")?;
    let _scan_time = r.f32("scan_time")?;
    let range_min = r.f32("range_min")? as f64;
    let range_max = r.f32("range_max")? as f64;
    let ranges = r.f32_vec("ranges")?;
    let intensities = r.f32_vec("intensities")?;
    r.finish()?;
    let scan = LaserScan {
        stamp: h.stamp,
        angle_min,
        angle_increment,
        range_min,
        range_max,
        ranges,
    };
    scan.validate()
        .map_err(|e| WireError::Invalid(e.to_string()))?;
    Ok(ScanMsg {
        frame_id: h.frame_id,
        scan,
        intensities,
    })
}

/// Encodes `sensor_msgs/LaserScan` (time_increment and scan_time are written as 0).
pub fn encode_laser_scan(seq: u32, msg: &ScanMsg) -> Vec<u8> {
    let mut w = WireWriter::new();
    let s = &msg.scan;
    write_header(
        &mut w,
        &Header {
            seq,
            stamp: s.stamp,
            frame_id: msg.frame_id.clone(),
        },
    );
    w.f32(s.angle_min as f32);
    w.f32(s.angle(s.len().saturating_sub(1)) as f32);
    w.f32(s.angle_increment as f32);
    w.f32(0.0);
    w.f32(0.0);
    w.f32(s.range_min as f32);
    w.f32(s.range_max as f32);
    w.f32_slice(&s.ranges);
    w.f32_slice(&msg.intensities);
    w.into_bytes()
}

/// Picks the planar (x, y, θ) block out of a row-major 6×6 (x, y, z, roll, pitch, yaw)
/// covariance.
fn planar_covariance(c: &[f64; 36]) -> [[f64; 3]; 3] {
    let idx = [0, 1, 5];
    let mut out = [[0.0; 3]; 3];
    for (i, &a) in idx.iter().enumerate() {
        for (j, &b) in idx.iter().enumerate() {
            out[i][j] = c[a * 6 + b];
        }
    }
    out
}

/// Picks the (v = linear.x, ω = angular.z) block out of a 6×6 twist covariance.
fn unicycle_covariance(c: &[f64; 36]) -> [[f64; 2]; 2] {
    [[c[0], c[5]], [c[30], c[35]]]
}

/// Decodes `nav_msgs/Odometry`.
pub fn decode_odometry(data: &[u8]) -> Result<OdometryMsg, WireError> {
    let mut r = WireReader::new(data);
    let h = header(&mut r)?;
    let child_frame_id = r.string("child_frame_id")?;
    let position = point(&mut r, "pose.pose.position")?;
    let orientation = quaternion(&mut r, "pose.pose.orientation")?;
    let pose_cov = r.f64_fixed::<36>("pose.covariance")?;
    let linear = point(&mut r, "twist.twist.linear")?;
    let angular = point(&mut r, "twist.twist.angular")?;
    let twist_cov = r.f64_fixed::<36>("twist.covariance")?;
    r.finish()?;
    let q = unit(orientation, "pose.pose.orientation")?;
    let mut odometry = Odometry::new(
        h.stamp,
        Pose2::new(position[0], position[1], q.yaw()),
        Twist::new(linear[0], angular[2]),
    );
    odometry.pose_covariance = planar_covariance(&pose_cov);
    odometry.twist_covariance = unicycle_covariance(&twist_cov);
    odometry
        .validate()
        .map_err(|e| WireError::Invalid(e.to_string()))?;
    Ok(OdometryMsg {
        frame_id: h.frame_id,
        child_frame_id,
        odometry,
    })
}

/// Encodes `nav_msgs/Odometry` (z = 0, the planar covariances placed in their 6×6 slots).
pub fn encode_odometry(seq: u32, msg: &OdometryMsg) -> Vec<u8> {
    let mut w = WireWriter::new();
    let o = &msg.odometry;
    write_header(
        &mut w,
        &Header {
            seq,
            stamp: o.stamp,
            frame_id: msg.frame_id.clone(),
        },
    );
    w.string(&msg.child_frame_id);
    for v in [o.pose.x, o.pose.y, 0.0] {
        w.f64(v);
    }
    write_quaternion(&mut w, &Quaternion::from_yaw(o.pose.theta));
    let mut pc = [0.0; 36];
    let idx = [0, 1, 5];
    for (i, &a) in idx.iter().enumerate() {
        for (j, &b) in idx.iter().enumerate() {
            pc[a * 6 + b] = o.pose_covariance[i][j];
        }
    }
    pc.iter().for_each(|v| w.f64(*v));
    for v in [o.twist.v, 0.0, 0.0, 0.0, 0.0, o.twist.omega] {
        w.f64(v);
    }
    let mut tc = [0.0; 36];
    tc[0] = o.twist_covariance[0][0];
    tc[5] = o.twist_covariance[0][1];
    tc[30] = o.twist_covariance[1][0];
    tc[35] = o.twist_covariance[1][1];
    tc.iter().for_each(|v| w.f64(*v));
    w.into_bytes()
}

/// Decodes `tf2_msgs/TFMessage` (and the identical `tf/tfMessage`).
pub fn decode_tf_message(data: &[u8]) -> Result<Vec<TransformStamped>, WireError> {
    let mut r = WireReader::new(data);
    // The smallest TransformStamped: 16 header bytes, 4 for an empty child name, 56 of numbers.
    let n = r.count("transforms", 76)?;
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let h = header(&mut r)?;
        let child = r.string("child_frame_id")?;
        let translation = point(&mut r, "transform.translation")?;
        let rotation = unit(
            quaternion(&mut r, "transform.rotation")?,
            "transform.rotation",
        )?;
        let transform = Transform3 {
            translation,
            rotation,
        };
        if !transform.is_finite() {
            return Err(WireError::Invalid(format!(
                "transform {} -> {child} is not finite",
                h.frame_id
            )));
        }
        out.push(TransformStamped {
            stamp: h.stamp,
            parent_frame: h.frame_id,
            child_frame: child,
            transform,
        });
    }
    r.finish()?;
    Ok(out)
}

/// Encodes `tf2_msgs/TFMessage`.
pub fn encode_tf_message(transforms: &[TransformStamped]) -> Vec<u8> {
    let mut w = WireWriter::new();
    w.u32(transforms.len() as u32);
    for t in transforms {
        write_header(
            &mut w,
            &Header {
                seq: 0,
                stamp: t.stamp,
                frame_id: t.parent_frame.clone(),
            },
        );
        w.string(&t.child_frame);
        t.transform.translation.iter().for_each(|v| w.f64(*v));
        write_quaternion(&mut w, &t.transform.rotation);
    }
    w.into_bytes()
}

/// Decodes `nav_msgs/OccupancyGrid`.
pub fn decode_occupancy_grid(data: &[u8]) -> Result<MapMsg, WireError> {
    let mut r = WireReader::new(data);
    let h = header(&mut r)?;
    let _map_load_time = r.time("info.map_load_time")?;
    let resolution = r.f32("info.resolution")? as f64;
    let width = r.u32("info.width")?;
    let height = r.u32("info.height")?;
    let origin = point(&mut r, "info.origin.position")?;
    let q = unit(
        quaternion(&mut r, "info.origin.orientation")?,
        "info.origin.orientation",
    )?;
    let n = r.count("data", 1)?;
    let cells: Vec<i8> = r.bytes(n, "data")?.iter().map(|&b| b as i8).collect();
    r.finish()?;
    let grid = OccupancyGrid::new(
        resolution,
        Pose2::new(origin[0], origin[1], q.yaw()),
        width,
        height,
        cells,
    )
    .map_err(|e| WireError::Invalid(e.to_string()))?;
    Ok(MapMsg {
        stamp: h.stamp,
        frame_id: h.frame_id,
        grid,
    })
}

/// Encodes `nav_msgs/OccupancyGrid` (map_load_time = the stamp).
pub fn encode_occupancy_grid(seq: u32, msg: &MapMsg) -> Vec<u8> {
    let mut w = WireWriter::new();
    write_header(
        &mut w,
        &Header {
            seq,
            stamp: msg.stamp,
            frame_id: msg.frame_id.clone(),
        },
    );
    let g = &msg.grid;
    w.time(msg.stamp);
    w.f32(g.resolution_m as f32);
    w.u32(g.width);
    w.u32(g.height);
    for v in [g.world_from_grid.x, g.world_from_grid.y, 0.0] {
        w.f64(v);
    }
    write_quaternion(&mut w, &Quaternion::from_yaw(g.world_from_grid.theta));
    w.u32(g.cells.len() as u32);
    w.bytes(&g.cells.iter().map(|&c| c as u8).collect::<Vec<u8>>());
    w.into_bytes()
}

fn leg_tracker_person(r: &mut WireReader<'_>) -> Result<PersonTrack, WireError> {
    let position = point(r, "pose.position")?;
    // The orientation is not used: the annotated tracks leave it all zero.
    let _orientation = quaternion(r, "pose.orientation")?;
    let id = r.u32("id")?;
    if !(position[0].is_finite() && position[1].is_finite()) {
        return Err(WireError::Invalid(format!(
            "person {id} position {position:?} is not finite"
        )));
    }
    Ok(PersonTrack {
        id: id as u64,
        position: Point2::new(position[0], position[1]),
    })
}

/// Decodes `leg_tracker/Person`; it has no header, so `record_time` becomes the stamp.
pub fn decode_leg_tracker_person(
    data: &[u8],
    record_time: Timestamp,
) -> Result<PeopleMsg, WireError> {
    let mut r = WireReader::new(data);
    let person = leg_tracker_person(&mut r)?;
    r.finish()?;
    Ok(PeopleMsg {
        stamp: record_time,
        frame_id: None,
        people: vec![person],
    })
}

/// Encodes `leg_tracker/Person` (identity orientation).
pub fn encode_leg_tracker_person(person: &PersonTrack) -> Vec<u8> {
    let mut w = WireWriter::new();
    for v in [person.position.x, person.position.y, 0.0] {
        w.f64(v);
    }
    write_quaternion(&mut w, &Quaternion::IDENTITY);
    w.u32(person.id as u32);
    w.into_bytes()
}

/// Decodes `leg_tracker/PersonArray`.
pub fn decode_leg_tracker_person_array(data: &[u8]) -> Result<PeopleMsg, WireError> {
    let mut r = WireReader::new(data);
    let h = header(&mut r)?;
    let n = r.count("people", 60)?;
    let people = (0..n)
        .map(|_| leg_tracker_person(&mut r))
        .collect::<Result<Vec<_>, _>>()?;
    r.finish()?;
    Ok(PeopleMsg {
        stamp: h.stamp,
        frame_id: Some(h.frame_id),
        people,
    })
}

/// A stable 64-bit id for a person's name: the integer itself when the name is one,
/// else FNV-1a of its bytes (deterministic across runs and machines).
pub fn id_from_name(name: &str) -> u64 {
    if let Ok(n) = name.trim().parse::<u64>() {
        return n;
    }
    name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Decodes `people_msgs/People`.
pub fn decode_people_msgs_people(data: &[u8]) -> Result<PeopleMsg, WireError> {
    let mut r = WireReader::new(data);
    let h = header(&mut r)?;
    // name (4) + position (24) + velocity (24) + reliability (8) + two empty arrays (8).
    let n = r.count("people", 68)?;
    let mut people = Vec::with_capacity(n);
    for _ in 0..n {
        let name = r.string("people.name")?;
        let position = point(&mut r, "people.position")?;
        let _velocity = point(&mut r, "people.velocity")?;
        let _reliability = r.f64("people.reliability")?;
        for field in ["people.tagnames", "people.tags"] {
            let k = r.count("people.tags", 4)?;
            for _ in 0..k {
                r.string(if field == "people.tags" {
                    "people.tags"
                } else {
                    "people.tagnames"
                })?;
            }
        }
        if !(position[0].is_finite() && position[1].is_finite()) {
            return Err(WireError::Invalid(format!(
                "person `{name}` position {position:?} is not finite"
            )));
        }
        people.push(PersonTrack {
            id: id_from_name(&name),
            position: Point2::new(position[0], position[1]),
        });
    }
    r.finish()?;
    Ok(PeopleMsg {
        stamp: h.stamp,
        frame_id: Some(h.frame_id),
        people,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn scan() -> ScanMsg {
        ScanMsg {
            frame_id: "left_laser".into(),
            scan: LaserScan {
                stamp: Timestamp::from_nanos(1_403_024_474_695_328_700),
                angle_min: -2.356_194_5,
                angle_increment: 0.006_135_923,
                range_min: 0.03,
                range_max: 11.0,
                ranges: vec![1.0, f32::NAN, f32::INFINITY, 10.5],
            },
            intensities: vec![],
        }
    }

    #[test]
    fn laser_scan_round_trips_with_its_frame() {
        let m = scan();
        let back = decode_laser_scan(&encode_laser_scan(3, &m)).unwrap();
        assert_eq!(back.frame_id, "left_laser");
        assert_eq!(back.scan.stamp, m.scan.stamp);
        assert_eq!(back.scan.ranges[0], 1.0);
        assert!(back.scan.ranges[1].is_nan());
        assert!((back.scan.angle_increment - m.scan.angle_increment).abs() < 1e-7);
    }

    #[test]
    fn odometry_yaw_and_covariances_survive_encoding() {
        let mut o = Odometry::new(
            Timestamp::from_nanos(5),
            Pose2::new(37.7, 0.11, 2.2),
            Twist::new(0.4, -0.1),
        );
        o.pose_covariance[2][2] = 0.01;
        o.pose_covariance[0][1] = 0.002;
        o.twist_covariance[1][1] = 0.03;
        let msg = OdometryMsg {
            frame_id: "/odom".into(),
            child_frame_id: "/base_link".into(),
            odometry: o.clone(),
        };
        let back = decode_odometry(&encode_odometry(1, &msg)).unwrap();
        assert!((back.odometry.pose.theta - 2.2).abs() < 1e-12);
        assert_eq!(back.odometry.pose_covariance, o.pose_covariance);
        assert_eq!(back.odometry.twist_covariance, o.twist_covariance);
        assert_eq!(back.odometry.twist, o.twist);
    }

    #[test]
    fn truncated_scan_names_the_field() {
        let bytes = encode_laser_scan(0, &scan());
        let err = decode_laser_scan(&bytes[..bytes.len() - 3]).unwrap_err();
        assert!(
            matches!(
                err,
                WireError::Truncated {
                    field: "ranges",
                    ..
                } | WireError::Truncated {
                    field: "intensities",
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn an_odometry_read_as_a_scan_is_rejected() {
        let msg = OdometryMsg {
            frame_id: "odom".into(),
            child_frame_id: "base_link".into(),
            odometry: Odometry::new(Timestamp::ZERO, Pose2::IDENTITY, Twist::ZERO),
        };
        assert!(decode_laser_scan(&encode_odometry(0, &msg)).is_err());
    }

    #[test]
    fn zero_quaternion_in_tf_is_an_error_not_a_guess() {
        let mut t = TransformStamped {
            stamp: Timestamp::ZERO,
            parent_frame: "a".into(),
            child_frame: "b".into(),
            transform: Transform3::IDENTITY,
        };
        t.transform.rotation = Quaternion::new(0.0, 0.0, 0.0, 0.0);
        let err = decode_tf_message(&encode_tf_message(&[t])).unwrap_err();
        assert!(err.to_string().contains("transform.rotation"), "{err}");
    }

    #[test]
    fn names_become_stable_ids() {
        assert_eq!(id_from_name("17"), 17);
        assert_eq!(id_from_name("alice"), id_from_name("alice"));
        assert_ne!(id_from_name("alice"), id_from_name("bob"));
    }
}
