//! `footsteps node [flags] [--ros-args …]`: the follower as a ROS 2 node.
//!
//! It runs until SIGINT or SIGTERM (or, with `--exit-on-stdin-close`, until its standard
//! input closes), then publishes zero velocity and prints its counters as one JSON line.
//! Every flag has a parameter of the same meaning (`--stale-after-s` ↔ `stale_after_s`);
//! a flag given on the command line wins over the parameters (see `footsteps_ros::params`).

use std::ffi::OsString;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, bail};
use clap::Parser;
use footsteps::follower::Recognition;
use footsteps::run::build_identifier;
use footsteps_core::Pose2;
use footsteps_ros::params::{ParamSource, Parameters, RosArgs, split_ros_args};
use footsteps_ros::{FollowerSpec, FootstepsNode, NetworkScope, NodeParams, TopicNames};
use footsteps_vision::detect::{DetectorParams, SsdDetector};
use footsteps_vision::identify::LeaderIdentifier;
use footsteps_vision::track::TrackerKind;

/// The follower as a ROS 2 node over RustDDS: sensors in, /cmd_vel out (loopback only
/// unless --network-interface names interfaces). ROS arguments (`--ros-args -r from:=to
/// -p name:=value --params-file FILE.yaml`) are accepted after the flags.
#[derive(Debug, Parser)]
#[command(
    name = "footsteps node",
    version,
    about,
    long_about = None,
    after_help = "ROS arguments, after the flags: --ros-args [-r FROM:=TO]… [-p NAME:=VALUE]… \
                  [--params-file FILE.yaml]… (`-r __node:=NAME`, `-r __ns:=/NS`). Every flag \
                  has a parameter of the same name without dashes; flags win over -p, which \
                  wins over --params-file, which wins over --config."
)]
pub struct NodeArgs {
    /// Robot config file (TOML; default: the built-in defaults of `config/robot.toml`).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// DDS domain id (default: $ROS_DOMAIN_ID, else 0), 0..=232.
    #[arg(long)]
    pub domain_id: Option<u16>,
    /// The ROS 2 node name (also `-r __node:=NAME`).
    #[arg(long)]
    pub node_name: Option<String>,
    /// A network interface DDS may use besides none (repeatable; default: loopback only).
    #[arg(long = "network-interface", value_name = "IFACE")]
    pub network_interfaces: Vec<String>,
    /// `sensor_msgs/LaserScan` input.
    #[arg(long)]
    pub scan_topic: Option<String>,
    /// `nav_msgs/Odometry` input.
    #[arg(long)]
    pub odom_topic: Option<String>,
    /// `sensor_msgs/Image` colour input (CNN).
    #[arg(long)]
    pub image_topic: Option<String>,
    /// `sensor_msgs/Image` depth input aligned to colour.
    #[arg(long)]
    pub depth_topic: Option<String>,
    /// `sensor_msgs/CameraInfo` of the colour camera.
    #[arg(long)]
    pub camera_info_topic: Option<String>,
    /// `vision_msgs/Detection2DArray` input: people boxes from an external detector.
    #[arg(long)]
    pub detections_topic: Option<String>,
    /// `tf2_msgs/TFMessage` in and out.
    #[arg(long)]
    pub tf_topic: Option<String>,
    /// `tf2_msgs/TFMessage` static transforms in.
    #[arg(long)]
    pub tf_static_topic: Option<String>,
    /// `rosgraph_msgs/Clock` input with --use-sim-time.
    #[arg(long)]
    pub clock_topic: Option<String>,
    /// The command output.
    #[arg(long)]
    pub cmd_vel_topic: Option<String>,
    /// `geometry_msgs/PoseWithCovarianceStamped` leader output.
    #[arg(long)]
    pub leader_topic: Option<String>,
    /// `nav_msgs/Path` footsteps output.
    #[arg(long)]
    pub path_topic: Option<String>,
    /// `std_msgs/String` state output.
    #[arg(long)]
    pub state_topic: Option<String>,
    /// `std_msgs/Bool` alarm output.
    #[arg(long)]
    pub alarm_topic: Option<String>,
    /// `visualization_msgs/MarkerArray` output.
    #[arg(long)]
    pub markers_topic: Option<String>,
    /// Send /cmd_vel as plain `geometry_msgs/Twist` (default: `TwistStamped` in the base
    /// frame, as ROS 2 Jazzy's diff_drive_controller subscribes).
    #[arg(long, conflicts_with = "cmd_vel_stamped")]
    pub cmd_vel_unstamped: bool,
    /// Send /cmd_vel as `geometry_msgs/TwistStamped` (the default).
    #[arg(long)]
    pub cmd_vel_stamped: bool,
    /// Take time from /clock (`use_sim_time`).
    #[arg(long)]
    pub use_sim_time: bool,
    /// A ROS map_server map (YAML + PGM) to localise against; without one the pose is
    /// dead-reckoned from odometry.
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// The robot's pose in the map at the start, `x,y,yaw` (m, m, rad).
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub initial_pose: Option<Pose2>,
    /// The map frame.
    #[arg(long)]
    pub map_frame: Option<String>,
    /// The odometry frame.
    #[arg(long)]
    pub odom_frame: Option<String>,
    /// The robot base frame.
    #[arg(long)]
    pub base_frame: Option<String>,
    /// The frame published at the leader.
    #[arg(long)]
    pub leader_frame: Option<String>,
    /// The scan's frame (default: the scans' `frame_id`).
    #[arg(long)]
    pub lidar_frame: Option<String>,
    /// The camera optical frame (default: the CameraInfo's `frame_id`).
    #[arg(long)]
    pub camera_frame: Option<String>,
    /// Zero /cmd_vel when scan or odometry has been silent longer than this (s, in (0, 2]).
    #[arg(long, allow_hyphen_values = true)]
    pub stale_after_s: Option<f64>,
    /// Wait this long (s) for TF to give the sensor mountings before using the config's.
    #[arg(long, allow_hyphen_values = true)]
    pub tf_wait_s: Option<f64>,
    /// Tell people apart by geometry only, without the CNN: raw images are not
    /// subscribed; the boxes come from the detections topic.
    #[arg(long)]
    pub no_cnn: bool,
    /// Image tracker between detection steps with the CNN: csrt, kcf, mosse or none.
    #[arg(long)]
    pub tracker: Option<String>,
    /// Folder of other people's crops (the CNN's KNN negatives; default:
    /// `recognition.gallery_dir`, else the shipped testdata/vision/gallery).
    #[arg(long)]
    pub gallery: Option<PathBuf>,
    /// Stop (publishing zero velocity) when standard input closes.
    #[arg(long)]
    pub exit_on_stdin_close: bool,
}

/// Parses `x,y,yaw` (m, m, rad).
fn parse_pose(text: &str) -> Result<Pose2, String> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("`{text}`: {e}"))?;
    match values[..] {
        [x, y, yaw] if values.iter().all(|v| v.is_finite()) => Ok(Pose2::new(x, y, yaw)),
        _ => Err(format!("`{text}` is not three finite numbers x,y,yaw")),
    }
}

/// The shipped gallery, when this binary runs from its source tree.
fn shipped_gallery() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/vision/gallery");
    dir.is_dir().then_some(dir)
}

/// A ROS name made absolute in `namespace` (`scan` in `/robot1` is `/robot1/scan`).
fn absolute(name: &str, namespace: &str) -> String {
    if name.starts_with('/') {
        name.to_string()
    } else {
        format!("{}/{name}", namespace.trim_end_matches('/'))
    }
}

/// Applies `-r from:=to` to the topics; returns the remaps that matched no topic.
fn remap_topics(topics: &mut TopicNames, ros: &RosArgs, namespace: &str) -> Vec<String> {
    let mut unused = Vec::new();
    for remap in ros.topic_remaps() {
        let (from, to) = (
            absolute(&remap.from, namespace),
            absolute(&remap.to, namespace),
        );
        let roles: Vec<&'static str> = topics
            .roles()
            .iter()
            .filter(|(_, name)| **name == from)
            .map(|(role, _)| *role)
            .collect();
        if roles.is_empty() {
            unused.push(format!("{}:={}", remap.from, remap.to));
        }
        for role in roles {
            if let Some(slot) = topics.get_mut(role) {
                *slot = to.clone();
            }
        }
    }
    unused
}

/// The CNN recogniser: the SSD detector on raw frames, the KNN with `gallery`, the image
/// tracker between detections.
fn load_recogniser(
    params: &footsteps::follower::FollowerParams,
    gallery: &Path,
    tracker: &str,
) -> anyhow::Result<LeaderIdentifier> {
    if footsteps_vision::models::model_path(footsteps_vision::models::EMBEDDER_FILE).is_err() {
        if !footsteps_vision::models::fetch_forbidden() {
            eprintln!(
                "footsteps node: the model files are missing; fetching them with {}",
                footsteps_vision::models::FETCH_COMMAND
            );
        }
        footsteps_vision::models::ensure_models().context("fetching the model files")?;
    }
    let detector =
        SsdDetector::new(DetectorParams::default()).context("loading the person detector")?;
    let mut identifier = build_identifier(
        gallery,
        params.identifier.clone(),
        params.knn.clone(),
        params.embedder_input_px,
    )
    .context("building the CNN recogniser")?
    .with_detector(Box::new(detector));
    if tracker != "none" {
        let kind: TrackerKind = tracker.parse()?;
        identifier = identifier.with_tracker(kind.create());
    }
    Ok(identifier)
}

/// Runs `footsteps node` with `args` (without the program name).
pub fn run(args: Vec<OsString>) -> anyhow::Result<()> {
    let (own, mut ros) = split_ros_args(args.clone(), "footsteps")?;
    let cli =
        NodeArgs::try_parse_from(std::iter::once(OsString::from("footsteps node")).chain(own))
            .unwrap_or_else(|e| e.exit());
    let node_name = ros
        .node_name()
        .map(str::to_string)
        .or_else(|| cli.node_name.clone())
        .unwrap_or_else(|| "footsteps".into());
    if node_name != "footsteps" {
        // `name:param:=value` forms are meant for the node's final name.
        ros = split_ros_args(args, &node_name)?.1;
    }
    let namespace = ros.namespace().unwrap_or("/").to_string();
    init_logging(ros.log_level.as_deref());

    let mut parameters = Parameters::new();
    if let Some(path) = &cli.config {
        parameters.add(ParamSource::toml_file(path)?)?;
    }
    for file in &ros.params_files {
        parameters.add(ParamSource::yaml_file(file, &namespace, &node_name)?)?;
    }
    for (name, value) in &ros.params {
        parameters.add(ParamSource::param(name, value)?)?;
    }
    let keys = parameters.node_keys()?;
    let mut follower_params = parameters.follower_params()?;

    let mut topics = TopicNames::default();
    let unused_remaps = remap_topics(&mut topics, &ros, &namespace);
    for (role, flag) in [
        ("scan", &cli.scan_topic),
        ("odom", &cli.odom_topic),
        ("image", &cli.image_topic),
        ("depth", &cli.depth_topic),
        ("camera_info", &cli.camera_info_topic),
        ("detections", &cli.detections_topic),
        ("tf", &cli.tf_topic),
        ("tf_static", &cli.tf_static_topic),
        ("clock", &cli.clock_topic),
        ("cmd_vel", &cli.cmd_vel_topic),
        ("leader", &cli.leader_topic),
        ("path", &cli.path_topic),
        ("state", &cli.state_topic),
        ("alarm", &cli.alarm_topic),
        ("markers", &cli.markers_topic),
    ] {
        if let (Some(name), Some(slot)) = (flag, topics.get_mut(role)) {
            *slot = absolute(name, &namespace);
        }
    }
    if !unused_remaps.is_empty() {
        eprintln!(
            "footsteps node: warning: remaps that match no topic of the node: {}",
            unused_remaps.join(", ")
        );
    }

    if cli.no_cnn {
        follower_params.recognition = Recognition::Geometric;
    }
    let cnn = follower_params.recognition == Recognition::Cnn;
    let tracker = cli
        .tracker
        .clone()
        .or(keys.tracker.clone())
        .unwrap_or_else(|| "kcf".into());
    if !matches!(tracker.as_str(), "csrt" | "kcf" | "mosse" | "none") {
        bail!("tracker {tracker:?}: expected csrt, kcf, mosse or none");
    }
    // The map's error names the file; the context names where it was given.
    let map_path = match (&cli.map, &keys.map) {
        (Some(path), _) => Some((path.clone(), "--map")),
        (None, Some(path)) => Some((PathBuf::from(path), "parameter `map`")),
        (None, None) => None,
    };
    let grid = match &map_path {
        Some((path, given_by)) => Some(
            footsteps_sim::load_ros_map(path).context(format!("{given_by}: loading the map"))?,
        ),
        None => None,
    };
    let initial_pose = match (cli.initial_pose, keys.initial_pose) {
        (Some(p), _) => p,
        (None, Some([x, y, yaw])) if [x, y, yaw].iter().all(|v| v.is_finite()) => {
            Pose2::new(x, y, yaw)
        }
        (None, Some(v)) => bail!("parameter `initial_pose` = {v:?}: must be three finite numbers"),
        (None, None) => Pose2::IDENTITY,
    };
    let interfaces = if cli.network_interfaces.is_empty() {
        keys.network_interfaces.clone().unwrap_or_default()
    } else {
        cli.network_interfaces.clone()
    };
    let domain_id = match cli.domain_id {
        Some(d) => d,
        None => match std::env::var("ROS_DOMAIN_ID") {
            Ok(v) if !v.trim().is_empty() => v
                .trim()
                .parse()
                .with_context(|| format!("ROS_DOMAIN_ID={v:?} is not a domain id"))?,
            _ => 0,
        },
    };
    let defaults = NodeParams::default();
    let mut frames = defaults.frames.clone();
    let pick = |flag: &Option<String>, key: &Option<String>, default: String| {
        flag.clone().or(key.clone()).unwrap_or(default)
    };
    frames.map = pick(&cli.map_frame, &keys.map_frame, frames.map);
    frames.odom = pick(&cli.odom_frame, &keys.odom_frame, frames.odom);
    frames.base = pick(&cli.base_frame, &keys.base_frame, frames.base);
    frames.leader = pick(&cli.leader_frame, &keys.leader_frame, frames.leader);
    frames.lidar = cli.lidar_frame.clone().or(keys.lidar_frame.clone());
    frames.camera = cli.camera_frame.clone().or(keys.camera_frame.clone());
    let cmd_vel_stamped = if cli.cmd_vel_unstamped {
        false
    } else if cli.cmd_vel_stamped {
        true
    } else {
        keys.cmd_vel_stamped.unwrap_or(defaults.cmd_vel_stamped)
    };
    let node_params = NodeParams {
        domain_id,
        namespace: namespace.clone(),
        node_name: node_name.clone(),
        network: NetworkScope::from_interface_names(&interfaces)?,
        topics,
        frames,
        stale_after_s: cli
            .stale_after_s
            .or(keys.stale_after_s)
            .unwrap_or(defaults.stale_after_s),
        tf_wait_s: cli
            .tf_wait_s
            .or(keys.tf_wait_s)
            .unwrap_or(defaults.tf_wait_s),
        use_sim_time: cli.use_sim_time || keys.use_sim_time.unwrap_or(false),
        cmd_vel_stamped,
        subscribe_images: cnn,
        ..defaults
    };
    node_params.validate()?;

    let (identifier, rebuild) = if cnn {
        let gallery = cli
            .gallery
            .clone()
            .or(parameters.gallery_dir())
            .or_else(shipped_gallery)
            .context(
                "the CNN recogniser needs a gallery of other people's crops: pass --gallery DIR \
                 or set recognition.gallery_dir (or run with --no-cnn)",
            )?;
        let identifier = load_recogniser(&follower_params, &gallery, &tracker)?;
        let (p, g, t) = (follower_params.clone(), gallery.clone(), tracker.clone());
        let rebuild: Box<dyn FnMut() -> Result<LeaderIdentifier, String>> =
            Box::new(move || load_recogniser(&p, &g, &t).map_err(|e| format!("{e:#}")));
        (Some(identifier), Some(rebuild))
    } else {
        (None, None)
    };
    let spec = FollowerSpec {
        params: follower_params,
        initial_pose,
        grid,
        identifier,
        rebuild_identifier: rebuild,
    };

    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = Arc::clone(&stop);
        ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst))
            .context("installing the SIGINT/SIGTERM handler")?;
    }
    if cli.exit_on_stdin_close {
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || {
            let mut sink = [0u8; 256];
            let mut stdin = std::io::stdin();
            // Whatever is written is ignored; end of file (or an error) stops the node.
            while matches!(stdin.read(&mut sink), Ok(n) if n > 0) {}
            stop.store(true, Ordering::SeqCst);
        });
    }
    let mut node = FootstepsNode::new(node_params, spec).context("starting the node")?;
    if !parameters.source_names().is_empty() {
        eprintln!(
            "footsteps node: parameters from {}",
            parameters.source_names().join(", ")
        );
    }
    let stats = node.run(&stop, |line| eprintln!("{line}"));
    println!("{}", serde_json::to_string(&stats)?);
    Ok(())
}

/// Logs to stderr; `RUST_LOG` wins over `--log-level`.
fn init_logging(level: Option<&str>) {
    // RustDDS warns at the heartbeat rate about discovery readers that a loopback-only
    // participant reaches by its loopback route; `RUST_LOG=rustdds=warn` shows them.
    // The node needs no ROS install, so an unset ROS_DISTRO is the normal case, not a
    // warning; a ROS_DISTRO that disagrees with the build is still logged as an error.
    let default = match level {
        Some("debug") => "debug,rustdds=warn",
        Some("info") => "info,rustdds=error,ros2_client::distributions=error",
        Some("error") | Some("fatal") => "error",
        _ => "warn,rustdds=error,ros2_client::distributions=error",
    };
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| default.into()),
        )
        .with_writer(std::io::stderr)
        .init();
}
