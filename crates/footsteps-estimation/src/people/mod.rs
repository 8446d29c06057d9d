//! A tracker of every person around the robot, and the leader as a belief over its tracks
//! (the standard of multi-target tracking: Bar-Shalom's global nearest neighbour with
//! Blackman's sequential track scores; leg_tracker and SPENCER are the robotics anchors).
//!
//! ```text
//!  person candidates of a scan (leg pairs, single legs) ─┐   camera points (box + depth,
//!  with covariances (range-dependent; partly hidden wider)│   wide along the ray) ─┐
//!                                                        ▼                         ▼
//!  tracks: one constant-velocity Kalman filter each, in the odometry frame ⟨O⟩
//!   1. predict every track to the scan; a leg pair whose two legs belong to two
//!      confirmed people (legs.rs) becomes one leg of each, and a person's two single
//!      legs one pair
//!   2. detection probability of each from the scan itself (hidden behind something
//!      nearer → a miss is expected)
//!   3. global assignment of candidates to tracks (Mahalanobis gate, −2 log-likelihood
//!      costs, Kuhn–Munkres), misses and new people at their own costs
//!   4. update; track scores (log-likelihood ratio person/clutter) confirm, then delete
//!   5. unassigned candidates start tentative tracks (never within a body of a person
//!      just updated); tracks that a sequential test over scans finds one person
//!      rather than two bodies side by side merge (duplicates.rs)
//!   6. camera points: a second assignment onto the tracks; position and appearance
//!  leader belief (belief.rs): swaps of confirmed tracks in step 3, appearance of step 6,
//!  drops, and tracks newly confirmed (someone new, or the unseen leader reappearing)
//!  ─▶ the leader track, its evidence this scan (the paper's fusion states), every track
//! ```
//!
//! Tracking happens in the odometry frame, so a track needs no carrying with the robot's
//! motion: the LIDAR's pose in ⟨O⟩ at each scan maps the candidates in. The paper's states
//! are derived from the leader track's evidence on each scan: `Bootstrap` before the
//! election, `Fused` (a candidate and a camera point), `LidarOnly`, `CameraOnly`,
//! `Coasting` (neither, or the belief on a track not yet confirmed), `Lost` (no track holds
//! the belief).
//!
//! **Bootstrap**: the leader is elected when a confirmed track inside the bootstrap cone
//! agrees with the camera's leader point (the box the vision stage chose: the one in front
//! during its bootstrap) on `bootstrap_min_matches` scans spanning
//! `bootstrap_min_duration_s`, as the paper's leader stands in front of the robot.
//!
//! Bad input never panics: a stamp older than the last one or a non-finite pose is a
//! [`TrackerError`] and changes nothing; non-finite candidates and camera points are
//! skipped and counted.

mod assign;
mod belief;
mod duplicates;
mod legs;
mod motion;
mod params;
mod visibility;

pub use params::PeopleTrackerParams;

use crate::cluster::ObjectKind;
use crate::filter::{CvKalman, CvParams};
use crate::fusion::{FusionState, FusionStats};
use belief::LeaderBelief;
use duplicates::DuplicateEvidence;
use footsteps_core::{LaserScan, Point2, Pose2, Timestamp};
use motion::MotionModes;
use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};
use std::f64::consts::PI;
use thiserror::Error;

/// Why a tracker step was refused; the tracker is unchanged after an error.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrackerError {
    /// A parameter is outside its domain.
    #[error("people tracker parameter `{name}` has invalid value {value}")]
    InvalidParameter {
        /// The field of [`PeopleTrackerParams`].
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The step's stamp is older than the previous step's.
    #[error("timestamp went backwards: {current} after {previous}")]
    TimeWentBackwards {
        /// The last stamp processed.
        previous: Timestamp,
        /// The stamp offered now.
        current: Timestamp,
    },
    /// The LIDAR's pose in the tracking frame is NaN or infinite.
    #[error("non-finite LIDAR pose {pose:?}")]
    NonFinitePose {
        /// The offending `odom_from_lidar`.
        pose: Pose2,
    },
    /// A point handed to [`PeopleTracker::start_at`] is NaN or infinite.
    #[error("non-finite start point ({x}, {y})")]
    NonFiniteStart {
        /// x (m).
        x: f64,
        /// y (m).
        y: f64,
    },
}

/// A LIDAR person candidate of one scan, in that scan's frame ⟨L⟩.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LidarDetection {
    /// The candidate's centre (m, ⟨L⟩).
    pub position_in_lidar: Point2,
    /// A leg pair or a single cluster.
    pub kind: ObjectKind,
    /// Whether something nearer hides part of it (its centroid may be off its centre).
    pub partly_hidden: bool,
    /// The centres of a leg pair's two legs (m, ⟨L⟩): two people side by side can show
    /// a pair made of one leg of each, which the tracker splits.
    pub legs_in_lidar: Option<[Point2; 2]>,
}

/// A person the camera saw, at their depth, in the LIDAR frame at the frame's time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraDetection {
    /// The box centre at the body's depth, projected into ⟨L⟩ (m).
    pub position_in_lidar: Point2,
    /// The recogniser's probability that this is the leader, when it judged the box by
    /// appearance (`None`: geometry only).
    pub leader_probability: Option<f64>,
    /// Whether the vision stage chose this box as the leader's (the bootstrap elects the
    /// track it agrees with).
    pub claims_leader: bool,
}

/// One scan's input.
#[derive(Debug, Clone, Copy)]
pub struct PeopleInput<'a> {
    /// Time of the scan.
    pub stamp: Timestamp,
    /// The LIDAR's pose in the tracking frame (odometry) at the scan.
    pub odom_from_lidar: Pose2,
    /// The scan's person candidates.
    pub detections: &'a [LidarDetection],
    /// The scan itself, for what it hides.
    pub scan: &'a LaserScan,
    /// Whether the leader has been asked to wait (the robot's alarm sounds, and they
    /// heed it): unseen, they stand rather than walk on.
    pub leader_asked_to_wait: bool,
    /// Per beam, whether its return belongs to something bigger than a person (a wall, a
    /// cupboard) that a person beside it would merge into; empty when unknown.
    pub merged_beams: &'a [bool],
}

/// A track after a step, in the tracking frame ⟨O⟩.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackReport {
    /// Stable id, never reused.
    pub id: u64,
    /// Position in ⟨O⟩ (m).
    pub position: Point2,
    /// Velocity in ⟨O⟩ (m/s).
    pub velocity: Point2,
    /// Covariance of [x, y, vx, vy].
    pub covariance: Matrix4<f64>,
    /// Probability that the person stands rather than walks.
    pub standing_probability: f64,
    /// Confirmed (not tentative).
    pub confirmed: bool,
    /// Belief that it is the leader.
    pub leader_belief: f64,
    /// Index of the LIDAR candidate it took this scan.
    pub detection: Option<usize>,
    /// Whether a camera point joined it this scan.
    pub camera: bool,
}

/// The leader track's part of a step, in the scan's frame ⟨L⟩.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeaderReport {
    /// The leader track's id.
    pub track_id: u64,
    /// Its belief.
    pub belief: f64,
    /// Position after the update (m, ⟨L⟩).
    pub position_in_lidar: Point2,
    /// Velocity (m/s) expressed in ⟨L⟩.
    pub velocity_in_lidar: Point2,
    /// The prediction before the update (m, ⟨L⟩).
    pub predicted_in_lidar: Point2,
    /// Radius (m) of the gate along its widest axis.
    pub gate_radius_m: f64,
    /// The measurement that updated it: its LIDAR candidate, or the camera point when
    /// only the camera saw it.
    pub measurement_in_lidar: Option<Point2>,
    /// Index of its LIDAR candidate.
    pub detection: Option<usize>,
    /// Whether its measurement this scan is a camera point alone.
    pub camera_only: bool,
}

/// Everything one step produced.
#[derive(Debug, Clone, PartialEq)]
pub struct PeopleOutput {
    /// The scan's stamp.
    pub stamp: Timestamp,
    /// The paper's state, derived from the leader track's evidence.
    pub state: FusionState,
    /// The leader, when a confirmed track holds the belief.
    pub leader: Option<LeaderReport>,
    /// Every track (tentative ones too).
    pub tracks: Vec<TrackReport>,
    /// Whether the camera's leader box went to a track that is not the leader.
    pub camera_rejected: bool,
    /// Non-finite candidates and camera points skipped.
    pub skipped_non_finite: usize,
}

/// A LIDAR candidate of this scan as the tracker measures with it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Candidate {
    /// Index in [`PeopleInput::detections`].
    source: usize,
    /// Where it lies in ⟨L⟩ (m).
    in_lidar: Point2,
    /// Where it lies in ⟨O⟩ (m).
    position: Vector2<f64>,
    /// Its round measurement variance (m²).
    variance: f64,
    /// A leg pair or a single cluster (a split leg is single).
    kind: ObjectKind,
    /// Whether something nearer hides part of it.
    partly_hidden: bool,
    /// Whether it is one leg of a pair split between two people.
    split: bool,
}

/// One person's track.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PersonTrack {
    id: u64,
    /// The combined estimate of `modes`.
    filter: CvKalman,
    /// Walking or standing.
    modes: MotionModes,
    /// The stamp of the last camera point it took.
    camera_stamp: Option<Timestamp>,
    /// Whether it missed the last scan.
    missed: bool,
    score: f64,
    best_score: f64,
    scans: u32,
    confirmed: bool,
}

impl PersonTrack {
    fn position(&self) -> Vector2<f64> {
        self.filter.state.fixed_rows::<2>(0).into_owned()
    }

    fn position_covariance(&self) -> Matrix2<f64> {
        self.filter.covariance.fixed_view::<2, 2>(0, 0).into_owned()
    }

    fn position_sigma_max(&self) -> f64 {
        let e = self.position_covariance().symmetric_eigenvalues();
        e.max().max(0.0).sqrt()
    }
}

/// A camera detection waiting for the next scan, in ⟨O⟩.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PendingCamera {
    stamp: Timestamp,
    position: Vector2<f64>,
    covariance: Matrix2<f64>,
    leader_probability: Option<f64>,
    claims_leader: bool,
}

/// The bootstrap's run of camera–track agreements.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Agreement {
    track: u64,
    first: Timestamp,
    last: Timestamp,
    matches: usize,
}

/// The tracker; see the module docs.
#[derive(Debug, Clone)]
pub struct PeopleTracker {
    params: PeopleTrackerParams,
    tracks: Vec<PersonTrack>,
    next_id: u64,
    belief: LeaderBelief,
    camera: Vec<PendingCamera>,
    /// The latest camera leader claim, kept for the bootstrap until it ages out.
    claim: Option<PendingCamera>,
    agreement: Option<Agreement>,
    /// The evidence that pairs of confirmed tracks are one person.
    duplicates: DuplicateEvidence,
    last_stamp: Option<Timestamp>,
    last_camera_stamp: Option<Timestamp>,
    state: FusionState,
    leader: Option<u64>,
    stats: FusionStats,
}

/// −2 ln of a probability, safe at 0.
fn neg2ln(p: f64) -> f64 {
    -2.0 * p.max(1e-12).ln()
}

/// The transition and process noise of someone standing (or asked to wait): their
/// velocity decays with the time constant `waiting_stop_s` (a reaction and a stop) and
/// their position spreads by the small `waiting_psd_m2_s3` of someone shuffling on the spot.
pub(crate) fn waiting_model(dt: f64, p: &PeopleTrackerParams) -> (Matrix4<f64>, Matrix4<f64>) {
    let tau = p.waiting_stop_s;
    let decay = (-dt / tau).exp();
    let travel = tau * (1.0 - decay);
    let mut a = Matrix4::identity();
    a[(0, 2)] = travel;
    a[(1, 3)] = travel;
    a[(2, 2)] = decay;
    a[(3, 3)] = decay;
    (a, CvKalman::process_noise(dt, p.waiting_psd_m2_s3))
}

/// The density N(ν; 0, S) and the squared Mahalanobis distance of ν.
fn gaussian(innovation: &Vector2<f64>, s: &Matrix2<f64>) -> Option<(f64, f64)> {
    let chol = s.cholesky()?;
    let m = innovation.dot(&(chol.inverse() * innovation));
    let det = s.determinant().max(1e-18);
    Some(((-0.5 * m).exp() / (2.0 * PI * det.sqrt()), m))
}

impl PeopleTracker {
    /// A tracker with no tracks, in `Bootstrap`.
    pub fn new(params: PeopleTrackerParams) -> Result<Self, TrackerError> {
        params.validate()?;
        Ok(Self {
            params,
            tracks: Vec::new(),
            next_id: 1,
            belief: LeaderBelief::default(),
            camera: Vec::new(),
            claim: None,
            agreement: None,
            duplicates: DuplicateEvidence::default(),
            last_stamp: None,
            last_camera_stamp: None,
            state: FusionState::Confirming,
            leader: None,
            stats: FusionStats::default(),
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &PeopleTrackerParams {
        &self.params
    }

    /// The state after the last step.
    pub fn state(&self) -> FusionState {
        self.state
    }

    /// Time per state and other counters.
    pub fn stats(&self) -> &FusionStats {
        &self.stats
    }

    /// The leader track's id, when one holds the belief.
    pub fn leader_id(&self) -> Option<u64> {
        self.leader
    }

    fn measurement_covariance(&self, kind: ObjectKind, partly_hidden: bool, at: Point2) -> f64 {
        let p = &self.params;
        let base = if partly_hidden {
            p.partly_hidden_sigma_m
        } else {
            match kind {
                ObjectKind::LegPair => p.lidar_pair_sigma_m,
                ObjectKind::Single => p.lidar_single_sigma_m,
            }
        };
        let sigma = base + p.lidar_sigma_per_m * at.norm();
        sigma * sigma
    }

    /// The scan's candidates in ⟨O⟩, a leg pair whose legs belong to two of the
    /// `predicted` confirmed people split into its two legs.
    fn candidates(
        &self,
        input: &PeopleInput<'_>,
        predicted: &[(Vector2<f64>, Matrix2<f64>)],
        skipped: &mut usize,
    ) -> Vec<Candidate> {
        let p = &self.params;
        let odom_from_lidar = input.odom_from_lidar;
        let to_odom = |q: Point2| {
            let z = odom_from_lidar * q;
            Vector2::new(z.x, z.y)
        };
        let confirmed: Vec<legs::Prediction> = self
            .tracks
            .iter()
            .zip(predicted)
            .filter(|(t, _)| t.confirmed)
            .map(|(_, x)| *x)
            .collect();
        let mut out = Vec::with_capacity(input.detections.len() + 2);
        for (i, d) in input.detections.iter().enumerate() {
            if !d.position_in_lidar.is_finite() {
                *skipped += 1;
                continue;
            }
            let split = d.legs_in_lidar.filter(|l| {
                l.iter().all(|q| q.is_finite())
                    && legs::belong_to_two_people(
                        &[to_odom(l[0]), to_odom(l[1])],
                        &confirmed,
                        p.lidar_single_sigma_m * p.lidar_single_sigma_m,
                        p.gate_mahalanobis_sq,
                        p.min_person_separation_m,
                    )
            });
            match split {
                Some(legs) => {
                    for leg in legs {
                        out.push(self.candidate(
                            odom_from_lidar,
                            i,
                            leg,
                            ObjectKind::Single,
                            d.partly_hidden,
                            true,
                        ));
                    }
                }
                None => out.push(self.candidate(
                    odom_from_lidar,
                    i,
                    d.position_in_lidar,
                    d.kind,
                    d.partly_hidden,
                    false,
                )),
            }
        }
        self.pair_legs_of_one_person(out, &confirmed, odom_from_lidar)
    }

    /// A leg split off a pair and a lone leg that belong to the same person (and to no one
    /// else's leg) are that person's two legs: one pair candidate at their midpoint.
    fn pair_legs_of_one_person(
        &self,
        mut candidates: Vec<Candidate>,
        confirmed: &[legs::Prediction],
        odom_from_lidar: Pose2,
    ) -> Vec<Candidate> {
        let p = &self.params;
        let owners: Vec<Option<usize>> = candidates
            .iter()
            .map(|c| {
                (c.kind == ObjectKind::Single)
                    .then(|| {
                        legs::owner(
                            &c.position,
                            confirmed,
                            p.lidar_single_sigma_m * p.lidar_single_sigma_m,
                            p.gate_mahalanobis_sq,
                        )
                    })
                    .flatten()
            })
            .collect();
        let mut gone = vec![false; candidates.len()];
        for person in 0..confirmed.len() {
            let mine: Vec<usize> = (0..candidates.len())
                .filter(|&i| owners[i] == Some(person))
                .collect();
            let [a, b] = mine[..] else {
                continue;
            };
            if !(candidates[a].split || candidates[b].split) {
                continue;
            }
            let (ca, cb) = (candidates[a], candidates[b]);
            let mid = (ca.in_lidar + cb.in_lidar) * 0.5;
            let hidden = ca.partly_hidden || cb.partly_hidden;
            candidates[a] = self.candidate(
                odom_from_lidar,
                ca.source,
                mid,
                ObjectKind::LegPair,
                hidden,
                false,
            );
            gone[b] = true;
        }
        candidates
            .into_iter()
            .zip(gone)
            .filter_map(|(c, g)| (!g).then_some(c))
            .collect()
    }

    /// A candidate at `in_lidar` (⟨L⟩) from detection `source`.
    fn candidate(
        &self,
        odom_from_lidar: Pose2,
        source: usize,
        in_lidar: Point2,
        kind: ObjectKind,
        partly_hidden: bool,
        split: bool,
    ) -> Candidate {
        let z = odom_from_lidar * in_lidar;
        Candidate {
            source,
            in_lidar,
            position: Vector2::new(z.x, z.y),
            variance: self.measurement_covariance(kind, partly_hidden, in_lidar),
            kind,
            partly_hidden,
            split,
        }
    }

    /// Stores the camera's people at `stamp`, seen with the LIDAR at `odom_from_lidar`,
    /// for the next scan.
    pub fn on_camera(
        &mut self,
        stamp: Timestamp,
        odom_from_lidar: Pose2,
        detections: &[CameraDetection],
    ) -> Result<usize, TrackerError> {
        if !odom_from_lidar.is_finite() {
            return Err(TrackerError::NonFinitePose {
                pose: odom_from_lidar,
            });
        }
        if let Some(previous) = self.last_camera_stamp.filter(|&p| stamp < p) {
            return Err(TrackerError::TimeWentBackwards {
                previous,
                current: stamp,
            });
        }
        self.last_camera_stamp = Some(stamp);
        let p = self.params;
        let mut skipped = 0;
        let (sin, cos) = odom_from_lidar.theta.sin_cos();
        let rotation = Matrix2::new(cos, -sin, sin, cos);
        for d in detections {
            let q = d.leader_probability;
            if !d.position_in_lidar.is_finite() || q.is_some_and(|q| !q.is_finite()) {
                skipped += 1;
                continue;
            }
            let z = d.position_in_lidar.norm();
            let along = p.camera_along_sigma_m + p.camera_along_sigma_per_m2 * z * z;
            let across = p.camera_across_sigma_m;
            let ray = d.position_in_lidar.angle();
            let (rs, rc) = ray.sin_cos();
            let local = Matrix2::new(rc, -rs, rs, rc);
            let in_lidar =
                local * Matrix2::new(along * along, 0.0, 0.0, across * across) * local.transpose();
            let position = odom_from_lidar * d.position_in_lidar;
            let pending = PendingCamera {
                stamp,
                position: Vector2::new(position.x, position.y),
                covariance: rotation * in_lidar * rotation.transpose(),
                leader_probability: q,
                claims_leader: d.claims_leader,
            };
            if d.claims_leader {
                self.claim = Some(pending);
            }
            self.camera.push(pending);
        }
        self.stats.skipped_non_finite += skipped as u64;
        Ok(skipped)
    }

    /// Elects the leader at `point_in_lidar` of the scan at `odom_from_lidar` directly (an
    /// operator's choice, or an annotated start): the nearest track within a body's reach,
    /// else a new confirmed one there.
    pub fn start_at(
        &mut self,
        stamp: Timestamp,
        odom_from_lidar: Pose2,
        point_in_lidar: Point2,
    ) -> Result<(), TrackerError> {
        if !point_in_lidar.is_finite() {
            return Err(TrackerError::NonFiniteStart {
                x: point_in_lidar.x,
                y: point_in_lidar.y,
            });
        }
        if !odom_from_lidar.is_finite() {
            return Err(TrackerError::NonFinitePose {
                pose: odom_from_lidar,
            });
        }
        if let Some(previous) = self.last_stamp.filter(|&p| stamp < p) {
            return Err(TrackerError::TimeWentBackwards {
                previous,
                current: stamp,
            });
        }
        let at = odom_from_lidar * point_in_lidar;
        let at = Vector2::new(at.x, at.y);
        let near = self
            .tracks
            .iter()
            .map(|t| (t.id, (t.position() - at).norm()))
            .filter(|(_, d)| *d <= self.params.match_distance_m)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(id, _)| id);
        let id = match near {
            Some(id) => {
                // An operator's choice confirms the person, however new their track.
                if let Some(t) = self.tracks.iter_mut().find(|t| t.id == id && !t.confirmed) {
                    t.confirmed = true;
                    t.score = t.score.max(self.params.confirm_score);
                    t.best_score = t.best_score.max(t.score);
                }
                id
            }
            None => {
                let variance = self.params.lidar_pair_sigma_m.powi(2);
                let id = self.spawn(at, variance);
                if let Some(t) = self.tracks.iter_mut().find(|t| t.id == id) {
                    t.confirmed = true;
                    t.score = self.params.confirm_score;
                    t.best_score = t.score;
                }
                id
            }
        };
        self.account(stamp);
        self.belief.elect(id);
        self.leader = Some(id);
        self.agreement = None;
        self.set_state(FusionState::LidarOnly);
        Ok(())
    }

    fn spawn(&mut self, at: Vector2<f64>, variance: f64) -> u64 {
        let id = self.next_id;
        self.next_id += 1;
        let v = self.params.initial_speed_sigma_m_s.powi(2);
        let covariance = Matrix4::from_diagonal(&Vector4::new(variance, variance, v, v));
        let filter = CvKalman::new(
            Vector4::new(at.x, at.y, 0.0, 0.0),
            covariance,
            CvParams {
                q: self.params.acceleration_psd_m2_s3,
            },
        );
        self.tracks.push(PersonTrack {
            id,
            filter,
            modes: MotionModes::new(&filter),
            score: (self.params.new_person_density_per_m2 / self.params.clutter_density_per_m2)
                .ln(),
            best_score: f64::NEG_INFINITY,
            scans: 1,
            confirmed: false,
            camera_stamp: None,
            missed: false,
        });
        id
    }

    /// One scan; see the module docs for the steps.
    pub fn step(&mut self, input: &PeopleInput<'_>) -> Result<PeopleOutput, TrackerError> {
        if !input.odom_from_lidar.is_finite() {
            return Err(TrackerError::NonFinitePose {
                pose: input.odom_from_lidar,
            });
        }
        if let Some(previous) = self.last_stamp.filter(|&p| input.stamp < p) {
            return Err(TrackerError::TimeWentBackwards {
                previous,
                current: input.stamp,
            });
        }
        let p = self.params;
        let dt = self.last_stamp.map_or(0.0, |l| input.stamp.secs_since(l));
        self.account(input.stamp);
        let odom_from_lidar = input.odom_from_lidar;
        let lidar_from_odom = odom_from_lidar.inverse();

        // 1. Predict. A leader asked to wait who is out of sight stands: their velocity dies
        // away over a reaction and a stop and their position hardly spreads.
        let waiting = input.leader_asked_to_wait;
        if dt > 0.0 {
            let leader = self.leader;
            for t in &mut self.tracks {
                let leader_waiting = waiting && t.missed && Some(t.id) == leader;
                t.modes.predict(dt, &p, leader_waiting, &mut t.filter);
            }
            if waiting {
                self.belief.wait_unseen(dt, &p);
            } else {
                self.belief.predict_unseen(
                    dt,
                    p.acceleration_psd_m2_s3,
                    p.unseen_leader_max_sigma_m,
                );
            }
        }
        let predicted: Vec<(Vector2<f64>, Matrix2<f64>)> = self
            .tracks
            .iter()
            .map(|t| (t.position(), t.position_covariance()))
            .collect();

        // Candidates into ⟨O⟩ (their covariances are round, so no rotation is needed).
        let mut skipped = 0;
        let detections = self.candidates(input, &predicted, &mut skipped);

        // 2. What each track could show.
        let detect: Vec<f64> = predicted
            .iter()
            .map(|(x, c)| {
                let in_lidar = lidar_from_odom * Point2::new(x.x, x.y);
                let sigma = c.symmetric_eigenvalues().max().max(0.0).sqrt();
                visibility::detection_probability(
                    input.scan,
                    input.merged_beams,
                    in_lidar,
                    sigma,
                    &p,
                )
            })
            .collect();

        // 3. Assignment.
        let mut likelihood = vec![vec![None; detections.len()]; self.tracks.len()];
        let mut pair_cost = vec![vec![None; detections.len()]; self.tracks.len()];
        for (t, (x, pcov)) in predicted.iter().enumerate() {
            for (d, c) in detections.iter().enumerate() {
                let s = pcov + Matrix2::identity() * c.variance;
                let Some((density, m)) = gaussian(&(c.position - x), &s) else {
                    continue;
                };
                if m <= p.gate_mahalanobis_sq && detect[t] > 0.0 {
                    likelihood[t][d] = Some(detect[t] * density);
                    pair_cost[t][d] = Some(-2.0 * (detect[t] * density).max(1e-300).ln());
                }
            }
        }
        let miss_cost: Vec<f64> = detect.iter().map(|pd| neg2ln(1.0 - pd)).collect();
        let new_cost =
            vec![neg2ln(p.new_person_density_per_m2 + p.clutter_density_per_m2); detections.len()];
        let assigned = assign::assign(&pair_cost, &miss_cost, &new_cost);
        // Identity: tracks whose detections could have been the other's exchange belief.
        self.mix_identities(&assigned, &likelihood, &detect);

        // 4. Update and score.
        let mut taken = vec![false; detections.len()];
        for (t, track) in self.tracks.iter_mut().enumerate() {
            track.missed = assigned[t].is_none();
            match assigned[t] {
                Some(d) => {
                    taken[d] = true;
                    let c = &detections[d];
                    let hit = likelihood[t][d].unwrap_or(1e-300);
                    track.modes.update(
                        c.position,
                        Matrix2::identity() * c.variance,
                        &mut track.filter,
                    );
                    track.score += (hit / p.clutter_density_per_m2).ln();
                }
                None => track.score += (1.0 - detect[t]).max(1e-12).ln(),
            }
            track.score = track.score.min(p.max_score);
            track.best_score = track.best_score.max(track.score);
        }
        for track in &mut self.tracks {
            track.scans += 1;
        }
        let detected_ids: Vec<Option<u64>> = assigned
            .iter()
            .enumerate()
            .map(|(t, a)| a.map(|_| self.tracks[t].id))
            .collect();
        // (track id, candidate index)
        let mut lidar_hit: Vec<(u64, usize)> = Vec::new();
        for (t, a) in assigned.iter().enumerate() {
            if let (Some(d), Some(id)) = (a, detected_ids[t]) {
                lidar_hit.push((id, *d));
            }
        }

        // 5. Births, never within a body of someone just updated (their other leg, the
        // rest of a half-hidden body).
        for (d, c) in detections.iter().enumerate() {
            if taken[d] {
                continue;
            }
            let near_someone = self.tracks.iter().any(|t| {
                (t.scans <= 1 || lidar_hit.iter().any(|(id, _)| *id == t.id))
                    && (t.position() - c.position).norm() < p.min_person_separation_m
            });
            if !near_someone {
                self.spawn(c.position, c.variance);
            }
        }

        // 6. Camera points onto the tracks.
        let (camera_hits, claim_went_to) = self.associate_camera(input.stamp);

        // Confirmation, deletion, the leader. A newly confirmed track is someone new or the
        // unseen leader reappearing; tentative ones (clutter flickers among them) are
        // neither yet.
        let mut confirmed_now = Vec::new();
        for t in &mut self.tracks {
            if !t.confirmed && t.scans >= 2 && t.score >= p.confirm_score {
                t.confirmed = true;
                confirmed_now.push((t.id, t.position(), t.position_covariance()));
            }
        }
        self.belief.births(
            &confirmed_now,
            p.new_person_density_per_m2 + p.clutter_density_per_m2,
        );
        self.prune();
        self.bootstrap(input.stamp, lidar_from_odom);
        let leader = self
            .belief
            .leader(p.leader_min_belief)
            .filter(|id| self.tracks.iter().any(|t| t.id == *id));
        let leader_confirmed =
            leader.filter(|id| self.tracks.iter().any(|t| t.id == *id && t.confirmed));
        let state = if !self.belief.elected() {
            FusionState::Confirming
        } else if let Some(id) = leader_confirmed {
            let lidar = lidar_hit.iter().any(|(t, _)| *t == id);
            // A camera frame counts until it ages out: camera and LIDAR run at their own
            // rates, so a scan between two frames still has the camera's word.
            let camera = self.tracks.iter().any(|t| {
                t.id == id
                    && t.camera_stamp
                        .is_some_and(|c| input.stamp.secs_since(c).abs() <= p.max_camera_age_s)
            });
            // Unseen, the leader track's prediction is followed only while it is precise
            // enough to be their footsteps; beyond that they are lost to the follower,
            // though the track and its belief live on to find them again.
            let usable = self
                .tracks
                .iter()
                .any(|t| t.id == id && t.position_sigma_max() <= p.leader_usable_sigma_m);
            match (lidar, camera, usable) {
                (true, true, _) => FusionState::Fused,
                (true, false, _) => FusionState::LidarOnly,
                (false, true, _) => FusionState::CameraOnly,
                (false, false, true) => FusionState::Coasting,
                (false, false, false) => FusionState::Lost,
            }
        } else if leader.is_some() {
            FusionState::Coasting
        } else {
            FusionState::Lost
        };
        if state == FusionState::Lost && self.state != FusionState::Lost {
            self.stats.losses += 1;
        }
        self.set_state(state);
        self.leader = leader_confirmed;
        // The camera's leader box, this scan, on someone who is not the leader.
        let camera_rejected = match (claim_went_to, leader_confirmed) {
            (Some(went_to), Some(id)) => went_to != Some(id),
            _ => false,
        };
        if camera_rejected {
            self.stats.camera_rejections += 1;
        }
        self.stats.skipped_non_finite += skipped as u64;
        self.stats.steps[state.index()] += 1;

        let leader_report = leader_confirmed.and_then(|id| {
            let t = self.tracks.iter().position(|t| t.id == id)?;
            let track = &self.tracks[t];
            let before = predicted
                .get(t)
                .map(|(x, _)| *x)
                .unwrap_or(track.position());
            let pcov = predicted
                .get(t)
                .map(|(_, c)| *c)
                .unwrap_or(track.position_covariance());
            let candidate = lidar_hit
                .iter()
                .find(|(i, _)| *i == id)
                .map(|(_, d)| &detections[*d]);
            let detection = candidate.map(|c| c.source);
            let camera_only = detection.is_none() && camera_hits.contains(&id);
            let to_lidar = |v: Vector2<f64>| lidar_from_odom * Point2::new(v.x, v.y);
            let velocity = Point2::new(track.filter.state[2], track.filter.state[3])
                .rotated(lidar_from_odom.theta);
            Some(LeaderReport {
                track_id: id,
                belief: self.belief.of(id),
                position_in_lidar: to_lidar(track.position()),
                velocity_in_lidar: velocity,
                predicted_in_lidar: to_lidar(before),
                gate_radius_m: (p.gate_mahalanobis_sq
                    * pcov.symmetric_eigenvalues().max().max(0.0))
                .sqrt(),
                measurement_in_lidar: candidate
                    .map(|c| c.in_lidar)
                    .or_else(|| camera_only.then(|| to_lidar(track.position()))),
                detection,
                camera_only,
            })
        });
        let tracks = self
            .tracks
            .iter()
            .map(|t| TrackReport {
                id: t.id,
                position: Point2::new(t.filter.state[0], t.filter.state[1]),
                velocity: Point2::new(t.filter.state[2], t.filter.state[3]),
                covariance: t.filter.covariance,
                standing_probability: t.modes.standing_probability(),
                confirmed: t.confirmed,
                leader_belief: self.belief.of(t.id),
                detection: lidar_hit
                    .iter()
                    .find(|(i, _)| *i == t.id)
                    .map(|(_, d)| detections[*d].source),
                camera: camera_hits.contains(&t.id),
            })
            .collect();
        Ok(PeopleOutput {
            stamp: input.stamp,
            state,
            leader: leader_report,
            tracks,
            camera_rejected,
            skipped_non_finite: skipped,
        })
    }

    /// Pairwise identity exchange: for two tracks, the probability that this scan's
    /// detections belong the other way round (both detected), or that the one detection
    /// went to the wrong one of them (one detected).
    fn mix_identities(
        &mut self,
        assigned: &[Option<usize>],
        likelihood: &[Vec<Option<f64>>],
        detect: &[f64],
    ) {
        if !self.belief.elected() {
            return;
        }
        let n = self.tracks.len();
        for a in 0..n {
            for b in (a + 1)..n {
                let (ida, idb) = (self.tracks[a].id, self.tracks[b].id);
                // Only people both tracked for sure can have been mistaken for each other;
                // a tentative track is as likely clutter.
                if !(self.tracks[a].confirmed && self.tracks[b].confirmed)
                    || self.belief.of(ida) + self.belief.of(idb) <= 1e-12
                {
                    continue;
                }
                let p = match (assigned[a], assigned[b]) {
                    (Some(da), Some(db)) => match (likelihood[a][db], likelihood[b][da]) {
                        (Some(ab), Some(ba)) => {
                            let kept =
                                likelihood[a][da].unwrap_or(0.0) * likelihood[b][db].unwrap_or(0.0);
                            let swapped = ab * ba;
                            swapped / (kept + swapped).max(1e-300)
                        }
                        _ => 0.0,
                    },
                    (None, Some(db)) => match likelihood[a][db] {
                        Some(ab) => {
                            let right = likelihood[b][db].unwrap_or(0.0) * (1.0 - detect[a]);
                            let wrong = ab * (1.0 - detect[b]);
                            wrong / (right + wrong).max(1e-300)
                        }
                        None => 0.0,
                    },
                    (Some(da), None) => match likelihood[b][da] {
                        Some(ba) => {
                            let right = likelihood[a][da].unwrap_or(0.0) * (1.0 - detect[b]);
                            let wrong = ba * (1.0 - detect[a]);
                            wrong / (right + wrong).max(1e-300)
                        }
                        None => 0.0,
                    },
                    (None, None) => 0.0,
                };
                if p > 1e-9 {
                    self.belief.swap(ida, idb, p);
                }
            }
        }
    }

    /// The camera points since the last scan (not older than `max_camera_age_s`) onto the
    /// tracks by a second assignment; returns the ids of the tracks that took one, and,
    /// when a leader claim was among them, the track it went to.
    fn associate_camera(&mut self, stamp: Timestamp) -> (Vec<u64>, Option<Option<u64>>) {
        let p = self.params;
        let pending: Vec<PendingCamera> = std::mem::take(&mut self.camera)
            .into_iter()
            .filter(|c| stamp.secs_since(c.stamp).abs() <= p.max_camera_age_s)
            .collect();
        let claimed = pending.iter().position(|c| c.claims_leader);
        if pending.is_empty() || self.tracks.is_empty() {
            return (Vec::new(), claimed.map(|_| None));
        }
        let detect_camera = p.detection_probability;
        let mut likelihood = vec![vec![None; pending.len()]; self.tracks.len()];
        let mut pair_cost = vec![vec![None; pending.len()]; self.tracks.len()];
        for (t, track) in self.tracks.iter().enumerate() {
            for (c, cam) in pending.iter().enumerate() {
                // The track where it was when the frame was taken.
                let back = stamp.secs_since(cam.stamp).max(0.0);
                let x = track.position()
                    - Vector2::new(track.filter.state[2], track.filter.state[3]) * back;
                let s = track.position_covariance() + cam.covariance;
                if let Some((density, m)) = gaussian(&(cam.position - x), &s)
                    && m <= p.gate_mahalanobis_sq
                {
                    likelihood[t][c] = Some(detect_camera * density);
                    pair_cost[t][c] = Some(-2.0 * (detect_camera * density).max(1e-300).ln());
                }
            }
        }
        let miss = vec![neg2ln(1.0 - detect_camera); self.tracks.len()];
        let new =
            vec![neg2ln(p.clutter_density_per_m2 + p.new_person_density_per_m2); pending.len()];
        let assigned = assign::assign(&pair_cost, &miss, &new);
        let clamp = |q: f64| q.clamp(p.appearance_clamp, 1.0 - p.appearance_clamp);
        let mut hits = Vec::new();
        let mut claim_went_to = claimed.map(|_| None);
        for (t, a) in assigned.iter().enumerate() {
            let Some(c) = *a else { continue };
            if Some(c) == claimed {
                claim_went_to = Some(Some(self.tracks[t].id));
            }
            let cam = pending[c];
            let track = &mut self.tracks[t];
            track
                .modes
                .update(cam.position, cam.covariance, &mut track.filter);
            track.camera_stamp = Some(cam.stamp);
            hits.push(track.id);
            if let Some(q) = cam.leader_probability {
                self.belief
                    .appearance(track.id, clamp(q), p.appearance_weight);
            }
        }
        (hits, claim_went_to)
    }

    /// Drops tracks whose score fell too far below its best or whose position grew too
    /// uncertain, merges tracks that are one person (one person split into two: a leg
    /// each), and drops the weakest beyond `max_tracks`.
    fn prune(&mut self) {
        let p = self.params;
        self.merge_duplicates();
        let mut keep = Vec::with_capacity(self.tracks.len());
        for t in std::mem::take(&mut self.tracks) {
            let lost = t.score < t.best_score - p.delete_score_drop
                || t.position_sigma_max() > p.max_position_sigma_m
                || !t.filter.state.iter().all(|v| v.is_finite());
            if lost {
                self.forget_track(&t);
            } else {
                keep.push(t);
            }
        }
        if keep.len() > p.max_tracks {
            keep.sort_by(|a, b| {
                (b.confirmed, b.score)
                    .partial_cmp(&(a.confirmed, a.score))
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
            for t in keep.split_off(p.max_tracks) {
                self.forget_track(&t);
            }
            keep.sort_by_key(|t| t.id);
        }
        self.tracks = keep;
    }

    /// Tracks that are one person are merged: the weaker (tentative before confirmed, then
    /// lower score) goes, its belief to the other. A tentative track within
    /// `min_person_separation_m` of another is that person's leg or half body, born while
    /// their track missed a scan. Two confirmed tracks merge once the sequential test of
    /// duplicates.rs has `merge_log_odds` of evidence that they are one person.
    fn merge_duplicates(&mut self) {
        let p = self.params;
        let mut gone: Vec<u64> = Vec::new();
        let n = self.tracks.len();
        for a in 0..n {
            for b in (a + 1)..n {
                let (ta, tb) = (&self.tracks[a], &self.tracks[b]);
                if gone.contains(&ta.id) || gone.contains(&tb.id) {
                    continue;
                }
                let difference = ta.position() - tb.position();
                let one_person = if ta.confirmed && tb.confirmed {
                    // A pair a separation apart has no evidence to gain (its ratio is at
                    // most 0), only some to lose.
                    if difference.norm() >= p.min_person_separation_m
                        && !self.duplicates.has(ta.id, tb.id)
                    {
                        continue;
                    }
                    let covariance = ta.position_covariance() + tb.position_covariance();
                    let ratio = duplicates::one_person_log_likelihood_ratio(
                        &difference,
                        &covariance,
                        p.min_person_separation_m,
                    )
                    .unwrap_or(0.0);
                    self.duplicates.add(ta.id, tb.id, ratio) >= p.merge_log_odds
                } else {
                    difference.norm() < p.min_person_separation_m
                };
                if !one_person {
                    continue;
                }
                let a_wins = (ta.confirmed, ta.score) >= (tb.confirmed, tb.score);
                let (winner, loser) = if a_wins {
                    (ta.id, tb.id)
                } else {
                    (tb.id, ta.id)
                };
                self.belief.absorb(winner, loser);
                if self.agreement.is_some_and(|g| g.track == loser) {
                    self.agreement = None;
                }
                gone.push(loser);
            }
        }
        self.tracks.retain(|t| !gone.contains(&t.id));
        let tracks = &self.tracks;
        self.duplicates
            .retain_tracks(|id| tracks.iter().any(|t| t.id == id));
    }

    fn forget_track(&mut self, t: &PersonTrack) {
        if t.confirmed {
            self.belief.lost_someone(
                1.0 - self.belief.of(t.id),
                t.filter.state,
                t.filter.covariance,
            );
        }
        if self.belief.of(t.id) > 0.0 {
            self.belief
                .drop_track(t.id, t.filter.state, t.filter.covariance);
        } else {
            self.belief.forget(t.id);
        }
        if self.agreement.is_some_and(|a| a.track == t.id) {
            self.agreement = None;
        }
    }

    /// Until a leader is elected: count the scans on which the camera's leader point
    /// agrees with one confirmed track inside the bootstrap cone.
    fn bootstrap(&mut self, stamp: Timestamp, lidar_from_odom: Pose2) {
        if self.belief.elected() {
            return;
        }
        let p = self.params;
        self.claim = self
            .claim
            .filter(|c| stamp.secs_since(c.stamp) <= p.bootstrap_max_gap_s);
        let agreeing = self.claim.and_then(|claim| {
            self.tracks
                .iter()
                .filter(|t| t.confirmed)
                .filter(|t| {
                    let x = t.position();
                    let l = lidar_from_odom * Point2::new(x.x, x.y);
                    l.x > 0.0
                        && l.norm() <= p.bootstrap_max_range_m
                        && l.angle().abs() <= p.bootstrap_half_angle_rad
                })
                .map(|t| (t.id, (t.position() - claim.position).norm()))
                .filter(|(_, d)| *d <= p.match_distance_m)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(id, _)| id)
        });
        let Some(track) = agreeing else {
            self.agreement = self
                .agreement
                .filter(|a| stamp.secs_since(a.last) <= p.bootstrap_max_gap_s);
            return;
        };
        let agreement = match self.agreement {
            Some(a) if a.track == track => Agreement {
                last: stamp,
                matches: a.matches + 1,
                ..a
            },
            _ => Agreement {
                track,
                first: stamp,
                last: stamp,
                matches: 1,
            },
        };
        if agreement.matches >= p.bootstrap_min_matches
            && stamp.secs_since(agreement.first) >= p.bootstrap_min_duration_s
        {
            self.belief.elect(track);
            self.agreement = None;
        } else {
            self.agreement = Some(agreement);
        }
    }

    fn account(&mut self, stamp: Timestamp) {
        if let Some(previous) = self.last_stamp {
            self.stats.seconds[self.state.index()] += stamp.secs_since(previous).max(0.0);
        }
        self.last_stamp = Some(stamp);
    }

    fn set_state(&mut self, state: FusionState) {
        if state != self.state {
            self.stats.transitions += 1;
            self.state = state;
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;
