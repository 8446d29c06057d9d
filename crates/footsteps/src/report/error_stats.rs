//! Following error: how far the robot strays from the leader's footsteps.
//!
//! The error of a robot position is its distance to the nearest point of the leader's
//! true trajectory (a polyline of ground-truth samples). It is what the paper's ±25 cm
//! figure measures: the robot is meant to walk *where the leader walked*, not behind the
//! leader's current position.

use footsteps_core::Point2;
use serde::Serialize;

/// How far (m) the robot must have gone from where it started before it counts as
/// following: the following error is only defined from then on.
pub const ROBOT_MOVED_M: f64 = 0.05;

/// Distance from `point` to the polyline `footsteps` (∞ for an empty polyline).
///
/// `hint` is the segment index found for the previous query; the search starts with a
/// window around it (a forward-moving robot finds its segment there), and the rest of
/// the polyline is then checked exactly but cheaply: a segment whose bounding box is
/// already farther than the best distance is skipped without computing its distance.
pub fn distance_to_polyline(point: Point2, footsteps: &[Point2], hint: &mut usize) -> f64 {
    match footsteps.len() {
        0 => return f64::INFINITY,
        1 => return point.distance(footsteps[0]),
        _ => {}
    }
    let segments = footsteps.len() - 1;
    let start = (*hint).min(segments - 1);
    // A window wide enough to cover the robot's lag behind the leader on a corridor
    // that doubles back; the pruned scan below catches anything outside it.
    let window = 400usize;
    let lo = start.saturating_sub(window);
    let hi = (start + window).min(segments);
    let (mut best_sq, mut best_i) = (f64::INFINITY, start);
    for i in lo..hi {
        let d_sq = squared_distance_to_segment(point, footsteps[i], footsteps[i + 1]);
        if d_sq < best_sq {
            best_sq = d_sq;
            best_i = i;
        }
    }
    for i in (0..lo).chain(hi..segments) {
        let (a, b) = (footsteps[i], footsteps[i + 1]);
        let dx = (a.x.min(b.x) - point.x)
            .max(point.x - a.x.max(b.x))
            .max(0.0);
        let dy = (a.y.min(b.y) - point.y)
            .max(point.y - a.y.max(b.y))
            .max(0.0);
        if dx * dx + dy * dy >= best_sq {
            continue;
        }
        let d_sq = squared_distance_to_segment(point, a, b);
        if d_sq < best_sq {
            best_sq = d_sq;
            best_i = i;
        }
    }
    *hint = best_i;
    best_sq.sqrt()
}

/// Distance from `p` to the segment `a`–`b`.
pub fn distance_to_segment(p: Point2, a: Point2, b: Point2) -> f64 {
    squared_distance_to_segment(p, a, b).sqrt()
}

/// Squared distance from `p` to the segment `a`–`b` (comparisons need no square root).
fn squared_distance_to_segment(p: Point2, a: Point2, b: Point2) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 == 0.0 {
        0.0
    } else {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    };
    (p - (a + ab * t)).norm_squared()
}

/// Summary statistics of a sample of errors (m); `None` where there was no sample, so an
/// unscored run can never read as a perfect one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorStats {
    /// Number of samples.
    pub samples: usize,
    /// Root mean square (m).
    pub rms_m: Option<f64>,
    /// 95th percentile (nearest rank, m).
    pub p95_m: Option<f64>,
    /// Maximum (m).
    pub max_m: Option<f64>,
}

impl ErrorStats {
    /// Statistics of `errors`; every statistic `None` for an empty sample. Non-finite
    /// values are counted as samples and make every statistic non-finite, so they cannot
    /// hide.
    pub fn from_errors(errors: &[f64]) -> Self {
        if errors.is_empty() {
            return Self {
                samples: 0,
                rms_m: None,
                p95_m: None,
                max_m: None,
            };
        }
        if errors.iter().any(|e| !e.is_finite()) {
            return Self {
                samples: errors.len(),
                rms_m: Some(f64::NAN),
                p95_m: Some(f64::NAN),
                max_m: Some(f64::NAN),
            };
        }
        let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
        let mut sorted = errors.to_vec();
        sorted.sort_by(f64::total_cmp);
        let rank = ((0.95 * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
        Self {
            samples: errors.len(),
            rms_m: Some(rms),
            p95_m: Some(sorted[rank - 1]),
            max_m: Some(sorted[sorted.len() - 1]),
        }
    }
}

/// A length for people: `0.123 m` to three decimals, or `–` where nothing was measured.
pub fn metres_or_dash(value: Option<f64>) -> String {
    value.map_or_else(|| "–".to_string(), |v| format!("{v:.3} m"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_to_an_l_shaped_polyline() {
        let path = [
            Point2::new(0.0, 0.0),
            Point2::new(10.0, 0.0),
            Point2::new(10.0, 10.0),
        ];
        let mut hint = 0;
        assert!(
            (distance_to_polyline(Point2::new(5.0, 0.3), &path, &mut hint) - 0.3).abs() < 1e-12
        );
        assert_eq!(hint, 0);
        // Inside the corner: nearer the second leg.
        assert!(
            (distance_to_polyline(Point2::new(9.0, 5.0), &path, &mut hint) - 1.0).abs() < 1e-12
        );
        assert_eq!(hint, 1);
        // Cutting the corner is an error the metric must see.
        assert!(
            (distance_to_polyline(Point2::new(9.0, 1.0), &path, &mut hint) - 1.0).abs() < 1e-12
        );
        assert_eq!(
            distance_to_polyline(Point2::ORIGIN, &[], &mut hint),
            f64::INFINITY
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha, ..Default::default() })]

        /// The windowed, pruned search finds the same distance as checking every segment,
        /// whatever the hint, on walks long enough to leave the window (1000 segments).
        #[test]
        fn pruned_search_equals_brute_force(
            steps in proptest::collection::vec((-0.3..0.3f64, -0.3..0.3f64), 1000..1200),
            queries in proptest::collection::vec((-8.0..8.0f64, -8.0..8.0f64), 1..20),
            start_hint in 0usize..2000,
        ) {
            let mut walk = vec![Point2::ORIGIN];
            for (dx, dy) in steps {
                let last = walk[walk.len() - 1];
                walk.push(Point2::new(last.x + dx, last.y + dy));
            }
            let mut hint = start_hint;
            for (x, y) in queries {
                let p = Point2::new(x, y);
                let brute = walk
                    .windows(2)
                    .map(|w| distance_to_segment(p, w[0], w[1]))
                    .fold(f64::INFINITY, f64::min);
                let fast = distance_to_polyline(p, &walk, &mut hint);
                proptest::prop_assert!((fast - brute).abs() <= 1e-12, "{fast} vs {brute}");
                let at_hint = distance_to_segment(p, walk[hint], walk[hint + 1]);
                proptest::prop_assert!((at_hint - brute).abs() <= 1e-12);
            }
        }
    }

    #[test]
    fn statistics_of_a_known_sample() {
        let errors: Vec<f64> = (1..=100).map(|i| i as f64 / 100.0).collect();
        let s = ErrorStats::from_errors(&errors);
        assert_eq!(s.samples, 100);
        assert!((s.p95_m.unwrap() - 0.95).abs() < 1e-12);
        assert!((s.max_m.unwrap() - 1.0).abs() < 1e-12);
        let rms = (errors.iter().map(|e| e * e).sum::<f64>() / 100.0).sqrt();
        assert!((s.rms_m.unwrap() - rms).abs() < 1e-12);
        assert!(
            ErrorStats::from_errors(&[0.1, f64::NAN])
                .rms_m
                .unwrap()
                .is_nan()
        );
    }

    #[test]
    fn no_samples_is_no_score_not_a_perfect_one() {
        let s = ErrorStats::from_errors(&[]);
        assert_eq!((s.rms_m, s.p95_m, s.max_m), (None, None, None));
        let json = serde_json::to_value(s).unwrap();
        assert!(json["rms_m"].is_null(), "{json}");
        assert_eq!(metres_or_dash(s.rms_m), "–");
    }
}
