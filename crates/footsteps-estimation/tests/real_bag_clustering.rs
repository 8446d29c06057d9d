//! Clustering and tracking on REAL data: the hand-annotated ROS 1 bag
//! `general_tracking_moving_1` (a moving robot's 768-beam LIDAR in a hallway, people
//! annotated on `/ground_truth_people_tracks`), trimmed to the 38 s that hold every
//! annotation by `testdata/estimation/real_bag/make_fixture.py`.
//!
//! The annotations are in the `left_laser` frame, the scan's own frame (the annotation
//! markers on `/visualization_marker` say so; `leg_tracker/Person` has no header), and
//! belong to the last scan recorded before them. Per annotated person the test measures
//! the distance from the truth to the nearest person-candidate cluster, the detection
//! rate, and the distance to the people tracker's leader elected on the person's
//! first annotation, tracked in the odometry frame (LIDAR only: the bag has no camera); over the
//! annotated scans it counts person-candidate clusters far from every annotation.
//! The numbers are written up in `docs/evaluation/real-bag-clustering.md`; run with
//! `--nocapture` to print the table.

#![allow(clippy::unwrap_used)]
// Scans, clusters and annotations are parallel arrays indexed by the scan number.
#![allow(clippy::needless_range_loop)]

use footsteps_core::{LaserScan, Point2, Pose2, Timestamp};
use footsteps_estimation::cluster::{ClusterParams, LaserClusterer};
use footsteps_estimation::people::{
    LidarDetection, PeopleInput, PeopleTracker, PeopleTrackerParams,
};
use std::collections::BTreeMap;

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../testdata/estimation/real_bag/general_tracking_moving_1.fsbag"
);

/// A cluster within this distance of an annotation detects the person (m): a body radius
/// plus the annotators' placement error.
const DETECTION_RADIUS_M: f64 = 0.35;
/// A person candidate farther than this from every annotation of its scan is false (m).
const FALSE_RADIUS_M: f64 = 0.6;

struct Annotation {
    scan: usize,
    id: u32,
    position_in_lidar: Point2,
}

struct Fixture {
    base_from_laser: Pose2,
    scans: Vec<LaserScan>,
    odometry: Vec<(Timestamp, Pose2)>,
    truth: Vec<Annotation>,
}

/// A little-endian cursor over the fixture; every read is bounds-checked by the slice.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let out: [u8; N] = self.bytes[self.at..self.at + N].try_into().unwrap();
        self.at += N;
        out
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn i64(&mut self) -> i64 {
        i64::from_le_bytes(self.take())
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
}

fn load() -> Fixture {
    let bytes = std::fs::read(FIXTURE).unwrap();
    assert_eq!(&bytes[..8], b"FSBAG1\0\0", "not a fixture: {FIXTURE}");
    let mut c = Cursor {
        bytes: &bytes,
        at: 8,
    };
    let base_from_laser = Pose2::new(c.f64(), c.f64(), c.f64());
    let beams = c.u32() as usize;
    let (angle_min, angle_increment, range_min, range_max) = (c.f64(), c.f64(), c.f64(), c.f64());
    let scans = (0..c.u32())
        .map(|_| {
            let stamp = Timestamp::from_nanos(c.i64());
            let ranges = (0..beams)
                .map(|_| match c.u16() {
                    0 => f32::NAN,
                    mm => mm as f32 * 1e-3,
                })
                .collect();
            LaserScan {
                stamp,
                angle_min,
                angle_increment,
                range_min,
                range_max,
                ranges,
            }
        })
        .collect();
    let odometry = (0..c.u32())
        .map(|_| {
            (
                Timestamp::from_nanos(c.i64()),
                Pose2::new(c.f64(), c.f64(), c.f64()),
            )
        })
        .collect();
    let truth = (0..c.u32())
        .map(|_| Annotation {
            scan: c.u32() as usize,
            id: c.u32(),
            position_in_lidar: Point2::new(c.f64(), c.f64()),
        })
        .collect();
    assert_eq!(c.at, bytes.len(), "trailing bytes in the fixture");
    Fixture {
        base_from_laser,
        scans,
        odometry,
        truth,
    }
}

/// `odom_from_base` at `stamp`, linear between the surrounding messages.
fn odometry_at(odometry: &[(Timestamp, Pose2)], stamp: Timestamp) -> Pose2 {
    let i = odometry.partition_point(|(t, _)| *t <= stamp);
    if i == 0 {
        return odometry[0].1;
    }
    if i == odometry.len() {
        return odometry[i - 1].1;
    }
    let ((t0, a), (t1, b)) = (odometry[i - 1], odometry[i]);
    let f = stamp.secs_since(t0) / t1.secs_since(t0);
    let d = a.between(b);
    a * Pose2::new(d.x * f, d.y * f, d.theta * f)
}

#[derive(Default)]
struct PersonReport {
    annotations: usize,
    detected: usize,
    nearest_cluster_m: Vec<f64>,
    track_m: Vec<f64>,
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    if s.is_empty() {
        f64::NAN
    } else {
        s[s.len() / 2]
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn clusters_and_tracks_follow_the_annotated_people_of_the_real_bag() {
    let fx = load();
    assert_eq!(fx.scans.len(), 285);
    assert_eq!(fx.truth.len(), 153);
    let mut clusterer = LaserClusterer::new(ClusterParams::default()).unwrap();
    let candidates: Vec<Vec<Point2>> = fx
        .scans
        .iter()
        .map(|s| {
            clusterer
                .cluster(s)
                .unwrap()
                .person_candidates()
                .map(|o| o.centroid_in_lidar)
                .collect()
        })
        .collect();

    // Detection: the nearest person candidate to each annotation.
    let mut people: BTreeMap<u32, PersonReport> = BTreeMap::new();
    for a in &fx.truth {
        let report = people.entry(a.id).or_default();
        let d = candidates[a.scan]
            .iter()
            .map(|c| c.distance(a.position_in_lidar))
            .fold(f64::INFINITY, f64::min);
        report.annotations += 1;
        report.nearest_cluster_m.push(d);
        if d <= DETECTION_RADIUS_M {
            report.detected += 1;
        }
    }

    // False clusters: person candidates far from every annotation, over annotated scans.
    let mut annotated_scans: BTreeMap<usize, Vec<Point2>> = BTreeMap::new();
    for a in &fx.truth {
        annotated_scans
            .entry(a.scan)
            .or_default()
            .push(a.position_in_lidar);
    }
    let false_clusters: usize = annotated_scans
        .iter()
        .map(|(&k, truth)| {
            candidates[k]
                .iter()
                .filter(|c| truth.iter().all(|t| t.distance(**c) > FALSE_RADIUS_M))
                .count()
        })
        .sum();
    let false_per_scan = false_clusters as f64 / annotated_scans.len() as f64;

    // Tracking: the tracker of every person, its leader elected on each person's first
    // annotation in turn, LIDAR only, in the odometry frame.
    let outputs: Vec<_> = fx
        .scans
        .iter()
        .map(|s| clusterer.cluster(s).unwrap())
        .collect();
    for (&id, report) in people.iter_mut() {
        let mine: BTreeMap<usize, Point2> = fx
            .truth
            .iter()
            .filter(|a| a.id == id)
            .map(|a| (a.scan, a.position_in_lidar))
            .collect();
        let (&first, &start) = mine.iter().next().unwrap();
        let &last = mine.keys().next_back().unwrap();
        let mut tracker = PeopleTracker::new(PeopleTrackerParams::default()).unwrap();
        // The tracker has seen the scans before the first annotation, as on a robot.
        for k in first.saturating_sub(20)..=last {
            let scan = &fx.scans[k];
            let odom_from_lidar = odometry_at(&fx.odometry, scan.stamp) * fx.base_from_laser;
            let detections: Vec<LidarDetection> = outputs[k]
                .person_candidates()
                .map(|o| LidarDetection {
                    position_in_lidar: o.centroid_in_lidar,
                    kind: o.kind,
                    partly_hidden: o.partly_hidden,
                    legs_in_lidar: o.leg_centres_in_lidar,
                })
                .collect();
            let merged_beams = outputs[k].non_person_beams(scan.len());
            let out = tracker
                .step(&PeopleInput {
                    stamp: scan.stamp,
                    odom_from_lidar,
                    detections: &detections,
                    scan,
                    leader_asked_to_wait: false,
                    merged_beams: &merged_beams,
                })
                .unwrap();
            if k == first {
                tracker
                    .start_at(scan.stamp, odom_from_lidar, start)
                    .unwrap();
                continue;
            }
            if k > first
                && let Some(truth) = mine.get(&k)
            {
                let leader = out.leader.filter(|_| out.state.is_tracking());
                report
                    .track_m
                    .push(leader.map_or(f64::INFINITY, |l| l.position_in_lidar.distance(*truth)));
            }
        }
    }

    println!(
        "| person | annotations | detected | detection rate | nearest cluster median (m) | track: annotations | track median (m) | track max (m) |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    for (id, r) in &people {
        let track_max = r.track_m.iter().copied().fold(0.0, f64::max);
        println!(
            "| {id} | {} | {} | {:.2} | {:.3} | {} | {:.3} | {:.3} |",
            r.annotations,
            r.detected,
            r.detected as f64 / r.annotations as f64,
            median(&r.nearest_cluster_m),
            r.track_m.len(),
            median(&r.track_m),
            track_max
        );
    }
    let annotations: usize = people.values().map(|r| r.annotations).sum();
    let detected: usize = people.values().map(|r| r.detected).sum();
    let all_nearest: Vec<f64> = people
        .values()
        .flat_map(|r| r.nearest_cluster_m.iter().copied())
        .collect();
    let all_track: Vec<f64> = people
        .values()
        .flat_map(|r| r.track_m.iter().copied())
        .collect();
    let tracked_within = all_track
        .iter()
        .filter(|&&d| d <= DETECTION_RADIUS_M)
        .count();
    println!(
        "overall: {detected}/{annotations} detected ({:.3}), nearest-cluster median {:.3} m mean(finite) {:.3} m; \
         track within {DETECTION_RADIUS_M} m on {tracked_within}/{} annotations ({:.3}), median {:.3} m; \
         false person candidates per annotated scan {false_per_scan:.2} over {} scans",
        detected as f64 / annotations as f64,
        median(&all_nearest),
        mean(
            &all_nearest
                .iter()
                .copied()
                .filter(|d| d.is_finite())
                .collect::<Vec<_>>()
        ),
        all_track.len(),
        tracked_within as f64 / all_track.len() as f64,
        median(&all_track),
        annotated_scans.len()
    );

    // Bounds a little outside the measured figures (99.3 %, 0.089 m, 94.3 %, 0.102 m,
    // 11.8 per scan), so that a regression in clustering or tracking fails here.
    assert!(
        detected as f64 / annotations as f64 >= 0.97,
        "detection rate {detected}/{annotations}"
    );
    for (id, r) in &people {
        if r.annotations >= 5 {
            assert!(
                r.detected as f64 / r.annotations as f64 >= 0.9,
                "person {id}: {}/{}",
                r.detected,
                r.annotations
            );
        }
    }
    assert!(
        median(&all_nearest) <= 0.12,
        "nearest-cluster median {}",
        median(&all_nearest)
    );
    assert!(
        tracked_within as f64 / all_track.len() as f64 >= 0.9,
        "track kept on {tracked_within}/{}",
        all_track.len()
    );
    assert!(
        median(&all_track) <= 0.12,
        "track median {}",
        median(&all_track)
    );
    assert!(
        false_per_scan <= 13.0,
        "false person candidates per scan {false_per_scan}"
    );
}
