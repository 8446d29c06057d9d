//! Whether two confirmed tracks follow one person: a sequential test over scans.
//!
//! Two people's centres are at least a separation apart; two tracks of one person (a
//! body seen as two candidates for a while) lie about the same point. On one scan the
//! difference of two estimates is a Gaussian with their summed covariance, centred on 0
//! if they are one person and on the nearest two-body layout (the same direction, the
//! separation long) if they are two. The log-likelihood ratio of one person against two
//! is summed over scans with a floor at 0 (Page's CUSUM form of Wald's test, so a pair
//! long apart is not barred from ever merging) and the tracks merge once it reaches
//! `merge_log_odds`. One scan's nearness is not enough: after an ambiguous assignment two
//! people's estimates can pass within half a separation of each other for a scan and
//! part again, and merging them hands both beliefs to one person.

use nalgebra::{Matrix2, Vector2};

/// The log-likelihood ratio (nats) of "one person" against "two people at least
/// `separation_m` apart" for the difference `difference` of two estimates whose summed
/// covariance is `covariance`; `None` when the covariance is singular or a value is not
/// finite.
pub(super) fn one_person_log_likelihood_ratio(
    difference: &Vector2<f64>,
    covariance: &Matrix2<f64>,
    separation_m: f64,
) -> Option<f64> {
    let inverse = covariance.try_inverse()?;
    let distance = difference.norm();
    let layout = if distance >= separation_m {
        *difference
    } else if distance > 1e-9 {
        difference * (separation_m / distance)
    } else {
        // Coincident estimates: any direction of the layout is as far.
        Vector2::new(separation_m, 0.0)
    };
    let apart = difference - layout;
    let ratio = 0.5 * (apart.dot(&(inverse * apart)) - difference.dot(&(inverse * difference)));
    ratio.is_finite().then_some(ratio)
}

/// The running evidence that two tracks are one person.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SamePerson {
    /// The two track ids, lower first.
    pub ids: (u64, u64),
    /// The summed log-likelihood ratio (nats, ≥ 0).
    pub log_odds: f64,
}

/// The running evidence of every pair of confirmed tracks that has some.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct DuplicateEvidence {
    pairs: Vec<SamePerson>,
}

impl DuplicateEvidence {
    /// Adds one scan's ratio for tracks `a` and `b` and returns the new sum.
    pub fn add(&mut self, a: u64, b: u64, ratio: f64) -> f64 {
        let ids = (a.min(b), a.max(b));
        match self.pairs.iter().position(|p| p.ids == ids) {
            Some(i) => {
                let sum = (self.pairs[i].log_odds + ratio).max(0.0);
                if sum > 0.0 {
                    self.pairs[i].log_odds = sum;
                } else {
                    self.pairs.swap_remove(i);
                }
                sum
            }
            None if ratio > 0.0 => {
                self.pairs.push(SamePerson {
                    ids,
                    log_odds: ratio,
                });
                ratio
            }
            None => 0.0,
        }
    }

    /// Whether tracks `a` and `b` have any evidence of being one person.
    pub fn has(&self, a: u64, b: u64) -> bool {
        let ids = (a.min(b), a.max(b));
        self.pairs.iter().any(|p| p.ids == ids)
    }

    /// Drops the evidence of every pair with a track that `exists` says is gone.
    pub fn retain_tracks(&mut self, exists: impl Fn(u64) -> bool) {
        self.pairs.retain(|p| exists(p.ids.0) && exists(p.ids.1));
    }

    /// The evidence of the pairs that have some.
    #[cfg(test)]
    pub fn pairs(&self) -> &[SamePerson] {
        &self.pairs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round(sigma_m: f64) -> Matrix2<f64> {
        Matrix2::identity() * (2.0 * sigma_m * sigma_m)
    }

    #[test]
    fn estimates_nearer_each_other_than_half_the_separation_favour_one_person() {
        let c = round(0.05);
        let near = one_person_log_likelihood_ratio(&Vector2::new(0.15, 0.0), &c, 0.4).unwrap();
        let far = one_person_log_likelihood_ratio(&Vector2::new(0.25, 0.0), &c, 0.4).unwrap();
        let half = one_person_log_likelihood_ratio(&Vector2::new(0.0, 0.2), &c, 0.4).unwrap();
        assert!(near > 0.0 && far < 0.0, "{near} {far}");
        assert!(half.abs() < 1e-9, "{half}");
        // By hand: ½ (0.25² − 0.15²) / 0.005 = 4 nats.
        assert!((near - 4.0).abs() < 1e-9, "{near}");
    }

    #[test]
    fn estimates_a_separation_apart_are_two_people_by_their_whole_distance() {
        let c = round(0.1);
        let r = one_person_log_likelihood_ratio(&Vector2::new(0.0, 0.6), &c, 0.4).unwrap();
        assert!((r + 0.5 * 0.36 / 0.02).abs() < 1e-9, "{r}");
        let same = one_person_log_likelihood_ratio(&Vector2::zeros(), &c, 0.4).unwrap();
        assert!((same - 0.5 * 0.16 / 0.02).abs() < 1e-9, "{same}");
    }

    #[test]
    fn a_singular_or_non_finite_covariance_gives_no_ratio() {
        let d = Vector2::new(0.1, 0.0);
        assert!(one_person_log_likelihood_ratio(&d, &Matrix2::zeros(), 0.4).is_none());
        let nan = Matrix2::identity() * f64::NAN;
        assert!(one_person_log_likelihood_ratio(&d, &nan, 0.4).is_none());
    }

    #[test]
    fn evidence_sums_over_scans_and_a_pair_that_parts_starts_again_from_nothing() {
        let mut e = DuplicateEvidence::default();
        assert_eq!(e.add(3, 1, 1.5), 1.5);
        assert_eq!(e.add(1, 3, 1.0), 2.5);
        assert_eq!(e.add(1, 3, -4.0), 0.0);
        assert!(e.pairs().is_empty());
        assert_eq!(e.add(1, 3, -1.0), 0.0);
        assert!(e.pairs().is_empty());
        assert_eq!(e.add(1, 3, 0.5), 0.5);
        assert!(e.has(3, 1) && !e.has(2, 5));
        e.add(2, 5, 1.0);
        e.retain_tracks(|id| id != 5);
        assert_eq!(e.pairs().len(), 1);
        assert_eq!(e.pairs()[0].ids, (1, 3));
    }
}
