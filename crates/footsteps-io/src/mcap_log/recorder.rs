//! The run recorder the CLI's `sim`, `demo` and `replay` commands call with
//! `--record FILE.mcap`: everything a run produces, as ROS 2 messages that Foxglove
//! shows as is (3D panel: fixed frame = [`RecorderFrames::fixed`], `map`).

use super::error::McapLogError;
use super::writer::{McapWriter, OfferedQos};
use crate::ros2::msgs::geometry_msgs::{PoseStamped, PoseWithCovarianceStamped, Twist};
use crate::ros2::msgs::nav_msgs::{Odometry, Path};
use crate::ros2::msgs::sensor_msgs::{CameraInfo, Image, LaserScan};
use crate::ros2::msgs::std_msgs::{BoolMsg, StringMsg};
use crate::ros2::msgs::tf2_msgs::TFMessage;
use crate::ros2::msgs::visualization_msgs::MarkerArray;
use footsteps_core as core;
use footsteps_core::{CameraFrame, PersonObservations, Point2, Pose2, Timestamp};
use std::path::Path as FsPath;

/// Topic names of a recording. Defaults follow ROS conventions (`/scan`, `/odom`,
/// `/cmd_vel`, `/tf`) and put footsteps' own outputs under `/footsteps/`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecorderTopics {
    /// `sensor_msgs/LaserScan`. Default `/scan`.
    pub scan: String,
    /// `nav_msgs/Odometry`. Default `/odom`.
    pub odom: String,
    /// `visualization_msgs/MarkerArray` of the camera's person boxes. Default `/footsteps/boxes`.
    pub boxes: String,
    /// `geometry_msgs/PoseWithCovarianceStamped` leader estimate. Default `/footsteps/leader`.
    pub leader: String,
    /// `nav_msgs/Path` of the leader's footsteps. Default `/footsteps/path`.
    pub path: String,
    /// `visualization_msgs/MarkerArray` of every tracked person. Default
    /// `/footsteps/tracked_people`.
    pub tracked_people: String,
    /// `geometry_msgs/PoseStamped` robot pose estimate. Default `/footsteps/robot_pose`.
    pub robot_pose: String,
    /// `geometry_msgs/PoseStamped` true robot pose (simulation). Default `/ground_truth/robot_pose`.
    pub ground_truth_robot: String,
    /// `geometry_msgs/PoseStamped` true leader pose. Default `/ground_truth/leader_pose`.
    pub ground_truth_leader: String,
    /// Prefix of the `geometry_msgs/PoseStamped` true pose of each other person: person
    /// `n` is on `{prefix}/{n}`. Default `/ground_truth/people`.
    pub ground_truth_people: String,
    /// `geometry_msgs/Twist` wheel commands. Default `/cmd_vel`.
    pub cmd_vel: String,
    /// `std_msgs/String` events (leader lost, fault, ...). Default `/footsteps/events`.
    pub events: String,
    /// `std_msgs/String` state machine state. Default `/footsteps/state`.
    pub state: String,
    /// `std_msgs/Bool` alarm (leader too far). Default `/footsteps/alarm`.
    pub alarm: String,
    /// `tf2_msgs/TFMessage` moving transforms. Default `/tf`.
    pub tf: String,
    /// `tf2_msgs/TFMessage` fixed transforms, written once. Default `/tf_static`.
    pub tf_static: String,
    /// `sensor_msgs/Image` colour frames. Default `/camera/color/image_raw`.
    pub image: String,
    /// `sensor_msgs/Image` aligned depth. Default `/camera/aligned_depth_to_color/image_raw`.
    pub depth: String,
    /// `sensor_msgs/CameraInfo`. Default `/camera/color/camera_info`.
    pub camera_info: String,
}

impl Default for RecorderTopics {
    fn default() -> Self {
        Self {
            scan: "/scan".into(),
            odom: "/odom".into(),
            boxes: "/footsteps/boxes".into(),
            leader: "/footsteps/leader".into(),
            path: "/footsteps/path".into(),
            tracked_people: "/footsteps/tracked_people".into(),
            robot_pose: "/footsteps/robot_pose".into(),
            ground_truth_robot: "/ground_truth/robot_pose".into(),
            ground_truth_leader: "/ground_truth/leader_pose".into(),
            ground_truth_people: "/ground_truth/people".into(),
            cmd_vel: "/cmd_vel".into(),
            events: "/footsteps/events".into(),
            state: "/footsteps/state".into(),
            alarm: "/footsteps/alarm".into(),
            tf: "/tf".into(),
            tf_static: "/tf_static".into(),
            image: "/camera/color/image_raw".into(),
            depth: "/camera/aligned_depth_to_color/image_raw".into(),
            camera_info: "/camera/color/camera_info".into(),
        }
    }
}

/// Frame names and the fixed mountings of the sensors on the robot. The recorded `/tf`
/// tree is REP-105's: `fixed → odom → robot → lidar → camera`, with `fixed → odom` from
/// the pose estimate, `odom → robot` from the odometry, the mountings on `/tf_static`,
/// and (in simulation) the true poses as frames of their own, `fixed → {truth}/robot`
/// and `fixed → {truth}/leader`, so that no frame has two parents.
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderFrames {
    /// The fixed frame poses and paths are given in: ⟨W⟩, the map. Default `map`. When
    /// it is the odometry frame itself (a replay without a map), no `fixed → odom`
    /// transform is written.
    pub fixed: String,
    /// The odometry frame. Default `odom`.
    pub odom: String,
    /// The robot base. Default `base_link`.
    pub robot: String,
    /// The LIDAR frame ⟨L⟩. Default `laser`.
    pub lidar: String,
    /// The camera's optical frame ⟨C⟩. Default `camera_optical`.
    pub camera: String,
    /// The prefix of the ground-truth frames. Default `truth`.
    pub truth: String,
    /// `robot_from_lidar`, the LIDAR's planar mounting. Default identity.
    pub robot_from_lidar: Pose2,
    /// `lidar_from_camera`, the calibrated extrinsic. Default: a forward camera at the LIDAR.
    pub lidar_from_camera: core::Isometry3,
}

impl Default for RecorderFrames {
    fn default() -> Self {
        Self {
            fixed: "map".into(),
            odom: "odom".into(),
            robot: "base_link".into(),
            lidar: "laser".into(),
            camera: "camera_optical".into(),
            truth: "truth".into(),
            robot_from_lidar: Pose2::IDENTITY,
            lidar_from_camera: core::Isometry3::forward_camera([0.0; 3], 0.0),
        }
    }
}

/// Options of a [`Recorder`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RecorderConfig {
    /// Topic names.
    pub topics: RecorderTopics,
    /// Frame names and mountings.
    pub frames: RecorderFrames,
    /// Whether [`Recorder::camera`] writes raw colour and depth images (about 1.5 MB per
    /// 640×480 frame: off by default; boxes and CameraInfo are always written).
    pub record_images: bool,
}

/// What a finished recording holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecordingSummary {
    /// Messages written.
    pub messages: u64,
    /// Colour and depth images written (0 without `record_images` or without camera
    /// frames).
    pub images: u64,
}

/// Records a run into an MCAP file. Methods take footsteps types and write the matching
/// ROS 2 messages; call them as the run produces data (any order, times need not be
/// monotonic: readers sort by log time), then [`Recorder::finish`].
#[derive(Debug)]
pub struct Recorder {
    writer: McapWriter,
    config: RecorderConfig,
    static_written: bool,
    /// The latest odometry pose `odom_from_robot`, for `fixed → odom`.
    last_odom: Option<Pose2>,
    images: u64,
}

/// Rotation matrix to quaternion.
fn quaternion_of(r: &[[f64; 3]; 3]) -> crate::ros2::msgs::geometry_msgs::Quaternion {
    crate::ros2::msgs::geometry_msgs::Quaternion::from_rotation(r)
}

impl Recorder {
    /// Creates the file.
    pub fn create(path: impl AsRef<FsPath>, config: RecorderConfig) -> Result<Self, McapLogError> {
        let mut writer = McapWriter::create(path)?;
        let t = &config.topics;
        writer.offer(&t.tf_static, OfferedQos::TransientLocal);
        for sensor in [&t.scan, &t.odom, &t.image, &t.depth, &t.camera_info] {
            writer.offer(sensor, OfferedQos::BestEffort);
        }
        Ok(Self {
            writer,
            config,
            static_written: false,
            last_odom: None,
            images: 0,
        })
    }

    /// The file being written.
    pub fn file(&self) -> &FsPath {
        self.writer.path()
    }

    /// The configuration.
    pub fn config(&self) -> &RecorderConfig {
        &self.config
    }

    /// Writes the sensor mountings on `/tf_static` once, at the first message's time.
    fn statics(&mut self, stamp: Timestamp) -> Result<(), McapLogError> {
        if self.static_written {
            return Ok(());
        }
        self.static_written = true;
        let f = &self.config.frames;
        let mut tf = TFMessage::from_pose2(stamp, &f.robot, &f.lidar, f.robot_from_lidar);
        let c = &f.lidar_from_camera;
        let mut cam = TFMessage::from_pose2(stamp, &f.lidar, &f.camera, Pose2::IDENTITY)
            .transforms
            .remove(0);
        cam.transform.translation.x = c.translation[0];
        cam.transform.translation.y = c.translation[1];
        cam.transform.translation.z = c.translation[2];
        cam.transform.rotation = quaternion_of(&c.rotation);
        tf.transforms.push(cam);
        let topic = self.config.topics.tf_static.clone();
        self.writer.write(&topic, stamp, &tf)
    }

    /// A LIDAR scan (in the LIDAR frame).
    pub fn scan(&mut self, scan: &core::LaserScan) -> Result<(), McapLogError> {
        self.statics(scan.stamp)?;
        let msg = LaserScan::from_core(scan, &self.config.frames.lidar);
        let topic = self.config.topics.scan.clone();
        self.writer.write(&topic, scan.stamp, &msg)
    }

    /// Wheel odometry (`odom_from_robot`), also published as the `odom → robot` transform.
    pub fn odometry(&mut self, odom: &core::Odometry) -> Result<(), McapLogError> {
        self.statics(odom.stamp)?;
        self.last_odom = Some(odom.pose);
        let f = &self.config.frames;
        let msg = Odometry::from_core(odom, &f.odom, &f.robot);
        let tf = TFMessage::from_pose2(odom.stamp, &f.odom, &f.robot, odom.pose);
        let (odom_topic, tf_topic) = (
            self.config.topics.odom.clone(),
            self.config.topics.tf.clone(),
        );
        self.writer.write(&odom_topic, odom.stamp, &msg)?;
        self.writer.write(&tf_topic, odom.stamp, &tf)
    }

    /// The robot's pose estimate `fixed_from_robot`, also published as the
    /// `fixed → odom` transform that puts the odometry's robot there (once odometry
    /// has been recorded, and unless the fixed frame is the odometry frame).
    pub fn robot_pose(
        &mut self,
        stamp: Timestamp,
        fixed_from_robot: Pose2,
    ) -> Result<(), McapLogError> {
        self.statics(stamp)?;
        let f = &self.config.frames;
        let msg = PoseStamped::from_pose2(stamp, &f.fixed, fixed_from_robot);
        let tf = self
            .last_odom
            .filter(|_| f.fixed != f.odom)
            .map(|odom_from_robot| {
                let fixed_from_odom = fixed_from_robot.compose(odom_from_robot.inverse());
                TFMessage::from_pose2(stamp, &f.fixed, &f.odom, fixed_from_odom)
            });
        let (pose_topic, tf_topic) = (
            self.config.topics.robot_pose.clone(),
            self.config.topics.tf.clone(),
        );
        self.writer.write(&pose_topic, stamp, &msg)?;
        match tf {
            Some(tf) => self.writer.write(&tf_topic, stamp, &tf),
            None => Ok(()),
        }
    }

    /// A truth frame `fixed → {truth}/{name}` on `/tf`.
    fn truth_frame(
        &mut self,
        stamp: Timestamp,
        name: &str,
        pose: Pose2,
    ) -> Result<(), McapLogError> {
        let f = &self.config.frames;
        let child = format!("{}/{name}", f.truth);
        let tf = TFMessage::from_pose2(stamp, &f.fixed, &child, pose);
        let topic = self.config.topics.tf.clone();
        self.writer.write(&topic, stamp, &tf)
    }

    /// The true robot pose (simulation), in the fixed frame; also the frame
    /// `{truth}/{robot}`.
    pub fn ground_truth_robot(
        &mut self,
        stamp: Timestamp,
        fixed_from_robot: Pose2,
    ) -> Result<(), McapLogError> {
        let msg = PoseStamped::from_pose2(stamp, &self.config.frames.fixed, fixed_from_robot);
        let topic = self.config.topics.ground_truth_robot.clone();
        self.writer.write(&topic, stamp, &msg)?;
        let robot = self.config.frames.robot.clone();
        self.truth_frame(stamp, &robot, fixed_from_robot)
    }

    /// The true leader position and heading, in the fixed frame; also the frame
    /// `{truth}/leader`.
    pub fn ground_truth_leader(
        &mut self,
        stamp: Timestamp,
        leader_in_fixed: Pose2,
    ) -> Result<(), McapLogError> {
        let msg = PoseStamped::from_pose2(stamp, &self.config.frames.fixed, leader_in_fixed);
        let topic = self.config.topics.ground_truth_leader.clone();
        self.writer.write(&topic, stamp, &msg)?;
        self.truth_frame(stamp, "leader", leader_in_fixed)
    }

    /// The true pose of another person (simulation: a pedestrian), in the fixed frame,
    /// on `{ground_truth_people}/{id}`.
    pub fn ground_truth_person(
        &mut self,
        id: u64,
        stamp: Timestamp,
        pose: Pose2,
    ) -> Result<(), McapLogError> {
        let msg = PoseStamped::from_pose2(stamp, &self.config.frames.fixed, pose);
        let topic = format!("{}/{id}", self.config.topics.ground_truth_people);
        self.writer.write(&topic, stamp, &msg)
    }

    /// The leader estimate: position in the fixed frame, heading (rad) and the 2×2
    /// position covariance (m²).
    pub fn leader(
        &mut self,
        stamp: Timestamp,
        position: Point2,
        heading: f64,
        covariance: &[[f64; 2]; 2],
    ) -> Result<(), McapLogError> {
        let msg = PoseWithCovarianceStamped::from_position(
            stamp,
            &self.config.frames.fixed,
            position,
            heading,
            covariance,
        );
        let topic = self.config.topics.leader.clone();
        self.writer.write(&topic, stamp, &msg)
    }

    /// Every tracked person of one step, in the fixed frame.
    pub fn tracked_people(
        &mut self,
        stamp: Timestamp,
        people: &[core::TrackedPerson],
    ) -> Result<(), McapLogError> {
        let msg = MarkerArray::from_tracked_people(stamp, &self.config.frames.fixed, people);
        let topic = self.config.topics.tracked_people.clone();
        self.writer.write(&topic, stamp, &msg)
    }

    /// The reconstructed path (the leader's footsteps), in the fixed frame.
    pub fn path(&mut self, stamp: Timestamp, points: &[Point2]) -> Result<(), McapLogError> {
        let msg = Path::from_points(stamp, &self.config.frames.fixed, points);
        let topic = self.config.topics.path.clone();
        self.writer.write(&topic, stamp, &msg)
    }

    /// A wheel command.
    pub fn command(&mut self, stamp: Timestamp, twist: core::Twist) -> Result<(), McapLogError> {
        let topic = self.config.topics.cmd_vel.clone();
        self.writer.write(&topic, stamp, &Twist::from_core(twist))
    }

    /// An event, as free text (e.g. `leader lost`, `fault: covariance bound exceeded`).
    pub fn event(&mut self, stamp: Timestamp, text: &str) -> Result<(), McapLogError> {
        let topic = self.config.topics.events.clone();
        self.writer.write(
            &topic,
            stamp,
            &StringMsg {
                data: text.to_owned(),
            },
        )
    }

    /// The pipeline's state (e.g. `bootstrap`, `following`, `lost`).
    pub fn state(&mut self, stamp: Timestamp, state: &str) -> Result<(), McapLogError> {
        let topic = self.config.topics.state.clone();
        self.writer.write(
            &topic,
            stamp,
            &StringMsg {
                data: state.to_owned(),
            },
        )
    }

    /// The alarm (leader too far) switching on or off.
    pub fn alarm(&mut self, stamp: Timestamp, on: bool) -> Result<(), McapLogError> {
        let topic = self.config.topics.alarm.clone();
        self.writer.write(&topic, stamp, &BoolMsg { data: on })
    }

    /// The people boxes of a camera frame (leader = index into `people.observations`)
    /// and the camera's intrinsics.
    pub fn people(
        &mut self,
        people: &PersonObservations,
        leader: Option<usize>,
    ) -> Result<(), McapLogError> {
        self.statics(people.stamp)?;
        let f = &self.config.frames;
        let boxes = MarkerArray::from_person_boxes(people, &f.camera, leader);
        let info = CameraInfo::from_intrinsics(people.stamp, &f.camera, &people.intrinsics);
        let (bt, it) = (
            self.config.topics.boxes.clone(),
            self.config.topics.camera_info.clone(),
        );
        self.writer.write(&bt, people.stamp, &boxes)?;
        self.writer.write(&it, people.stamp, &info)
    }

    /// A raw camera frame: CameraInfo always, colour and depth images only when
    /// [`RecorderConfig::record_images`] is set.
    pub fn camera(&mut self, frame: &CameraFrame) -> Result<(), McapLogError> {
        self.statics(frame.stamp)?;
        let cam = self.config.frames.camera.clone();
        let info = CameraInfo::from_intrinsics(frame.stamp, &cam, &frame.intrinsics);
        let topic = self.config.topics.camera_info.clone();
        self.writer.write(&topic, frame.stamp, &info)?;
        if self.config.record_images {
            let (it, dt) = (
                self.config.topics.image.clone(),
                self.config.topics.depth.clone(),
            );
            self.writer.write(
                &it,
                frame.stamp,
                &Image::from_rgb(frame.stamp, &cam, &frame.rgb),
            )?;
            self.writer.write(
                &dt,
                frame.stamp,
                &Image::from_depth(frame.stamp, &cam, &frame.depth),
            )?;
            self.images += 2;
        }
        Ok(())
    }

    /// Any footsteps pipeline input message (scan, odometry, camera frame, people).
    pub fn message(&mut self, message: &core::Message) -> Result<(), McapLogError> {
        match message {
            core::Message::Scan(s) => self.scan(s),
            core::Message::Odometry(o) => self.odometry(o),
            core::Message::Camera(c) => self.camera(c),
            core::Message::People(p) => self.people(p, None),
        }
    }

    /// Finishes the file (summary and index) and reports what it holds.
    pub fn finish(self) -> Result<RecordingSummary, McapLogError> {
        let messages = self.writer.message_count();
        self.writer.finish()?;
        Ok(RecordingSummary {
            messages,
            images: self.images,
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn rotation_matrices_become_the_same_rotation() {
        for (roll, pitch, yaw) in [
            (0.0, 0.0, 0.0),
            (0.3, -0.2, 2.9),
            (3.1, 0.1, -3.0),
            (-1.5, 1.4, 0.2),
        ] {
            let iso = core::Isometry3::from_translation_rpy([0.0; 3], roll, pitch, yaw);
            let q = quaternion_of(&iso.rotation);
            let q = crate::ros1::Quaternion::new(q.x, q.y, q.z, q.w);
            assert!((q.norm() - 1.0).abs() < 1e-12);
            let v = [0.3, -1.2, 0.7];
            let a = q.rotate(v);
            let b = iso.transform_point(core::Point3::new(v[0], v[1], v[2]));
            assert!(
                (a[0] - b.x).abs() < 1e-12
                    && (a[1] - b.y).abs() < 1e-12
                    && (a[2] - b.z).abs() < 1e-12
            );
        }
    }
}
