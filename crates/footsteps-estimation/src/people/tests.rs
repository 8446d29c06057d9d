//! The tracker on small worlds written out by hand: people as discs on a 360° scan seen
//! from a robot standing at the origin, each person a leg-pair candidate where the scan
//! sees them.

use super::*;
use footsteps_core::Timestamp;
use std::f64::consts::TAU;

const BEAMS: usize = 720;
const DT_S: f64 = 0.1;

/// A scan from the origin of discs (centre, radius), nearest echo per beam.
fn scan_of(discs: &[(Point2, f64)], stamp: Timestamp) -> LaserScan {
    let increment = TAU / BEAMS as f64;
    let ranges = (0..BEAMS)
        .map(|i| {
            let bearing = -PI + i as f64 * increment;
            let (s, c) = bearing.sin_cos();
            discs
                .iter()
                .filter_map(|(centre, radius)| {
                    let along = centre.x * c + centre.y * s;
                    let across_sq = centre.norm_squared() - along * along;
                    let half = radius * radius - across_sq;
                    (along > 0.0 && half >= 0.0).then(|| along - half.sqrt())
                })
                .fold(f64::INFINITY, f64::min) as f32
        })
        .collect();
    LaserScan {
        stamp,
        angle_min: -PI,
        angle_increment: increment,
        range_min: 0.1,
        range_max: 20.0,
        ranges,
    }
}

/// Whether a disc nearer than `point` (by the clearance of a body) lies on its ray.
fn hidden(point: Point2, obstacles: &[(Point2, f64)]) -> bool {
    obstacles.iter().any(|(c, r)| {
        let n = point.norm();
        let t = (c.x * point.x + c.y * point.y) / n;
        let across_sq = c.norm_squared() - t * t;
        t > 0.0 && t < n - 0.3 && across_sq < r * r
    })
}

/// Each person shows two legs 0.1 m either side of their centre across the line of sight:
/// a leg pair at the centre where the scan sees both, the visible leg alone (partly hidden)
/// where it sees one.
fn visible(people: &[Point2], obstacles: &[(Point2, f64)]) -> Vec<LidarDetection> {
    people
        .iter()
        .filter_map(|p| {
            let across = Point2::new(-p.y, p.x) * (0.1 / p.norm());
            let legs = [*p + across, *p - across];
            let seen: Vec<Point2> = legs
                .iter()
                .copied()
                .filter(|leg| !hidden(*leg, obstacles))
                .collect();
            match seen.len() {
                2 => Some(LidarDetection {
                    position_in_lidar: *p,
                    kind: ObjectKind::LegPair,
                    partly_hidden: false,
                    legs_in_lidar: Some([legs[0], legs[1]]),
                }),
                1 => Some(LidarDetection {
                    position_in_lidar: seen[0],
                    kind: ObjectKind::Single,
                    partly_hidden: true,
                    legs_in_lidar: None,
                }),
                _ => None,
            }
        })
        .collect()
}

struct World {
    tracker: PeopleTracker,
    t_s: f64,
}

impl World {
    fn new(leader_at: Point2) -> Self {
        let mut tracker = PeopleTracker::new(PeopleTrackerParams::default()).unwrap();
        tracker
            .start_at(Timestamp::ZERO, Pose2::IDENTITY, leader_at)
            .unwrap();
        Self { tracker, t_s: 0.0 }
    }

    fn step(&mut self, people: &[Point2], obstacles: &[(Point2, f64)]) -> PeopleOutput {
        self.step_waiting(people, obstacles, false)
    }

    fn step_waiting(
        &mut self,
        people: &[Point2],
        obstacles: &[(Point2, f64)],
        waiting: bool,
    ) -> PeopleOutput {
        self.t_s += DT_S;
        let stamp = Timestamp::from_secs_f64(self.t_s);
        let mut discs: Vec<(Point2, f64)> = people.iter().map(|p| (*p, 0.2)).collect();
        discs.extend_from_slice(obstacles);
        let scan = scan_of(&discs, stamp);
        let detections = visible(people, obstacles);
        self.tracker
            .step(&PeopleInput {
                stamp,
                odom_from_lidar: Pose2::IDENTITY,
                detections: &detections,
                scan: &scan,
                leader_asked_to_wait: waiting,
                merged_beams: &[],
            })
            .unwrap()
    }
}

fn leader_position(out: &PeopleOutput) -> Option<Point2> {
    out.leader.map(|l| l.position_in_lidar)
}

#[test]
fn each_walker_gets_a_confirmed_track_with_their_velocity() {
    let mut world = World::new(Point2::new(2.0, 0.0));
    let mut out = None;
    for k in 0..30 {
        let t = k as f64 * DT_S;
        let people = [
            Point2::new(2.0 + 0.8 * t, 0.0),
            Point2::new(5.0 - 1.2 * t, 2.0),
            Point2::new(-3.0, -2.0 + 0.5 * t),
        ];
        out = Some(world.step(&people, &[]));
    }
    let out = out.unwrap();
    let confirmed: Vec<&TrackReport> = out.tracks.iter().filter(|t| t.confirmed).collect();
    assert_eq!(confirmed.len(), 3, "{:?}", out.tracks);
    for (velocity, near) in [
        (Point2::new(0.8, 0.0), Point2::new(4.3, 0.0)),
        (Point2::new(-1.2, 0.0), Point2::new(1.5, 2.0)),
        (Point2::new(0.0, 0.5), Point2::new(-3.0, -0.6)),
    ] {
        let track = confirmed
            .iter()
            .min_by(|a, b| {
                a.position
                    .distance(near)
                    .total_cmp(&b.position.distance(near))
            })
            .unwrap();
        assert!(
            track.position.distance(near) < 0.15,
            "{track:?} vs {near:?}"
        );
        assert!(
            track.velocity.distance(velocity) < 0.15,
            "{track:?} vs {velocity:?}"
        );
    }
    assert_eq!(out.state, FusionState::LidarOnly);
    assert!(
        leader_position(&out)
            .unwrap()
            .distance(Point2::new(4.3, 0.0))
            < 0.15
    );
}

#[test]
fn two_people_walking_side_by_side_keep_their_own_tracks() {
    // Shoulder to shoulder, 0.45 m between centres; each stride sways the leg-pair centres
    // 6 cm towards each other and back, so for half a second at a time they are measured
    // nearer than two bodies can stand.
    let mut world = World::new(Point2::new(2.0, 0.0));
    let mut leader_track = None;
    for k in 0..120 {
        let t = k as f64 * DT_S;
        let sway = if (k / 5) % 2 == 0 { 0.06 } else { -0.06 };
        let leader = Point2::new(2.0 + 0.9 * t, 0.0);
        let companion = Point2::new(2.0 + 0.9 * t, -0.45);
        let discs = [(leader, 0.2), (companion, 0.2)];
        let stamp = Timestamp::from_secs_f64(world.t_s + DT_S);
        world.t_s += DT_S;
        let detections: Vec<LidarDetection> = [
            Point2::new(leader.x, leader.y - sway),
            Point2::new(companion.x, companion.y + sway),
        ]
        .iter()
        .map(|p| LidarDetection {
            position_in_lidar: *p,
            kind: ObjectKind::LegPair,
            partly_hidden: false,
            legs_in_lidar: None,
        })
        .collect();
        let out = world
            .tracker
            .step(&PeopleInput {
                stamp,
                odom_from_lidar: Pose2::IDENTITY,
                detections: &detections,
                scan: &scan_of(&discs, stamp),
                leader_asked_to_wait: false,
                merged_beams: &[],
            })
            .unwrap();
        let at = leader_position(&out).expect("the leader stays tracked");
        assert!(
            (at - leader).norm() < 0.15,
            "scan {k}: leader estimate {at:?}, leader at {leader:?}, companion at {companion:?}"
        );
        let id = out.leader.unwrap().track_id;
        assert_eq!(
            *leader_track.get_or_insert(id),
            id,
            "scan {k}: the leader's track changed"
        );
        if k >= 10 {
            let confirmed = out.tracks.iter().filter(|t| t.confirmed).count();
            assert_eq!(confirmed, 2, "scan {k}: {} confirmed tracks", confirmed);
        }
    }
}

#[test]
fn two_people_measured_close_together_as_they_come_out_of_hiding_keep_their_own_tracks() {
    // Walking side by side 0.5 m apart, both hidden for 0.7 s by someone passing in front;
    // on the first scan they show again only their inner legs, so the two uncertain tracks
    // are pulled to within half a separation of each other for one scan. Which is who is
    // then a toss-up, but they are still two people.
    let mut world = World::new(Point2::new(3.0, 0.0));
    let mut ids: Option<Vec<u64>> = None;
    for k in 0..60 {
        let t = k as f64 * DT_S;
        let leader = Point2::new(3.0 + 0.5 * t, 0.0);
        let companion = Point2::new(3.0 + 0.5 * t, -0.5);
        let hidden = (20..27).contains(&k);
        let discs = [
            (leader, 0.2),
            (companion, 0.2),
            (Point2::new(1.5, -0.25), 0.5),
        ];
        let stamp = Timestamp::from_secs_f64(world.t_s + DT_S);
        world.t_s += DT_S;
        let detections: Vec<LidarDetection> = if hidden {
            Vec::new()
        } else if k == 27 {
            [
                leader - Point2::new(0.0, 0.24),
                companion + Point2::new(0.0, 0.24),
            ]
            .iter()
            .map(|p| LidarDetection {
                position_in_lidar: *p,
                kind: ObjectKind::Single,
                partly_hidden: true,
                legs_in_lidar: None,
            })
            .collect()
        } else {
            visible(&[leader, companion], &[])
        };
        let scan = scan_of(if hidden { &discs } else { &discs[..2] }, stamp);
        let out = world
            .tracker
            .step(&PeopleInput {
                stamp,
                odom_from_lidar: Pose2::IDENTITY,
                detections: &detections,
                scan: &scan,
                leader_asked_to_wait: false,
                merged_beams: &[],
            })
            .unwrap();
        if k < 10 {
            continue;
        }
        let confirmed: Vec<&TrackReport> = out.tracks.iter().filter(|t| t.confirmed).collect();
        let now: Vec<u64> = confirmed.iter().map(|t| t.id).collect();
        assert_eq!(
            ids.get_or_insert_with(|| now.clone()),
            &now,
            "scan {k}: the confirmed tracks changed"
        );
        let belief: f64 = confirmed.iter().map(|t| t.leader_belief).sum();
        assert!((belief - 1.0).abs() < 1e-6, "scan {k}: belief {belief}");
        if k >= 30 {
            for person in [leader, companion] {
                let on_them = confirmed
                    .iter()
                    .filter(|t| (t.position - person).norm() < 0.15)
                    .count();
                assert_eq!(on_them, 1, "scan {k}: tracks on the person at {person:?}");
            }
        }
    }
}

#[test]
fn a_second_confirmed_track_on_the_leader_merges_into_theirs_and_the_belief_stays() {
    // One person followed by two confirmed tracks a few centimetres apart (a leg that
    // grew its own track): they are one person, merged at once, the leader's belief kept.
    let mut world = World::new(Point2::new(3.0, 0.0));
    let walker = |k: usize| Point2::new(3.0 + 0.05 * k as f64, 0.0);
    for k in 0..10 {
        world.step(&[walker(k)], &[]);
    }
    let original = world
        .tracker
        .tracks
        .iter()
        .find(|t| t.confirmed)
        .copied()
        .unwrap();
    let mut duplicate = original;
    duplicate.id = 999;
    duplicate.filter.state[1] += 0.06;
    duplicate.modes = MotionModes::new(&duplicate.filter);
    world.tracker.tracks.push(duplicate);
    let out = world.step(&[walker(10)], &[]);
    let confirmed: Vec<&TrackReport> = out.tracks.iter().filter(|t| t.confirmed).collect();
    assert_eq!(confirmed.len(), 1, "{confirmed:?}");
    assert_eq!(confirmed[0].id, original.id);
    assert!((confirmed[0].leader_belief - 1.0).abs() < 1e-9);
    assert_eq!(out.leader.map(|l| l.track_id), Some(original.id));
}

/// One scan of a leader and a companion walking side by side as the clusterer pairs their
/// legs: each person's two legs `leg_offset_m` either side of their centre across the
/// walk; with `inner_pair`, the two middle legs (one of each) as one pair and the outer
/// legs alone, else each person's own pair.
fn side_by_side_scan(
    leader: Point2,
    companion: Point2,
    leg_offset_m: f64,
    inner_pair: bool,
) -> Vec<LidarDetection> {
    let across = Point2::new(0.0, leg_offset_m);
    let own = |p: Point2| LidarDetection {
        position_in_lidar: p,
        kind: ObjectKind::LegPair,
        partly_hidden: false,
        legs_in_lidar: Some([p + across, p - across]),
    };
    let single = |p: Point2| LidarDetection {
        position_in_lidar: p,
        kind: ObjectKind::Single,
        partly_hidden: false,
        legs_in_lidar: None,
    };
    if !inner_pair {
        return vec![own(leader), own(companion)];
    }
    let (inner_a, inner_b) = (leader - across, companion + across);
    vec![
        single(leader + across),
        LidarDetection {
            position_in_lidar: (inner_a + inner_b) * 0.5,
            kind: ObjectKind::LegPair,
            partly_hidden: false,
            legs_in_lidar: Some([inner_a, inner_b]),
        },
        single(companion - across),
    ]
}

#[test]
fn a_pair_made_of_one_leg_of_each_of_two_people_side_by_side_is_split_between_them() {
    let mut world = World::new(Point2::new(2.0, 0.0));
    for k in 0..80 {
        let t = k as f64 * DT_S;
        let leader = Point2::new(2.0 + 0.9 * t, 0.0);
        let companion = Point2::new(2.0 + 0.9 * t, -0.55);
        // Each stride spreads the legs wide enough for the middle two to pair up.
        let inner_pair = k >= 10 && (k / 3) % 2 == 0;
        let detections = side_by_side_scan(leader, companion, 0.17, inner_pair);
        world.t_s += DT_S;
        let stamp = Timestamp::from_secs_f64(world.t_s);
        let out = world
            .tracker
            .step(&PeopleInput {
                stamp,
                odom_from_lidar: Pose2::IDENTITY,
                detections: &detections,
                scan: &scan_of(&[(leader, 0.2), (companion, 0.2)], stamp),
                leader_asked_to_wait: false,
                merged_beams: &[],
            })
            .unwrap();
        let at = leader_position(&out).expect("the leader stays tracked");
        assert!(
            (at - leader).norm() < 0.15,
            "scan {k}: leader estimate {at:?}, leader at {leader:?}, companion at {companion:?}"
        );
        if k >= 10 {
            let companion_track = nearest(&out, companion);
            assert!(
                companion_track.confirmed && companion_track.position.distance(companion) < 0.15,
                "scan {k}: {companion_track:?}"
            );
        }
    }
}

#[test]
fn crossing_walkers_do_not_exchange_the_leader() {
    // The leader walks along +x, another person crosses their path along +y, passing
    // 0.5 m in front at the moment of crossing.
    let mut world = World::new(Point2::new(1.5, 0.0));
    for k in 0..60 {
        let t = k as f64 * DT_S;
        let leader = Point2::new(1.5 + 0.6 * t, 0.0);
        let crosser = Point2::new(4.0, -3.0 + 1.0 * t);
        let out = world.step(&[leader, crosser], &[]);
        let at = leader_position(&out).expect("the leader stays tracked");
        assert!(at.distance(leader) < 0.3, "scan {k}: {at:?} vs {leader:?}");
    }
}

#[test]
fn a_leader_hidden_behind_a_pillar_keeps_their_track_and_belief() {
    // A 40 cm pillar between the robot and the leader's path hides them for ~1 s.
    let pillar = (Point2::new(1.5, 0.0), 0.2);
    let mut world = World::new(Point2::new(3.0, -2.0));
    let mut ids = Vec::new();
    for k in 0..50 {
        let t = k as f64 * DT_S;
        let leader = Point2::new(3.0, -2.0 + 0.8 * t);
        let out = world.step(&[leader], &[pillar]);
        let report = out.leader.expect("the hidden leader is still believed in");
        ids.push(report.track_id);
        assert!(report.position_in_lidar.distance(leader) < 0.5, "scan {k}");
    }
    assert!(
        ids.iter().all(|id| *id == ids[0]),
        "one track throughout: {ids:?}"
    );
}

#[test]
fn a_lost_leader_is_not_handed_to_someone_who_was_seen_elsewhere() {
    // The leader walks away behind a wall-sized object and does not come back; another
    // person, tracked all along on the other side, must not inherit the belief.
    let wall = (Point2::new(3.0, 3.0), 1.2);
    let mut world = World::new(Point2::new(1.0, 1.0));
    let mut last = None;
    for k in 0..80 {
        let t = k as f64 * DT_S;
        let leader = Point2::new(1.0 + 0.7 * t, 1.0 + 0.7 * t);
        let other = Point2::new(2.0, -2.0);
        last = Some(world.step(&[leader, other], &[wall]));
    }
    let out = last.unwrap();
    if let Some(l) = out.leader {
        assert!(
            l.position_in_lidar.distance(Point2::new(2.0, -2.0)) > 1.0,
            "the bystander took the belief: {l:?}"
        );
    }
    let bystander = out
        .tracks
        .iter()
        .find(|t| t.position.distance(Point2::new(2.0, -2.0)) < 0.3)
        .expect("the bystander is tracked");
    assert!(bystander.leader_belief < 0.1, "{bystander:?}");
}

#[test]
fn a_leader_asked_to_wait_out_of_sight_is_expected_where_they_stopped() {
    // The leader slows to a stop just inside a pillar's shadow and waits there, out of
    // sight, for three seconds while the alarm asks them to.
    let pillar = (Point2::new(1.5, 0.0), 0.35);
    let mut world = World::new(Point2::new(3.0, -1.5));
    let mut y = -1.5;
    let mut speed = 0.5;
    let mut out = None;
    for k in 0..45 {
        let hidden = y > -0.75;
        if hidden {
            speed = (speed - 0.5 * DT_S).max(0.0);
        }
        y += speed * DT_S;
        let leader = Point2::new(3.0, y);
        out = Some(world.step_waiting(&[leader], &[pillar], hidden));
        assert!(k < 16 || hidden, "the leader walked out of the shadow");
    }
    let at = leader_position(&out.unwrap()).expect("still believed in");
    assert!(at.distance(Point2::new(3.0, y)) < 0.5, "{at:?} vs {y}");
}

#[test]
fn the_bootstrap_elects_the_track_the_camera_claims() {
    let mut tracker = PeopleTracker::new(PeopleTrackerParams::default()).unwrap();
    let leader = Point2::new(1.5, 0.2);
    let other = Point2::new(2.0, -1.0);
    let mut out = None;
    for k in 1..=12 {
        let stamp = Timestamp::from_secs_f64(k as f64 * DT_S);
        tracker
            .on_camera(
                stamp,
                Pose2::IDENTITY,
                &[
                    CameraDetection {
                        position_in_lidar: Point2::new(1.6, 0.2),
                        leader_probability: None,
                        claims_leader: true,
                    },
                    CameraDetection {
                        position_in_lidar: other,
                        leader_probability: None,
                        claims_leader: false,
                    },
                ],
            )
            .unwrap();
        let scan = scan_of(&[(leader, 0.2), (other, 0.2)], stamp);
        let detections = visible(&[leader, other], &[]);
        out = Some(
            tracker
                .step(&PeopleInput {
                    stamp,
                    odom_from_lidar: Pose2::IDENTITY,
                    detections: &detections,
                    scan: &scan,
                    leader_asked_to_wait: false,
                    merged_beams: &[],
                })
                .unwrap(),
        );
    }
    let out = out.unwrap();
    assert_eq!(out.state, FusionState::Fused);
    assert!(leader_position(&out).unwrap().distance(leader) < 0.1);
}

#[test]
fn bad_steps_are_refused_and_change_nothing() {
    let mut world = World::new(Point2::new(2.0, 0.0));
    world.step(&[Point2::new(2.0, 0.0)], &[]);
    let before = world.tracker.clone();
    let scan = scan_of(&[], Timestamp::ZERO);
    let input = PeopleInput {
        stamp: Timestamp::ZERO,
        odom_from_lidar: Pose2::IDENTITY,
        detections: &[],
        scan: &scan,
        leader_asked_to_wait: false,
        merged_beams: &[],
    };
    assert!(matches!(
        world.tracker.step(&input),
        Err(TrackerError::TimeWentBackwards { .. })
    ));
    let nan_pose = PeopleInput {
        stamp: Timestamp::from_secs_f64(5.0),
        odom_from_lidar: Pose2::new(f64::NAN, 0.0, 0.0),
        ..input
    };
    assert!(matches!(
        world.tracker.step(&nan_pose),
        Err(TrackerError::NonFinitePose { .. })
    ));
    assert_eq!(world.tracker.tracks, before.tracks);
    assert!(matches!(
        world.tracker.start_at(
            Timestamp::from_secs_f64(5.0),
            Pose2::IDENTITY,
            Point2::new(f64::INFINITY, 0.0)
        ),
        Err(TrackerError::NonFiniteStart { .. })
    ));
    // A NaN candidate is skipped and counted; the rest of the scan is used.
    let detections = [
        LidarDetection {
            position_in_lidar: Point2::new(f64::NAN, 1.0),
            kind: ObjectKind::Single,
            partly_hidden: false,
            legs_in_lidar: None,
        },
        LidarDetection {
            position_in_lidar: Point2::new(2.05, 0.0),
            kind: ObjectKind::LegPair,
            partly_hidden: false,
            legs_in_lidar: None,
        },
    ];
    let out = world
        .tracker
        .step(&PeopleInput {
            stamp: Timestamp::from_secs_f64(0.3),
            detections: &detections,
            ..input
        })
        .unwrap();
    assert_eq!(out.skipped_non_finite, 1);
    assert_eq!(out.leader.unwrap().detection, Some(1));
}

#[test]
fn invalid_parameters_are_named() {
    let params = PeopleTrackerParams {
        gate_mahalanobis_sq: -1.0,
        ..PeopleTrackerParams::default()
    };
    match PeopleTracker::new(params) {
        Err(TrackerError::InvalidParameter { name, .. }) => {
            assert_eq!(name, "gate_mahalanobis_sq")
        }
        other => panic!("{other:?}"),
    }
}

/// The largest velocity standard deviation (m/s) of a track.
fn velocity_sigma_m_s(track: &TrackReport) -> f64 {
    let c = track.covariance.fixed_view::<2, 2>(2, 2).into_owned();
    c.symmetric_eigenvalues().max().max(0.0).sqrt()
}

/// The track nearest `at`.
fn nearest(out: &PeopleOutput, at: Point2) -> TrackReport {
    *out.tracks
        .iter()
        .min_by(|a, b| a.position.distance(at).total_cmp(&b.position.distance(at)))
        .unwrap()
}

#[test]
fn someone_standing_is_known_to_stand_and_to_walk_the_moment_they_step_off() {
    let mut world = World::new(Point2::new(2.0, 0.0));
    // Leg-centre jitter of a few centimetres, as the scan's returns give it.
    let jitter = |k: u32| Point2::new(0.03 * f64::from(k).sin(), 0.03 * f64::from(k * 7).cos());
    let bystander = Point2::new(4.0, 1.5);
    let mut out = None;
    for k in 0..60 {
        let walker = Point2::new(0.0 + 0.1 * f64::from(k), -1.5);
        out = Some(world.step(&[Point2::new(2.0, 0.0), bystander + jitter(k), walker], &[]));
    }
    let out = out.unwrap();
    let standing = nearest(&out, bystander);
    let walking = nearest(&out, Point2::new(5.9, -1.5));
    // A constant-velocity filter alone keeps σ_v ≈ 0.6 m/s for someone who stands: the
    // walking acceleration noise. Known to stand, the track's velocity is known too.
    assert!(standing.standing_probability > 0.9, "{standing:?}");
    assert!(velocity_sigma_m_s(&standing) < 0.2, "{standing:?}");
    assert!(walking.standing_probability < 0.1, "{walking:?}");
    assert!(
        walking.velocity.distance(Point2::new(1.0, 0.0)) < 0.15,
        "{walking:?}"
    );

    // The bystander steps off towards −y at 1.2 m/s.
    let mut at = bystander;
    let mut out = None;
    for k in 60..80 {
        at = at + Point2::new(0.0, -1.2 * DT_S);
        out = Some(world.step(&[Point2::new(2.0, 0.0), at + jitter(k)], &[]));
    }
    let out = out.unwrap();
    let stepped_off = nearest(&out, at);
    assert!(stepped_off.standing_probability < 0.2, "{stepped_off:?}");
    assert!(
        stepped_off.velocity.distance(Point2::new(0.0, -1.2)) < 0.3,
        "{stepped_off:?}"
    );
}
