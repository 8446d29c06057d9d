//! The leader as a belief over the tracks: P(track i is the leader) for every track, and
//! the probability that the leader is in none of them (unseen: hidden, or their track was
//! dropped), with a Gaussian of where that unseen leader could be.
//!
//! What moves belief between hypotheses, and nothing else:
//! - **association continuity**: two tracks whose detections could have been swapped
//!   this scan exchange belief by the probability of the swap;
//! - **appearance**: a camera detection with the recogniser's leader probability q scales
//!   its track's belief by q^w and every other hypothesis by (1 − q)^w;
//! - **a dropped track** hands its belief to the unseen leader, and its last state to the
//!   unseen leader's Gaussian;
//! - **a newly confirmed track** takes from the unseen leader the share that its position
//!   is the leader reappearing rather than someone or something new: b_∅·N(x) /
//!   (b_∅·N(x) + β + Σ_j w_j·N_j(x)), with N the unseen leader's density there, β the
//!   density of new people and clutter, and N_j the densities of the other people whose
//!   tracks were dropped (each with the weight w_j of not being the leader): someone
//!   reappearing where another person was lost is likelier that person than the leader.
//!
//! So a lost leader is never handed to a track for being nearest: a track that was seen
//! while the leader was elsewhere has no belief to gain, and a new one gains only as much
//! as its position is more likely the leader's than anyone's.

use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};
use std::collections::BTreeMap;

/// Most other unseen people remembered.
const MAX_OTHERS_UNSEEN: usize = 32;

/// Where the unseen leader could be: a constant-velocity Gaussian over [x, y, vx, vy].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Unseen {
    pub(crate) state: Vector4<f64>,
    pub(crate) covariance: Matrix4<f64>,
}

/// The belief.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct LeaderBelief {
    /// Belief per live track id.
    per_track: BTreeMap<u64, f64>,
    /// Belief that the leader is in no track.
    unseen: f64,
    /// Where the unseen leader could be, once there was a leader to lose.
    unseen_at: Option<Unseen>,
    /// Whether a leader was ever elected (before that nobody is the leader).
    elected: bool,
    /// The other people whose confirmed tracks were dropped, where they could be, each
    /// with the probability that they are someone other than the leader.
    others_unseen: Vec<(f64, Unseen)>,
}

/// The density at `position` (with its own `covariance`) of someone unseen at `u`.
fn density_under(u: &Unseen, position: &Vector2<f64>, covariance: &Matrix2<f64>) -> f64 {
    let s = u.covariance.fixed_view::<2, 2>(0, 0) + covariance;
    let Some(chol) = s.cholesky() else {
        return 0.0;
    };
    let d = position - u.state.fixed_rows::<2>(0);
    let m = d.dot(&(chol.inverse() * d));
    let det = s.determinant().max(1e-12);
    (-0.5 * m).exp() / (2.0 * std::f64::consts::PI * det.sqrt())
}

impl LeaderBelief {
    /// Whether a leader was ever elected.
    pub(crate) fn elected(&self) -> bool {
        self.elected
    }

    /// The belief that track `id` is the leader.
    pub(crate) fn of(&self, id: u64) -> f64 {
        self.per_track.get(&id).copied().unwrap_or(0.0)
    }

    /// Makes track `id` the leader for certain (the bootstrap's election, or an external
    /// choice).
    pub(crate) fn elect(&mut self, id: u64) {
        self.per_track.clear();
        self.per_track.insert(id, 1.0);
        self.unseen = 0.0;
        self.unseen_at = None;
        self.others_unseen.clear();
        self.elected = true;
    }

    /// The track holding at least `min_belief`, if one does.
    pub(crate) fn leader(&self, min_belief: f64) -> Option<u64> {
        self.per_track
            .iter()
            .filter(|(_, b)| **b >= min_belief)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(id, _)| *id)
    }

    /// Tracks `a` and `b` may have swapped people with probability `p`.
    pub(crate) fn swap(&mut self, a: u64, b: u64, p: f64) {
        if !self.elected || p.is_nan() || p <= 0.0 {
            return;
        }
        let p = p.min(1.0);
        let (ba, bb) = (self.of(a), self.of(b));
        if ba + bb <= 0.0 {
            return;
        }
        self.per_track.insert(a, (1.0 - p) * ba + p * bb);
        self.per_track.insert(b, (1.0 - p) * bb + p * ba);
    }

    /// A camera detection on track `id` whose recogniser says it is the leader with
    /// probability `q` (already clamped away from 0 and 1), weighed by `weight`.
    pub(crate) fn appearance(&mut self, id: u64, q: f64, weight: f64) {
        if !self.elected || !self.per_track.contains_key(&id) {
            return;
        }
        let yes = q.powf(weight);
        let no = (1.0 - q).powf(weight);
        for (track, b) in self.per_track.iter_mut() {
            *b *= if *track == id { yes } else { no };
        }
        self.unseen *= no;
        self.normalise();
    }

    /// Track `id` was dropped with its last state: its belief goes to the unseen leader,
    /// whose Gaussian becomes the belief-weighted mixture of the two, moment-matched.
    pub(crate) fn drop_track(&mut self, id: u64, state: Vector4<f64>, covariance: Matrix4<f64>) {
        let b = self.per_track.remove(&id).unwrap_or(0.0);
        if b <= 0.0 {
            return;
        }
        let merged = match self.unseen_at {
            Some(u) if self.unseen > 0.0 => {
                let (wa, wb) = (self.unseen / (self.unseen + b), b / (self.unseen + b));
                let mean = u.state * wa + state * wb;
                let da = u.state - mean;
                let db = state - mean;
                Unseen {
                    state: mean,
                    covariance: (u.covariance + da * da.transpose()) * wa
                        + (covariance + db * db.transpose()) * wb,
                }
            }
            _ => Unseen { state, covariance },
        };
        self.unseen += b;
        self.unseen_at = Some(merged);
    }

    /// A confirmed track was dropped with its last state: with probability `not_leader` it
    /// was someone other than the leader, who may reappear near where they were lost.
    pub(crate) fn lost_someone(
        &mut self,
        not_leader: f64,
        state: Vector4<f64>,
        covariance: Matrix4<f64>,
    ) {
        if !self.elected || not_leader.is_nan() || not_leader <= 0.0 {
            return;
        }
        if self.others_unseen.len() >= MAX_OTHERS_UNSEEN {
            self.others_unseen.remove(0);
        }
        self.others_unseen
            .push((not_leader.min(1.0), Unseen { state, covariance }));
    }

    /// Moves the unseen leader's Gaussian on by the constant-velocity model, its position
    /// spread capped at `max_sigma_m`.
    pub(crate) fn predict_unseen(&mut self, dt: f64, q: f64, max_sigma_m: f64) {
        if dt.is_nan() || dt <= 0.0 {
            return;
        }
        self.predict_others(dt, q, max_sigma_m);
        let Some(u) = self.unseen_at.as_mut() else {
            return;
        };
        let spread = u.covariance.fixed_view::<2, 2>(0, 0).trace() * 0.5;
        if spread >= max_sigma_m * max_sigma_m {
            // Someone waiting unseen is not walking on forever: past the cap the position
            // stays where it spread to and the speed is forgotten.
            for i in 0..4 {
                for j in 0..4 {
                    if i >= 2 || j >= 2 {
                        u.covariance[(i, j)] = 0.0;
                    }
                }
            }
            u.state[2] = 0.0;
            u.state[3] = 0.0;
            return;
        }
        let a = crate::filter::CvKalman::transition(dt);
        u.state = a * u.state;
        u.covariance =
            a * u.covariance * a.transpose() + crate::filter::CvKalman::process_noise(dt, q);
    }

    /// Moves the other unseen people on by the constant-velocity model; one whose position
    /// spread passes `max_sigma_m` could be anywhere and is forgotten.
    fn predict_others(&mut self, dt: f64, q: f64, max_sigma_m: f64) {
        let a = crate::filter::CvKalman::transition(dt);
        let noise = crate::filter::CvKalman::process_noise(dt, q);
        for (_, o) in &mut self.others_unseen {
            o.state = a * o.state;
            o.covariance = a * o.covariance * a.transpose() + noise;
        }
        self.others_unseen.retain(|(w, o)| {
            *w > 1e-3
                && o.covariance.fixed_view::<2, 2>(0, 0).trace() * 0.5 < max_sigma_m * max_sigma_m
        });
    }

    /// Moves the unseen leader's Gaussian on as someone asked to wait
    /// ([`super::waiting_model`]).
    pub(crate) fn wait_unseen(&mut self, dt: f64, p: &super::PeopleTrackerParams) {
        if dt.is_nan() || dt <= 0.0 {
            return;
        }
        self.predict_others(dt, p.acceleration_psd_m2_s3, p.unseen_leader_max_sigma_m);
        let Some(u) = self.unseen_at.as_mut() else {
            return;
        };
        let (a, q) = super::waiting_model(dt, p);
        u.state = a * u.state;
        u.covariance = a * u.covariance * a.transpose() + q;
    }

    /// The tracks confirmed this scan, each `(id, position, position covariance)`: each may
    /// be the unseen leader reappearing (density b_∅·N(x) under the unseen leader's
    /// Gaussian) or someone or something new (density `new_density_per_m2`), and at most
    /// one of them is the leader. The posterior over "an existing track", "still unseen" and "born k" is
    /// 1 − b_∅ : b_∅ : b_∅·N_k/β, normalised.
    pub(crate) fn births(
        &mut self,
        born: &[(u64, Vector2<f64>, Matrix2<f64>)],
        new_density_per_m2: f64,
    ) {
        for (id, _, _) in born {
            self.per_track.entry(*id).or_insert(0.0);
        }
        if !self.elected || born.is_empty() {
            return;
        }
        let unseen_at = self.unseen_at.filter(|_| self.unseen > 0.0);
        let mut consumed = vec![0.0; self.others_unseen.len()];
        let ratios: Vec<f64> = born
            .iter()
            .map(|(_, position, covariance)| {
                let leader = unseen_at.map_or(0.0, |u| density_under(&u, position, covariance));
                let others: Vec<f64> = self
                    .others_unseen
                    .iter()
                    .map(|(w, o)| w * density_under(o, position, covariance))
                    .collect();
                let someone_else = new_density_per_m2 + others.iter().sum::<f64>();
                for (c, o) in consumed.iter_mut().zip(&others) {
                    *c += o / (someone_else + self.unseen * leader);
                }
                leader / someone_else
            })
            .collect();
        for ((w, _), c) in self.others_unseen.iter_mut().zip(consumed) {
            *w *= (1.0 - c).max(0.0);
        }
        if unseen_at.is_none() {
            return;
        }
        let z = 1.0 + self.unseen * ratios.iter().sum::<f64>();
        for b in self.per_track.values_mut() {
            *b /= z;
        }
        for ((id, _, _), ratio) in born.iter().zip(&ratios) {
            *self.per_track.entry(*id).or_insert(0.0) += self.unseen * ratio / z;
        }
        self.unseen /= z;
    }

    /// Track `from` turned out to be the same person as track `into`: its belief joins it.
    pub(crate) fn absorb(&mut self, into: u64, from: u64) {
        let b = self.per_track.remove(&from).unwrap_or(0.0);
        *self.per_track.entry(into).or_insert(0.0) += b;
    }

    /// Forgets a track that never carried belief (a tentative track that died).
    pub(crate) fn forget(&mut self, id: u64) {
        if self.per_track.get(&id).is_some_and(|b| *b <= 0.0) {
            self.per_track.remove(&id);
        }
    }

    fn normalise(&mut self) {
        let total: f64 = self.per_track.values().sum::<f64>() + self.unseen;
        if total > 0.0 && total.is_finite() {
            for b in self.per_track.values_mut() {
                *b /= total;
            }
            self.unseen /= total;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(x: f64, y: f64) -> Vector4<f64> {
        Vector4::new(x, y, 0.0, 0.0)
    }

    #[test]
    fn a_swap_exchanges_belief_by_its_probability_and_keeps_the_total() {
        let mut b = LeaderBelief::default();
        b.elect(1);
        b.births(
            &[(2, Vector2::new(1.0, 0.0), Matrix2::identity() * 0.01)],
            0.003,
        );
        b.swap(1, 2, 0.3);
        assert!((b.of(1) - 0.7).abs() < 1e-12 && (b.of(2) - 0.3).abs() < 1e-12);
        assert_eq!(b.leader(0.5), Some(1));
    }

    #[test]
    fn appearance_on_look_alikes_does_not_move_belief_between_them() {
        let mut b = LeaderBelief::default();
        b.elect(1);
        b.births(
            &[(2, Vector2::new(3.0, 0.0), Matrix2::identity() * 0.01)],
            0.003,
        );
        b.swap(1, 2, 0.4);
        b.appearance(1, 0.9, 1.0);
        b.appearance(2, 0.9, 1.0);
        assert!((b.of(1) - 0.6).abs() < 1e-9, "{}", b.of(1));
        // Evidence on one of them alone moves belief to it.
        b.appearance(2, 0.9, 1.0);
        assert!(b.of(2) > b.of(1));
    }

    #[test]
    fn a_dropped_leader_is_unseen_and_reappears_only_where_they_could_be() {
        let mut b = LeaderBelief::default();
        b.elect(1);
        b.drop_track(1, state(5.0, 0.0), Matrix4::identity() * 0.04);
        assert_eq!(b.leader(0.5), None);
        assert!((b.unseen - 1.0).abs() < 1e-12);
        // Someone new 3 m away from where the leader was is someone new.
        b.births(
            &[(2, Vector2::new(8.0, 0.0), Matrix2::identity() * 0.01)],
            0.003,
        );
        assert!(b.of(2) < 1e-6, "{}", b.of(2));
        // Someone right where the leader was hidden is the leader.
        b.births(
            &[(3, Vector2::new(5.1, 0.0), Matrix2::identity() * 0.01)],
            0.003,
        );
        assert!(b.of(3) > 0.9, "{}", b.of(3));
        assert_eq!(b.leader(0.5), Some(3));
    }

    #[test]
    fn someone_reappearing_where_another_person_was_lost_is_likelier_them_than_the_leader() {
        // The leader and a companion half a metre beside them went out of sight together;
        // someone is confirmed again where the companion was.
        let lost_together = || {
            let mut b = LeaderBelief::default();
            b.elect(1);
            b.drop_track(1, state(5.0, 0.0), Matrix4::identity() * 0.04);
            b
        };
        let reappearing = [(3, Vector2::new(5.0, 0.6), Matrix2::identity() * 0.01)];
        let mut leader_alone = lost_together();
        leader_alone.births(&reappearing, 0.003);
        let mut with_companion = lost_together();
        with_companion.lost_someone(1.0, state(5.0, 0.6), Matrix4::identity() * 0.04);
        with_companion.births(&reappearing, 0.003);
        assert!(leader_alone.of(3) > 0.5, "{}", leader_alone.of(3));
        assert!(with_companion.of(3) < 0.3, "{}", with_companion.of(3));
        // The companion is accounted for: the leader reappearing next is the leader.
        with_companion.births(
            &[(4, Vector2::new(5.0, 0.0), Matrix2::identity() * 0.01)],
            0.003,
        );
        assert!(with_companion.of(4) > 0.5, "{}", with_companion.of(4));
    }

    #[test]
    fn other_lost_people_are_forgotten_once_they_could_be_anywhere() {
        let mut b = LeaderBelief::default();
        b.elect(1);
        b.lost_someone(1.0, state(2.0, 0.0), Matrix4::identity() * 0.04);
        assert_eq!(b.others_unseen.len(), 1);
        for _ in 0..200 {
            b.predict_unseen(0.1, 1.0, 2.0);
        }
        assert!(b.others_unseen.is_empty());
    }

    #[test]
    fn the_unseen_leader_spreads_and_forgets_their_speed_at_the_cap() {
        let mut b = LeaderBelief::default();
        b.elect(1);
        let mut walking = state(0.0, 0.0);
        walking[2] = 1.0;
        b.drop_track(1, walking, Matrix4::identity() * 0.01);
        for _ in 0..100 {
            b.predict_unseen(0.1, 1.0, 2.0);
        }
        let u = b.unseen_at.unwrap();
        assert_eq!(u.state[2], 0.0);
        let sigma = (u.covariance[(0, 0)]).sqrt();
        assert!(sigma > 2.0 && sigma < 3.0, "{sigma}");
    }

    #[test]
    fn before_any_election_nothing_moves() {
        let mut b = LeaderBelief::default();
        b.births(&[(1, Vector2::new(0.0, 0.0), Matrix2::identity())], 0.003);
        b.appearance(1, 0.95, 1.0);
        assert_eq!(b.leader(0.5), None);
        assert!(!b.elected());
    }
}
