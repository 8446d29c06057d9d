//! The simulated robot on the other side of DDS: plays a scenario into a running node
//! and drives the simulated robot with the node's `/cmd_vel`, closing the loop across
//! processes (and, with [`CycloneTransport`], across DDS implementations).
//!
//! The simulator stands in for the robot: its scans go out as `sensor_msgs/LaserScan`,
//! its wheel odometry as `nav_msgs/Odometry`, its sensor mountings once on `/tf_static`,
//! and its camera's person boxes (the simulator renders boxes, not images) as
//! `vision_msgs/Detection2DArray` with the colour `CameraInfo` (or, for the CNN, rendered
//! colour and depth images). Simulated time is paced to the wall clock. The player first
//! waits for the node's first `/cmd_vel` (the node commands zero while it has no inputs),
//! so no bootstrap frame is lost to discovery. At `report_at_s` simulated seconds it
//! reports the following error (distance from the robot to the leader's true footsteps,
//! as `footsteps sim` scores it), then plays on until told to stop.

use std::io::{Read, Write};
use std::process::{Child, ChildStdin};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use footsteps::report::error_stats::{ErrorStats, distance_to_polyline};
use footsteps_core::{
    DepthImage, Isometry3, Message, PersonObservation, PersonObservations, Point2, RgbImage,
    Timestamp, Twist,
};
use footsteps_io::ros2::msgs::geometry_msgs::{
    Transform, TransformStamped, Twist as TwistMsg, TwistStamped,
};
use footsteps_io::ros2::msgs::nav_msgs::Odometry as OdometryMsg;
use footsteps_io::ros2::msgs::rosgraph_msgs::Clock;
use footsteps_io::ros2::msgs::sensor_msgs::{CameraInfo, Image, LaserScan as LaserScanMsg};
use footsteps_io::ros2::msgs::std_msgs::Header;
use footsteps_io::ros2::msgs::tf2_msgs::TFMessage;
use footsteps_io::ros2::{self as ros2, RosMessage};
use footsteps_ros::node::{advertise, subscribe};
use footsteps_ros::{
    Detection2DArray, NetworkScope, TopicNames, dds_node, latched_qos, reliable_qos, sensor_qos,
};
use footsteps_sim::{Scenario, SensorMounts, SimEvent, Simulator};
use ros2_client::Publisher;
use serde::Serialize;

/// The frames the simulated robot publishes in.
pub const LIDAR_FRAME: &str = "laser";
/// The camera's optical frame.
pub const CAMERA_FRAME: &str = "camera_color_optical_frame";

/// One message for the node.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // One message at a time, moved straight to the wire.
pub enum Outgoing {
    /// `/scan`.
    Scan(LaserScanMsg),
    /// `/odom`.
    Odom(OdometryMsg),
    /// `/camera/color/camera_info`.
    Info(CameraInfo),
    /// `/footsteps/people`.
    Boxes(Detection2DArray),
    /// `/camera/color/image_raw`.
    Rgb(Image),
    /// `/camera/aligned_depth_to_color/image_raw`.
    Depth(Image),
    /// `/tf_static`.
    TfStatic(TFMessage),
    /// `/clock`.
    Clock(Clock),
}

/// How the player reaches the node.
pub trait Transport {
    /// Sends one message; false if it could not be sent.
    fn send(&mut self, message: Outgoing) -> bool;
    /// The commands that arrived since the last call, oldest first.
    fn commands(&mut self) -> Vec<Twist>;
}

/// A RustDDS participant of our own, in this process.
pub struct RustDdsTransport {
    scan: Publisher<LaserScanMsg>,
    odom: Publisher<OdometryMsg>,
    info: Publisher<CameraInfo>,
    boxes: Publisher<Detection2DArray>,
    rgb: Publisher<Image>,
    depth: Publisher<Image>,
    tf_static: Publisher<TFMessage>,
    clock: Publisher<Clock>,
    cmd: CmdSubscription,
    _node: ros2_client::Node,
}

enum CmdSubscription {
    Stamped(ros2_client::Subscription<TwistStamped>),
    Plain(ros2_client::Subscription<TwistMsg>),
}

impl RustDdsTransport {
    /// A player node on `domain` within `scope`, subscribing `/cmd_vel` as TwistStamped
    /// (`stamped`) or Twist.
    pub fn new(domain: u16, scope: &NetworkScope, topics: &TopicNames, stamped: bool) -> Self {
        let (mut node, _context) =
            dds_node(domain, scope, "/", "footsteps_player").expect("player node");
        let sensor = sensor_qos();
        let cmd = if stamped {
            CmdSubscription::Stamped(
                subscribe(&mut node, &topics.cmd_vel, reliable_qos()).expect("cmd"),
            )
        } else {
            CmdSubscription::Plain(
                subscribe(&mut node, &topics.cmd_vel, reliable_qos()).expect("cmd"),
            )
        };
        Self {
            scan: advertise(&mut node, &topics.scan, sensor.clone()).expect("scan"),
            odom: advertise(&mut node, &topics.odom, sensor.clone()).expect("odom"),
            info: advertise(&mut node, &topics.camera_info, sensor.clone()).expect("info"),
            boxes: advertise(&mut node, &topics.detections, sensor.clone()).expect("boxes"),
            rgb: advertise(&mut node, &topics.image, sensor.clone()).expect("rgb"),
            depth: advertise(&mut node, &topics.depth, sensor.clone()).expect("depth"),
            tf_static: advertise(&mut node, &topics.tf_static, latched_qos()).expect("tf_static"),
            clock: advertise(&mut node, &topics.clock, sensor).expect("clock"),
            cmd,
            _node: node,
        }
    }
}

impl Transport for RustDdsTransport {
    fn send(&mut self, message: Outgoing) -> bool {
        match message {
            Outgoing::Scan(m) => self.scan.publish(m).is_ok(),
            Outgoing::Odom(m) => self.odom.publish(m).is_ok(),
            Outgoing::Info(m) => self.info.publish(m).is_ok(),
            Outgoing::Boxes(m) => self.boxes.publish(m).is_ok(),
            Outgoing::Rgb(m) => self.rgb.publish(m).is_ok(),
            Outgoing::Depth(m) => self.depth.publish(m).is_ok(),
            Outgoing::TfStatic(m) => self.tf_static.publish(m).is_ok(),
            Outgoing::Clock(m) => self.clock.publish(m).is_ok(),
        }
    }

    fn commands(&mut self) -> Vec<Twist> {
        let mut out = Vec::new();
        match &self.cmd {
            CmdSubscription::Stamped(s) => {
                while let Ok(Some((m, _))) = s.take() {
                    out.extend(m.twist.to_core().ok());
                }
            }
            CmdSubscription::Plain(s) => {
                while let Ok(Some((m, _))) = s.take() {
                    out.extend(m.to_core().ok());
                }
            }
        }
        out
    }
}

/// Eclipse Cyclone DDS, through its Python binding: `cyclone_relay.py` publishes what it
/// reads on its standard input and writes the `/cmd_vel` it receives to its standard
/// output, both as CDR (serialised and deserialised by Cyclone's own IDL types).
pub struct CycloneTransport {
    child: Child,
    stdin: ChildStdin,
    commands: mpsc::Receiver<Twist>,
}

impl CycloneTransport {
    /// Starts the relay with `python` on `domain`; its log goes to `log`.
    pub fn new(python: &str, domain: u16, log: std::fs::File) -> Self {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
        let mut child = std::process::Command::new(python)
            .arg(dir.join("cyclone_relay.py"))
            .arg(domain.to_string())
            .env(
                "CYCLONEDDS_URI",
                format!("file://{}", dir.join("cyclonedds-loopback.xml").display()),
            )
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .stderr(log)
            .spawn()
            .expect("starting the Cyclone DDS relay");
        let stdin = child.stdin.take().expect("relay stdin");
        let mut stdout = child.stdout.take().expect("relay stdout");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut len = [0u8; 4];
            while stdout.read_exact(&mut len).is_ok() {
                let mut data = vec![0u8; u32::from_le_bytes(len) as usize];
                if stdout.read_exact(&mut data).is_err() {
                    break;
                }
                if let Ok(m) = ros2::decode::<TwistStamped>(&data)
                    && let Ok(t) = m.twist.to_core()
                    && tx.send(t).is_err()
                {
                    break;
                }
            }
        });
        Self {
            child,
            stdin,
            commands: rx,
        }
    }

    fn frame<T: RosMessage + Serialize>(&mut self, topic: u8, msg: &T) -> bool {
        let Ok(data) = ros2::encode(msg) else {
            return false;
        };
        let mut frame = vec![topic];
        frame.extend((data.len() as u32).to_le_bytes());
        frame.extend(data);
        self.stdin
            .write_all(&frame)
            .and_then(|()| self.stdin.flush())
            .is_ok()
    }
}

impl Drop for CycloneTransport {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Transport for CycloneTransport {
    fn send(&mut self, message: Outgoing) -> bool {
        // The topic numbers of cyclone_relay.py.
        match &message {
            Outgoing::Scan(m) => self.frame(0, m),
            Outgoing::Odom(m) => self.frame(1, m),
            Outgoing::Info(m) => self.frame(2, m),
            Outgoing::Boxes(m) => self.frame(3, m),
            Outgoing::TfStatic(m) => self.frame(4, m),
            Outgoing::Clock(m) => self.frame(5, m),
            Outgoing::Rgb(_) | Outgoing::Depth(_) => false,
        }
    }

    fn commands(&mut self) -> Vec<Twist> {
        self.commands.try_iter().collect()
    }
}

/// What to play.
#[derive(Debug, Clone)]
pub struct PlayOptions {
    /// Simulated seconds after which the report is made.
    pub report_at_s: f64,
    /// Rendered images instead of boxes (for the CNN).
    pub images: bool,
    /// Publish the sensor mountings on `/tf_static`.
    pub tf_static: bool,
    /// Publish `/clock` (sim time) at every physics step.
    pub clock: bool,
    /// Longest wait for the node's first `/cmd_vel` (wall seconds).
    pub wait_s: f64,
}

impl Default for PlayOptions {
    fn default() -> Self {
        Self {
            report_at_s: 16.0,
            images: false,
            tf_static: true,
            clock: false,
            wait_s: 30.0,
        }
    }
}

/// The report of a played run.
#[derive(Debug, Clone, Serialize)]
pub struct PlayerReport {
    /// Scenario name.
    pub scenario: String,
    /// Seed.
    pub seed: u64,
    /// Simulated seconds played.
    pub sim_time_s: f64,
    /// Wall seconds since the simulation started.
    pub wall_s: f64,
    /// Distance the robot drove (m).
    pub travelled_m: f64,
    /// Distance the leader walked (m).
    pub leader_walked_m: f64,
    /// Distance from the robot to the leader's true footsteps once the robot moves (m).
    pub following_error: ErrorStats,
    /// Mean of the same (m).
    pub mean_error_m: f64,
    /// Distance from the robot to the leader at the end (m).
    pub gap_to_leader_m: f64,
    /// /cmd_vel messages applied.
    pub commands_received: u64,
    /// Of those, how many were not zero.
    pub nonzero_commands: u64,
    /// The command in force at the end.
    pub last_command: [f64; 2],
    /// Collisions with walls or obstacles.
    pub collisions: u64,
    /// The robot drove more than 1 m and never strayed more than 1 m from the footsteps.
    pub moved_along_path: bool,
}

/// The mountings of the simulated robot as `/tf_static` (`base_link → laser`,
/// `base_link → camera optical frame`).
pub fn tf_static_of(mounts: &SensorMounts) -> TFMessage {
    let p = mounts.robot_from_lidar;
    let base_from_lidar =
        Isometry3::from_translation_rpy([p.x, p.y, mounts.lidar_height_m], 0.0, 0.0, p.theta);
    let base_from_camera = base_from_lidar.compose(&mounts.lidar_from_camera);
    let edge = |child: &str, iso: &Isometry3| TransformStamped {
        header: Header::new(Timestamp::ZERO, "base_link"),
        child_frame_id: child.into(),
        transform: Transform::from_isometry(iso),
    };
    TFMessage {
        transforms: vec![
            edge(LIDAR_FRAME, &base_from_lidar),
            edge(CAMERA_FRAME, &base_from_camera),
        ],
    }
}

/// Plays `sim` into the node through `transport` until `stop` is set (or the scenario
/// ends); the report goes to `report` at `options.report_at_s`.
pub fn play(
    mut sim: Simulator,
    transport: &mut dyn Transport,
    options: &PlayOptions,
    stop: &AtomicBool,
    report: mpsc::Sender<PlayerReport>,
) {
    let tf = tf_static_of(sim.mounts());
    // Wait for the node: it publishes zero while it has no inputs.
    let waited = Instant::now();
    let mut last_tf = None::<Instant>;
    loop {
        if options.tf_static && last_tf.is_none_or(|t| t.elapsed() > Duration::from_millis(500)) {
            transport.send(Outgoing::TfStatic(tf.clone()));
            last_tf = Some(Instant::now());
        }
        if !transport.commands().is_empty() {
            break;
        }
        assert!(
            waited.elapsed().as_secs_f64() < options.wait_s,
            "no /cmd_vel from the node within {} s",
            options.wait_s
        );
        if stop.load(Ordering::SeqCst) {
            return;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    // Discovery of the other direction completes in the same exchange; a short grace
    // lets the node's subscriptions match before the first scan goes out.
    std::thread::sleep(Duration::from_millis(500));
    if options.tf_static {
        transport.send(Outgoing::TfStatic(tf.clone()));
    }
    transport.commands();
    eprintln!(
        "player: node found after {:.1} s; playing {}",
        waited.elapsed().as_secs_f64(),
        sim.scenario().name
    );

    let intrinsics = sim.intrinsics();
    let robot_start = sim.truth().robot.position();
    let mut command = Twist::ZERO;
    let (mut received, mut nonzero, mut collisions) = (0u64, 0u64, 0u64);
    let mut travelled = 0.0;
    let mut last_robot = robot_start;
    let mut moving = false;
    let mut samples: Vec<Point2> = Vec::new();
    let mut reported = false;
    let wall = Instant::now();
    while !sim.is_finished() && !stop.load(Ordering::SeqCst) {
        for twist in transport.commands() {
            command = twist;
            received += 1;
            if twist != Twist::ZERO {
                nonzero += 1;
            }
        }
        let out = sim.step(command);
        if options.clock {
            transport.send(Outgoing::Clock(Clock {
                clock: out.stamp.into(),
            }));
        }
        collisions += out
            .events
            .iter()
            .filter(|e| matches!(e, SimEvent::Collision { .. }))
            .count() as u64;
        for message in &out.messages {
            match message {
                Message::Scan(scan) => {
                    transport.send(Outgoing::Scan(LaserScanMsg::from_core(scan, LIDAR_FRAME)));
                }
                Message::Odometry(o) => {
                    transport.send(Outgoing::Odom(OdometryMsg::from_core(
                        o,
                        "odom",
                        "base_link",
                    )));
                }
                Message::People(people) => {
                    transport.send(Outgoing::Info(CameraInfo::from_intrinsics(
                        people.stamp,
                        CAMERA_FRAME,
                        &intrinsics,
                    )));
                    if options.images {
                        let (rgb, depth) = render(people);
                        transport.send(Outgoing::Rgb(Image::from_rgb(
                            people.stamp,
                            CAMERA_FRAME,
                            &rgb,
                        )));
                        transport.send(Outgoing::Depth(Image::from_depth(
                            people.stamp,
                            CAMERA_FRAME,
                            &depth,
                        )));
                    } else {
                        transport.send(Outgoing::Boxes(Detection2DArray::from_people(
                            people,
                            CAMERA_FRAME,
                        )));
                    }
                }
                Message::Camera(_) => {}
            }
        }
        let robot = out.truth.robot.position();
        travelled += robot.distance(last_robot);
        last_robot = robot;
        if !moving && (robot.distance(robot_start) > 0.05 || out.truth.robot_twist.v.abs() > 0.05) {
            moving = true;
        }
        if moving && !reported {
            samples.push(robot);
        }
        let t = sim.time().as_secs_f64();
        if !reported && t >= options.report_at_s {
            let _ = report.send(score(
                &sim,
                &samples,
                robot_start,
                travelled,
                [received, nonzero, collisions],
                command,
                wall.elapsed().as_secs_f64(),
            ));
            reported = true;
        }
        // Pace simulated time to the wall clock; a loaded machine that falls behind
        // catches up without sleeping.
        let target = Duration::from_secs_f64(t);
        if let Some(wait) = target.checked_sub(wall.elapsed()) {
            std::thread::sleep(wait);
        }
    }
    if !reported {
        let _ = report.send(score(
            &sim,
            &samples,
            robot_start,
            travelled,
            [received, nonzero, collisions],
            command,
            wall.elapsed().as_secs_f64(),
        ));
    }
}

/// Runs [`play`] on its own thread; the handle's `stop` ends it.
pub struct PlayerThread {
    /// Set to stop playing (the sensors die).
    pub stop: Arc<AtomicBool>,
    /// The report, once made.
    pub report: mpsc::Receiver<PlayerReport>,
    handle: Option<std::thread::JoinHandle<()>>,
}

impl PlayerThread {
    /// Starts playing `scenario` (with `seed`) through the transport `make` builds, both
    /// on the new thread.
    pub fn start<T: Transport + 'static>(
        scenario: Scenario,
        seed: u64,
        options: PlayOptions,
        make: impl FnOnce() -> T + Send + 'static,
    ) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let (tx, rx) = mpsc::channel();
        let flag = Arc::clone(&stop);
        let handle = std::thread::spawn(move || {
            let sim = Simulator::new(&scenario, seed).expect("simulator");
            let mut transport = make();
            play(sim, &mut transport, &options, &flag, tx);
        });
        Self {
            stop,
            report: rx,
            handle: Some(handle),
        }
    }

    /// Stops the player and waits until its transport is gone (its sensors are dead).
    pub fn kill(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

impl Drop for PlayerThread {
    fn drop(&mut self) {
        self.kill();
    }
}

/// Scores the run so far against the leader's true footsteps.
fn score(
    sim: &Simulator,
    samples: &[Point2],
    robot_start: Point2,
    travelled_m: f64,
    [commands_received, nonzero_commands, collisions]: [u64; 3],
    command: Twist,
    wall_s: f64,
) -> PlayerReport {
    // The footsteps start where the robot stood: it first drives up to the spot where
    // the leader stood at the bootstrap.
    let mut footsteps = vec![robot_start];
    footsteps.extend(sim.leader_trajectory().iter().map(|p| p.pose.position()));
    let leader_walked_m = footsteps
        .windows(2)
        .skip(1)
        .map(|w| w[0].distance(w[1]))
        .sum();
    let mut hint = 0;
    let errors: Vec<f64> = samples
        .iter()
        .map(|&p| distance_to_polyline(p, &footsteps, &mut hint))
        .collect();
    let mean_error_m = if errors.is_empty() {
        0.0
    } else {
        errors.iter().sum::<f64>() / errors.len() as f64
    };
    let following_error = ErrorStats::from_errors(&errors);
    let truth = sim.truth();
    PlayerReport {
        scenario: sim.scenario().name.clone(),
        seed: sim.seed(),
        sim_time_s: sim.time().as_secs_f64(),
        wall_s,
        travelled_m,
        leader_walked_m,
        following_error,
        mean_error_m,
        gap_to_leader_m: truth
            .robot
            .position()
            .distance(truth.leader.pose.position()),
        commands_received,
        nonzero_commands,
        last_command: [command.v, command.omega],
        collisions,
        moved_along_path: travelled_m > 1.0 && following_error.max_m.is_some_and(|m| m < 1.0),
    }
}

/// Grey of the rendered background (the simulator has no scenery to draw).
const BACKGROUND: [u8; 3] = [118, 118, 118];

/// A colour and an aligned depth image of one camera frame: each person's appearance
/// crop scaled (nearest neighbour) into its box, far people first so near ones occlude
/// them, and the box's depth in the depth image (0, no data, elsewhere). People without a
/// crop or a depth are left out of the respective image.
fn render(people: &PersonObservations) -> (RgbImage, DepthImage) {
    let (w, h) = (people.intrinsics.width_px, people.intrinsics.height_px);
    let pixels = w as usize * h as usize;
    let mut rgb =
        RgbImage::from_raw(w, h, BACKGROUND.repeat(pixels)).unwrap_or_else(|| RgbImage::new(w, h));
    let mut depth = DepthImage {
        width_px: w,
        height_px: h,
        depth_m: vec![0.0; pixels],
    };
    let far = |o: &&PersonObservation| o.depth_m.unwrap_or(f64::INFINITY);
    let mut order: Vec<&PersonObservation> = people.observations.iter().collect();
    order.sort_by(|a, b| far(b).total_cmp(&far(a)));
    for obs in order {
        let b = obs.bbox;
        let c = b.clipped(f64::from(w), f64::from(h));
        if !(b.w >= 1.0 && b.h >= 1.0 && c.w >= 1.0 && c.h >= 1.0) {
            continue;
        }
        let (u0, v0) = (c.x as u32, c.y as u32);
        let (u1, v1) = (((c.x + c.w) as u32).min(w), ((c.y + c.h) as u32).min(h));
        for v in v0..v1 {
            for u in u0..u1 {
                if let Some(crop) = obs
                    .crop
                    .as_deref()
                    .filter(|c| c.width() > 0 && c.height() > 0)
                {
                    // The crop pixel under (u, v), with the crop stretched over the box.
                    let cu = (f64::from(u) + 0.5 - b.x) / b.w * f64::from(crop.width());
                    let cv = (f64::from(v) + 0.5 - b.y) / b.h * f64::from(crop.height());
                    let (cu, cv) = (
                        (cu.max(0.0) as u32).min(crop.width() - 1),
                        (cv.max(0.0) as u32).min(crop.height() - 1),
                    );
                    rgb.put_pixel(u, v, *crop.get_pixel(cu, cv));
                }
                if let Some(d) = obs.depth_m {
                    depth.depth_m[(v * w + u) as usize] = d as f32;
                }
            }
        }
    }
    (rgb, depth)
}
