//! The guessed walk across a stretch where no sensor saw the leader.
//!
//! When the leader comes back into sight after a loss, or after a coast whose predictions
//! missed, the path has a hole between the last footstep it recorded and the new one. A
//! walking person cannot change heading on the spot, so a guess that uses what was seen
//! is the smoothest curve leaving the old footstep along the heading the leader walked
//! there and reaching the new one along the heading they walk now: the G1 Hermite
//! clothoid between the two (Bertolazzi & Frego's fit, `footsteps_path`). A straight
//! chord is that curve only when both headings point along it; when the leader turned
//! while hidden, the chord cuts the corner, and a robot that stops on it waits beside the
//! footsteps, not on them.
//!
//! The guesses are tried in order and the first one the robot could drive is kept, since
//! the leader's own walk is one (the paper's premise: the human finds the safe way):
//! - one turn, to one side (end headings on opposite sides of the chord): the clothoid,
//!   then the chord;
//! - an S (both headings on the same side: two turns, which could lie anywhere along the
//!   hidden stretch, and the chord is the middle of them all): the chord, then the
//!   clothoid — a leader who wove round a pillar on the chord's line;
//! - a leader found standing (no heading now): the circular arc leaving along the heading
//!   they walked with when lost (the G1 clothoid to the mirrored heading), the least
//!   turning walk that reaches them, then the chord;
//! - a clothoid that is no plausible walk (an end heading more than [`MAX_END_TURN_RAD`]
//!   off the chord: the person walked away and came back; or longer than
//!   [`MAX_LENGTH_OVER_CHORD`] chords), or no heading where they were lost: the chord.
//!
//! "Could drive" means every point of the guess is at least the clearance the caller
//! asks (the safety corridor's half-width) from the map's walls; with no map every guess
//! is. When no guess is, the preferred one cannot be the leader's walk and the other is
//! kept (the safety corridor still stops the robot for whatever its scans show on the
//! way: a leader who wove round a pillar on the chord's line and turned behind it leaves
//! an S that the robot follows up to the pillar, on the footsteps, and no further).

use footsteps_core::Point2;
use footsteps_path::fit_g1;
use std::f64::consts::FRAC_PI_2;

/// Largest angle (rad) between an end heading and the chord for the clothoid to count as
/// one walk: 90°, a leader who walked across the chord's direction at most.
pub const MAX_END_TURN_RAD: f64 = FRAC_PI_2;
/// Longest clothoid, in chord lengths, kept as a guess (a 90°/90° turn is ≈ 1.3).
pub const MAX_LENGTH_OVER_CHORD: f64 = 1.5;

/// What a bridge was made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BridgeShape {
    /// The clothoid tangent to the leader's heading at both ends.
    Clothoid,
    /// The straight chord.
    Straight,
}

/// How many bridges of each shape were laid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BridgeCounts {
    /// Clothoids tangent to the leader's heading at both ends.
    pub clothoid: usize,
    /// Straight chords.
    pub straight: usize,
}

impl BridgeCounts {
    /// Counts one bridge of `shape`.
    pub fn count(&mut self, shape: BridgeShape) {
        match shape {
            BridgeShape::Clothoid => self.clothoid += 1,
            BridgeShape::Straight => self.straight += 1,
        }
    }
}

/// The two ends of a hidden stretch and what is known of the leader's heading there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HiddenStretch {
    /// The path's last footstep.
    pub from: Point2,
    /// The leader's heading there (rad), if they were walking.
    pub from_heading: Option<f64>,
    /// Where the leader was seen again.
    pub to: Point2,
    /// The heading they walk with now (rad), if known.
    pub to_heading: Option<f64>,
}

/// Positions about `step` m apart along the guessed walk across `stretch`, both ends
/// excluded (`from` is on the path already and `to` is the measurement that follows), and
/// the shape used. `clearance` gives a point's distance (m) from the nearest wall; a
/// guess counts as drivable when it stays `min_clearance_m` away from every wall.
pub fn hidden_walk(
    stretch: &HiddenStretch,
    step: f64,
    clearance: impl Fn(Point2) -> f64,
    min_clearance_m: f64,
) -> (Vec<Point2>, BridgeShape) {
    let HiddenStretch { from, to, .. } = *stretch;
    let chord = from.distance(to);
    if !(step > 0.0 && chord > 2.0 * step) {
        return (Vec::new(), BridgeShape::Straight);
    }
    let count = (chord / step).floor() as usize;
    let straight: Vec<Point2> = (1..count)
        .map(|k| from + (to - from) * (k as f64 / count as f64))
        .collect();
    let mut guesses = vec![(straight, BridgeShape::Straight)];
    if let Some((curve, one_turn)) = clothoid_walk(stretch, step) {
        let at = if one_turn { 0 } else { 1 };
        guesses.insert(at, (curve, BridgeShape::Clothoid));
    }
    let min_clearances: Vec<f64> = guesses
        .iter()
        .map(|(points, _)| {
            points
                .iter()
                .map(|p| clearance(*p))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let chosen = min_clearances
        .iter()
        .position(|c| *c >= min_clearance_m)
        // None is drivable: the preferred guess cannot be the leader's walk (the leader
        // walked where the robot fits), so the alternative is kept.
        .unwrap_or(min_clearances.len() - 1);
    guesses.swap_remove(chosen)
}

/// The clothoid's interior points and whether it is one turn, or `None` when it is no
/// plausible walk.
fn clothoid_walk(stretch: &HiddenStretch, step: f64) -> Option<(Vec<Point2>, bool)> {
    let h0 = stretch.from_heading?;
    let HiddenStretch { from, to, .. } = *stretch;
    let chord_angle = (to - from).angle();
    // A leader found standing gives no heading: the least-turning walk from the known
    // one is the circular arc, which meets the chord at the mirrored angle.
    let h1 = stretch.to_heading.unwrap_or(2.0 * chord_angle - h0);
    let off0 = footsteps_core::wrap_angle(h0 - chord_angle);
    let off1 = footsteps_core::wrap_angle(h1 - chord_angle);
    if off0.abs() > MAX_END_TURN_RAD || off1.abs() > MAX_END_TURN_RAD {
        return None;
    }
    let segment = fit_g1(from, h0, to, h1).ok()?.segment;
    if segment.length.is_nan() || segment.length > MAX_LENGTH_OVER_CHORD * from.distance(to) {
        return None;
    }
    let count = (segment.length / step).floor() as usize;
    let points: Vec<Point2> = (1..count)
        .map(|k| segment.point_at(segment.length * k as f64 / count as f64))
        .collect();
    let one_turn = off0 * off1 <= 0.0;
    points
        .iter()
        .all(|p| p.is_finite())
        .then_some((points, one_turn))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const OPEN: fn(Point2) -> f64 = |_| f64::INFINITY;

    fn stretch(from: Point2, h0: Option<f64>, to: Point2, h1: Option<f64>) -> HiddenStretch {
        HiddenStretch {
            from,
            from_heading: h0,
            to,
            to_heading: h1,
        }
    }

    /// Lost at (0, 0.5) walking north, found at (−1.5, 2) walking west.
    fn north_then_west() -> HiddenStretch {
        stretch(
            Point2::new(0.0, 0.5),
            Some(FRAC_PI_2),
            Point2::new(-1.5, 2.0),
            Some(PI),
        )
    }

    /// The distance field of a round pillar.
    fn round_pillar(centre: Point2, radius: f64) -> impl Fn(Point2) -> f64 {
        move |p: Point2| p.distance(centre) - radius
    }

    fn farthest_from_chord(points: &[Point2], from: Point2, to: Point2) -> f64 {
        let d = (to - from) * (1.0 / from.distance(to));
        points
            .iter()
            .map(|p| {
                let v = *p - from;
                (v.x * d.y - v.y * d.x).abs()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn headings_along_the_chord_give_the_straight_line() {
        let from = Point2::new(0.0, 0.0);
        let to = Point2::new(3.0, 0.0);
        let (points, shape) = hidden_walk(&stretch(from, Some(0.0), to, Some(0.0)), 0.1, OPEN, 0.3);
        assert_eq!(shape, BridgeShape::Clothoid);
        assert_eq!(points.len(), 29);
        assert!(farthest_from_chord(&points, from, to) < 1e-9);
        for pair in points.windows(2) {
            assert!((pair[0].distance(pair[1]) - 0.1).abs() < 1e-9);
        }
    }

    #[test]
    fn a_turn_made_out_of_sight_is_bridged_round_the_corner() {
        // Walking north, then west along y = 2 after a corner at (0, 2): lost at (0, 0.5),
        // found at (−1.5, 2). The chord passes 1.06 m from the corner; the clothoid,
        // tangent to both legs, is here the quarter circle round (−1.5, 0.5), 0.62 m.
        let corner_turn = north_then_west();
        let (from, to) = (corner_turn.from, corner_turn.to);
        let (points, shape) = hidden_walk(&corner_turn, 0.1, OPEN, 0.3);
        assert_eq!(shape, BridgeShape::Clothoid);
        let corner = Point2::new(0.0, 2.0);
        let nearest_to_corner = points
            .iter()
            .map(|p| p.distance(corner))
            .fold(f64::INFINITY, f64::min);
        let chord_to_corner = 1.5 / 2f64.sqrt();
        let arc_to_corner = 1.5 * 2f64.sqrt() - 1.5;
        assert!(
            (nearest_to_corner - arc_to_corner).abs() < 0.01 && arc_to_corner < chord_to_corner,
            "{nearest_to_corner} m from the corner"
        );
        let centre = Point2::new(-1.5, 0.5);
        assert!(
            points
                .iter()
                .all(|p| (p.distance(centre) - 1.5).abs() < 1e-9)
        );
        // It leaves north and arrives heading west.
        assert!(points[0].y - from.y > 0.09 && (points[0].x - from.x).abs() < 0.01);
        let last = points[points.len() - 1];
        assert!(last.x - to.x > 0.09 && (last.y - to.y).abs() < 0.01);
    }

    #[test]
    fn a_turn_through_a_wall_falls_back_to_the_chord() {
        // A wall along x = 0.2 (the corner's outside): the clothoid comes within 0.3 m.
        let wall = |p: Point2| 0.2 - p.x;
        let (_, shape) = hidden_walk(&north_then_west(), 0.1, wall, 0.3);
        assert_eq!(shape, BridgeShape::Straight);
    }

    #[test]
    fn an_s_bend_gets_the_chord_unless_the_chord_is_blocked() {
        // Leaving 20° left of the chord and arriving 60° left of it: two turns, an S.
        let from = Point2::new(0.0, 0.0);
        let to = Point2::new(4.0, 0.0);
        let s_bend = stretch(from, Some(20f64.to_radians()), to, Some(60f64.to_radians()));
        let (points, shape) = hidden_walk(&s_bend, 0.1, OPEN, 0.3);
        assert_eq!(shape, BridgeShape::Straight);
        assert!(farthest_from_chord(&points, from, to) < 1e-12);
        // A pillar of radius 0.1 m on the chord at x = 2: the leader wove round it. The S
        // has room, the chord has none.
        let pillar = round_pillar(Point2::new(2.0, 0.0), 0.1);
        let (points, shape) = hidden_walk(&s_bend, 0.1, &pillar, 0.1);
        assert_eq!(shape, BridgeShape::Clothoid);
        assert!(points.iter().all(|p| pillar(*p) >= 0.1));
    }

    #[test]
    fn with_every_guess_too_close_the_alternative_is_kept() {
        let from = Point2::new(0.0, 0.0);
        let to = Point2::new(4.0, 0.0);
        // Walls 0.25 m from the chord: nothing here leaves the 1 m asked for.
        let narrow = |p: Point2| 0.25 - p.y.abs();
        // One turn: the clothoid is preferred, so the chord is kept.
        let one_turn = stretch(from, Some(0.3), to, Some(-0.3));
        assert_eq!(
            hidden_walk(&one_turn, 0.1, narrow, 1.0).1,
            BridgeShape::Straight
        );
        // An S: the chord is preferred, so the clothoid is kept.
        let s_bend = stretch(from, Some(0.3), to, Some(0.5));
        assert_eq!(
            hidden_walk(&s_bend, 0.1, narrow, 1.0).1,
            BridgeShape::Clothoid
        );
    }

    #[test]
    fn a_leader_who_came_back_the_other_way_gets_the_chord() {
        let from = Point2::new(0.0, 0.0);
        let to = Point2::new(2.0, 0.0);
        // Walked east when lost, walks west when found: they turned round somewhere ahead.
        let (points, shape) = hidden_walk(&stretch(from, Some(0.0), to, Some(PI)), 0.1, OPEN, 0.3);
        assert_eq!(shape, BridgeShape::Straight);
        assert!(farthest_from_chord(&points, from, to) < 1e-12);
        // Heading unknown: also the chord.
        let (_, shape) = hidden_walk(&stretch(from, None, to, Some(0.0)), 0.1, OPEN, 0.3);
        assert_eq!(shape, BridgeShape::Straight);
    }

    #[test]
    fn a_leader_found_standing_gets_the_arc_from_their_last_heading() {
        // Lost walking east at the origin, found standing at (1, 1): the quarter circle
        // round (0, 1), tangent to the east at the start.
        let from = Point2::new(0.0, 0.0);
        let to = Point2::new(1.0, 1.0);
        let (points, shape) = hidden_walk(&stretch(from, Some(0.0), to, None), 0.05, OPEN, 0.3);
        assert_eq!(shape, BridgeShape::Clothoid);
        let centre = Point2::new(0.0, 1.0);
        for p in &points {
            assert!((p.distance(centre) - 1.0).abs() < 1e-9, "{p:?}");
        }
        assert!(points[0].y < 0.01 && points[0].x > 0.0, "{:?}", points[0]);
        // Found standing straight ahead: the chord itself.
        let ahead = Point2::new(2.0, 0.0);
        let (points, _) = hidden_walk(&stretch(from, Some(0.0), ahead, None), 0.1, OPEN, 0.3);
        assert!(farthest_from_chord(&points, from, ahead) < 1e-9);
    }

    #[test]
    fn a_turn_longer_than_the_limit_gets_the_chord() {
        // 89° off the chord at both ends, one turn: a near half circle, π/2 ≈ 1.57 chords.
        let from = Point2::new(0.0, 0.0);
        let to = Point2::new(2.0, 0.0);
        let h = 89f64.to_radians();
        let (_, shape) = hidden_walk(&stretch(from, Some(h), to, Some(-h)), 0.1, OPEN, 0.3);
        assert_eq!(shape, BridgeShape::Straight);
        let (_, shape) = hidden_walk(
            &stretch(from, Some(0.5 * h), to, Some(-0.5 * h)),
            0.1,
            OPEN,
            0.3,
        );
        assert_eq!(shape, BridgeShape::Clothoid);
    }

    #[test]
    fn a_short_gap_needs_no_bridge() {
        let short = stretch(
            Point2::new(0.0, 0.0),
            Some(0.0),
            Point2::new(0.15, 0.0),
            Some(0.0),
        );
        assert!(hidden_walk(&short, 0.1, OPEN, 0.3).0.is_empty());
    }
}
