//! `footsteps replay BAG`: replays a recorded ROS 1 bag or ROS 2 MCAP (told apart by
//! their magic bytes) through the pipeline, in the bag's time order, and scores the
//! leader estimate against annotated people.
//!
//! Two modes:
//! - **Follower** (default): scans, odometry and, when the MCAP has colour + depth +
//!   CameraInfo and the CNN is available, camera frames go into the whole [`Follower`];
//!   the report has its states and events. Without a camera (the real laser data set),
//!   the replay stands in for the camera at the bootstrap: while the Follower is not
//!   tracking, each scan's *person in front* (the person candidate nearest the robot
//!   inside [`FRONT_RANGE_M`] and ±[`FRONT_HALF_ANGLE_RAD`]) is handed to it as one
//!   synthetic person box of a virtual camera, and the Follower's own fusion bootstrap
//!   (several box–cluster agreements over half a second) confirms it. When the Follower
//!   loses the leader (fusion state `lost`), the loss is reported and the bootstrap
//!   starts over: a fresh Follower, at the pose the old one had reached, waits for the
//!   person in front again. It never jumps to whoever is nearest the lost track.
//! - **LIDAR-only** (`--lidar-only`): the estimation stage's `LeaderTracker` alone; the
//!   person in front is elected directly with `LeaderTracker::start_at`, and re-elected
//!   the same way after each loss.
//!
//! `--start-on-truth` elects the leader at its first annotation instead of by the
//! front rule (scores the tracking apart from the election); later losses still
//! re-acquire by the front rule.
//!
//! Scoring happens in the LIDAR frame of each scan. The ground-truth people
//! (`leg_tracker/Person` in the `general_tracking_moving_1` data set) carry no header:
//! their positions are in the scan's frame and each belongs to the last scan recorded
//! before it (the convention of `testdata/estimation/real_bag/make_fixture.py`). Tracks
//! that do name a frame are moved into the scan's frame through `/tf`. In an MCAP (e.g.
//! one written by `footsteps sim --record`), the ground truth is the leader's
//! `PoseStamped` in the fixed frame, carried into the scan's LIDAR frame by the robot's
//! true pose (`--ground-truth-robot`) and the LIDAR mount from `/tf_static`; the first
//! truth after a scan belongs to it.
//!
//! A `.zip` bag is unpacked first (its first `.bag` entry, by name) into a private
//! temporary folder (random name, owner-only) that is removed on every exit, SIGINT and
//! SIGTERM included; the unpacked size is bounded (`--max-unzipped-mb`, and at most
//! [`MAX_UNZIP_RATIO`] times the compressed size).
//!
//! `--record` refuses an existing file unless `--force`, and always the bag itself; an
//! interrupted replay closes its recording before it exits. Messages that do not decode
//! or hold what a robot cannot mean (a non-finite or absurd pose) are skipped and counted
//! in `refused_messages`, and MCAP chunks whose CRC fails in `corrupt_chunks_skipped`.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use anyhow::{Context, bail};
use footsteps::follower::{Follower, FollowerParams, Recognition, lidar_to_pixel};
use footsteps::record::source::{BagFormat, BagSource, ReplayInput, SourceTopics};
use footsteps::record::{RunRecorder, check_output};
use footsteps::report::error_stats::metres_or_dash;
use footsteps_core::{
    BoxPx, CameraIntrinsics, Message, Odometry, PersonObservation, PersonObservations, Point2,
    Point3, Pose2, Timestamp,
};
use footsteps_estimation::fusion::FusionState;
use footsteps_estimation::leader::{LeaderTracker, LeaderTrackerParams, LeaderUpdate};
use footsteps_io::mcap_log::{RecorderConfig, RecorderFrames};
use serde::Serialize;

/// A person candidate farther than this from the robot is not "in front" (m).
pub const FRONT_RANGE_M: f64 = 2.0;
/// Half the opening of the "in front" cone around the robot's heading (rad, 30°).
pub const FRONT_HALF_ANGLE_RAD: f64 = std::f64::consts::PI / 6.0;
/// An estimate within this distance of the leader's annotation counts as tracked (m).
pub const TRACKED_RADIUS_M: f64 = 0.5;
/// With `--start-on-truth`, the candidate nearest the latest annotation of the leader
/// is followed from scan to scan until the track starts if it is within this distance
/// (m): a walking person moves about 0.15 m between scans.
pub const START_MATCH_M: f64 = 0.3;
/// Ground-truth people topic of ROS 1 bags (the laser data set's name).
pub const ROS1_GROUND_TRUTH: &str = "/ground_truth_people_tracks";
/// Ground-truth leader topic of MCAP recordings (`footsteps sim --record`).
pub const MCAP_GROUND_TRUTH: &str = "/ground_truth/leader_pose";
/// Ground-truth robot topic of MCAP recordings.
pub const MCAP_GROUND_TRUTH_ROBOT: &str = "/ground_truth/robot_pose";
/// The track id given to an MCAP's single ground-truth leader.
pub const MCAP_LEADER_ID: u64 = 1;
/// Prefix of the other people's ground-truth topics in an MCAP (`{prefix}/{n}`).
pub const MCAP_GROUND_TRUTH_PEOPLE: &str = "/ground_truth/people";
/// Person `n` of an MCAP's ground truth is scored as track `MCAP_PEOPLE_ID_BASE + n`,
/// apart from the leader's id.
pub const MCAP_PEOPLE_ID_BASE: u64 = 100;

/// Default bound on what a zipped bag may unpack to (MiB).
pub const DEFAULT_MAX_UNZIPPED_MB: u64 = 4096;
/// Largest compression ratio a zipped bag may have: bags compress 2–15 times (the laser
/// data set's 10 times); a zip that claims more is a bomb.
pub const MAX_UNZIP_RATIO: u64 = 100;

/// Arguments of `footsteps replay`.
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The bag: ROS 1 (`.bag`, or a `.zip` holding one) or ROS 2 MCAP.
    pub bag: PathBuf,
    /// Print one JSON object instead of a text summary.
    #[arg(long)]
    pub json: bool,
    /// Write the per-scan estimates as CSV `t,x,y,tracked` (scan LIDAR frame, t in s).
    #[arg(long)]
    pub estimates: Option<PathBuf>,
    /// Write every confirmed person track per scan as CSV `t,track_id,x,y` (t: the
    /// scan's stamp in s; x, y in the scan's LIDAR frame), for multi-person tracking
    /// scores (`scripts/score-tracks.py`).
    #[arg(long, value_name = "FILE.csv")]
    pub tracks: Option<PathBuf>,
    /// The ground-truth topic: people tracks (ROS 1, default
    /// `/ground_truth_people_tracks`) or the leader's PoseStamped (MCAP, default
    /// `/ground_truth/leader_pose`). Without it in the bag nothing is scored.
    #[arg(long)]
    pub ground_truth: Option<String>,
    /// MCAP: the robot's true PoseStamped (default `/ground_truth/robot_pose`).
    #[arg(long)]
    pub ground_truth_robot: Option<String>,
    /// The leader's track id (default: the annotated person nearest the front first).
    #[arg(long)]
    pub leader_id: Option<u64>,
    /// The `sensor_msgs/LaserScan` topic.
    #[arg(long, default_value = "/scan")]
    pub scan_topic: String,
    /// The `nav_msgs/Odometry` topic (default `/odom` when the bag has it; without
    /// odometry the robot is taken to stand still).
    #[arg(long)]
    pub odom_topic: Option<String>,
    /// MCAP: colour images (default `/camera/color/image_raw` when present).
    #[arg(long)]
    pub image_topic: Option<String>,
    /// MCAP: aligned depth images (default `/camera/aligned_depth_to_color/image_raw`).
    #[arg(long)]
    pub depth_topic: Option<String>,
    /// MCAP: CameraInfo (default `/camera/color/camera_info` when present).
    #[arg(long)]
    pub camera_info_topic: Option<String>,
    /// Replay through the LIDAR-only leader tracker instead of the whole Follower.
    #[arg(long)]
    pub lidar_only: bool,
    /// Elect the leader at its first annotation instead of by the "person in front"
    /// rule (scores the tracking alone): `--leader-id`, else the annotated person nearest
    /// the front first. Later losses still re-acquire by the front rule.
    #[arg(long)]
    pub start_on_truth: bool,
    /// Do not run the CNN on the bag's camera frames (the virtual camera stands in).
    #[arg(long)]
    pub no_cnn: bool,
    /// Robot config file (TOML) for the Follower (default: built-in defaults).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Record the replay (inputs and the pipeline's outputs) as MCAP.
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// With `--record`: also write the bag's colour and depth images (large).
    #[arg(long, requires = "record")]
    pub record_images: bool,
    /// With `--record`: overwrite an existing file (never the bag itself).
    #[arg(long, requires = "record")]
    pub force: bool,
    /// A `.zip` bag may unpack to at most this many MiB.
    #[arg(long, default_value_t = DEFAULT_MAX_UNZIPPED_MB)]
    pub max_unzipped_mb: u64,
}

/// One event of the replay, for the report.
#[derive(Debug, Clone, Serialize)]
struct ReportEvent {
    /// Seconds after the first scan.
    t_s: f64,
    /// What happened.
    event: String,
}

/// The scores of one replay.
#[derive(Debug, Serialize)]
struct ReplayReport {
    /// `follower` or `lidar_only`.
    mode: &'static str,
    /// `ros1` or `mcap`.
    format: &'static str,
    /// Where leader boxes came from: `virtual` (the front rule), `cnn` (the bag's
    /// camera), or `none` (LIDAR-only mode).
    camera: &'static str,
    /// Root mean square error of the estimate over scored scans with an estimate (m);
    /// `None` when no scored scan had one.
    rmse_m: Option<f64>,
    /// Largest such error (m).
    max_error_m: Option<f64>,
    /// Why nothing was scored, when nothing was.
    not_scored_because: Option<String>,
    /// Scored scans with an estimate within [`TRACKED_RADIUS_M`] of the leader.
    tracked_fraction: f64,
    /// Times the estimate went from the leader to nearer another annotated person.
    identity_switches: usize,
    /// Times the leader was lost.
    losses: usize,
    /// Times a track started again after a loss (by the front rule).
    reacquisitions: usize,
    /// Scans replayed.
    scans: usize,
    /// Scans with an annotation of the leader (the scored ones).
    scored_scans: usize,
    /// The leader's track id.
    leader_id: Option<u64>,
    /// Time from the first to the last scan (s).
    duration_s: f64,
    /// Seconds after the first scan at which each loss happened.
    loss_times_s: Vec<f64>,
    /// Seconds after the first scan at which each re-acquisition happened.
    reacquisition_times_s: Vec<f64>,
    /// Seconds in each state (Follower states, or fusion states in LIDAR-only mode).
    state_seconds: BTreeMap<&'static str, f64>,
    /// The Follower's events (state and fusion changes, control events), in order.
    events: Vec<ReportEvent>,
    /// Camera frames fed to the Follower.
    camera_frames: usize,
    /// Messages the Follower refused (each logged as a warning), skipped.
    refused_messages: usize,
    /// Odometry or scan messages skipped because their stamp went backwards.
    skipped_out_of_order: usize,
    /// MCAP chunks skipped because their CRC did not match.
    corrupt_chunks_skipped: usize,
    /// What the reader tolerated (an unfinished recording, skipped chunks).
    warnings: Vec<String>,
    /// The MCAP recording, with `--record`.
    recording: Option<PathBuf>,
}

/// One scan's outcome.
struct ScanResult {
    stamp: Timestamp,
    frame: String,
    robot_from_lidar: Pose2,
    leader_in_lidar: Option<Point2>,
    /// Every confirmed person track, `(id, position in the scan's LIDAR frame)`.
    people_in_lidar: Vec<(u64, Point2)>,
}

/// Runs `footsteps replay`.
pub fn run(args: ReplayArgs) -> anyhow::Result<()> {
    if !args.bag.exists() {
        bail!("bag {} does not exist", args.bag.display());
    }
    let unpacked = unpack_if_zip(&args.bag, args.max_unzipped_mb)?;
    let bag = unpacked.as_ref().map_or(&args.bag, |u| &u.bag);
    if let Some(out) = &args.record {
        check_output(out, args.force, &[args.bag.as_path(), bag.as_path()]).context("--record")?;
    }
    let result = replay(bag, &args);
    drop(unpacked);
    let report = result?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "{}: {} bag, {} scans over {:.1} s, {}",
            args.bag.display(),
            report.format,
            report.scans,
            report.duration_s,
            match report.leader_id {
                Some(id) => format!(
                    "leader: person {id}{}, annotated on {} scans",
                    if args.leader_id.is_some() {
                        ""
                    } else {
                        " (annotated nearest the front first; --leader-id to choose)"
                    },
                    report.scored_scans
                ),
                None => "no leader annotated".to_string(),
            }
        );
        println!(
            "mode {} (camera: {}), {} camera frames",
            report.mode, report.camera, report.camera_frames
        );
        if let Some(why) = &report.not_scored_because {
            println!("not scored: {why}");
        }
        println!(
            "rmse {}, max {}, tracked {:.1} %, identity switches {}, losses {}, re-acquisitions {}",
            metres_or_dash(report.rmse_m),
            metres_or_dash(report.max_error_m),
            100.0 * report.tracked_fraction,
            report.identity_switches,
            report.losses,
            report.reacquisitions
        );
        let states: Vec<String> = report
            .state_seconds
            .iter()
            .map(|(k, v)| format!("{k} {v:.1} s"))
            .collect();
        println!("states {}", states.join(", "));
        for t in &report.loss_times_s {
            println!("lost the track {t:.2} s after the first scan");
        }
        for t in &report.reacquisition_times_s {
            println!("re-acquired a track by the front rule {t:.2} s after the first scan");
        }
        if let Some(r) = &report.recording {
            println!("recording {}", r.display());
        }
    }
    Ok(())
}

/// A private temporary folder holding an unzipped bag, removed on drop and on an
/// interrupt.
struct Unpacked {
    bag: PathBuf,
    // Dropped first: the interrupt handler no longer removes the folder the `TempDir`
    // removes itself.
    _on_interrupt: super::interrupt::InterruptGuard,
    _dir: tempfile::TempDir,
}

fn unpack_if_zip(path: &Path, max_unzipped_mb: u64) -> anyhow::Result<Option<Unpacked>> {
    let is_zip = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("zip"));
    if !is_zip {
        return Ok(None);
    }
    let file = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let mut archive = zip::ZipArchive::new(std::io::BufReader::new(file))
        .with_context(|| format!("{} is not a readable zip archive", path.display()))?;
    let mut bags: Vec<String> = archive
        .file_names()
        .filter(|n| !n.ends_with('/') && n.to_ascii_lowercase().ends_with(".bag"))
        .map(str::to_owned)
        .collect();
    bags.sort();
    let Some(name) = bags.first().cloned() else {
        bail!("{} holds no .bag file", path.display());
    };
    if bags.len() > 1 {
        eprintln!(
            "footsteps: {} holds {} bags; replaying the first by name, {name}",
            path.display(),
            bags.len()
        );
    }
    let mut entry = archive
        .by_name(&name)
        .with_context(|| format!("{}: reading entry {name}", path.display()))?;
    let limit = max_unzipped_mb.saturating_mul(1024 * 1024);
    let declared = entry.size();
    let compressed = entry.compressed_size().max(1);
    if declared > limit {
        bail!(
            "{}: {name} unpacks to {declared} bytes, more than --max-unzipped-mb {max_unzipped_mb}",
            path.display()
        );
    }
    if declared / compressed > MAX_UNZIP_RATIO {
        bail!(
            "{}: {name} claims {declared} bytes from {compressed} compressed, a ratio over {MAX_UNZIP_RATIO} (MAX_UNZIP_RATIO): refused as a zip bomb",
            path.display()
        );
    }
    // The removal is registered before the folder exists, and the folder is made while
    // holding the slot the handler reads: an interrupt at any moment removes it.
    let slot: Arc<Mutex<Option<PathBuf>>> = Arc::default();
    let on_interrupt = super::interrupt::on_interrupt({
        let slot = Arc::clone(&slot);
        move || {
            let taken = match slot.lock() {
                Ok(mut g) => g.take(),
                Err(poisoned) => poisoned.into_inner().take(),
            };
            if let Some(dir) = taken {
                let _ = std::fs::remove_dir_all(dir);
            }
        }
    });
    let dir = {
        let mut held = match slot.lock() {
            Ok(g) => g,
            Err(poisoned) => poisoned.into_inner(),
        };
        let dir = tempfile::Builder::new()
            .prefix("footsteps-replay-")
            .tempdir()
            .context("creating a private temporary folder")?;
        *held = Some(dir.path().to_owned());
        dir
    };
    let base = Path::new(&name)
        .file_name()
        .map_or_else(|| "replay.bag".into(), |n| n.to_owned());
    let bag = dir.path().join(base);
    let mut out =
        std::fs::File::create(&bag).with_context(|| format!("creating {}", bag.display()))?;
    // Never more than declared, whatever the compressed stream holds.
    let written = std::io::copy(&mut std::io::Read::take(&mut entry, declared + 1), &mut out)
        .with_context(|| format!("{}: unpacking {name}", path.display()))?;
    if written != declared {
        bail!(
            "{}: {name} unpacks to {} bytes, its header declares {declared}",
            path.display(),
            if written > declared {
                "more".to_string()
            } else {
                written.to_string()
            }
        );
    }
    Ok(Some(Unpacked {
        bag,
        _on_interrupt: on_interrupt,
        _dir: dir,
    }))
}

/// The candidate the "person in front" rule elects, if any (robot frame test).
fn front_candidate(candidates_in_lidar: &[Point2], robot_from_lidar: Pose2) -> Option<Point2> {
    candidates_in_lidar
        .iter()
        .copied()
        .filter(|&p| {
            let q = robot_from_lidar * p;
            q.x > 0.0 && q.norm() <= FRONT_RANGE_M && q.y.atan2(q.x).abs() <= FRONT_HALF_ANGLE_RAD
        })
        .min_by(|a, b| {
            let (a, b) = (robot_from_lidar * *a, robot_from_lidar * *b);
            a.norm().total_cmp(&b.norm())
        })
}

/// Horizontal field of view of the virtual camera (rad, 150°): wide enough to see every
/// person the front rule can elect from a LIDAR mounted off the robot's centre line.
pub const VIRTUAL_HFOV_RAD: f64 = 150.0 * std::f64::consts::PI / 180.0;
/// Half-angle of the fusion's bootstrap cone in virtual-camera mode (rad, 80°): the front
/// rule, in the robot frame, is the election's cone; seen from a LIDAR mounted at a corner
/// (the laser data set's sits 0.85 m ahead and 0.24 m left of the base, turned 42°) its
/// people lie well outside the forward camera's cone that the default assumes.
pub const VIRTUAL_BOOTSTRAP_HALF_ANGLE_RAD: f64 = 80.0 * std::f64::consts::PI / 180.0;

/// The virtual camera of the Follower mode without a real one: 640×480 pixels,
/// [`VIRTUAL_HFOV_RAD`] wide.
fn virtual_intrinsics() -> CameraIntrinsics {
    CameraIntrinsics::from_hfov(640, 480, VIRTUAL_HFOV_RAD)
}

/// One synthetic person box whose centre and depth carry the Follower's camera geometry
/// back to `target_in_lidar` exactly (the inverse of its `box_to_lidar`). `None` when
/// the point is outside the virtual camera's view.
fn virtual_person(
    stamp: Timestamp,
    target_in_lidar: Point2,
    params: &FollowerParams,
) -> Option<PersonObservations> {
    let k = virtual_intrinsics();
    let m = &params.mounting;
    let height = m.body_centre_above_lidar_m;
    let (u, v) = lidar_to_pixel(target_in_lidar, height, &k, &m.lidar_from_camera)?;
    let in_camera = m.lidar_from_camera.inverse().transform_point(Point3::new(
        target_in_lidar.x,
        target_in_lidar.y,
        height,
    ));
    let depth_m = in_camera.z - params.depth_to_body_centre_m;
    if !(depth_m.is_finite() && depth_m > 0.0) {
        return None;
    }
    // A small box: its size plays no part in the geometric recogniser beyond being valid.
    let (w, h) = (20.0, 40.0);
    Some(PersonObservations {
        stamp,
        intrinsics: k,
        observations: vec![PersonObservation {
            bbox: BoxPx::new(u - 0.5 * w, v - 0.5 * h, w, h),
            depth_m: Some(depth_m),
            score: 1.0,
            crop: None,
        }],
    })
}

/// What the engine did with one scan.
struct ScanOutcome {
    /// The leader estimate in the scan's LIDAR frame (`None` when not tracking).
    leader_in_lidar: Option<Point2>,
    /// Every confirmed person track in the scan's LIDAR frame.
    people_in_lidar: Vec<(u64, Point2)>,
    /// Whether the scan ended a track.
    lost: bool,
    /// Whether the scan started a track after an earlier one (re-acquisition).
    reacquired: bool,
    /// The state to account the time since the previous scan to.
    state: &'static str,
}

/// Who elects the leader when the pipeline is not tracking.
struct Election {
    /// With `--start-on-truth`: the annotated start, followed from scan to scan until a
    /// track starts; afterwards `None` (the front rule).
    truth_target: Option<Point2>,
    /// Whether `--start-on-truth` is waiting for the first annotation.
    waiting_for_truth: bool,
}

impl Election {
    /// The point to elect among this scan's candidates, if any.
    fn target(&mut self, candidates: &[Point2], robot_from_lidar: Pose2) -> Option<Point2> {
        if self.waiting_for_truth {
            let start = self.truth_target?;
            let nearest = candidates
                .iter()
                .copied()
                .filter(|c| c.distance(start) <= START_MATCH_M)
                .min_by(|a, b| a.distance(start).total_cmp(&b.distance(start)));
            // Without a candidate near the start, the box still points at the start:
            // the fusion only accepts it when a cluster agrees.
            let target = nearest.unwrap_or(start);
            self.truth_target = Some(target);
            return Some(target);
        }
        front_candidate(candidates, robot_from_lidar)
    }

    /// A track started: later elections use the front rule.
    fn started(&mut self) {
        self.waiting_for_truth = false;
        self.truth_target = None;
    }
}

/// The LIDAR-only engine: the `LeaderTracker` alone.
struct LidarEngine {
    params: LeaderTrackerParams,
    tracker: Option<LeaderTracker>,
    pending_odometry: Vec<Odometry>,
    tracked_once: bool,
    last_update: Option<LeaderUpdate>,
}

impl LidarEngine {
    fn odometry(&mut self, o: &Odometry) -> anyhow::Result<()> {
        match self.tracker.as_mut() {
            Some(t) => t
                .on_odometry(o)
                .with_context(|| format!("odometry at {}", o.stamp)),
            None => {
                self.pending_odometry.push(o.clone());
                Ok(())
            }
        }
    }

    fn scan(
        &mut self,
        scan: &footsteps_core::LaserScan,
        robot_from_lidar: Pose2,
        election: &mut Election,
    ) -> anyhow::Result<ScanOutcome> {
        if self.tracker.is_none() {
            let mut t = LeaderTracker::new(self.params, robot_from_lidar, Pose2::IDENTITY)
                .context("building the leader tracker")?;
            for o in self.pending_odometry.drain(..) {
                t.on_odometry(&o)
                    .with_context(|| format!("odometry at {}", o.stamp))?;
            }
            self.tracker = Some(t);
        }
        let Some(t) = self.tracker.as_mut() else {
            bail!("the leader tracker was not built");
        };
        let was_tracking = t.state().is_tracking();
        let update = t
            .on_scan(scan)
            .with_context(|| format!("scan at {}", scan.stamp))?;
        let lost = was_tracking && !update.fusion.state.is_tracking();
        let mut reacquired = false;
        let mut leader_in_lidar = update.fusion.leader_in_lidar;
        if !update.fusion.state.is_tracking()
            && let Some(p) = election.target(&update.candidates_in_lidar, robot_from_lidar)
        {
            t.start_at(p).context("starting the track")?;
            leader_in_lidar = Some(p);
            reacquired = self.tracked_once;
            self.tracked_once = true;
            election.started();
        }
        if update.fusion.state.is_tracking() {
            self.tracked_once = true;
        }
        let state = update.fusion.state.name();
        let lidar_from_world = (update.world_from_robot * robot_from_lidar).inverse();
        let people_in_lidar = confirmed_people(&update.people, lidar_from_world, 0);
        self.last_update = Some(update);
        Ok(ScanOutcome {
            leader_in_lidar,
            people_in_lidar,
            lost,
            reacquired,
            state,
        })
    }
}

/// The Follower engine (see the module docs).
struct FollowerEngine {
    params: FollowerParams,
    follower: Option<Follower>,
    /// The CNN recogniser, handed to the first Follower (camera mode only).
    identifier: Option<footsteps_vision::identify::LeaderIdentifier>,
    /// Whether the bag's camera frames feed the Follower (else the virtual camera).
    camera_mode: bool,
    pending_odometry: Vec<Odometry>,
    last_odometry: Option<Odometry>,
    tracked_once: bool,
    refused: usize,
    camera_frames: usize,
    events: Vec<(Timestamp, String)>,
    /// Followers built before the current one.
    generation: u64,
}

impl FollowerEngine {
    fn handle(
        &mut self,
        message: &Message,
        recorder: Option<&mut RunRecorder>,
    ) -> Option<footsteps::follower::FollowerOutput> {
        let follower = self.follower.as_mut()?;
        match follower.handle(message) {
            Ok(output) => {
                for e in &output.events {
                    self.events
                        .push((message.stamp(), footsteps::record::event_text(e)));
                }
                if let Some(r) = recorder {
                    r.follower(message, follower, &output);
                }
                Some(output)
            }
            Err(e) => {
                self.refused += 1;
                tracing::warn!(stamp = %message.stamp(), error = %e, "the follower refused a message");
                None
            }
        }
    }

    fn odometry(&mut self, o: &Odometry, recorder: Option<&mut RunRecorder>) {
        self.last_odometry = Some(o.clone());
        if self.follower.is_none() {
            self.pending_odometry.push(o.clone());
            return;
        }
        self.handle(&Message::Odometry(o.clone()), recorder);
    }

    fn camera(&mut self, frame: footsteps_core::CameraFrame, recorder: Option<&mut RunRecorder>) {
        if self.camera_mode && self.follower.is_some() {
            self.camera_frames += 1;
            self.handle(&Message::Camera(frame), recorder);
        }
    }

    /// A new Follower at `world_from_robot`, fed the latest odometry so that its dead
    /// reckoning continues from there.
    fn build(&mut self, robot_from_lidar: Pose2, world_from_robot: Pose2) -> anyhow::Result<()> {
        let mut params = self.params.clone();
        params.mounting.robot_from_lidar = robot_from_lidar;
        let identifier = self.identifier.take();
        if identifier.is_none() {
            params.recognition = Recognition::Geometric;
        }
        let mut follower = Follower::new(params, world_from_robot, None, identifier)
            .context("building the follower")?;
        if self.follower.is_some() {
            self.generation += 1;
        }
        let odometry: Vec<Odometry> = if self.pending_odometry.is_empty() {
            self.last_odometry.iter().cloned().collect()
        } else {
            self.pending_odometry.drain(..).collect()
        };
        for o in odometry {
            if let Err(e) = follower.handle(&Message::Odometry(o)) {
                self.refused += 1;
                tracing::warn!(error = %e, "the follower refused an odometry message");
            }
        }
        self.follower = Some(follower);
        Ok(())
    }

    fn scan(
        &mut self,
        scan: &footsteps_core::LaserScan,
        robot_from_lidar: Pose2,
        election: &mut Election,
        mut recorder: Option<&mut RunRecorder>,
    ) -> anyhow::Result<ScanOutcome> {
        // The pipeline's bootstrap cone and camera geometry assume a LIDAR that faces
        // forward; a LIDAR mounted turned (the laser data set's is) is presented to it as
        // the same scan in a frame turned to face forward, ⟨F⟩, at the same place.
        let forward_from_lidar = Pose2::new(0.0, 0.0, robot_from_lidar.theta);
        let robot_from_forward = Pose2::new(robot_from_lidar.x, robot_from_lidar.y, 0.0);
        let mut forward_scan = scan.clone();
        forward_scan.angle_min += robot_from_lidar.theta;
        if self.follower.is_none() {
            if self.camera_mode {
                // A real camera is calibrated against the LIDAR: carry it into ⟨F⟩ once.
                // (The virtual camera is placed facing forward in ⟨F⟩ as it is.)
                let turn = footsteps_core::Isometry3::from_translation_rpy(
                    [0.0; 3],
                    0.0,
                    0.0,
                    robot_from_lidar.theta,
                );
                self.params.mounting.lidar_from_camera =
                    turn.compose(&self.params.mounting.lidar_from_camera);
            }
            self.build(robot_from_forward, Pose2::IDENTITY)?;
        }
        let was_tracking = self
            .follower
            .as_ref()
            .is_some_and(|f| f.tracker().state().is_tracking());
        let message = Message::Scan(forward_scan);
        let output = self.handle(&message, recorder.as_deref_mut());
        let Some(follower) = self.follower.as_ref() else {
            bail!("the follower was not built");
        };
        let Some(update) = follower.last_update().filter(|_| output.is_some()) else {
            return Ok(ScanOutcome {
                leader_in_lidar: None,
                people_in_lidar: Vec::new(),
                lost: false,
                reacquired: false,
                state: follower.state().name(),
            });
        };
        let tracking = update.fusion.state.is_tracking();
        let lidar_from_world =
            (update.world_from_robot * robot_from_forward * forward_from_lidar).inverse();
        let leader_in_lidar = update
            .estimate
            .as_ref()
            .filter(|_| tracking)
            .map(|e| lidar_from_world * e.position);
        let people_in_lidar = confirmed_people(&update.people, lidar_from_world, self.generation);
        let lost = was_tracking && !tracking;
        let reacquired = !was_tracking && tracking && self.tracked_once;
        if tracking {
            self.tracked_once = true;
            election.started();
        }
        let state = follower.state().name();
        let lidar_from_forward = forward_from_lidar.inverse();
        let candidates: Vec<Point2> = update
            .candidates_in_lidar
            .iter()
            .map(|c| lidar_from_forward * *c)
            .collect();
        let world_from_robot = update.world_from_robot;
        let lost_now = follower.tracker().state() == FusionState::Lost;
        if !self.camera_mode && !tracking {
            if self.tracked_once && lost_now {
                // The bootstrap rule after a loss: start over with a fresh Follower where
                // the old one had got to, and wait for the person in front.
                let text = "bootstrap again after the loss";
                self.events.push((scan.stamp, text.into()));
                if let Some(r) = recorder.as_deref_mut() {
                    r.event(scan.stamp, text);
                }
                self.build(robot_from_forward, world_from_robot)?;
                self.handle(&message, None);
            }
            let target = election.target(&candidates, robot_from_lidar);
            let people = target
                .and_then(|t| virtual_person(scan.stamp, forward_from_lidar * t, &self.params));
            tracing::debug!(?target, ?robot_from_lidar, forward = ?target.map(|t| forward_from_lidar * t), boxed = people.is_some(), "virtual camera");
            if let Some(people) = people {
                self.handle(&Message::People(people), recorder);
            }
        }
        Ok(ScanOutcome {
            leader_in_lidar,
            people_in_lidar,
            lost,
            reacquired,
            state,
        })
    }
}

/// The confirmed tracks of `people` (⟨W⟩) in a scan's LIDAR frame. Track ids of the
/// Follower built `generation` times before are moved into their own range, so that a
/// fresh Follower's tracks are never scored as the old one's.
fn confirmed_people(
    people: &[footsteps_core::TrackedPerson],
    lidar_from_world: Pose2,
    generation: u64,
) -> Vec<(u64, Point2)> {
    people
        .iter()
        .filter(|p| p.confirmed)
        .map(|p| ((generation << 32) | p.id, lidar_from_world * p.position))
        .collect()
}

/// The engine the replay runs.
// One engine per replay: the Follower is boxed already, the LIDAR engine holds the
// tracker by value; the size difference costs nothing.
#[allow(clippy::large_enum_variant)]
enum Engine {
    Lidar(LidarEngine),
    Follower(Box<FollowerEngine>),
}

impl Engine {
    /// The leader's first annotation is known (`--start-on-truth`): the LIDAR-only
    /// tracker starts there at once (the annotation is in the last scan's frame, the frame
    /// `start_at` expects); the Follower's virtual camera points there from the next scan.
    fn start_on_truth(&mut self, election: &mut Election) -> anyhow::Result<()> {
        if let (Engine::Lidar(e), Some(point)) = (self, election.truth_target)
            && let Some(t) = e.tracker.as_mut()
        {
            t.start_at(point)
                .context("starting the track on the truth")?;
            e.tracked_once = true;
            election.started();
        }
        Ok(())
    }
}

/// The topics of a replay, from the arguments and the bag's format.
fn source_topics(path: &Path, args: &ReplayArgs) -> anyhow::Result<SourceTopics> {
    let format = BagFormat::detect(path)?;
    // Look at the bag once to fill in the defaults that are present.
    let probe = BagSource::open(
        path,
        SourceTopics {
            scan: args.scan_topic.clone(),
            odom: None,
            ground_truth: None,
            ground_truth_robot: None,
            ground_truth_people: None,
            image: None,
            depth: None,
            camera_info: None,
        },
    )?;
    let default = |given: &Option<String>, name: &str| {
        given
            .clone()
            .or_else(|| probe.has_topic(name).then(|| name.to_owned()))
    };
    let mcap = format == BagFormat::Mcap;
    let camera =
        |given: &Option<String>, name: &str| if mcap { default(given, name) } else { None };
    Ok(SourceTopics {
        scan: args.scan_topic.clone(),
        odom: default(&args.odom_topic, "/odom"),
        ground_truth: default(
            &args.ground_truth,
            if mcap {
                MCAP_GROUND_TRUTH
            } else {
                ROS1_GROUND_TRUTH
            },
        ),
        ground_truth_robot: if mcap {
            default(&args.ground_truth_robot, MCAP_GROUND_TRUTH_ROBOT)
        } else {
            None
        },
        ground_truth_people: mcap.then(|| MCAP_GROUND_TRUTH_PEOPLE.to_owned()),
        image: camera(&args.image_topic, "/camera/color/image_raw"),
        depth: camera(
            &args.depth_topic,
            "/camera/aligned_depth_to_color/image_raw",
        ),
        camera_info: camera(&args.camera_info_topic, "/camera/color/camera_info"),
    })
}

fn replay(bag_path: &Path, args: &ReplayArgs) -> anyhow::Result<ReplayReport> {
    let topics = source_topics(bag_path, args)
        .with_context(|| format!("opening bag {}", bag_path.display()))?;
    let source = BagSource::open(bag_path, topics)
        .with_context(|| format!("opening bag {}", bag_path.display()))?;
    let format = source.format();
    for w in source.warnings() {
        eprintln!("footsteps: warning: {}: {w}", bag_path.display());
    }
    // The leader scored (and, with `--start-on-truth`, elected): the one asked for, an
    // MCAP's single leader, or else the annotated person nearest the front first.
    let mut leader_id = args
        .leader_id
        .or_else(|| (format == BagFormat::Mcap).then_some(MCAP_LEADER_ID));
    if source.topics().ground_truth.is_none() {
        eprintln!(
            "footsteps: {} has no ground-truth topic; the replay is not scored",
            bag_path.display()
        );
    }
    let mut engine = if args.lidar_only {
        Engine::Lidar(LidarEngine {
            params: LeaderTrackerParams::default(),
            tracker: None,
            pending_odometry: Vec::new(),
            tracked_once: false,
            last_update: None,
        })
    } else {
        let mut params = super::demo::load_params(args.config.as_deref())?;
        let camera_mode = source.has_camera() && !args.no_cnn;
        if !camera_mode {
            let people = &mut params.tracker.people;
            people.bootstrap_half_angle_rad = people
                .bootstrap_half_angle_rad
                .max(VIRTUAL_BOOTSTRAP_HALF_ANGLE_RAD);
        }
        let identifier = if camera_mode {
            // Raw frames need the SSD person detector on top of the recogniser.
            let detector = super::engine::detector(
                params.inference_engine,
                footsteps_vision::detect::DetectorParams::default(),
            )
            .context("loading the person detector")?;
            Some(super::demo::load_identifier(args.json, &params)?.with_detector(detector))
        } else {
            None
        };
        Engine::Follower(Box::new(FollowerEngine {
            params,
            follower: None,
            identifier,
            camera_mode,
            pending_odometry: Vec::new(),
            last_odometry: None,
            tracked_once: false,
            refused: 0,
            camera_frames: 0,
            events: Vec::new(),
            generation: 0,
        }))
    };
    let mut election = Election {
        truth_target: None,
        waiting_for_truth: args.start_on_truth,
    };
    let mut recorder: Option<RunRecorder> = None;
    let mut recorder_on_interrupt: Option<super::interrupt::InterruptGuard> = None;
    let mut refused_inputs = 0usize;

    let mut robot_frame = String::from("base_link");
    let mut results: Vec<ScanResult> = Vec::new();
    // Ground truth per scan index: (id, position in that scan's LIDAR frame).
    let mut truth: BTreeMap<usize, Vec<(u64, Point2)>> = BTreeMap::new();
    let mut robot_truth: Option<Pose2> = None;
    let mut losses = Vec::new();
    let mut reacquisitions = Vec::new();
    let mut state_seconds: BTreeMap<&'static str, f64> = BTreeMap::new();
    let mut last_state: Option<&'static str> = None;
    let mut skipped = 0usize;
    let mut last_odom: Option<Timestamp> = None;

    for input in source
        .inputs()
        .with_context(|| format!("reading {}", bag_path.display()))?
    {
        let input = match input {
            Ok(input) => input,
            Err(e) if e.is_message_level() => {
                refused_inputs += 1;
                tracing::warn!(error = %e, "skipped a message");
                continue;
            }
            Err(e) => return Err(e).with_context(|| format!("decoding {}", bag_path.display())),
        };
        match input {
            ReplayInput::Odometry {
                child_frame,
                odometry,
            } => {
                if last_odom.is_some_and(|t| odometry.stamp < t) {
                    skipped += 1;
                    continue;
                }
                last_odom = Some(odometry.stamp);
                robot_frame = child_frame;
                if let Some(r) = recorder.as_mut() {
                    r.message(&Message::Odometry(odometry.clone()));
                }
                match &mut engine {
                    Engine::Lidar(e) => {
                        if let Err(err) = e.odometry(&odometry) {
                            refused_inputs += 1;
                            tracing::warn!(error = %err, "the leader tracker refused odometry");
                        }
                    }
                    Engine::Follower(e) => e.odometry(&odometry, recorder.as_mut()),
                }
            }
            ReplayInput::Scan { frame, scan } => {
                if results.last().is_some_and(|r| scan.stamp < r.stamp) {
                    skipped += 1;
                    continue;
                }
                let robot_from_lidar = source.mount(&robot_frame, &frame, scan.stamp);
                if recorder.is_none()
                    && let Some(path) = &args.record
                {
                    let config = RecorderConfig {
                        frames: RecorderFrames {
                            robot_from_lidar,
                            ..RecorderFrames::default()
                        },
                        record_images: args.record_images,
                        ..RecorderConfig::default()
                    };
                    let r = RunRecorder::create(path, config)
                        .with_context(|| format!("creating the recording {}", path.display()))?;
                    recorder_on_interrupt =
                        Some(super::interrupt::on_interrupt(r.interrupt_finisher()));
                    recorder = Some(r);
                }
                if let Some(r) = recorder.as_mut() {
                    r.message(&Message::Scan(scan.clone()));
                }
                let outcome = match &mut engine {
                    Engine::Lidar(e) => {
                        let outcome = e.scan(&scan, robot_from_lidar, &mut election)?;
                        if let (Some(r), Some(u)) = (recorder.as_mut(), e.last_update.as_ref()) {
                            r.robot_pose(scan.stamp, u.world_from_robot);
                            if let Some(est) = u
                                .estimate
                                .as_ref()
                                .filter(|_| outcome.leader_in_lidar.is_some())
                            {
                                r.leader(est);
                            }
                        }
                        outcome
                    }
                    Engine::Follower(e) => {
                        e.scan(&scan, robot_from_lidar, &mut election, recorder.as_mut())?
                    }
                };
                let first_stamp = results.first().map_or(scan.stamp, |r| r.stamp);
                let t = scan.stamp.secs_since(first_stamp);
                if outcome.lost {
                    losses.push(t);
                    if let (Some(r), Engine::Lidar(_)) = (recorder.as_mut(), &engine) {
                        r.event(scan.stamp, "leader lost");
                    }
                }
                if outcome.reacquired {
                    reacquisitions.push(t);
                }
                if let (Some(state), Some(prev)) = (last_state, results.last()) {
                    *state_seconds.entry(state).or_default() += scan.stamp.secs_since(prev.stamp);
                }
                last_state = Some(outcome.state);
                tracing::debug!(
                    scan = results.len(),
                    state = outcome.state,
                    leader = ?outcome.leader_in_lidar,
                    "scan"
                );
                results.push(ScanResult {
                    stamp: scan.stamp,
                    frame,
                    robot_from_lidar,
                    leader_in_lidar: outcome.leader_in_lidar,
                    people_in_lidar: outcome.people_in_lidar,
                });
            }
            ReplayInput::People { frame, people } => {
                // Annotations belong to the last scan recorded before them.
                let Some(k) = results.len().checked_sub(1) else {
                    continue;
                };
                let scan = &results[k];
                let gt = source.topics().ground_truth.clone().unwrap_or_default();
                let lidar_from_people = match frame {
                    None => Pose2::IDENTITY,
                    Some(f) if f == scan.frame => Pose2::IDENTITY,
                    Some(f) => source
                        .lookup(&scan.frame, &f, scan.stamp)
                        .with_context(|| format!("moving {gt} from {f} into {}", scan.frame))?,
                };
                if election.waiting_for_truth && leader_id.is_none() {
                    let in_lidar: Vec<(u64, Point2)> = people
                        .iter()
                        .map(|(id, p)| (*id, lidar_from_people * *p))
                        .collect();
                    leader_id = nearest_the_front(&in_lidar, scan.robot_from_lidar);
                }
                if election.waiting_for_truth
                    && let Some(start) = people
                        .iter()
                        .find(|(id, _)| Some(*id) == leader_id)
                        .map(|(_, p)| lidar_from_people * *p)
                {
                    // Every annotation until the track starts moves the start along.
                    election.truth_target = Some(start);
                    engine.start_on_truth(&mut election)?;
                }
                let entry = truth.entry(k).or_default();
                for (id, position) in &people {
                    tracing::debug!(scan = k, id, x = position.x, y = position.y, "ground truth");
                    entry.push((*id, lidar_from_people * *position));
                }
            }
            ReplayInput::RobotTruth { pose, .. } => robot_truth = Some(pose),
            ReplayInput::LeaderTruth { pose, .. } => {
                let (Some(k), Some(robot)) = (results.len().checked_sub(1), robot_truth) else {
                    continue;
                };
                let entry = truth.entry(k).or_default();
                if entry.iter().any(|(id, _)| *id == MCAP_LEADER_ID) {
                    continue;
                }
                let lidar_from_fixed = (robot * results[k].robot_from_lidar).inverse();
                let leader = lidar_from_fixed * pose.position();
                entry.push((MCAP_LEADER_ID, leader));
                if election.waiting_for_truth {
                    election.truth_target = Some(leader);
                    engine.start_on_truth(&mut election)?;
                }
            }
            ReplayInput::PersonTruth { id, pose, .. } => {
                let (Some(k), Some(robot)) = (results.len().checked_sub(1), robot_truth) else {
                    continue;
                };
                let id = MCAP_PEOPLE_ID_BASE + id;
                let entry = truth.entry(k).or_default();
                if entry.iter().any(|(i, _)| *i == id) {
                    continue;
                }
                let lidar_from_fixed = (robot * results[k].robot_from_lidar).inverse();
                entry.push((id, lidar_from_fixed * pose.position()));
            }
            ReplayInput::Camera(frame) => {
                if let Some(r) = recorder.as_mut() {
                    r.message(&Message::Camera(frame.clone()));
                }
                if let Engine::Follower(e) = &mut engine {
                    e.camera(frame, recorder.as_mut());
                }
            }
        }
    }
    if results.is_empty() {
        bail!(
            "bag {} has no scans on {}",
            bag_path.display(),
            args.scan_topic
        );
    }
    drop(recorder_on_interrupt);
    let recording = match (recorder, &args.record) {
        (Some(r), Some(path)) => {
            let summary = r
                .finish()
                .with_context(|| format!("writing the recording {}", path.display()))?;
            if let Some(w) = super::recording::images_warning(args.record_images, &summary, path) {
                eprintln!("{w}");
            }
            Some(path.clone())
        }
        _ => None,
    };

    let leader_id = leader_id.or_else(|| {
        truth
            .iter()
            .find_map(|(&k, people)| nearest_the_front(people, results[k].robot_from_lidar))
    });

    let mut errors = Vec::new();
    let mut scored = 0usize;
    let mut tracked = 0usize;
    let mut switches = 0usize;
    let mut on_other = false;
    for (&k, people) in &truth {
        let Some(leader) = people
            .iter()
            .find(|(id, _)| Some(*id) == leader_id)
            .map(|(_, p)| *p)
        else {
            continue;
        };
        scored += 1;
        let Some(estimate) = results[k].leader_in_lidar else {
            on_other = false;
            continue;
        };
        let error = estimate.distance(leader);
        errors.push(error);
        if error <= TRACKED_RADIUS_M {
            tracked += 1;
        }
        let nearer_other = people
            .iter()
            .any(|(id, p)| Some(*id) != leader_id && estimate.distance(*p) < error);
        if nearer_other && !on_other {
            switches += 1;
        }
        on_other = nearer_other;
    }

    if let Some(path) = &args.estimates {
        write_estimates(path, &results)?;
    }
    if let Some(path) = &args.tracks {
        write_tracks(path, &results)?;
    }

    let rmse_m = (!errors.is_empty())
        .then(|| (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt());
    let first = results[0].stamp;
    let last = results[results.len() - 1].stamp;
    let not_scored_because = errors.is_empty().then(|| {
        why_not_scored(
            source.topics().ground_truth.as_deref(),
            leader_id,
            &truth,
            &results,
            args.lidar_only,
        )
    });
    let (mode, camera, events, camera_frames, refused) = match &engine {
        Engine::Lidar(_) => ("lidar_only", "none", Vec::new(), 0, 0),
        Engine::Follower(e) => (
            "follower",
            if e.camera_mode { "cnn" } else { "virtual" },
            e.events
                .iter()
                .map(|(t, event)| ReportEvent {
                    t_s: t.secs_since(first),
                    event: event.clone(),
                })
                .collect(),
            e.camera_frames,
            e.refused,
        ),
    };
    Ok(ReplayReport {
        mode,
        format: format.name(),
        camera,
        rmse_m,
        max_error_m: errors.iter().copied().reduce(f64::max),
        not_scored_because,
        tracked_fraction: if scored == 0 {
            0.0
        } else {
            tracked as f64 / scored as f64
        },
        identity_switches: switches,
        losses: losses.len(),
        reacquisitions: reacquisitions.len(),
        scans: results.len(),
        scored_scans: scored,
        leader_id,
        duration_s: last.secs_since(first),
        loss_times_s: losses,
        reacquisition_times_s: reacquisitions,
        state_seconds,
        events,
        camera_frames,
        refused_messages: refused + refused_inputs,
        skipped_out_of_order: skipped,
        corrupt_chunks_skipped: source.corrupt_chunks(),
        warnings: source.warnings().to_vec(),
        recording,
    })
}

/// The annotated person nearest the robot's heading (smallest bearing, ahead of it) among
/// `people` in a scan's LIDAR frame: the default leader.
fn nearest_the_front(people: &[(u64, Point2)], robot_from_lidar: Pose2) -> Option<u64> {
    people
        .iter()
        .map(|(id, p)| (*id, robot_from_lidar * *p))
        .filter(|(_, p)| p.x > 0.0)
        .min_by(|(_, a), (_, b)| a.y.atan2(a.x).abs().total_cmp(&b.y.atan2(b.x).abs()))
        .map(|(id, _)| id)
}

/// Why a replay scored nothing, in words that say what to try.
fn why_not_scored(
    ground_truth: Option<&str>,
    leader_id: Option<u64>,
    truth: &BTreeMap<usize, Vec<(u64, Point2)>>,
    results: &[ScanResult],
    lidar_only: bool,
) -> String {
    let Some(topic) = ground_truth else {
        return "the bag has no ground-truth topic (--ground-truth names one)".to_string();
    };
    let Some(id) = leader_id else {
        return format!("{topic} annotates nobody ahead of the robot (--leader-id names one)");
    };
    let annotated: Vec<usize> = truth
        .iter()
        .filter(|(_, people)| people.iter().any(|(i, _)| *i == id))
        .map(|(&k, _)| k)
        .collect();
    let (Some(&first_k), Some(&last_k)) = (annotated.first(), annotated.last()) else {
        return format!("person {id} is never annotated on {topic}");
    };
    let t = |k: usize| results[k].stamp.secs_since(results[0].stamp);
    let first_estimate = results.iter().position(|r| r.leader_in_lidar.is_some());
    match first_estimate {
        None => format!(
            "no leader was ever reported, so none of the {} scans annotating person {id} ({:.2}–{:.2} s) has an estimate",
            annotated.len(),
            t(first_k),
            t(last_k)
        ),
        Some(k) if k > last_k => format!(
            "the first leader estimate came at {:.2} s, after person {id}'s last annotation at {:.2} s{}",
            t(k),
            t(last_k),
            if lidar_only {
                ""
            } else {
                " (the Follower confirms a leader only after its bootstrap: --lidar-only --start-on-truth elects at the first annotation)"
            }
        ),
        Some(_) => format!(
            "no estimate on any of the {} scans annotating person {id}: the track was lost or not yet started on each",
            annotated.len()
        ),
    }
}

fn write_estimates(path: &Path, results: &[ScanResult]) -> anyhow::Result<()> {
    let file = std::fs::File::create(path)
        .with_context(|| format!("--estimates: creating {}", path.display()))?;
    // Any write may be the one that fails (the buffer fills every 8 KiB), not only the
    // last flush: every one names the file.
    let write = || -> std::io::Result<()> {
        let mut out = std::io::BufWriter::new(file);
        let first = results.first().map_or(Timestamp::ZERO, |r| r.stamp);
        writeln!(out, "t,x,y,tracked")?;
        for r in results {
            let t = r.stamp.secs_since(first);
            match r.leader_in_lidar {
                Some(p) => writeln!(out, "{t:.6},{:.4},{:.4},1", p.x, p.y)?,
                None => writeln!(out, "{t:.6},,,0")?,
            }
        }
        out.flush()
    };
    write().with_context(|| format!("--estimates: writing {}", path.display()))
}

fn write_tracks(path: &Path, results: &[ScanResult]) -> anyhow::Result<()> {
    let file = std::fs::File::create(path)
        .with_context(|| format!("--tracks: creating {}", path.display()))?;
    let write = || -> std::io::Result<()> {
        let mut out = std::io::BufWriter::new(file);
        writeln!(out, "t,track_id,x,y")?;
        for r in results {
            let t = r.stamp.as_secs_f64();
            for (id, p) in &r.people_in_lidar {
                writeln!(out, "{t:.6},{id},{:.4},{:.4}", p.x, p.y)?;
            }
        }
        out.flush()
    };
    write().with_context(|| format!("--tracks: writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use footsteps::follower::box_to_lidar;

    #[test]
    fn the_virtual_box_carries_the_follower_back_to_the_elected_point() {
        let params = FollowerParams::default();
        for target in [
            Point2::new(1.5, 0.0),
            Point2::new(1.0, -0.9),
            Point2::new(0.6, 1.2),
            Point2::new(3.0, 0.4),
        ] {
            let people = virtual_person(Timestamp::from_nanos(5), target, &params)
                .expect("a point in front is in view");
            let o = &people.observations[0];
            let back = box_to_lidar(
                &o.bbox,
                o.depth_m.expect("a depth") + params.depth_to_body_centre_m,
                &people.intrinsics,
                &params.mounting.lidar_from_camera,
            )
            .expect("a usable box");
            assert!(back.distance(target) < 1e-9, "{target:?} -> {back:?}");
        }
        // Behind the LIDAR nothing is seen.
        assert!(virtual_person(Timestamp::ZERO, Point2::new(-1.0, 0.0), &params).is_none());
    }

    #[test]
    fn the_front_rule_takes_the_nearest_person_inside_the_cone_only() {
        let mount = Pose2::new(0.85, 0.24, 0.73);
        let in_lidar = |x: f64, y: f64| mount.inverse() * Point2::new(x, y);
        let near_side = in_lidar(0.5, 1.0); // 63° left: outside the cone
        let front = in_lidar(1.6, 0.3);
        let far_front = in_lidar(1.9, -0.2);
        let behind = in_lidar(-0.5, 0.0);
        let chosen = front_candidate(&[near_side, far_front, behind, front], mount).unwrap();
        assert!(chosen.distance(front) < 1e-12);
        assert!(front_candidate(&[near_side, behind], mount).is_none());
        assert!(
            front_candidate(&[in_lidar(2.5, 0.0)], mount).is_none(),
            "beyond 2 m"
        );
    }

    #[test]
    fn start_on_truth_follows_the_annotation_then_hands_over_to_the_front_rule() {
        let mut election = Election {
            truth_target: None,
            waiting_for_truth: true,
        };
        let candidates = [Point2::new(1.0, 0.0), Point2::new(3.0, 1.0)];
        assert_eq!(election.target(&candidates, Pose2::IDENTITY), None);
        election.truth_target = Some(Point2::new(2.9, 1.1));
        assert_eq!(
            election.target(&candidates, Pose2::IDENTITY),
            Some(Point2::new(3.0, 1.0))
        );
        election.started();
        assert_eq!(
            election.target(&candidates, Pose2::IDENTITY),
            Some(Point2::new(1.0, 0.0))
        );
    }
}
