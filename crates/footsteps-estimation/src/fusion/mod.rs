//! Local camera–LIDAR fusion (§III-B): the paper's spatio-temporal correspondence, a
//! finite-state machine that decides, scan by scan, which LIDAR object is the leader.
//!
//! Everything happens in the LIDAR frame of the current scan, ⟨L_k⟩. The leader's last
//! position (and a velocity estimate) is carried into the new frame with the robot's
//! motion between the scans (`prev_lidar_from_lidar`, from odometry by eq. 1 or from the
//! map localiser), predicted forward by the elapsed time, and gates the association:
//! a cluster is the leader only if it lies within a radius of the prediction that grows
//! with the time since the last match, and never farther than [`FusionParams::gate_max_m`].
//! Inside the gate the cluster that agrees with the camera's leader point wins; without a
//! camera point, the cluster nearest the prediction; among several clusters that agree
//! with the camera point, also the one nearest the prediction. A prior from the global filter
//! (§III-D), when offered and consistent, replaces the FSM's own prediction.
//!
//! | state | meaning | leaves to | when |
//! | --- | --- | --- | --- |
//! | `Confirming` | start: waiting for the leader to stand in front | `Fused` | `bootstrap_min_matches` consecutive box–cluster agreements (camera point within `match_distance_m` of a cluster; steps without one pause the count, a gap over `bootstrap_max_gap_s` restarts it), inside the cone `bootstrap_half_angle_rad` × `bootstrap_max_range_m`, each within `gate_base_m` of the previous one and spanning ≥ `bootstrap_min_duration_s` |
//! | `Fused` | a cluster in the gate agrees with the camera point | `LidarOnly` / `CameraOnly` / `Coasting` | the camera point is missing or disagrees / no cluster in the gate / neither |
//! | `LidarOnly` | a cluster in the gate, no agreeing camera point (leader outside the camera cone, no box, or a box on someone else) | `Fused` / `CameraOnly` / `Coasting` | as above |
//! | `CameraOnly` | no cluster in the gate, the camera point is within max(`camera_gate_m`, gate) of the prediction | `Fused` / `LidarOnly` / `Coasting` | as above |
//! | `Coasting` | neither sensor: the prediction is carried on, the gate grows by `gate_growth_m_per_s` (by `max_speed_m_s` while the track has fewer than two measurements, so no velocity yet) | any tracking state / `Lost` | a measurement in the gate / `lost_timeout_s` since the last accepted measurement |
//! | `Lost` | the track is dropped | `Fused` | re-acquisition: the same agreement test as Confirming, out to `reacquire_max_range_m` |
//!
//! The camera point is the leader's box centre with depth, projected to ⟨L⟩ (see
//! [`crate::camera`]); it is trusted only inside the gate, so a box that jumped to
//! another person is rejected (counted in [`FusionStats::camera_rejections`]) while the
//! LIDAR keeps the track. A cluster that re-appears in the grown gate after a hidden
//! spell must move like the leader before it is taken; one that continues a person seen
//! in the same scan as the leader's measurement, at least `others_separation_m` from it,
//! and tracked since without a break of `others_memory_s`, is refused outright (and kept
//! out of a re-acquisition after `Lost`): the leader cannot have been in two places at
//! once. Time spent in each state is accumulated for reports
//! ([`FusionStats::seconds_in`]): the interval between two calls counts for the state
//! held during it.
//!
//! Bad input never panics: a stamp older than the last one or a non-finite motion is a
//! [`FusionError`] and changes nothing; NaN cluster or camera points are skipped and
//! counted in the output.

mod params;

pub use params::FusionParams;

use footsteps_core::{Point2, Pose2, Timestamp};
use thiserror::Error;

/// Why a fusion step was refused; the state machine is unchanged after an error.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FusionError {
    /// A parameter is outside its domain.
    #[error("fusion parameter `{name}` has invalid value {value}")]
    InvalidParameter {
        /// The field of [`FusionParams`].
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
    /// The robot motion between scans is NaN or infinite.
    #[error("non-finite motion between scans {motion:?}")]
    NonFiniteMotion {
        /// The offending `prev_lidar_from_lidar`.
        motion: Pose2,
    },
    /// A point handed to [`LeaderFusion::start_at`] is NaN or infinite.
    #[error("non-finite start point ({x}, {y})")]
    NonFiniteStart {
        /// x (m).
        x: f64,
        /// y (m).
        y: f64,
    },
}

/// The states of the fusion FSM; see the module docs' table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FusionState {
    /// Confirming the leader at the paper's bootstrap: waiting for enough box–cluster
    /// agreements in front of the robot (the `bootstrap_*` parameters). Named apart from
    /// the bootstrap itself, the seconds the leader stands before walking.
    Confirming,
    /// Camera and LIDAR agree on the leader.
    Fused,
    /// Only a LIDAR cluster supports the track.
    LidarOnly,
    /// Only the camera point supports the track.
    CameraOnly,
    /// No sensor supports the track; it is predicted on.
    Coasting,
    /// The track was dropped after `lost_timeout_s`.
    Lost,
}

impl FusionState {
    /// All states, in the order of [`FusionStats`]' counters.
    pub const ALL: [FusionState; 6] = [
        FusionState::Confirming,
        FusionState::Fused,
        FusionState::LidarOnly,
        FusionState::CameraOnly,
        FusionState::Coasting,
        FusionState::Lost,
    ];

    /// Whether the FSM holds a track in this state.
    pub fn is_tracking(self) -> bool {
        matches!(
            self,
            FusionState::Fused
                | FusionState::LidarOnly
                | FusionState::CameraOnly
                | FusionState::Coasting
        )
    }

    /// A short lower-case name for reports.
    pub fn name(self) -> &'static str {
        match self {
            FusionState::Confirming => "confirming",
            FusionState::Fused => "fused",
            FusionState::LidarOnly => "lidar_only",
            FusionState::CameraOnly => "camera_only",
            FusionState::Coasting => "coasting",
            FusionState::Lost => "lost",
        }
    }

    pub(crate) fn index(self) -> usize {
        self as usize
    }
}

/// What one step sees, all in the current LIDAR frame ⟨L_k⟩.
#[derive(Debug, Clone, Copy)]
pub struct FusionInput<'a> {
    /// Time of the scan.
    pub stamp: Timestamp,
    /// Centroids of the person-candidate objects of this scan (m, ⟨L_k⟩).
    pub clusters_in_lidar: &'a [Point2],
    /// For each of `clusters_in_lidar`, whether something nearer hides part of it
    /// ([`crate::cluster::Object::partly_hidden`]); shorter (or empty) means the rest are
    /// fully seen.
    pub clusters_partly_hidden: &'a [bool],
    /// The camera's leader point (box centre + depth) projected into ⟨L_k⟩, if the vision
    /// stage identified the leader in a frame taken at this scan's time.
    pub camera_in_lidar: Option<Point2>,
    /// The robot's motion since the previous step: the pose of ⟨L_k⟩ in ⟨L_{k−1}⟩
    /// (identity for the first step or a robot standing still).
    pub prev_lidar_from_lidar: Pose2,
    /// The global filter's predicted leader position at this stamp, in ⟨L_k⟩, if any.
    pub prior_in_lidar: Option<Point2>,
}

/// The result of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusionOutput {
    /// The step's stamp.
    pub stamp: Timestamp,
    /// The state after this step.
    pub state: FusionState,
    /// The leader measurement accepted this step (a cluster centroid, or the camera point
    /// in CameraOnly), to feed the global filter; `None` when nothing was accepted.
    pub measurement_in_lidar: Option<Point2>,
    /// The FSM's own leader estimate after this step (measurement or prediction);
    /// `None` when not tracking.
    pub leader_in_lidar: Option<Point2>,
    /// The leader velocity estimate (m/s), a world velocity expressed in ⟨L_k⟩.
    pub velocity_in_lidar: Option<Point2>,
    /// The gate centre used this step (prediction or prior), if tracking.
    pub predicted_in_lidar: Option<Point2>,
    /// The gate radius used this step (m); 0 when not tracking.
    pub gate_radius_m: f64,
    /// Index into `clusters_in_lidar` of the cluster taken for the leader.
    pub cluster_index: Option<usize>,
    /// Whether a camera point was offered and rejected as not the leader.
    pub camera_rejected: bool,
    /// Non-finite cluster or camera points that were skipped.
    pub skipped_non_finite: usize,
}

/// Counters over a run, for reports.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FusionStats {
    /// Seconds spent in each state, indexed like [`FusionState::ALL`].
    pub seconds: [f64; 6],
    /// Steps that ended in each state, indexed like [`FusionState::ALL`].
    pub steps: [u64; 6],
    /// State changes.
    pub transitions: u64,
    /// Camera points offered while tracking and rejected.
    pub camera_rejections: u64,
    /// Times the leader was lost.
    pub losses: u64,
    /// Non-finite points skipped.
    pub skipped_non_finite: u64,
    /// Clusters that re-appeared in the gate after the leader was hidden and were refused
    /// because they moved unlike the leader (see [`FusionParams::reassociation_after_s`]).
    pub reassociations_refused: u64,
}

impl FusionStats {
    /// Seconds spent in `state`.
    pub fn seconds_in(&self, state: FusionState) -> f64 {
        self.seconds[state.index()]
    }

    /// Steps that ended in `state`.
    pub fn steps_in(&self, state: FusionState) -> u64 {
        self.steps[state.index()]
    }

    /// Total seconds accounted.
    pub fn total_seconds(&self) -> f64 {
        self.seconds.iter().sum()
    }
}

/// The carried leader track.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Track {
    position: Point2,
    velocity: Point2,
    last_match: Timestamp,
    /// Measurements accepted since the track started; the velocity is unknown until the
    /// second one.
    matches: u32,
}

/// A cluster that entered the gate after the leader was hidden for a while, being
/// confirmed: its own velocity, from its first to its latest sighting, must match the
/// track's before it is taken for the leader.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Reappearing {
    /// The first sighting, carried into the current frame.
    first: Point2,
    first_stamp: Timestamp,
    /// The latest sighting, carried into the current frame.
    last: Point2,
    last_stamp: Timestamp,
    scans: u32,
}

/// A person refused as the leader: predicted on with their own velocity and kept out of
/// the association until unseen for `impostor_memory_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Impostor {
    position: Point2,
    velocity: Point2,
    last_seen: Timestamp,
}

/// Someone else in view: a person candidate not taken for the leader, tracked from scan
/// to scan by its nearest cluster.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Other {
    position: Point2,
    velocity: Point2,
    last_seen: Timestamp,
    /// Seen in the same scan as the leader's measurement, farther than
    /// [`FusionParams::others_separation_m`] from it, and tracked since without a break.
    beside_leader: bool,
}

/// The most other people tracked at once; more are not followed (bounded memory).
const MAX_OTHERS: usize = 32;

/// A candidate being confirmed in Confirming or after Lost.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Candidate {
    position: Point2,
    first: Timestamp,
    /// The latest agreement.
    last: Timestamp,
    matches: usize,
}

/// The fusion state machine; see the module docs.
#[derive(Debug, Clone)]
pub struct LeaderFusion {
    params: FusionParams,
    state: FusionState,
    track: Option<Track>,
    candidate: Option<Candidate>,
    reappearing: Option<Reappearing>,
    impostor: Option<Impostor>,
    others: Vec<Other>,
    last_stamp: Option<Timestamp>,
    stats: FusionStats,
}

impl LeaderFusion {
    /// A state machine in Confirming.
    pub fn new(params: FusionParams) -> Result<Self, FusionError> {
        params.validate()?;
        Ok(Self {
            params,
            state: FusionState::Confirming,
            track: None,
            candidate: None,
            reappearing: None,
            impostor: None,
            others: Vec::new(),
            last_stamp: None,
            stats: FusionStats::default(),
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &FusionParams {
        &self.params
    }

    /// The current state.
    pub fn state(&self) -> FusionState {
        self.state
    }

    /// Counters since construction.
    pub fn stats(&self) -> &FusionStats {
        &self.stats
    }

    /// The leader estimate in the frame of the last step, if tracking.
    pub fn leader_in_lidar(&self) -> Option<Point2> {
        self.track.map(|t| t.position)
    }

    /// Elects the leader at `point_in_lidar` directly (an external bootstrap, e.g. an
    /// operator's choice or an annotated start), skipping Confirming: the state becomes
    /// `LidarOnly`. The point is in the frame of the scan at `stamp`, which becomes the
    /// frame of the next step's `prev_lidar_from_lidar`.
    pub fn start_at(
        &mut self,
        stamp: Timestamp,
        point_in_lidar: Point2,
    ) -> Result<(), FusionError> {
        if !point_in_lidar.is_finite() {
            return Err(FusionError::NonFiniteStart {
                x: point_in_lidar.x,
                y: point_in_lidar.y,
            });
        }
        if let Some(previous) = self.last_stamp.filter(|&p| stamp < p) {
            return Err(FusionError::TimeWentBackwards {
                previous,
                current: stamp,
            });
        }
        self.account(stamp);
        self.track = Some(Track {
            position: point_in_lidar,
            velocity: Point2::ORIGIN,
            last_match: stamp,
            matches: 1,
        });
        self.candidate = None;
        self.reappearing = None;
        self.impostor = None;
        self.set_state(FusionState::LidarOnly);
        self.stats.steps[self.state.index()] += 1;
        Ok(())
    }

    /// One step; see the module docs for the rules.
    pub fn step(&mut self, input: &FusionInput<'_>) -> Result<FusionOutput, FusionError> {
        if !input.prev_lidar_from_lidar.is_finite() {
            return Err(FusionError::NonFiniteMotion {
                motion: input.prev_lidar_from_lidar,
            });
        }
        if let Some(previous) = self.last_stamp.filter(|&p| input.stamp < p) {
            return Err(FusionError::TimeWentBackwards {
                previous,
                current: input.stamp,
            });
        }
        let dt = self.last_stamp.map_or(0.0, |p| input.stamp.secs_since(p));
        self.account(input.stamp);
        let lidar_from_prev = input.prev_lidar_from_lidar.inverse();
        let mut skipped = input
            .clusters_in_lidar
            .iter()
            .filter(|c| !c.is_finite())
            .count();
        let camera = match input.camera_in_lidar {
            Some(c) if !c.is_finite() => {
                skipped += 1;
                None
            }
            other => other,
        };
        let prior = input.prior_in_lidar.filter(|p| p.is_finite());
        self.stats.skipped_non_finite += skipped as u64;
        let mut out = FusionOutput {
            stamp: input.stamp,
            state: self.state,
            measurement_in_lidar: None,
            leader_in_lidar: None,
            velocity_in_lidar: None,
            predicted_in_lidar: None,
            gate_radius_m: 0.0,
            cluster_index: None,
            camera_rejected: false,
            skipped_non_finite: skipped,
        };
        self.carry_others(lidar_from_prev, dt, input.stamp);
        match self.track {
            Some(track) => {
                self.track_step(track, lidar_from_prev, dt, input, camera, prior, &mut out)
            }
            None => self.acquire_step(lidar_from_prev, input, camera, &mut out),
        }
        self.update_others(input, &out);
        out.state = self.state;
        self.stats.steps[self.state.index()] += 1;
        Ok(out)
    }

    /// Confirming / Lost: confirm a box–cluster agreement over several steps.
    fn acquire_step(
        &mut self,
        lidar_from_prev: Pose2,
        input: &FusionInput<'_>,
        camera: Option<Point2>,
        out: &mut FusionOutput,
    ) {
        let p = self.params;
        let max_range = if self.state == FusionState::Lost {
            p.reacquire_max_range_m.max(p.bootstrap_max_range_m)
        } else {
            p.bootstrap_max_range_m
        };
        let matched = camera.and_then(|z| {
            nearest(input.clusters_in_lidar, z, p.match_distance_m).filter(|&(_, c)| {
                c.x > 0.0
                    && c.norm() <= max_range
                    && c.angle().abs() <= p.bootstrap_half_angle_rad
                    && !self.seen_beside_leader(c)
            })
        });
        let Some((index, cluster)) = matched else {
            // Camera and LIDAR run at different rates, so a scan without an agreement only
            // pauses the count; a longer gap restarts it.
            self.candidate = self
                .candidate
                .filter(|c| input.stamp.secs_since(c.last) <= p.bootstrap_max_gap_s)
                .map(|c| Candidate {
                    position: lidar_from_prev * c.position,
                    ..c
                });
            return;
        };
        let candidate = match self.candidate {
            Some(c) if (lidar_from_prev * c.position).distance(cluster) <= p.gate_base_m => {
                Candidate {
                    position: cluster,
                    first: c.first,
                    last: input.stamp,
                    matches: c.matches + 1,
                }
            }
            _ => Candidate {
                position: cluster,
                first: input.stamp,
                last: input.stamp,
                matches: 1,
            },
        };
        if candidate.matches >= p.bootstrap_min_matches
            && input.stamp.secs_since(candidate.first) >= p.bootstrap_min_duration_s
        {
            self.track = Some(Track {
                position: cluster,
                velocity: Point2::ORIGIN,
                last_match: input.stamp,
                matches: 1,
            });
            self.candidate = None;
            self.reappearing = None;
            self.impostor = None;
            self.set_state(FusionState::Fused);
            out.measurement_in_lidar = Some(cluster);
            out.leader_in_lidar = Some(cluster);
            out.velocity_in_lidar = Some(Point2::ORIGIN);
            out.cluster_index = Some(index);
        } else {
            self.candidate = Some(candidate);
        }
    }

    /// Tracking: carry, predict, gate, associate, update.
    #[allow(clippy::too_many_arguments)]
    fn track_step(
        &mut self,
        track: Track,
        lidar_from_prev: Pose2,
        dt: f64,
        input: &FusionInput<'_>,
        camera: Option<Point2>,
        prior: Option<Point2>,
        out: &mut FusionOutput,
    ) {
        let p = self.params;
        // Carry the track into ⟨L_k⟩: positions through the full transform, the velocity
        // (a free vector) through the rotation only.
        let carried = lidar_from_prev * track.position;
        let velocity = track.velocity.rotated(lidar_from_prev.theta);
        let own_prediction = carried + velocity * dt;
        let prediction = match prior {
            Some(prior) if prior.distance(own_prediction) <= p.prior_agreement_m => prior,
            _ => own_prediction,
        };
        let unseen_s = input.stamp.secs_since(track.last_match).max(0.0);
        // Until a second measurement gives the velocity, the leader may be walking at any
        // plausible speed: the gate grows at that speed instead.
        let growth = if track.matches < 2 {
            p.max_speed_m_s.max(p.gate_growth_m_per_s)
        } else {
            p.gate_growth_m_per_s
        };
        let gate = (p.gate_base_m + growth * unseen_s).min(p.gate_max_m);
        out.predicted_in_lidar = Some(prediction);
        out.gate_radius_m = gate;

        // The camera point counts only inside its gate; then the in-gate cluster that
        // agrees with it wins, else the in-gate cluster nearest the prediction.
        let camera_gate = gate.max(p.camera_gate_m);
        // A person refused earlier stays out of the association while still in view, for
        // the camera point as for the clusters.
        let excluded = self.carry_impostor(lidar_from_prev, dt, input);
        let near_impostor = |z: Point2| {
            self.impostor
                .is_some_and(|imp| imp.position.distance(z) <= p.gate_base_m)
        };
        let camera_ok =
            camera.filter(|z| z.distance(prediction) <= camera_gate && !near_impostor(*z));
        // Among the in-gate clusters that agree with the camera, the one nearest the
        // prediction: the camera vouches for identity, but its depth is biased towards
        // the body's front and noisier than the LIDAR, so it must not pick between two
        // agreeing clusters (a crossing pedestrian's leg paired with one of the leader's).
        let agreeing = camera_ok.and_then(|z| {
            nearest_where(input.clusters_in_lidar, prediction, gate, |i, c| {
                Some(i) != excluded && c.distance(z) <= p.match_distance_m
            })
        });
        let nearest_in_gate = nearest_where(input.clusters_in_lidar, prediction, gate, |i, _| {
            Some(i) != excluded
        });
        // A cluster right on the prediction beats one the camera agrees with at the gate's
        // edge: the camera's box is then on someone beside the leader (a companion who
        // covers them in the image), and following it would walk the track off the leader.
        let agreeing = agreeing.filter(|&(_, a)| {
            nearest_in_gate.is_none_or(|(_, n)| {
                let (near, off) = (n.distance(prediction), a.distance(prediction));
                !(near <= p.camera_veto_on_track_m && off - near >= p.camera_veto_margin_m)
            })
        });
        let (mut state, mut measurement, mut index) = match (agreeing, nearest_in_gate, camera_ok) {
            (Some((i, c)), _, _) => (FusionState::Fused, Some(c), Some(i)),
            (None, Some((i, c)), _) => (FusionState::LidarOnly, Some(c), Some(i)),
            (None, None, Some(z)) => (FusionState::CameraOnly, Some(z), None),
            (None, None, None) => (FusionState::Coasting, None, None),
        };
        // After a long hidden spell a cluster (or a camera point) in the grown gate must
        // first prove that it moves like the leader; until then the track coasts.
        let mut pending = false;
        // Only a track with an established velocity can judge another's (10 matches:
        // the velocity filter has settled).
        if unseen_s >= p.reassociation_after_s
            && track.matches >= 10
            && let Some(cluster) =
                measurement.filter(|c| c.distance(prediction) > p.reassociation_free_radius_m)
        {
            let partly_hidden =
                index.is_some_and(|i| input.clusters_partly_hidden.get(i) == Some(&true));
            let verdict = if self.seen_beside_leader(cluster) {
                self.refuse_reappearing(input.stamp, cluster)
            } else if partly_hidden {
                // Half behind the thing that hid them, a person's centroid slides along
                // the body as more of it comes out: their velocity is judged only from
                // sightings in full view.
                self.reappearing = None;
                Reappearance::Pending
            } else {
                self.confirm_reappearing(lidar_from_prev, input.stamp, cluster, velocity)
            };
            match verdict {
                Reappearance::Leader => {}
                verdict => {
                    pending = verdict == Reappearance::Pending;
                    state = FusionState::Coasting;
                    measurement = None;
                    index = None;
                }
            }
        } else {
            if index.is_some() {
                self.reappearing = None;
            }
            self.reappearing = self
                .reappearing
                .filter(|r| input.stamp.secs_since(r.last_stamp) <= p.bootstrap_max_gap_s);
            if let Some(r) = &mut self.reappearing {
                r.first = lidar_from_prev * r.first;
                r.last = lidar_from_prev * r.last;
            }
        }
        out.camera_rejected =
            camera.is_some() && state != FusionState::Fused && state != FusionState::CameraOnly;
        if out.camera_rejected {
            self.stats.camera_rejections += 1;
        }
        let updated = match measurement {
            Some(m) => {
                let gain = if state == FusionState::CameraOnly {
                    p.camera_only_gain
                } else {
                    1.0
                };
                let innovation = m - prediction;
                let position = prediction + innovation * gain;
                // The innovation built up over the whole unseen span, not just this step.
                let span = unseen_s.max(dt);
                let mut v = velocity;
                // The velocity is corrected by the error of its own prediction: measured
                // against the prior instead (which centres the gate when it agrees), the
                // error says nothing about this velocity, and it drifted to 2.5 m/s at a
                // corner while the prior followed the leader well.
                let own_error = m - own_prediction;
                if span > 0.0 {
                    v = v + own_error * (p.velocity_gain / span);
                }
                let speed = v.norm();
                if speed > p.max_speed_m_s {
                    v = v * (p.max_speed_m_s / speed);
                }
                Some(Track {
                    position,
                    velocity: v,
                    last_match: input.stamp,
                    matches: track.matches.saturating_add(1),
                })
            }
            // A cluster being confirmed holds the track a little past the timeout.
            None if unseen_s > p.lost_timeout_s
                && !(pending && unseen_s <= 2.0 * p.lost_timeout_s) =>
            {
                None
            }
            None => Some(Track {
                position: prediction,
                velocity,
                ..track
            }),
        };
        match updated {
            Some(t) => {
                self.track = Some(t);
                self.set_state(state);
                out.measurement_in_lidar = measurement;
                out.leader_in_lidar = Some(t.position);
                out.velocity_in_lidar = Some(t.velocity);
                out.cluster_index = index;
            }
            None => {
                self.track = None;
                self.reappearing = None;
                self.impostor = None;
                self.stats.losses += 1;
                self.set_state(FusionState::Lost);
            }
        }
    }

    /// Carries the remembered impostor into ⟨L_k⟩ and finds their cluster, whose index
    /// is returned so that the association skips it.
    fn carry_impostor(
        &mut self,
        lidar_from_prev: Pose2,
        dt: f64,
        input: &FusionInput<'_>,
    ) -> Option<usize> {
        let p = self.params;
        let imp = self.impostor?;
        let velocity = imp.velocity.rotated(lidar_from_prev.theta);
        let predicted = lidar_from_prev * imp.position + velocity * dt;
        match nearest(input.clusters_in_lidar, predicted, p.gate_base_m) {
            Some((i, c)) => {
                let mut v = velocity;
                if dt > 0.0 {
                    v = v + (c - predicted) * (p.velocity_gain / dt);
                }
                let speed = v.norm();
                if speed > p.max_speed_m_s {
                    v = v * (p.max_speed_m_s / speed);
                }
                self.impostor = Some(Impostor {
                    position: c,
                    velocity: v,
                    last_seen: input.stamp,
                });
                Some(i)
            }
            None => {
                self.impostor = (input.stamp.secs_since(imp.last_seen) <= p.impostor_memory_s)
                    .then_some(Impostor {
                        position: predicted,
                        velocity,
                        ..imp
                    });
                None
            }
        }
    }

    /// Carries the other people into ⟨L_k⟩ and predicts them to the stamp; forgets those
    /// unseen for longer than [`FusionParams::others_memory_s`].
    fn carry_others(&mut self, lidar_from_prev: Pose2, dt: f64, stamp: Timestamp) {
        let memory = self.params.others_memory_s;
        self.others
            .retain(|o| stamp.secs_since(o.last_seen) <= memory);
        for o in &mut self.others {
            o.velocity = o.velocity.rotated(lidar_from_prev.theta);
            o.position = lidar_from_prev * o.position + o.velocity * dt;
        }
    }

    /// Whether `point` is where a person seen beside the leader, and tracked since, now is.
    fn seen_beside_leader(&self, point: Point2) -> bool {
        let radius = self.params.gate_base_m;
        self.others
            .iter()
            .any(|o| o.beside_leader && o.position.distance(point) <= radius)
    }

    /// Follows every cluster not taken for the leader this step with its nearest other
    /// person (or starts a new one), and marks those seen beside the leader's measurement.
    fn update_others(&mut self, input: &FusionInput<'_>, out: &FusionOutput) {
        let p = self.params;
        let leader = out.cluster_index.and(out.measurement_in_lidar);
        let dt_of = |o: &Other| input.stamp.secs_since(o.last_seen);
        let mut matched = vec![false; self.others.len()];
        for (i, &c) in input.clusters_in_lidar.iter().enumerate() {
            if Some(i) == out.cluster_index || !c.is_finite() {
                continue;
            }
            let beside = leader.is_some_and(|m| m.distance(c) >= p.others_separation_m);
            let nearest = self
                .others
                .iter()
                .enumerate()
                .filter(|&(k, _)| !matched[k])
                .map(|(k, o)| (k, o.position.distance(c)))
                .filter(|&(_, d)| d <= p.gate_base_m)
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match nearest {
                Some((k, _)) => {
                    matched[k] = true;
                    let o = &mut self.others[k];
                    let dt = dt_of(o);
                    let mut v = o.velocity;
                    if dt > 0.0 {
                        v = v + (c - o.position) * (p.velocity_gain / dt);
                    }
                    let speed = v.norm();
                    if speed > p.max_speed_m_s {
                        v = v * (p.max_speed_m_s / speed);
                    }
                    *o = Other {
                        position: c,
                        velocity: v,
                        last_seen: input.stamp,
                        beside_leader: o.beside_leader || beside,
                    };
                }
                None if self.others.len() < MAX_OTHERS => {
                    matched.push(true);
                    self.others.push(Other {
                        position: c,
                        velocity: Point2::ORIGIN,
                        last_seen: input.stamp,
                        beside_leader: beside,
                    });
                }
                None => {}
            }
        }
        // The leader's own cluster is nobody else.
        if let Some(m) = leader {
            self.others
                .retain(|o| o.last_seen == input.stamp || o.position.distance(m) > p.gate_base_m);
        }
    }

    /// A re-appearing cluster that is someone seen beside the leader: refused at once and
    /// remembered as an impostor.
    fn refuse_reappearing(&mut self, stamp: Timestamp, cluster: Point2) -> Reappearance {
        self.reappearing = None;
        self.stats.reassociations_refused += 1;
        let velocity = self
            .others
            .iter()
            .filter(|o| o.beside_leader)
            .min_by(|a, b| {
                a.position
                    .distance(cluster)
                    .total_cmp(&b.position.distance(cluster))
            })
            .map_or(Point2::ORIGIN, |o| o.velocity);
        self.impostor = Some(Impostor {
            position: cluster,
            velocity,
            last_seen: stamp,
        });
        Reappearance::Impostor
    }

    /// One more sighting of a cluster that entered the gate after a hidden spell: the
    /// verdict once it has been seen on `reassociation_min_scans` scans.
    fn confirm_reappearing(
        &mut self,
        lidar_from_prev: Pose2,
        stamp: Timestamp,
        cluster: Point2,
        track_velocity: Point2,
    ) -> Reappearance {
        let p = self.params;
        let seen = match self.reappearing {
            Some(r)
                if (lidar_from_prev * r.last).distance(cluster) <= p.gate_base_m
                    && stamp.secs_since(r.last_stamp) <= p.bootstrap_max_gap_s =>
            {
                Reappearing {
                    first: lidar_from_prev * r.first,
                    last: cluster,
                    last_stamp: stamp,
                    scans: r.scans + 1,
                    ..r
                }
            }
            _ => Reappearing {
                first: cluster,
                first_stamp: stamp,
                last: cluster,
                last_stamp: stamp,
                scans: 1,
            },
        };
        let span = stamp.secs_since(seen.first_stamp);
        if seen.scans < p.reassociation_min_scans.max(1)
            || span <= 0.0
            || span < p.reassociation_min_span_s
        {
            self.reappearing = Some(seen);
            return Reappearance::Pending;
        }
        self.reappearing = None;
        let velocity = (seen.last - seen.first) * (1.0 / span);
        if velocity.distance(track_velocity) <= p.reassociation_max_velocity_gap_m_s {
            Reappearance::Leader
        } else {
            self.stats.reassociations_refused += 1;
            self.impostor = Some(Impostor {
                position: cluster,
                velocity,
                last_seen: stamp,
            });
            Reappearance::Impostor
        }
    }

    /// Attributes the time since the last call to the state held during it.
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

/// The verdict on a cluster that re-appeared in the gate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reappearance {
    /// Not seen on enough scans yet: coast on.
    Pending,
    /// It moves like the leader: take it.
    Leader,
    /// It moves unlike the leader: refuse it and remember it.
    Impostor,
}

/// The finite point nearest `to` within `radius`, with its index.
fn nearest(points: &[Point2], to: Point2, radius: f64) -> Option<(usize, Point2)> {
    nearest_where(points, to, radius, |_, _| true)
}

/// The finite point nearest `to` within `radius` that passes `keep`, with its index.
fn nearest_where(
    points: &[Point2],
    to: Point2,
    radius: f64,
    keep: impl Fn(usize, Point2) -> bool,
) -> Option<(usize, Point2)> {
    points
        .iter()
        .copied()
        .enumerate()
        .filter(|&(i, c)| c.is_finite() && keep(i, c))
        .map(|(i, c)| (i, c, c.distance(to)))
        .filter(|&(_, _, d)| d <= radius)
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .map(|(i, c, _)| (i, c))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;
