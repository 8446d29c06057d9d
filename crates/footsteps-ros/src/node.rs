//! [`FootstepsNode`]: the [`Follower`] on a robot's topics.
//!
//! One thread polls every subscription, converts what arrived with `footsteps-io`'s ROS 2
//! converters and feeds the follower in arrival order (the messages of one poll, a few
//! milliseconds apart, oldest stamp first). Raw camera frames are the exception: the CNN
//! takes tens to hundreds of milliseconds per frame, so only the newest frame of a poll is
//! fed, after the scans and odometry, and after each frame the node drops frames long
//! enough to spend at most `camera_duty_cycle` of its time on the camera. Outputs go out
//! at the pipeline's rate: a command per odometry message; the leader, the path, `/tf`
//! and the markers per scan; the state and the alarm when they change and once a second.
//!
//! **Start-up.** The follower is built once scan and odometry flow and the mountings are
//! known: from TF (`base → scan frame`, `base → camera optical frame`) when the tree
//! connects them, else, after `tf_wait_s`, from the robot config ([`crate::mounting`]).
//! Without a map the follower's world frame ⟨W⟩ is the odometry frame itself (its start
//! pose is the first odometry pose), so the leader and path are published in `odom`;
//! with a map ⟨W⟩ is `map` and the node publishes `map → odom` (REP-105).
//!
//! **Safety.** The follower's command is replaced by zero whenever a required input
//! (scan, odometry) has been silent longer than `stale_after_s` on the node's clock
//! ([`crate::watchdog`], [`crate::clock`]), and before start-up; zero is then repeated
//! every `zero_repeat_s`. A `/clock` that goes backwards holds the robot still and
//! starts the follower over. Stopping the node publishes zero before it returns.

use crate::camera_sync::CameraSync;
use crate::clock::{ClockError, RosClock};
use crate::detections::{DepthForBoxes, Detection2DArray};
use crate::markers::{MarkerScene, markers};
use crate::mounting::{ResolvedMounting, resolve};
use crate::participant::{self, NetworkScope, dds_node};
use crate::tf::TfBuffer;
use crate::topics::{TopicNames, image_qos, latched_qos, reliable_qos, sensor_qos, type_name};
use crate::watchdog::{RequiredInput, StalenessWatchdog};
use crate::{NodeError, outputs};
use footsteps::follower::{Follower, FollowerEvent, FollowerParams, FollowerState};
use footsteps_control::EventKind;
use footsteps_core::{Message, OccupancyGrid, Odometry, Point2, Pose2, Timestamp, Twist};
use footsteps_io::ros2::RosMessage;
use footsteps_io::ros2::msgs::geometry_msgs::{
    PoseWithCovarianceStamped, Twist as TwistMsg, TwistStamped,
};
use footsteps_io::ros2::msgs::nav_msgs::{Odometry as OdometryMsg, Path as PathMsg};
use footsteps_io::ros2::msgs::rosgraph_msgs::Clock;
use footsteps_io::ros2::msgs::sensor_msgs::{CameraInfo, Image, LaserScan as LaserScanMsg};
use footsteps_io::ros2::msgs::std_msgs::{BoolMsg, StringMsg};
use footsteps_io::ros2::msgs::tf2_msgs::TFMessage;
use footsteps_io::ros2::msgs::visualization_msgs::MarkerArray;
use footsteps_vision::identify::LeaderIdentifier;
use ros2_client::{Name, Node, Publisher, QosProfile, Subscription};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Frame names (REP-105).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameNames {
    /// The map frame, ⟨W⟩ when localising against a map. Default `map`.
    pub map: String,
    /// The odometry frame, ⟨W⟩ without a map. Default `odom`.
    pub odom: String,
    /// The robot base. Default `base_link`.
    pub base: String,
    /// The frame published at the leader. Default `footsteps/leader`.
    pub leader: String,
    /// The scan's frame; `None` takes the first scan's `header.frame_id`.
    pub lidar: Option<String>,
    /// The camera's optical frame; `None` takes the first CameraInfo's `header.frame_id`.
    pub camera: Option<String>,
}

impl Default for FrameNames {
    fn default() -> Self {
        Self {
            map: "map".into(),
            odom: "odom".into(),
            base: "base_link".into(),
            leader: "footsteps/leader".into(),
            lidar: None,
            camera: None,
        }
    }
}

/// Parameters of [`FootstepsNode`].
#[derive(Debug, Clone, PartialEq)]
pub struct NodeParams {
    /// DDS domain (`ROS_DOMAIN_ID`), 0..=232. Default 0.
    pub domain_id: u16,
    /// The ROS 2 namespace (`__ns`). Default `/`.
    pub namespace: String,
    /// The ROS 2 node name (`__node`). Default `footsteps`.
    pub node_name: String,
    /// The networks DDS uses. Default loopback only.
    pub network: NetworkScope,
    /// Topic names.
    pub topics: TopicNames,
    /// Frame names.
    pub frames: FrameNames,
    /// A required input silent longer than this (s, node clock) zeroes `/cmd_vel`, in
    /// (0, 2]. Default 0.5 s: ten odometry periods at 20 Hz, as `diff_drive_controller`'s
    /// `cmd_vel_timeout`; lower it for fast robots.
    pub stale_after_s: f64,
    /// While stale, zero is republished this often (s). Default 0.1 s.
    pub zero_repeat_s: f64,
    /// State and alarm are republished this often (s) even when unchanged. Default 1 s.
    pub status_period_s: f64,
    /// Sleep between polls when nothing arrived (s), in (0, 0.05]. Default 0.002 s; it
    /// bounds the latency added to each command.
    pub poll_interval_s: f64,
    /// Subscribe to the colour and depth images (needs the CNN recogniser). Default true.
    pub subscribe_images: bool,
    /// Largest stamp difference (s) between a colour and a depth image of one frame, or
    /// between a detector's boxes and the depth image they take their depth from.
    /// Default 0.005 s (RealSense stamps both alike).
    pub camera_sync_tolerance_s: f64,
    /// Largest share of wall time spent on camera frames (the CNN's detector and
    /// embedder), in (0, 1]. Default 0.5.
    pub camera_duty_cycle: f64,
    /// `/cmd_vel` as `geometry_msgs/TwistStamped` (frame: the base), as ROS 2 Jazzy's
    /// `diff_drive_controller` subscribes by default; false sends plain `Twist`.
    /// Default true.
    pub cmd_vel_stamped: bool,
    /// Take time from `/clock` (`use_sim_time`). Default false.
    pub use_sim_time: bool,
    /// How long (s, wall clock) the node waits, once scan and odometry flow, for TF to
    /// connect the base to the scan frame before it falls back to the robot config's
    /// mounting, in [0, 60]. Default 2 s.
    pub tf_wait_s: f64,
}

impl Default for NodeParams {
    fn default() -> Self {
        Self {
            domain_id: 0,
            namespace: "/".into(),
            node_name: "footsteps".into(),
            network: NetworkScope::Loopback,
            topics: TopicNames::default(),
            frames: FrameNames::default(),
            stale_after_s: 0.5,
            zero_repeat_s: 0.1,
            status_period_s: 1.0,
            poll_interval_s: 0.002,
            subscribe_images: true,
            camera_sync_tolerance_s: 0.005,
            camera_duty_cycle: 0.5,
            cmd_vel_stamped: true,
            use_sim_time: false,
            tf_wait_s: 2.0,
        }
    }
}

/// The longest `stale_after_s`: beyond it the robot would drive blind for longer than
/// any base's own command timeout, which is what turning the check off would mean.
pub const MAX_STALE_AFTER_S: f64 = 2.0;

/// The largest message the node accepts with images (bytes): a 1920 × 1080 depth image
/// in 32FC1 (8.3 MB) with its header.
pub const MAX_IMAGE_MESSAGE_BYTES: usize = 9 << 20;

impl NodeParams {
    /// Checks every value.
    pub fn validate(&self) -> Result<(), NodeError> {
        let range = |name, v: f64, lo: f64, lo_open: bool, hi: f64| {
            let above = if lo_open { v > lo } else { v >= lo };
            if v.is_finite() && above && v <= hi {
                Ok(())
            } else {
                Err(NodeError::Param {
                    name,
                    value: v.to_string(),
                    reason: format!("must be in {}{lo}, {hi}]", if lo_open { "(" } else { "[" }),
                })
            }
        };
        range(
            "stale_after_s",
            self.stale_after_s,
            0.0,
            true,
            MAX_STALE_AFTER_S,
        )?;
        range(
            "zero_repeat_s",
            self.zero_repeat_s,
            0.0,
            true,
            self.stale_after_s.max(0.0),
        )?;
        range("status_period_s", self.status_period_s, 0.0, true, 60.0)?;
        range("poll_interval_s", self.poll_interval_s, 0.0, true, 0.05)?;
        range(
            "camera_sync_tolerance_s",
            self.camera_sync_tolerance_s,
            0.0,
            false,
            1.0,
        )?;
        range("camera_duty_cycle", self.camera_duty_cycle, 0.0, true, 1.0)?;
        range("tf_wait_s", self.tf_wait_s, 0.0, false, 60.0)?;
        if self.domain_id > participant::MAX_DOMAIN_ID {
            return Err(NodeError::DomainId(self.domain_id));
        }
        self.topics.validate()?;
        let f = &self.frames;
        for (name, frame) in [
            ("map_frame", &f.map),
            ("odom_frame", &f.odom),
            ("base_frame", &f.base),
            ("leader_frame", &f.leader),
        ] {
            if frame.trim_start_matches('/').is_empty() || frame.contains(char::is_whitespace) {
                return Err(NodeError::Param {
                    name,
                    value: format!("{frame:?}"),
                    reason: "must be a frame name without spaces".into(),
                });
            }
        }
        if f.map == f.odom || f.odom == f.base || f.map == f.base {
            return Err(NodeError::Param {
                name: "odom_frame",
                value: format!("map {:?}, odom {:?}, base {:?}", f.map, f.odom, f.base),
                reason: "map, odom and base frames must differ (REP-105)".into(),
            });
        }
        Ok(())
    }

    /// The largest sample DDS reassembles for this node (bytes): the depth image is
    /// subscribed in every mode (the CNN's frames, or the depth of a detector's boxes).
    pub fn max_message_bytes(&self) -> usize {
        MAX_IMAGE_MESSAGE_BYTES
    }
}

/// What the follower is built from once the mountings are known.
pub struct FollowerSpec {
    /// The pipeline's parameters, with the robot config's mounting as the fallback.
    pub params: FollowerParams,
    /// The robot's pose in the map at the start (with a map; ignored without one).
    pub initial_pose: Pose2,
    /// The map to localise against, if any.
    pub grid: Option<OccupancyGrid>,
    /// The CNN recogniser, if the node runs it.
    pub identifier: Option<LeaderIdentifier>,
    /// Builds another CNN recogniser when the follower starts over (a sim reset).
    pub rebuild_identifier: Option<Box<dyn FnMut() -> Result<LeaderIdentifier, String>>>,
}

impl std::fmt::Debug for FollowerSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FollowerSpec")
            .field("initial_pose", &self.initial_pose)
            .field("map", &self.grid.is_some())
            .field("cnn", &self.identifier.is_some())
            .finish_non_exhaustive()
    }
}

/// Counters of a node's life, printed when it stops.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct NodeStats {
    /// Scans fed to the follower.
    pub scans: u64,
    /// Odometry messages fed to the follower.
    pub odometry: u64,
    /// Camera frames (colour + depth) fed to the follower.
    pub camera_frames: u64,
    /// Detection arrays fed to the follower.
    pub detection_arrays: u64,
    /// Boxes of detection arrays that took their depth from the depth image.
    pub boxes_given_depth: u64,
    /// Messages that could not be decoded or converted, or that the follower refused.
    pub rejected: u64,
    /// Transforms refused (loops, broken values) or that moved a frame to a new parent.
    pub tf_problems: u64,
    /// Commands from the follower published on `/cmd_vel`.
    pub commands: u64,
    /// Zero commands published because an input went stale or before start-up.
    pub stale_zeros: u64,
    /// Times the inputs went stale (after having flowed).
    pub stale_episodes: u64,
    /// Times `/clock` went backwards (each starts the follower over).
    pub clock_resets: u64,
    /// Zero commands published while shutting down.
    pub shutdown_zeros: u64,
    /// Camera frames dropped: older than a newer frame of the same poll, or inside the
    /// duty-cycle pause after an expensive one.
    pub camera_frames_dropped: u64,
    /// DDS fragments dropped for a sample larger than the node accepts (process-wide).
    pub oversized_fragments: u64,
    /// The last pipeline state (`starting` before the follower is built).
    pub state: String,
}

/// The node's publishers.
struct Outputs {
    cmd_vel: CmdPublisher,
    leader: Publisher<PoseWithCovarianceStamped>,
    path: Publisher<PathMsg>,
    state: Publisher<StringMsg>,
    alarm: Publisher<BoolMsg>,
    tf: Publisher<TFMessage>,
    markers: Publisher<MarkerArray>,
}

/// `/cmd_vel` in the type the base subscribes.
enum CmdPublisher {
    Stamped(Publisher<TwistStamped>),
    Plain(Publisher<TwistMsg>),
}

/// The node's subscriptions.
struct Inputs {
    scan: Subscription<LaserScanMsg>,
    odom: Subscription<OdometryMsg>,
    detections: Subscription<Detection2DArray>,
    camera_info: Subscription<CameraInfo>,
    tf: Subscription<TFMessage>,
    tf_static: Subscription<TFMessage>,
    clock: Option<Subscription<Clock>>,
    rgb: Option<Subscription<Image>>,
    depth: Subscription<Image>,
}

/// At most this many samples are taken from one subscription per poll, so a flood on one
/// topic cannot starve the others.
const MAX_TAKE_PER_POLL: usize = 64;

/// Zero is published this many times on shutdown (reliable, but the robot base may have
/// just dropped a sample before we exit).
const SHUTDOWN_ZEROS: u64 = 3;

/// Before the follower is built: what start-up waits for.
#[derive(Debug, Default)]
struct Starting {
    since: Option<Instant>,
    lidar_frame: Option<String>,
    odometry: Option<(Odometry, String, String)>,
}

/// The follower and how it was built.
struct Running {
    follower: Follower,
    mounting: ResolvedMounting,
    /// The latest odometry pose fed (for `map → odom`).
    odom_from_base: Option<Pose2>,
}

enum Phase {
    Starting(Box<Starting>),
    Running(Box<Running>),
}

/// A message converted for the follower, with the input it counts as.
enum Incoming {
    Scan(Message, String),
    Odometry(Message, String, String),
    Camera(Message),
    People(Message),
}

impl Incoming {
    fn message(&self) -> &Message {
        match self {
            Self::Scan(m, _) | Self::Odometry(m, _, _) | Self::Camera(m) | Self::People(m) => m,
        }
    }
}

/// The follower running as a ROS 2 node.
pub struct FootstepsNode {
    params: NodeParams,
    spec: FollowerSpec,
    phase: Phase,
    // Fields drop in order: the readers and writers go before the node and its
    // participant, which must outlive them.
    inputs: Inputs,
    outputs: Outputs,
    node: Node,
    /// Held only to outlive `node` (see [`dds_node`]).
    _context: ros2_client::Context,
    clock: RosClock,
    tf: TfBuffer,
    watchdog: StalenessWatchdog,
    camera: CameraSync,
    depth_for_boxes: DepthForBoxes,
    camera_ready_at: Option<Instant>,
    stale: bool,
    ever_flowed: bool,
    last_zero: Option<Timestamp>,
    last_status: Option<Instant>,
    alarm: bool,
    path_key: Option<(usize, u64)>,
    path_points: Vec<Point2>,
    stats: NodeStats,
    warnings: u64,
    announcements: Vec<String>,
}

impl std::fmt::Debug for FootstepsNode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FootstepsNode")
            .field("params", &self.params)
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

fn topic_name(name: &str) -> Result<Name, NodeError> {
    Name::parse(name).map_err(|e| NodeError::Name(format!("topic {name:?}: {e:?}")))
}

/// Creates a subscription to `name` carrying `T`.
pub fn subscribe<T: RosMessage + DeserializeOwned + 'static>(
    node: &mut Node,
    name: &str,
    qos: QosProfile,
) -> Result<Subscription<T>, NodeError> {
    let topic = node
        .create_topic(&topic_name(name)?, type_name(T::TYPE_NAME), &qos)
        .map_err(|e| NodeError::Dds(format!("topic {name}: {e:?}")))?;
    node.create_subscription::<T>(&topic, Some(qos))
        .map_err(|e| NodeError::Dds(format!("subscription {name}: {e:?}")))
}

/// Creates a publisher of `T` on `name`.
pub fn advertise<T: RosMessage + Serialize>(
    node: &mut Node,
    name: &str,
    qos: QosProfile,
) -> Result<Publisher<T>, NodeError> {
    let topic = node
        .create_topic(&topic_name(name)?, type_name(T::TYPE_NAME), &qos)
        .map_err(|e| NodeError::Dds(format!("topic {name}: {e:?}")))?;
    node.create_publisher::<T>(&topic, Some(qos))
        .map_err(|e| NodeError::Dds(format!("publisher {name}: {e:?}")))
}

/// Takes up to [`MAX_TAKE_PER_POLL`] samples; a sample that cannot be decoded is counted
/// in `rejected` and skipped.
fn take_all<T: DeserializeOwned + 'static>(
    sub: &Subscription<T>,
    rejected: &mut u64,
    topic: &str,
) -> Vec<T> {
    let mut out = Vec::new();
    for _ in 0..MAX_TAKE_PER_POLL {
        match sub.take() {
            Ok(Some((msg, _info))) => out.push(msg),
            Ok(None) => break,
            Err(e) => {
                *rejected += 1;
                tracing::warn!("{topic}: cannot read a sample: {e:?}");
            }
        }
    }
    out
}

impl FootstepsNode {
    /// Joins the DDS domain and creates every subscription and publisher; the follower
    /// is built from `spec` once the inputs flow (see the module docs).
    pub fn new(params: NodeParams, spec: FollowerSpec) -> Result<Self, NodeError> {
        params.validate()?;
        participant::bound_fragmented_samples(params.max_message_bytes());
        let (mut node, context) = dds_node(
            params.domain_id,
            &params.network,
            &params.namespace,
            &params.node_name,
        )?;
        let t = &params.topics;
        let sensor = sensor_qos();
        let inputs = Inputs {
            scan: subscribe(&mut node, &t.scan, sensor.clone())?,
            odom: subscribe(&mut node, &t.odom, sensor.clone())?,
            detections: subscribe(&mut node, &t.detections, sensor.clone())?,
            camera_info: subscribe(&mut node, &t.camera_info, sensor.clone())?,
            tf: subscribe(&mut node, &t.tf, reliable_qos())?,
            tf_static: subscribe(&mut node, &t.tf_static, latched_qos())?,
            clock: if params.use_sim_time {
                Some(subscribe(&mut node, &t.clock, sensor)?)
            } else {
                None
            },
            rgb: if params.subscribe_images {
                Some(subscribe(&mut node, &t.image, image_qos())?)
            } else {
                None
            },
            depth: subscribe(&mut node, &t.depth, image_qos())?,
        };
        let reliable = reliable_qos();
        let cmd_vel = if params.cmd_vel_stamped {
            CmdPublisher::Stamped(advertise(&mut node, &t.cmd_vel, reliable.clone())?)
        } else {
            CmdPublisher::Plain(advertise(&mut node, &t.cmd_vel, reliable.clone())?)
        };
        let outputs = Outputs {
            cmd_vel,
            leader: advertise(&mut node, &t.leader, reliable.clone())?,
            path: advertise(&mut node, &t.path, reliable.clone())?,
            state: advertise(&mut node, &t.state, reliable.clone())?,
            alarm: advertise(&mut node, &t.alarm, reliable.clone())?,
            tf: advertise(&mut node, &t.tf, reliable.clone())?,
            markers: advertise(&mut node, &t.markers, reliable)?,
        };
        let announcements = vec![startup_line(&params)];
        Ok(Self {
            clock: if params.use_sim_time {
                RosClock::sim()
            } else {
                RosClock::wall()
            },
            watchdog: StalenessWatchdog::new(params.stale_after_s),
            camera: CameraSync::new(params.camera_sync_tolerance_s),
            depth_for_boxes: DepthForBoxes::new(params.camera_sync_tolerance_s),
            camera_ready_at: None,
            stats: NodeStats {
                state: "starting".into(),
                ..NodeStats::default()
            },
            params,
            spec,
            phase: Phase::Starting(Box::default()),
            node,
            _context: context,
            inputs,
            outputs,
            tf: TfBuffer::new(),
            stale: true,
            ever_flowed: false,
            last_zero: None,
            last_status: None,
            alarm: false,
            path_key: None,
            path_points: Vec::new(),
            warnings: 0,
            announcements,
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &NodeParams {
        &self.params
    }

    /// The counters so far.
    pub fn stats(&self) -> &NodeStats {
        &self.stats
    }

    /// The follower, once built.
    pub fn follower(&self) -> Option<&Follower> {
        match &self.phase {
            Phase::Running(r) => Some(&r.follower),
            Phase::Starting(_) => None,
        }
    }

    /// The mountings the follower was built with, once built.
    pub fn mounting(&self) -> Option<&ResolvedMounting> {
        match &self.phase {
            Phase::Running(r) => Some(&r.mounting),
            Phase::Starting(_) => None,
        }
    }

    /// The transform tree heard so far.
    pub fn tf(&self) -> &TfBuffer {
        &self.tf
    }

    /// The underlying ROS 2 node.
    pub fn ros_node(&self) -> &Node {
        &self.node
    }

    /// What the node has to tell the user since the last call (the resolved topics,
    /// frames and mountings at start-up), one paragraph each.
    pub fn take_announcements(&mut self) -> Vec<String> {
        std::mem::take(&mut self.announcements)
    }

    /// Polls until `stop` is set, then publishes zero and returns the counters. `announce`
    /// gets every start-up report as it is made.
    pub fn run(&mut self, stop: &AtomicBool, mut announce: impl FnMut(&str)) -> NodeStats {
        let idle = Duration::from_secs_f64(self.params.poll_interval_s);
        while !stop.load(Ordering::SeqCst) {
            let handled = self.spin_once(Instant::now());
            for line in self.take_announcements() {
                announce(&line);
            }
            if handled == 0 {
                std::thread::sleep(idle);
            }
        }
        self.stop_robot();
        self.stats.clone()
    }

    /// Publishes zero [`SHUTDOWN_ZEROS`] times, a few milliseconds apart.
    pub fn stop_robot(&mut self) {
        for _ in 0..SHUTDOWN_ZEROS {
            if self.publish_cmd(self.clock.ros_time(), Twist::ZERO) {
                self.stats.shutdown_zeros += 1;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        // Give the reliable writer a moment to see the zero acknowledged before the
        // participant is torn down.
        std::thread::sleep(Duration::from_millis(100));
    }

    /// Handles everything that arrived, then the watchdog and the status heartbeat.
    /// Returns how many messages were handled.
    pub fn spin_once(&mut self, now: Instant) -> usize {
        let batch = self.collect();
        let handled = batch.len();
        let clock_now = self.clock.monotonic(now);
        // Whatever this poll took counts as heard before anything is judged stale: after
        // a slow camera frame the queued scans and odometry are fresh, not silent.
        for incoming in &batch {
            match incoming {
                Incoming::Scan(..) => self.watchdog.heard(RequiredInput::Scan, clock_now),
                Incoming::Odometry(..) => self.watchdog.heard(RequiredInput::Odometry, clock_now),
                Incoming::Camera(_) | Incoming::People(_) => {}
            }
        }
        self.update_staleness(clock_now);
        if let Phase::Starting(starting) = &mut self.phase {
            for incoming in &batch {
                match incoming {
                    Incoming::Scan(_, frame) if starting.lidar_frame.is_none() => {
                        starting.lidar_frame = Some(frame.clone());
                    }
                    Incoming::Odometry(Message::Odometry(o), parent, child) => {
                        starting.odometry = Some((o.clone(), parent.clone(), child.clone()));
                    }
                    _ => {}
                }
            }
            if starting.since.is_none() && !batch.is_empty() {
                starting.since = Some(now);
            }
            self.try_start(now);
        } else {
            self.feed_batch(batch);
        }
        self.update_staleness(self.clock.monotonic(now));
        self.heartbeat(now);
        self.stats.oversized_fragments = participant::refused_fragmented_samples();
        handled
    }

    /// Builds the follower once scan and odometry flow and TF has answered (or the wait
    /// for it is over).
    fn try_start(&mut self, now: Instant) {
        let Phase::Starting(starting) = &self.phase else {
            return;
        };
        let (Some(lidar_reported), Some((odometry, odom_parent, odom_child))) =
            (starting.lidar_frame.clone(), starting.odometry.clone())
        else {
            return;
        };
        let since = starting.since;
        let lidar_frame = self.params.frames.lidar.clone().unwrap_or(lidar_reported);
        let camera_frame = self
            .params
            .frames
            .camera
            .clone()
            .or_else(|| self.camera.info().map(|i| i.header.frame_id.clone()))
            .filter(|f| !f.is_empty());
        let base = self.params.frames.base.clone();
        // Both mountings from TF, or the wait is over (a robot without a camera, or
        // without TF, starts `tf_wait_s` after its scans and odometry).
        let tf_ready = self.tf.lookup(&base, &lidar_frame).is_ok()
            && camera_frame
                .as_deref()
                .is_some_and(|c| self.tf.lookup(&base, c).is_ok());
        let waited = since.is_some_and(|t| {
            now.saturating_duration_since(t).as_secs_f64() >= self.params.tf_wait_s
        });
        if !(tf_ready || waited) {
            return;
        }
        let mut notes = Vec::new();
        if odom_child.trim_start_matches('/') != base.trim_start_matches('/') {
            notes.push(format!(
                "odometry's child_frame_id is {odom_child:?}, the base frame {base:?}"
            ));
        }
        if odom_parent.trim_start_matches('/') != self.params.frames.odom.trim_start_matches('/') {
            notes.push(format!(
                "odometry's frame_id is {odom_parent:?}, the odom frame {:?}",
                self.params.frames.odom
            ));
        }
        let resolved = resolve(
            &self.tf,
            &base,
            &lidar_frame,
            camera_frame.as_deref(),
            &self.spec.params.mounting,
        );
        let mut params = self.spec.params.clone();
        params.mounting = resolved.mounting;
        // Without a map, ⟨W⟩ is the odometry frame: the follower starts at the odometry
        // pose it is fed first.
        let start_pose = if self.spec.grid.is_some() {
            self.spec.initial_pose
        } else {
            odometry.pose
        };
        let identifier = match self.spec.identifier.take() {
            Some(id) => Some(id),
            None => match &mut self.spec.rebuild_identifier {
                Some(rebuild) => match rebuild() {
                    Ok(id) => Some(id),
                    Err(e) => {
                        self.warn_limited(format_args!("rebuilding the CNN recogniser: {e}"));
                        return;
                    }
                },
                None => None,
            },
        };
        let follower = match Follower::new(params, start_pose, self.spec.grid.as_ref(), identifier)
        {
            Ok(f) => f,
            Err(e) => {
                self.warn_limited(format_args!("cannot build the follower: {e}"));
                return;
            }
        };
        self.announcements.push(mounting_report(
            &self.params,
            &resolved,
            self.spec.grid.is_some(),
            &notes,
        ));
        self.stats.state = follower.state().name().to_string();
        self.phase = Phase::Running(Box::new(Running {
            follower,
            mounting: resolved,
            odom_from_base: None,
        }));
        // The odometry the start pose came from goes first, so ⟨W⟩ ≡ odom exactly.
        let first = Incoming::Odometry(Message::Odometry(odometry), odom_parent, odom_child);
        self.feed(&first);
    }

    /// Feeds one poll's messages (see the module docs for the order).
    fn feed_batch(&mut self, batch: Vec<Incoming>) {
        let (mut frames, mut rest): (Vec<Incoming>, Vec<Incoming>) = batch
            .into_iter()
            .partition(|m| matches!(m, Incoming::Camera(_)));
        rest.sort_by_key(|m| m.message().stamp());
        for incoming in &rest {
            self.feed(incoming);
        }
        frames.sort_by_key(|m| m.message().stamp());
        if let Some(frame) = frames.pop() {
            self.stats.camera_frames_dropped += frames.len() as u64;
            let ready = self.camera_ready_at.is_none_or(|t| Instant::now() >= t);
            if ready {
                let started = Instant::now();
                self.feed(&frame);
                let cost = started.elapsed();
                let pause = cost.mul_f64(1.0 / self.params.camera_duty_cycle - 1.0);
                self.camera_ready_at = Some(Instant::now() + pause);
            } else {
                self.stats.camera_frames_dropped += 1;
            }
        }
    }

    /// Drains the subscriptions and converts what they held.
    fn collect(&mut self) -> Vec<Incoming> {
        let t = self.params.topics.clone();
        let mut rejected = 0;
        let mut batch = Vec::new();
        if let Some(clock) = &self.inputs.clock {
            for msg in take_all(clock, &mut rejected, &t.clock) {
                let now: Timestamp = msg.clock.into();
                if let Err(e) = self.clock.on_clock(now) {
                    self.restart_on_clock_jump(&e, now);
                }
            }
        }
        for (sub, is_static, topic) in [
            (&self.inputs.tf_static, true, &t.tf_static),
            (&self.inputs.tf, false, &t.tf),
        ] {
            for msg in take_all(sub, &mut rejected, topic) {
                for note in self.tf.insert_message(&msg, is_static) {
                    self.stats.tf_problems += 1;
                    self.warnings += 1;
                    if self.warnings <= 10 || self.warnings.is_multiple_of(100) {
                        tracing::warn!("{topic}: {note}");
                    }
                }
            }
        }
        for info in take_all(&self.inputs.camera_info, &mut rejected, &t.camera_info) {
            self.camera.on_info(info);
        }
        for msg in take_all(&self.inputs.scan, &mut rejected, &t.scan) {
            let frame = msg.header.frame_id.clone();
            match msg.to_core() {
                Ok(scan) => batch.push(Incoming::Scan(Message::Scan(scan), frame)),
                Err(e) => {
                    rejected += 1;
                    tracing::warn!("{}: {e}", t.scan);
                }
            }
        }
        for msg in take_all(&self.inputs.odom, &mut rejected, &t.odom) {
            let (parent, child) = (msg.header.frame_id.clone(), msg.child_frame_id.clone());
            match msg.to_core() {
                Ok(o) => batch.push(Incoming::Odometry(Message::Odometry(o), parent, child)),
                Err(e) => {
                    rejected += 1;
                    tracing::warn!("{}: {e}", t.odom);
                }
            }
        }
        let mut frames = Vec::new();
        let depth_images = take_all(&self.inputs.depth, &mut rejected, &t.depth);
        if let Some(rgb) = &self.inputs.rgb {
            for image in take_all(rgb, &mut rejected, &t.image) {
                frames.extend(self.camera.on_rgb(image));
            }
            for image in depth_images {
                frames.extend(self.camera.on_depth(image));
            }
        } else {
            for image in depth_images {
                match image.to_depth() {
                    Ok(d) => self.depth_for_boxes.on_depth(image.header.timestamp(), d),
                    Err(e) => {
                        rejected += 1;
                        tracing::warn!("{}: {e}", t.depth);
                    }
                }
            }
        }
        for frame in frames {
            match frame {
                Ok(frame) => batch.push(Incoming::Camera(Message::Camera(frame))),
                Err(e) => {
                    rejected += 1;
                    tracing::warn!("camera: {e}");
                }
            }
        }
        let detections = take_all(&self.inputs.detections, &mut rejected, &t.detections);
        if !detections.is_empty() {
            match self.camera.info().map(CameraInfo::to_intrinsics) {
                Some(Ok(intrinsics)) => {
                    for msg in detections {
                        let (mut people, _skipped) = msg.to_people(intrinsics);
                        self.stats.boxes_given_depth +=
                            self.depth_for_boxes.fill(&mut people) as u64;
                        batch.push(Incoming::People(Message::People(people)));
                    }
                }
                Some(Err(e)) => {
                    rejected += detections.len() as u64;
                    tracing::warn!("{}: {e}", t.camera_info);
                }
                None => {
                    // Boxes without a calibration cannot be placed; they are dropped
                    // until the first CameraInfo arrives.
                    rejected += detections.len() as u64;
                }
            }
        }
        self.stats.rejected += rejected;
        batch
    }

    /// `/clock` went backwards: hold the robot still and start the follower over at the
    /// new time (dynamic TF and the watchdog's arrivals belong to the old time).
    fn restart_on_clock_jump(&mut self, error: &ClockError, now: Timestamp) {
        tracing::error!("{error}: holding the robot still and starting the follower over");
        self.stats.clock_resets += 1;
        self.clock.restart_at(now);
        self.tf.clear_dynamic();
        self.watchdog.reset();
        self.camera = CameraSync::new(self.params.camera_sync_tolerance_s);
        self.path_key = None;
        self.path_points.clear();
        self.phase = Phase::Starting(Box::default());
        self.stats.state = "starting".into();
        self.publish_cmd(now, Twist::ZERO);
    }

    /// Feeds one message to the follower and publishes what it answers.
    fn feed(&mut self, incoming: &Incoming) {
        let message = incoming.message();
        let handled = {
            let Phase::Running(running) = &mut self.phase else {
                return;
            };
            let handled = running.follower.handle(message);
            if let (Ok(_), Message::Odometry(o)) = (&handled, message) {
                running.odom_from_base = Some(o.pose);
            }
            handled
        };
        match incoming {
            Incoming::Scan(..) => self.stats.scans += 1,
            Incoming::Odometry(..) => self.stats.odometry += 1,
            Incoming::Camera(_) => self.stats.camera_frames += 1,
            Incoming::People(_) => self.stats.detection_arrays += 1,
        }
        let output = match handled {
            Ok(output) => output,
            Err(e) => {
                self.stats.rejected += 1;
                self.warn_limited(format_args!(
                    "follower refused a message at {}: {e}",
                    message.stamp()
                ));
                return;
            }
        };
        if let Some(twist) = output.command
            && !self.stale
            && self.publish_cmd(message.stamp(), twist)
        {
            self.stats.commands += 1;
        }
        let world = self.world_frame().to_string();
        if let Some(estimate) = &output.leader {
            let msg = outputs::leader(estimate, &world);
            self.publish(&self.outputs.leader, msg, "leader");
            let frame = outputs::leader_frame(estimate, &world, &self.params.frames.leader);
            self.publish(&self.outputs.tf, frame, "tf");
        }
        if matches!(incoming, Incoming::Scan(..)) {
            self.after_scan(message.stamp(), output.leader.as_ref());
        }
        let mut status_changed = false;
        for event in &output.events {
            match event {
                FollowerEvent::State { .. } => status_changed = true,
                FollowerEvent::Control(e) if e.kind == EventKind::AlarmOn => {
                    self.alarm = true;
                    status_changed = true;
                }
                FollowerEvent::Control(e) if e.kind == EventKind::AlarmOff => {
                    self.alarm = false;
                    status_changed = true;
                }
                _ => {}
            }
        }
        if status_changed {
            self.publish_status(output.state);
        }
    }

    /// The frame ⟨W⟩ is published in: `map` with a map, else `odom`.
    fn world_frame(&self) -> &str {
        if self.spec.grid.is_some() {
            &self.params.frames.map
        } else {
            &self.params.frames.odom
        }
    }

    /// After a scan: the path (when it grew), `map → odom`, the markers.
    fn after_scan(
        &mut self,
        stamp: Timestamp,
        leader: Option<&footsteps_estimation::filter::LeaderEstimate>,
    ) {
        let Phase::Running(running) = &self.phase else {
            return;
        };
        let follower = &running.follower;
        let world = self.world_frame().to_string();
        // The path changes only when a waypoint is added; resample only then.
        let key = follower
            .path()
            .map(|p| (follower.waypoints().len(), p.length().to_bits()));
        if key.is_some() && key != self.path_key {
            self.path_key = key;
            self.path_points = outputs::path_points(follower).unwrap_or_default();
            if !self.path_points.is_empty() {
                let msg = PathMsg::from_points(stamp, &world, &self.path_points);
                self.publish(&self.outputs.path, msg, "path");
            }
        }
        let map_from_base = follower.world_from_robot();
        if self.spec.grid.is_some()
            && let Some(odom_from_base) = running.odom_from_base
        {
            let f = &self.params.frames;
            let msg = outputs::map_to_odom(stamp, &f.map, &f.odom, map_from_base, odom_from_base);
            self.publish(&self.outputs.tf, msg, "tf");
        }
        let people: Vec<Point2> = follower
            .last_update()
            .map(|u| {
                let world_from_lidar = u
                    .world_from_robot
                    .compose(follower.params().mounting.robot_from_lidar);
                let leader_cluster = u.fusion.cluster_index;
                u.candidates_in_lidar
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| Some(*i) != leader_cluster)
                    .map(|(_, &p)| world_from_lidar.transform_point(p))
                    .collect()
            })
            .unwrap_or_default();
        let scene = MarkerScene {
            stamp,
            frame: &world,
            path: &self.path_points,
            leader: leader.or_else(|| follower.last_update().and_then(|u| u.estimate.as_ref())),
            people: &people,
            robot: map_from_base,
            state: follower.state().name(),
            alarm: self.alarm,
        };
        let msg = markers(&scene);
        self.publish(&self.outputs.markers, msg, "markers");
    }

    fn publish_status(&mut self, state: FollowerState) {
        self.stats.state = state.name().to_string();
        self.publish(&self.outputs.state, outputs::state(state), "state");
        self.publish(&self.outputs.alarm, outputs::alarm(self.alarm), "alarm");
    }

    fn heartbeat(&mut self, now: Instant) {
        let due = self.last_status.is_none_or(|t| {
            now.saturating_duration_since(t).as_secs_f64() >= self.params.status_period_s
        });
        if due {
            self.last_status = Some(now);
            match self.follower().map(Follower::state) {
                Some(state) => self.publish_status(state),
                None => {
                    let msg = StringMsg {
                        data: "starting".into(),
                    };
                    self.publish(&self.outputs.state, msg, "state");
                    self.publish(&self.outputs.alarm, outputs::alarm(false), "alarm");
                }
            }
        }
    }

    /// Tracks the watchdog; while stale (or starting), publishes zero every
    /// `zero_repeat_s` of the node's clock.
    fn update_staleness(&mut self, now: Timestamp) {
        let stale_input = self.watchdog.stale_input(now);
        let stale = stale_input.is_some() || matches!(self.phase, Phase::Starting(_));
        if stale != self.stale {
            if stale {
                if self.ever_flowed {
                    self.stats.stale_episodes += 1;
                }
                if let Some(input) = stale_input {
                    tracing::warn!(
                        "{} silent for more than {:.3} s: commanding zero velocity",
                        input.name(),
                        self.params.stale_after_s
                    );
                }
                self.last_zero = None;
            } else {
                self.ever_flowed = true;
                tracing::info!("scan and odometry flowing: following");
            }
            self.stale = stale;
        }
        if stale {
            let repeat_ns = (self.params.zero_repeat_s * 1e9) as i64;
            let due = self
                .last_zero
                .is_none_or(|t| now.nanos() - t.nanos() >= repeat_ns || now < t);
            if due && self.publish_cmd(self.clock.ros_time(), Twist::ZERO) {
                self.last_zero = Some(now);
                self.stats.stale_zeros += 1;
            }
        }
    }

    fn publish_cmd(&self, stamp: Timestamp, twist: Twist) -> bool {
        match &self.outputs.cmd_vel {
            CmdPublisher::Stamped(p) => {
                let msg = outputs::cmd_vel_stamped(stamp, &self.params.frames.base, twist);
                self.publish(p, msg, "cmd_vel")
            }
            CmdPublisher::Plain(p) => self.publish(p, outputs::cmd_vel(twist), "cmd_vel"),
        }
    }

    fn publish<T: Serialize + std::fmt::Debug>(
        &self,
        publisher: &Publisher<T>,
        msg: T,
        what: &str,
    ) -> bool {
        match publisher.publish(msg) {
            Ok(()) => true,
            Err(e) => {
                tracing::warn!("publishing {what}: {e:?}");
                false
            }
        }
    }

    fn warn_limited(&mut self, args: std::fmt::Arguments<'_>) {
        // The first ten, then every hundredth: a stream of bad messages must not flood
        // the log at the sensor rate.
        self.warnings += 1;
        if self.warnings <= 10 || self.warnings.is_multiple_of(100) {
            tracing::warn!("{args} ({} so far)", self.warnings);
        }
    }
}

/// The first start-up report: network, clock and topics.
fn startup_line(p: &NodeParams) -> String {
    let t = &p.topics;
    let cmd_type = if p.cmd_vel_stamped {
        "geometry_msgs/TwistStamped"
    } else {
        "geometry_msgs/Twist"
    };
    let images = if p.subscribe_images {
        format!("{} + {} (CNN)", t.image, t.depth)
    } else {
        format!("{} (depth for boxes)", t.depth)
    };
    format!(
        "footsteps node {}{}: DDS domain {}, {}; clock: {}\n  in:  {} {} {} {} {} {} {}{}\n  out: {} ({cmd_type}) {} {} {} {} {} {}",
        p.namespace.trim_end_matches('/'),
        format_args!("/{}", p.node_name),
        p.domain_id,
        p.network.describe(),
        if p.use_sim_time {
            format!("sim time from {}", t.clock)
        } else {
            "wall".to_string()
        },
        t.scan,
        t.odom,
        t.camera_info,
        images,
        t.detections,
        t.tf,
        t.tf_static,
        if p.use_sim_time {
            format!(" {}", t.clock)
        } else {
            String::new()
        },
        t.cmd_vel,
        t.leader,
        t.path,
        t.state,
        t.alarm,
        t.markers,
        t.tf,
    )
}

/// The second start-up report: frames and where each mounting came from.
fn mounting_report(
    p: &NodeParams,
    m: &ResolvedMounting,
    localised: bool,
    notes: &[String],
) -> String {
    let f = &p.frames;
    let world = if localised {
        format!(
            "{} (localised on the map; publishing {} -> {})",
            f.map, f.map, f.odom
        )
    } else {
        format!("{} (dead reckoning)", f.odom)
    };
    let mut out = format!(
        "footsteps node: following\n  frames: world {world}, base {}, scan {}, camera {}, leader {}\n  LIDAR mounting {}\n  camera mounting {}",
        f.base,
        m.lidar_frame,
        m.camera_frame.as_deref().unwrap_or("(unknown)"),
        f.leader,
        m.lidar.describe(),
        m.camera.describe(),
    );
    for w in m.warnings.iter().chain(notes) {
        out.push_str(&format!("\n  warning: {w}"));
    }
    out
}
