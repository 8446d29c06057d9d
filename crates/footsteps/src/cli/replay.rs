//! `footsteps replay BAG [--json] [--estimates FILE.csv] [--ground-truth TOPIC]
//! [--leader-id N] [--scan-topic /scan] [--odom-topic /odom]`: replays a recorded ROS 1
//! bag through the LIDAR-only leader tracker and scores it against annotated people.
//!
//! The bag has no camera, so the fusion FSM cannot bootstrap from a box–cluster
//! agreement. Instead the leader is elected from the LIDAR alone with the paper's rule
//! "the person in front at the start is the leader": the person candidate nearest the
//! robot inside [`FRONT_RANGE_M`] and ±[`FRONT_HALF_ANGLE_RAD`] of its heading is handed
//! to [`LeaderTracker::start_at`]. After a loss (the FSM drops to `Lost`) the same rule
//! re-acquires, and every loss is counted (over the whole bag, including losses of
//! tracks the rule re-acquired on other people or objects). `--start-on-truth` elects
//! the leader at its first annotation instead, to score the tracking apart from the
//! election.
//!
//! Scoring happens in the LIDAR frame of each scan. The ground-truth people
//! (`leg_tracker/Person` in the `general_tracking_moving_1` data set) carry no header:
//! their positions are in the scan's frame and each belongs to the last scan recorded
//! before it (the convention of `testdata/estimation/real_bag/make_fixture.py`). Tracks
//! that do name a frame are moved into the scan's frame through `/tf`.
//!
//! A `.zip` bag is unpacked with the system `unzip` into a temporary folder first.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use footsteps_core::{Point2, Pose2, Timestamp};
use footsteps_estimation::leader::{LeaderTracker, LeaderTrackerParams};
use footsteps_io::ros1::{Bag, BagMessage, Ros1Topics, TfBuffer, TfParams, msgs};
use serde::Serialize;

/// A person candidate farther than this from the robot is not "in front" (m).
pub const FRONT_RANGE_M: f64 = 2.0;
/// Half the opening of the "in front" cone around the robot's heading (rad, 30°).
pub const FRONT_HALF_ANGLE_RAD: f64 = std::f64::consts::PI / 6.0;
/// An estimate within this distance of the leader's annotation counts as tracked (m).
pub const TRACKED_RADIUS_M: f64 = 0.5;

/// Arguments of `footsteps replay`.
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The ROS 1 bag (`.bag`, or a `.zip` holding one).
    pub bag: PathBuf,
    /// Print one JSON object instead of a text summary.
    #[arg(long)]
    pub json: bool,
    /// Write the per-scan estimates as CSV `t,x,y,tracked` (scan LIDAR frame, t in s).
    #[arg(long)]
    pub estimates: Option<PathBuf>,
    /// The people-tracks topic with the ground truth.
    #[arg(long, default_value = "/ground_truth_people_tracks")]
    pub ground_truth: String,
    /// The leader's track id (default: the annotated person nearest the front first).
    #[arg(long)]
    pub leader_id: Option<u64>,
    /// The `sensor_msgs/LaserScan` topic.
    #[arg(long, default_value = "/scan")]
    pub scan_topic: String,
    /// The `nav_msgs/Odometry` topic.
    #[arg(long, default_value = "/odom")]
    pub odom_topic: String,
    /// Elect the leader at its first annotation instead of by the "person in front"
    /// rule (scores the tracking alone); needs `--leader-id`. Later losses still
    /// re-acquire by the front rule.
    #[arg(long, requires = "leader_id")]
    pub start_on_truth: bool,
    /// Centre the fusion gate on the world filter's prediction (the tracker's default).
    /// Off by default here: on `general_tracking_moving_1` it drags the gate off the
    /// leader (RMSE 2.1 m instead of 0.19 m on the annotated excerpt).
    #[arg(long)]
    pub filter_prior: bool,
}

/// The scores of one replay.
#[derive(Debug, Serialize)]
struct ReplayReport {
    /// Root mean square error of the estimate over scored scans with an estimate (m).
    rmse_m: f64,
    /// Largest such error (m).
    max_error_m: f64,
    /// Scored scans with an estimate within [`TRACKED_RADIUS_M`] of the leader.
    tracked_fraction: f64,
    /// Times the estimate went from the leader to nearer another annotated person.
    identity_switches: usize,
    /// Times the fusion FSM dropped the track.
    losses: usize,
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
    /// Odometry or scan messages skipped because their stamp went backwards.
    skipped_out_of_order: usize,
}

/// One scan's outcome.
struct ScanResult {
    stamp: Timestamp,
    frame: String,
    robot_from_lidar: Pose2,
    leader_in_lidar: Option<Point2>,
}

/// Runs `footsteps replay`.
pub fn run(args: ReplayArgs) -> anyhow::Result<()> {
    if !args.bag.exists() {
        bail!("bag {} does not exist", args.bag.display());
    }
    let unpacked = unpack_if_zip(&args.bag)?;
    let result = replay(unpacked.as_ref().map_or(&args.bag, |u| &u.bag), &args);
    drop(unpacked);
    let report = result?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "{}: {} scans over {:.1} s, leader {:?} annotated on {} scans",
            args.bag.display(),
            report.scans,
            report.duration_s,
            report.leader_id,
            report.scored_scans
        );
        println!(
            "rmse {:.3} m, max {:.3} m, tracked {:.1} %, identity switches {}, losses {}",
            report.rmse_m,
            report.max_error_m,
            100.0 * report.tracked_fraction,
            report.identity_switches,
            report.losses
        );
        for t in &report.loss_times_s {
            println!("lost the track {t:.2} s after the first scan");
        }
    }
    Ok(())
}

/// A temporary folder holding an unzipped bag, removed on drop.
struct Unpacked {
    dir: PathBuf,
    bag: PathBuf,
}

impl Drop for Unpacked {
    fn drop(&mut self) {
        // Best effort: a leftover temporary folder is harmless.
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn unpack_if_zip(path: &Path) -> anyhow::Result<Option<Unpacked>> {
    let is_zip = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("zip"));
    if !is_zip {
        return Ok(None);
    }
    let dir = std::env::temp_dir().join(format!("footsteps-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut unpacked = Unpacked {
        dir: dir.clone(),
        bag: PathBuf::new(),
    };
    let status = std::process::Command::new("unzip")
        .arg("-q")
        .arg("-o")
        .arg(path)
        .arg("-d")
        .arg(&dir)
        .status()
        .with_context(|| {
            format!(
                "running `unzip` on {} (install unzip or unzip the bag yourself)",
                path.display()
            )
        })?;
    if !status.success() {
        bail!("`unzip` failed on {} ({status})", path.display());
    }
    unpacked.bag =
        find_bag(&dir)?.with_context(|| format!("{} holds no .bag file", path.display()))?;
    Ok(Some(unpacked))
}

fn find_bag(dir: &Path) -> anyhow::Result<Option<PathBuf>> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for p in &entries {
        if p.extension().is_some_and(|e| e == "bag") {
            return Ok(Some(p.clone()));
        }
    }
    for p in &entries {
        if p.is_dir() {
            if let Some(found) = find_bag(p)? {
                return Ok(Some(found));
            }
        }
    }
    Ok(None)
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

/// The mount of the scan's frame on the robot, from `/tf` (identity when unknown).
fn mount(tf: Option<&TfBuffer>, frame: &str, robot_frame: &str, stamp: Timestamp) -> Pose2 {
    tf.and_then(|tf| tf.lookup_pose2(robot_frame, frame, stamp).ok())
        .unwrap_or(Pose2::IDENTITY)
}

fn replay(bag_path: &Path, args: &ReplayArgs) -> anyhow::Result<ReplayReport> {
    let bag = Bag::open(bag_path).with_context(|| format!("opening bag {}", bag_path.display()))?;
    for topic in [&args.scan_topic, &args.odom_topic, &args.ground_truth] {
        if !bag.has_topic(topic) {
            bail!(
                "bag {} has no topic {topic} (it has: {})",
                bag_path.display(),
                bag.topics()
                    .into_iter()
                    .map(|(t, _)| t)
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }
    let topics = Ros1Topics {
        scan: Some(args.scan_topic.clone()),
        odom: Some(args.odom_topic.clone()),
        people: Some(args.ground_truth.clone()),
        ..Ros1Topics::none()
    };
    let tf = if bag.has_topic("/tf") {
        let tf_topics = Ros1Topics {
            tf: Some("/tf".into()),
            tf_static: bag.has_topic("/tf_static").then(|| "/tf_static".into()),
            ..Ros1Topics::none()
        };
        Some(
            bag.tf_buffer(&tf_topics, TfParams::default())
                .with_context(|| format!("reading /tf of {}", bag_path.display()))?,
        )
    } else {
        None
    };

    let mut tracker: Option<LeaderTracker> = None;
    let mut robot_frame = String::from("base_link");
    let mut results: Vec<ScanResult> = Vec::new();
    // Ground truth per scan index: (id, position in that scan's LIDAR frame).
    let mut truth: BTreeMap<usize, Vec<(u64, Point2)>> = BTreeMap::new();
    let mut losses = Vec::new();
    let mut skipped = 0usize;
    let mut last_odom: Option<Timestamp> = None;
    let mut pending_odometry = Vec::new();
    let mut started_on_truth = false;

    let records = bag
        .messages(&topics)
        .with_context(|| format!("reading {}", bag_path.display()))?;
    for record in records {
        let record = record.with_context(|| format!("decoding {}", bag_path.display()))?;
        match record.message {
            BagMessage::Odometry(o) => {
                if last_odom.is_some_and(|t| o.odometry.stamp < t) {
                    skipped += 1;
                    continue;
                }
                last_odom = Some(o.odometry.stamp);
                robot_frame = msgs::normalize_frame(&o.child_frame_id).to_owned();
                match tracker.as_mut() {
                    Some(t) => t
                        .on_odometry(&o.odometry)
                        .with_context(|| format!("odometry at {}", o.odometry.stamp))?,
                    None => pending_odometry.push(o.odometry),
                }
            }
            BagMessage::Scan(s) => {
                let frame = msgs::normalize_frame(&s.frame_id).to_owned();
                let robot_from_lidar = mount(tf.as_ref(), &frame, &robot_frame, s.scan.stamp);
                if tracker.is_none() {
                    let params = LeaderTrackerParams {
                        use_filter_prior: args.filter_prior,
                        ..LeaderTrackerParams::default()
                    };
                    let mut t = LeaderTracker::new(params, robot_from_lidar, Pose2::IDENTITY)
                        .context("building the leader tracker")?;
                    for o in pending_odometry.drain(..) {
                        t.on_odometry(&o)
                            .with_context(|| format!("odometry at {}", o.stamp))?;
                    }
                    tracker = Some(t);
                }
                let Some(t) = tracker.as_mut() else {
                    continue;
                };
                if results.last().is_some_and(|r| s.scan.stamp < r.stamp) {
                    skipped += 1;
                    continue;
                }
                let was_tracking = t.state().is_tracking();
                let update = t
                    .on_scan(&s.scan)
                    .with_context(|| format!("scan at {}", s.scan.stamp))?;
                let first_stamp = results.first().map_or(s.scan.stamp, |r| r.stamp);
                if was_tracking && !update.fusion.state.is_tracking() {
                    losses.push(s.scan.stamp.secs_since(first_stamp));
                }
                let mut leader_in_lidar = update.fusion.leader_in_lidar;
                let may_elect = !args.start_on_truth || started_on_truth;
                if may_elect && !update.fusion.state.is_tracking() {
                    if let Some(p) = front_candidate(&update.candidates_in_lidar, robot_from_lidar)
                    {
                        t.start_at(p).context("starting the track")?;
                        leader_in_lidar = Some(p);
                    }
                }
                tracing::debug!(
                    scan = results.len(),
                    state = update.fusion.state.name(),
                    leader = ?leader_in_lidar,
                    "scan"
                );
                results.push(ScanResult {
                    stamp: s.scan.stamp,
                    frame,
                    robot_from_lidar,
                    leader_in_lidar,
                });
            }
            BagMessage::People(p) => {
                // Annotations belong to the last scan recorded before them.
                let Some(k) = results.len().checked_sub(1) else {
                    continue;
                };
                let scan = &results[k];
                let lidar_from_people = match p.frame_id.as_deref().map(msgs::normalize_frame) {
                    None => Pose2::IDENTITY,
                    Some(f) if f == scan.frame => Pose2::IDENTITY,
                    Some(f) => tf
                        .as_ref()
                        .with_context(|| {
                            format!(
                                "{} is in frame {f} but the bag has no /tf",
                                args.ground_truth
                            )
                        })?
                        .lookup_pose2(&scan.frame, f, scan.stamp)
                        .with_context(|| {
                            format!("moving {} from {f} into {}", args.ground_truth, scan.frame)
                        })?,
                };
                if args.start_on_truth && !started_on_truth {
                    let start = p
                        .people
                        .iter()
                        .find(|q| Some(q.id) == args.leader_id)
                        .map(|q| lidar_from_people * q.position);
                    if let (Some(point), Some(t)) = (start, tracker.as_mut()) {
                        // The annotation is in the frame of the last scan, the frame
                        // `start_at` expects.
                        t.start_at(point)
                            .context("starting the track on the truth")?;
                        started_on_truth = true;
                    }
                }
                let entry = truth.entry(k).or_default();
                for person in &p.people {
                    tracing::debug!(
                        scan = k,
                        id = person.id,
                        x = person.position.x,
                        y = person.position.y,
                        "ground truth"
                    );
                    entry.push((person.id, lidar_from_people * person.position));
                }
            }
            _ => {}
        }
    }
    if results.is_empty() {
        bail!(
            "bag {} has no scans on {}",
            bag_path.display(),
            args.scan_topic
        );
    }

    let leader_id = args.leader_id.or_else(|| {
        truth.iter().find_map(|(&k, people)| {
            let mount = results[k].robot_from_lidar;
            people
                .iter()
                .filter(|(_, p)| (mount * *p).x > 0.0)
                .min_by(|(_, a), (_, b)| {
                    let (a, b) = (mount * *a, mount * *b);
                    a.y.atan2(a.x).abs().total_cmp(&b.y.atan2(b.x).abs())
                })
                .map(|(id, _)| *id)
        })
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

    let n = errors.len().max(1) as f64;
    let rmse_m = if errors.is_empty() {
        f64::NAN
    } else {
        (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt()
    };
    let first = results[0].stamp;
    let last = results[results.len() - 1].stamp;
    Ok(ReplayReport {
        rmse_m,
        max_error_m: errors.iter().copied().fold(0.0, f64::max),
        tracked_fraction: if scored == 0 {
            0.0
        } else {
            tracked as f64 / scored as f64
        },
        identity_switches: switches,
        losses: losses.len(),
        scans: results.len(),
        scored_scans: scored,
        leader_id,
        duration_s: last.secs_since(first),
        loss_times_s: losses,
        skipped_out_of_order: skipped,
    })
}

fn write_estimates(path: &Path, results: &[ScanResult]) -> anyhow::Result<()> {
    let file =
        std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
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
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
