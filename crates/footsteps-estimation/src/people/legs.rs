//! Which person each leg of a leg pair belongs to.
//!
//! The clusterer pairs two leg-sized clusters that lie within a body width of each other
//! without knowing who is where. Two people side by side, or one passing close by another,
//! show four legs, and the middle two can lie nearer each other than to their own
//! partners: the pair they make has its centre between the two people, where neither is.
//! A leg lies about its own person's centre with the spread of a single leg
//! (`lidar_single_sigma_m`), so, given the confirmed tracks' predictions, it belongs to the
//! person under whom it is most likely. A pair whose two legs belong to two people who
//! stand at least a body apart is two single legs, one of each; a person's split leg and
//! their other, lone leg then make their own pair.

use nalgebra::{Matrix2, Vector2};
use std::f64::consts::PI;

/// A person's predicted position and its covariance (⟨O⟩).
pub(super) type Prediction = (Vector2<f64>, Matrix2<f64>);

/// The index of the person in `people` under whom `leg` is most likely, among those whose
/// gate (squared Mahalanobis distance `gate_sq`, with the prediction's covariance widened
/// by `leg_variance`) it falls in.
pub(super) fn owner(
    leg: &Vector2<f64>,
    people: &[Prediction],
    leg_variance: f64,
    gate_sq: f64,
) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, (centre, covariance)) in people.iter().enumerate() {
        let s = covariance + Matrix2::identity() * leg_variance;
        let Some(inverse) = s.try_inverse() else {
            continue;
        };
        let innovation = leg - centre;
        let m = innovation.dot(&(inverse * innovation));
        if !m.is_finite() || m > gate_sq {
            continue;
        }
        let density = (-0.5 * m).exp() / (2.0 * PI * s.determinant().max(1e-18).sqrt());
        if best.is_none_or(|(_, b)| density > b) {
            best = Some((i, density));
        }
    }
    best.map(|(i, _)| i)
}

/// Whether the two legs of a pair belong to two different people of `people`: each leg
/// in someone's gate, most likely under a different person, and those two predicted at
/// least `min_separation_m` apart (nearer, they are one person tracked twice, whose legs a
/// split would hand one to each track).
pub(super) fn belong_to_two_people(
    legs: &[Vector2<f64>; 2],
    people: &[Prediction],
    leg_variance: f64,
    gate_sq: f64,
    min_separation_m: f64,
) -> bool {
    match (
        owner(&legs[0], people, leg_variance, gate_sq),
        owner(&legs[1], people, leg_variance, gate_sq),
    ) {
        (Some(a), Some(b)) => a != b && (people[a].0 - people[b].0).norm() >= min_separation_m,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn person(x: f64, y: f64, sigma_m: f64) -> Prediction {
        (
            Vector2::new(x, y),
            Matrix2::identity() * (sigma_m * sigma_m),
        )
    }

    const LEG_VARIANCE: f64 = 0.12 * 0.12;
    const GATE: f64 = 13.8;
    const SEPARATION_M: f64 = 0.4;

    fn split(legs: [Vector2<f64>; 2], people: &[Prediction]) -> bool {
        belong_to_two_people(&legs, people, LEG_VARIANCE, GATE, SEPARATION_M)
    }

    #[test]
    fn the_inner_legs_of_two_people_side_by_side_are_one_of_each() {
        let people = [person(2.0, 0.3, 0.05), person(2.0, -0.3, 0.05)];
        assert!(split(
            [Vector2::new(2.0, 0.15), Vector2::new(2.0, -0.15)],
            &people
        ));
    }

    #[test]
    fn one_person_s_legs_stay_together_beside_someone() {
        let people = [person(2.0, 0.0, 0.05), person(2.0, -0.6, 0.05)];
        assert!(!split(
            [Vector2::new(2.0, 0.15), Vector2::new(2.0, -0.15)],
            &people
        ));
    }

    #[test]
    fn a_precise_track_keeps_its_leg_from_a_vague_one_nearby() {
        // The vague track (someone unseen for a while) reaches both legs, but the leg
        // beside the precise track is far likelier that person's.
        let legs = [Vector2::new(2.0, 0.2), Vector2::new(2.0, -0.15)];
        let people = [person(2.0, 0.35, 0.05), person(2.0, -0.2, 0.4)];
        assert!(split(legs, &people));
        assert!(!split(legs, &[person(2.0, -0.2, 0.4)]));
    }

    #[test]
    fn one_person_tracked_twice_keeps_their_pair() {
        let people = [person(2.0, 0.12, 0.05), person(2.0, -0.12, 0.05)];
        assert!(!split(
            [Vector2::new(2.0, 0.15), Vector2::new(2.0, -0.15)],
            &people
        ));
    }

    #[test]
    fn a_leg_outside_every_gate_belongs_to_no_one() {
        let people = [person(2.0, 0.3, 0.05), person(5.0, 0.0, 0.05)];
        assert!(!split(
            [Vector2::new(2.0, 0.15), Vector2::new(3.5, 0.0)],
            &people
        ));
    }
}
