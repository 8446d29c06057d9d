//! Recorded bags as one time-ordered stream of replay inputs, whatever their format:
//! ROS 1 bags (`#ROSBAG V2.0`) and ROS 2 MCAP files (`\x89MCAP0\r\n`), told apart by
//! their magic bytes, not by their names.
//!
//! A [`BagSource`] checks the topics up front (a missing topic is an error that lists
//! the topics the bag has; a topic of the wrong type names both types), then
//! [`BagSource::inputs`] decodes lazily, so a long bag with images is never held decoded
//! in memory.

use footsteps_core::{CameraFrame, LaserScan, Odometry, Point2, Pose2, Timestamp};
use footsteps_io::mcap_log::{CameraSync, McapLogError, McapReader, Ros2Message, Ros2Topics};
use footsteps_io::ros1::{
    self, Bag, BagMessage, Ros1Error, Ros1Topics, TfBuffer, TfError, TfParams, msgs,
};
use footsteps_io::ros2::msgs::geometry_msgs::PoseStamped;
use footsteps_io::ros2::msgs::tf2_msgs::TFMessage;
use footsteps_io::ros2::{Ros2Error, RosMessage};
use std::io::Read;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The first bytes of a ROS 1 bag.
pub const ROS1_MAGIC: &[u8] = b"#ROSBAG V2.0\n";
/// The first bytes of an MCAP file.
pub const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";
/// Largest stamp difference (s) between the colour and depth images of one camera frame.
pub const CAMERA_MAX_SKEW_S: f64 = 0.02;

/// A file's first bytes as hex and as ASCII text with the rest escaped (`\n`, `\x89`),
/// written once and in backticks so that nothing is escaped twice.
fn describe_start(start: &[u8]) -> String {
    if start.is_empty() {
        return "the file is empty".into();
    }
    let hex: Vec<String> = start.iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "its first {} bytes are {} (`{}`)",
        start.len(),
        hex.join(" "),
        start.escape_ascii()
    )
}

/// Why a bag could not be replayed.
#[derive(Debug, Error)]
pub enum SourceError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is neither a ROS 1 bag nor an MCAP file.
    #[error(
        "{path}: neither a ROS 1 bag nor an MCAP file: {}; a bag starts with `{}`, an MCAP file with `{}`",
        describe_start(start),
        ROS1_MAGIC.escape_ascii(),
        MCAP_MAGIC.escape_ascii()
    )]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// Its first bytes.
        start: Vec<u8>,
    },
    /// A topic the replay needs is not in the bag.
    #[error("{path} has no topic {topic} (it has: {available})")]
    UnknownTopic {
        /// The file.
        path: PathBuf,
        /// The topic asked for.
        topic: String,
        /// The topics the file has, comma-separated.
        available: String,
    },
    /// A topic carries another message type than its role needs.
    #[error("{path}: topic {topic} is {found}, expected {expected}")]
    WrongType {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The accepted type(s).
        expected: String,
        /// The type found.
        found: String,
    },
    /// The ROS 1 reader refused the bag or one of its messages.
    #[error(transparent)]
    Ros1(#[from] Ros1Error),
    /// The MCAP reader refused the file or one of its messages.
    #[error(transparent)]
    Mcap(#[from] McapLogError),
    /// A ROS 2 message did not convert (e.g. an image whose size disagrees with its
    /// CameraInfo).
    #[error("{path}: topic {topic}: {source}")]
    Ros2 {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The conversion's error.
        #[source]
        source: Ros2Error,
    },
    /// A message decoded but holds what a robot cannot mean (a non-finite or absurd
    /// pose or speed): it is not handed to the pipeline.
    #[error("{path}: message on {topic} at {stamp}: {source}")]
    Refused {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The message's stamp.
        stamp: Timestamp,
        /// What is wrong with it.
        #[source]
        source: Box<footsteps_core::MessageError>,
    },
    /// A transform could not be used.
    #[error("{path}: {source}")]
    Tf {
        /// The file.
        path: PathBuf,
        /// The transform buffer's error.
        #[source]
        source: TfError,
    },
}

impl SourceError {
    /// Whether the error is about one message (which a replay skips and counts) rather
    /// than about the file (which stops it).
    pub fn is_message_level(&self) -> bool {
        matches!(
            self,
            SourceError::Refused { .. }
                | SourceError::Ros2 { .. }
                | SourceError::Ros1(Ros1Error::Decode { .. })
                | SourceError::Mcap(McapLogError::Decode { .. })
        )
    }
}

/// The two bag formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BagFormat {
    /// ROS 1 bag (v2.0).
    Ros1,
    /// ROS 2 MCAP with CDR messages.
    Mcap,
}

impl BagFormat {
    /// The format of `path`, from its magic bytes.
    pub fn detect(path: &Path) -> Result<Self, SourceError> {
        let io = |source| SourceError::Io {
            path: path.to_owned(),
            source,
        };
        let mut start = Vec::with_capacity(16);
        std::fs::File::open(path)
            .map_err(io)?
            .take(16)
            .read_to_end(&mut start)
            .map_err(io)?;
        if start.starts_with(ROS1_MAGIC) {
            Ok(Self::Ros1)
        } else if start.starts_with(MCAP_MAGIC) {
            Ok(Self::Mcap)
        } else {
            Err(SourceError::UnknownFormat {
                path: path.to_owned(),
                start,
            })
        }
    }

    /// Snake-case name, as in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ros1 => "ros1",
            Self::Mcap => "mcap",
        }
    }
}

/// Topic names of a replay. `None` skips an optional role; a role that is `Some` must be
/// in the bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceTopics {
    /// `sensor_msgs/LaserScan` (required).
    pub scan: String,
    /// `nav_msgs/Odometry`.
    pub odom: Option<String>,
    /// The ground truth: people tracks (`leg_tracker/Person`, `people_msgs/People`) in a
    /// ROS 1 bag, the leader's `geometry_msgs/PoseStamped` in an MCAP.
    pub ground_truth: Option<String>,
    /// MCAP only: the robot's true `geometry_msgs/PoseStamped`, which carries the
    /// leader's pose into the LIDAR frame.
    pub ground_truth_robot: Option<String>,
    /// MCAP only: the prefix of the other people's true `PoseStamped` topics
    /// (`{prefix}/{n}` for person `n`), to count identity switches against.
    pub ground_truth_people: Option<String>,
    /// MCAP only: `sensor_msgs/Image` or `CompressedImage` colour frames.
    pub image: Option<String>,
    /// MCAP only: aligned depth `sensor_msgs/Image`.
    pub depth: Option<String>,
    /// MCAP only: `sensor_msgs/CameraInfo`.
    pub camera_info: Option<String>,
}

/// One input of a replay, in the bag's time order.
#[derive(Debug, Clone, PartialEq)]
// Inputs are handled one at a time; boxing the camera frame would allocate per message.
#[allow(clippy::large_enum_variant)]
pub enum ReplayInput {
    /// A laser scan and its frame.
    Scan {
        /// The scan's frame (normalised, no leading `/`).
        frame: String,
        /// The scan.
        scan: LaserScan,
    },
    /// Wheel odometry and the robot's frame.
    Odometry {
        /// `child_frame_id` (normalised): the robot base.
        child_frame: String,
        /// The odometry.
        odometry: Odometry,
    },
    /// Annotated people (ROS 1 tracks): ids and positions in `frame` (the scan's frame
    /// when `None`).
    People {
        /// The tracks' frame, when the message names one.
        frame: Option<String>,
        /// (track id, position in m).
        people: Vec<(u64, Point2)>,
    },
    /// The robot's true pose in the fixed frame (MCAP ground truth).
    RobotTruth {
        /// When.
        stamp: Timestamp,
        /// `fixed_from_robot`.
        pose: Pose2,
    },
    /// Another person's true pose in the fixed frame (MCAP ground truth).
    PersonTruth {
        /// The person's number (the `n` of `{prefix}/{n}`).
        id: u64,
        /// When.
        stamp: Timestamp,
        /// The person's pose.
        pose: Pose2,
    },
    /// The leader's true pose in the fixed frame (MCAP ground truth).
    LeaderTruth {
        /// When.
        stamp: Timestamp,
        /// The leader's pose.
        pose: Pose2,
    },
    /// A colour + depth camera frame (MCAP with the camera topics).
    Camera(CameraFrame),
}

enum Reader {
    Ros1(Bag),
    Mcap(McapReader),
}

/// A bag opened for replay; see the module docs.
pub struct BagSource {
    path: PathBuf,
    format: BagFormat,
    topics: SourceTopics,
    reader: Reader,
    tf: Option<TfBuffer>,
}

impl std::fmt::Debug for BagSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BagSource")
            .field("path", &self.path)
            .field("format", &self.format)
            .finish_non_exhaustive()
    }
}

/// A ROS 2 transform as the ROS 1 buffer's type.
fn ros1_transform(
    t: &footsteps_io::ros2::msgs::geometry_msgs::TransformStamped,
) -> msgs::TransformStamped {
    let r = &t.transform.rotation;
    let v = &t.transform.translation;
    msgs::TransformStamped {
        stamp: t.header.timestamp(),
        parent_frame: msgs::normalize_frame(&t.header.frame_id).to_owned(),
        child_frame: msgs::normalize_frame(&t.child_frame_id).to_owned(),
        transform: ros1::Transform3 {
            translation: [v.x, v.y, v.z],
            rotation: ros1::Quaternion::new(r.x, r.y, r.z, r.w),
        },
    }
}

impl BagSource {
    /// Opens `path` (either format), checks every named topic and reads the transforms.
    pub fn open(path: &Path, topics: SourceTopics) -> Result<Self, SourceError> {
        let format = BagFormat::detect(path)?;
        let mut source = match format {
            BagFormat::Ros1 => Self {
                reader: Reader::Ros1(Bag::open(path)?),
                path: path.to_owned(),
                format,
                topics,
                tf: None,
            },
            BagFormat::Mcap => Self {
                reader: Reader::Mcap(McapReader::open(path)?),
                path: path.to_owned(),
                format,
                topics,
                tf: None,
            },
        };
        source.check_topics()?;
        source.tf = source.read_tf()?;
        Ok(source)
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The detected format.
    pub fn format(&self) -> BagFormat {
        self.format
    }

    /// The topics in use.
    pub fn topics(&self) -> &SourceTopics {
        &self.topics
    }

    /// The bag's topics with their types, sorted.
    pub fn available(&self) -> Vec<(String, String)> {
        match &self.reader {
            Reader::Ros1(bag) => bag.topics(),
            Reader::Mcap(r) => {
                let mut t: Vec<(String, String)> = r
                    .channels()
                    .iter()
                    .map(|c| (c.topic.clone(), c.schema_name.clone()))
                    .collect();
                t.sort();
                t.dedup();
                t
            }
        }
    }

    /// Whether the bag has `topic`.
    pub fn has_topic(&self, topic: &str) -> bool {
        self.available().iter().any(|(t, _)| t == topic)
    }

    /// What the reader skipped or tolerated while opening the file (unfinished recording,
    /// chunks whose CRC failed), one line each.
    pub fn warnings(&self) -> &[String] {
        match &self.reader {
            Reader::Ros1(_) => &[],
            Reader::Mcap(r) => r.warnings(),
        }
    }

    /// MCAP chunks skipped because their CRC did not match (0 for ROS 1 bags).
    pub fn corrupt_chunks(&self) -> usize {
        match &self.reader {
            Reader::Ros1(_) => 0,
            Reader::Mcap(r) => r.corrupt_chunks(),
        }
    }

    /// Whether the replay gets camera frames (MCAP with image, depth and CameraInfo).
    pub fn has_camera(&self) -> bool {
        self.format == BagFormat::Mcap
            && self.topics.image.is_some()
            && self.topics.depth.is_some()
            && self.topics.camera_info.is_some()
    }

    /// The transforms of `/tf` and `/tf_static`, when the bag has them.
    pub fn tf(&self) -> Option<&TfBuffer> {
        self.tf.as_ref()
    }

    /// The other people's ground-truth topics with their person numbers, sorted.
    pub fn people_topics(&self) -> Vec<(String, u64)> {
        let Some(prefix) = self.topics.ground_truth_people.as_deref() else {
            return Vec::new();
        };
        let mut found: Vec<(String, u64)> = self
            .available()
            .into_iter()
            .filter_map(|(topic, _)| {
                let id = topic
                    .strip_prefix(prefix)?
                    .strip_prefix('/')?
                    .parse()
                    .ok()?;
                Some((topic, id))
            })
            .collect();
        found.sort();
        found.dedup();
        found
    }

    fn unknown_topic(&self, topic: &str) -> SourceError {
        SourceError::UnknownTopic {
            path: self.path.clone(),
            topic: topic.to_owned(),
            available: self
                .available()
                .into_iter()
                .map(|(t, ty)| format!("{t} [{ty}]"))
                .collect::<Vec<_>>()
                .join(", "),
        }
    }

    fn check_topics(&self) -> Result<(), SourceError> {
        let t = &self.topics;
        let mut named: Vec<&String> = vec![&t.scan];
        named.extend(t.odom.iter());
        named.extend(t.ground_truth.iter());
        if self.format == BagFormat::Mcap {
            named.extend(t.ground_truth_robot.iter());
            named.extend(t.image.iter());
            named.extend(t.depth.iter());
            named.extend(t.camera_info.iter());
        }
        for topic in named {
            if !self.has_topic(topic) {
                return Err(self.unknown_topic(topic));
            }
        }
        if let Reader::Mcap(reader) = &self.reader {
            let people: Vec<Option<String>> = self
                .people_topics()
                .into_iter()
                .map(|(t, _)| Some(t))
                .collect();
            let truth = [&t.ground_truth, &t.ground_truth_robot]
                .into_iter()
                .chain(&people);
            for topic in truth.flatten() {
                for c in reader.channels().iter().filter(|c| &c.topic == topic) {
                    if c.schema_name != PoseStamped::TYPE_NAME {
                        return Err(SourceError::WrongType {
                            path: self.path.clone(),
                            topic: topic.clone(),
                            expected: PoseStamped::TYPE_NAME.into(),
                            found: c.schema_name.clone(),
                        });
                    }
                }
            }
        }
        Ok(())
    }

    fn read_tf(&self) -> Result<Option<TfBuffer>, SourceError> {
        let (tf, tf_static) = (
            self.has_topic("/tf").then(|| "/tf".to_owned()),
            self.has_topic("/tf_static")
                .then(|| "/tf_static".to_owned()),
        );
        if tf.is_none() && tf_static.is_none() {
            return Ok(None);
        }
        match &self.reader {
            Reader::Ros1(bag) => {
                let topics = Ros1Topics {
                    tf,
                    tf_static,
                    ..Ros1Topics::none()
                };
                Ok(Some(bag.tf_buffer(&topics, TfParams::default())?))
            }
            Reader::Mcap(reader) => {
                let mut buffer = TfBuffer::new(TfParams::default());
                for (topic, is_static) in [(tf, false), (tf_static, true)] {
                    let Some(topic) = topic else { continue };
                    for (_, msg) in reader.read::<TFMessage>(&topic)? {
                        let transforms: Vec<msgs::TransformStamped> =
                            msg.transforms.iter().map(ros1_transform).collect();
                        buffer.insert_all(&transforms, is_static);
                    }
                }
                Ok(Some(buffer))
            }
        }
    }

    /// `robot_from_frame` at `stamp` from the bag's transforms (identity without them
    /// or when the frames are not connected).
    pub fn mount(&self, robot_frame: &str, frame: &str, stamp: Timestamp) -> Pose2 {
        self.tf
            .as_ref()
            .and_then(|tf| tf.lookup_pose2(robot_frame, frame, stamp).ok())
            .unwrap_or(Pose2::IDENTITY)
    }

    /// `target_from_source` at `stamp`, as a typed error when it is not known.
    pub fn lookup(
        &self,
        target: &str,
        source: &str,
        stamp: Timestamp,
    ) -> Result<Pose2, SourceError> {
        let Some(tf) = &self.tf else {
            return Err(SourceError::UnknownTopic {
                path: self.path.clone(),
                topic: "/tf".into(),
                available: format!("needed to move {source} into {target}"),
            });
        };
        tf.lookup_pose2(target, source, stamp)
            .map_err(|source| SourceError::Tf {
                path: self.path.clone(),
                source,
            })
    }

    /// The inputs in the bag's time order, decoded as the iterator advances.
    pub fn inputs(
        &self,
    ) -> Result<Box<dyn Iterator<Item = Result<ReplayInput, SourceError>> + '_>, SourceError> {
        let t = &self.topics;
        match &self.reader {
            Reader::Ros1(bag) => {
                let topics = Ros1Topics {
                    scan: Some(t.scan.clone()),
                    odom: t.odom.clone(),
                    people: t.ground_truth.clone(),
                    ..Ros1Topics::none()
                };
                let messages = bag.messages(&topics)?;
                let path = self.path.clone();
                Ok(Box::new(messages.filter_map(move |record| {
                    let record = match record {
                        Ok(r) => r,
                        Err(e) => return Some(Err(SourceError::from(e))),
                    };
                    if let BagMessage::Odometry(o) = &record.message
                        && let Err(source) = o.odometry.validate()
                    {
                        return Some(Err(SourceError::Refused {
                            path: path.clone(),
                            topic: record.topic.clone(),
                            stamp: o.odometry.stamp,
                            source: Box::new(source),
                        }));
                    }
                    match record.message {
                        BagMessage::Scan(s) => Some(Ok(ReplayInput::Scan {
                            frame: msgs::normalize_frame(&s.frame_id).to_owned(),
                            scan: s.scan,
                        })),
                        BagMessage::Odometry(o) => Some(Ok(ReplayInput::Odometry {
                            child_frame: msgs::normalize_frame(&o.child_frame_id).to_owned(),
                            odometry: o.odometry,
                        })),
                        BagMessage::People(p) => Some(Ok(ReplayInput::People {
                            frame: p
                                .frame_id
                                .as_deref()
                                .map(|f| msgs::normalize_frame(f).to_owned()),
                            people: p.people.iter().map(|q| (q.id, q.position)).collect(),
                        })),
                        _ => None,
                    }
                })))
            }
            Reader::Mcap(reader) => {
                let roles = Ros2Topics {
                    scan: Some(t.scan.clone()),
                    odom: t.odom.clone(),
                    tf: None,
                    tf_static: None,
                    image: t.image.clone(),
                    depth: t.depth.clone(),
                    camera_info: t.camera_info.clone(),
                };
                let mut sync = self
                    .has_camera()
                    .then(|| CameraSync::new(&roles, CAMERA_MAX_SKEW_S));
                // The roles' types are checked here; the ground-truth topics were checked
                // in `open`.
                drop(reader.sensor_messages(&roles)?);
                let mut all: Vec<&str> = [
                    Some(&t.scan),
                    t.odom.as_ref(),
                    t.ground_truth.as_ref(),
                    t.ground_truth_robot.as_ref(),
                ]
                .into_iter()
                .flatten()
                .map(String::as_str)
                .collect();
                let people = self.people_topics();
                all.extend(people.iter().map(|(t, _)| t.as_str()));
                if sync.is_some() {
                    all.extend(
                        [&t.image, &t.depth, &t.camera_info]
                            .into_iter()
                            .flatten()
                            .map(String::as_str),
                    );
                }
                let messages = reader.messages(&all)?;
                let path = self.path.clone();
                let topics = t.clone();
                let people: std::collections::BTreeMap<String, u64> = people.into_iter().collect();
                Ok(Box::new(messages.filter_map(move |record| {
                    let record = match record {
                        Ok(r) => r,
                        Err(e) => return Some(Err(SourceError::from(e))),
                    };
                    let ros2 = |source| SourceError::Ros2 {
                        path: path.clone(),
                        topic: record.topic.clone(),
                        source,
                    };
                    let is = |role: &Option<String>| role.as_deref() == Some(record.topic.as_str());
                    if let Err(e) = plausible(&record.message) {
                        return Some(Err(SourceError::Refused {
                            path: path.clone(),
                            topic: record.topic.clone(),
                            stamp: record.log_time,
                            source: Box::new(e),
                        }));
                    }
                    match &record.message {
                        Ros2Message::LaserScan(s) if record.topic == topics.scan => Some(
                            s.to_core()
                                .map(|scan| ReplayInput::Scan {
                                    frame: msgs::normalize_frame(&s.header.frame_id).to_owned(),
                                    scan,
                                })
                                .map_err(ros2),
                        ),
                        Ros2Message::Odometry(o) if is(&topics.odom) => Some(
                            o.to_core()
                                .map(|odometry| ReplayInput::Odometry {
                                    child_frame: msgs::normalize_frame(&o.child_frame_id)
                                        .to_owned(),
                                    odometry,
                                })
                                .map_err(ros2),
                        ),
                        Ros2Message::PoseStamped(p) if is(&topics.ground_truth_robot) => Some(
                            p.pose
                                .to_pose2()
                                .map(|pose| ReplayInput::RobotTruth {
                                    stamp: p.header.timestamp(),
                                    pose,
                                })
                                .map_err(ros2),
                        ),
                        Ros2Message::PoseStamped(p) if is(&topics.ground_truth) => Some(
                            p.pose
                                .to_pose2()
                                .map(|pose| ReplayInput::LeaderTruth {
                                    stamp: p.header.timestamp(),
                                    pose,
                                })
                                .map_err(ros2),
                        ),
                        Ros2Message::PoseStamped(p) if people.contains_key(&record.topic) => {
                            let id = people.get(&record.topic).copied().unwrap_or_default();
                            Some(
                                p.pose
                                    .to_pose2()
                                    .map(|pose| ReplayInput::PersonTruth {
                                        id,
                                        stamp: p.header.timestamp(),
                                        pose,
                                    })
                                    .map_err(ros2),
                            )
                        }
                        _ => {
                            let sync = sync.as_mut()?;
                            match sync.push(&record) {
                                Ok(frame) => frame.map(|f| Ok(ReplayInput::Camera(f))),
                                Err(e) => Some(Err(ros2(e))),
                            }
                        }
                    }
                })))
            }
        }
    }
}

/// Checks what a replay hands on from a decoded ROS 2 message: odometry within what a
/// robot can mean, truth poses finite and within [`footsteps_core::MAX_POSITION_M`].
/// (Conversions refuse the non-finite themselves; this refuses the absurd.)
fn plausible(message: &Ros2Message) -> Result<(), footsteps_core::MessageError> {
    match message {
        Ros2Message::Odometry(o) => match o.to_core() {
            Ok(odometry) => odometry.validate(),
            // A failed conversion is reported by the conversion itself.
            Err(_) => Ok(()),
        },
        Ros2Message::PoseStamped(p) => match p.pose.to_pose2() {
            Ok(pose) => footsteps_core::check_pose("PoseStamped", "pose", &pose),
            Err(_) => Ok(()),
        },
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn repo(path: &str) -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(path)
    }

    #[test]
    fn formats_are_told_by_their_magic_bytes_not_their_names() {
        let ros1 = repo("testdata/io/tracking_moving_1_excerpt.bag");
        let mcap = repo("testdata/io/ros2_python.mcap");
        assert_eq!(BagFormat::detect(&ros1).ok(), Some(BagFormat::Ros1));
        assert_eq!(BagFormat::detect(&mcap).ok(), Some(BagFormat::Mcap));
        let dir = std::env::temp_dir().join(format!("footsteps-source-{}", std::process::id()));
        std::fs::create_dir_all(&dir).ok();
        // An MCAP named .bag is still an MCAP; junk and empty files are named errors.
        let renamed = dir.join("really_mcap.bag");
        std::fs::copy(&mcap, &renamed).ok();
        assert_eq!(BagFormat::detect(&renamed).ok(), Some(BagFormat::Mcap));
        for (name, bytes) in [
            ("junk.bag", &b"#ROSBAG V1.2\n"[..]),
            ("empty.mcap", &b""[..]),
        ] {
            let path = dir.join(name);
            std::fs::write(&path, bytes).ok();
            let err = BagFormat::detect(&path).err().map(|e| e.to_string());
            assert!(
                err.as_deref().is_some_and(|e| e.contains(name)),
                "{name}: {err:?}"
            );
        }
        let missing = BagFormat::detect(&dir.join("missing.bag")).err();
        assert!(matches!(missing, Some(SourceError::Io { .. })));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_ros2_bag_yields_its_scan_odometry_and_camera_frame_in_time_order() {
        let topics = SourceTopics {
            scan: "/scan".into(),
            odom: Some("/odom".into()),
            ground_truth: None,
            ground_truth_robot: None,
            ground_truth_people: None,
            image: Some("/camera/color/image_raw".into()),
            depth: Some("/camera/aligned_depth_to_color/image_raw".into()),
            camera_info: Some("/camera/color/camera_info".into()),
        };
        let source = BagSource::open(&repo("testdata/io/ros2_python.mcap"), topics)
            .map_err(|e| e.to_string());
        let source = match source {
            Ok(s) => s,
            Err(e) => panic!("{e}"),
        };
        assert!(source.has_camera());
        let inputs: Vec<ReplayInput> = match source.inputs() {
            Ok(it) => it.filter_map(Result::ok).collect(),
            Err(e) => panic!("{e}"),
        };
        let kinds: Vec<&str> = inputs
            .iter()
            .map(|i| match i {
                ReplayInput::Scan { .. } => "scan",
                ReplayInput::Odometry { .. } => "odom",
                ReplayInput::Camera(_) => "camera",
                _ => "other",
            })
            .collect();
        assert_eq!(
            kinds.iter().filter(|k| **k == "scan").count(),
            1,
            "{kinds:?}"
        );
        assert_eq!(
            kinds.iter().filter(|k| **k == "camera").count(),
            1,
            "{kinds:?}"
        );
        assert!(kinds.contains(&"odom"), "{kinds:?}");
    }
}
