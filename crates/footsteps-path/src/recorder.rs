//! The first step of §IV-A: keep a leader position only if the leader moved.

use crate::error::PathError;
use footsteps_core::{Point2, Timestamp};
use serde::{Deserialize, Serialize};

/// Settings of the [`Recorder`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RecorderParams {
    /// A position is recorded only if it is farther than this from the last recorded one,
    /// m. Default 0.05: above the leader estimate's jitter when standing, below a step.
    pub min_distance: f64,
}

impl Default for RecorderParams {
    fn default() -> Self {
        Self { min_distance: 0.05 }
    }
}

/// A recorded leader position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimedPoint {
    /// When the leader was there.
    pub stamp: Timestamp,
    /// Where, in the path's frame (the world frame in the pipeline), m.
    pub point: Point2,
}

/// Filters the stream of leader positions so a leader standing still adds nothing.
#[derive(Debug, Clone)]
pub struct Recorder {
    params: RecorderParams,
    last: Option<TimedPoint>,
    seen: usize,
    recorded: usize,
}

impl Recorder {
    /// A recorder; `min_distance` must be finite and non-negative.
    pub fn new(params: RecorderParams) -> Result<Self, PathError> {
        if !(params.min_distance >= 0.0 && params.min_distance.is_finite()) {
            return Err(PathError::InvalidParameter {
                name: "min_distance",
                value: params.min_distance,
                reason: "must be finite and non-negative",
            });
        }
        Ok(Self {
            params,
            last: None,
            seen: 0,
            recorded: 0,
        })
    }

    /// Offers a position: `Ok(Some(_))` if recorded, `Ok(None)` if too close to the last.
    ///
    /// Non-finite positions and stamps not after the last recorded one are errors (the
    /// LOESS needs strictly increasing time); nothing is recorded then.
    pub fn offer(
        &mut self,
        stamp: Timestamp,
        point: Point2,
    ) -> Result<Option<TimedPoint>, PathError> {
        let index = self.seen;
        self.seen += 1;
        if !point.x.is_finite() {
            return Err(PathError::NonFinite {
                what: "x",
                index,
                value: point.x,
            });
        }
        if !point.y.is_finite() {
            return Err(PathError::NonFinite {
                what: "y",
                index,
                value: point.y,
            });
        }
        if let Some(last) = self.last {
            if stamp <= last.stamp {
                return Err(PathError::TimeNotIncreasing {
                    index,
                    previous: last.stamp.as_secs_f64(),
                    value: stamp.as_secs_f64(),
                });
            }
            if point.distance(last.point) <= self.params.min_distance {
                return Ok(None);
            }
        }
        let accepted = TimedPoint { stamp, point };
        self.last = Some(accepted);
        self.recorded += 1;
        Ok(Some(accepted))
    }

    /// The last recorded position.
    pub fn last(&self) -> Option<TimedPoint> {
        self.last
    }

    /// Positions offered so far.
    pub fn offered(&self) -> usize {
        self.seen
    }

    /// Positions recorded so far.
    pub fn recorded(&self) -> usize {
        self.recorded
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_standing_leader_adds_nothing() {
        let mut r = Recorder::new(RecorderParams::default()).expect("params");
        let t = |s: f64| Timestamp::from_secs_f64(s);
        assert!(
            r.offer(t(0.0), Point2::new(0.0, 0.0))
                .expect("first")
                .is_some()
        );
        // Five minutes of 3 cm jitter at 20 Hz.
        for i in 1..6000 {
            let jitter = Point2::new(0.03 * (i as f64).sin(), 0.03 * (i as f64 * 1.7).cos());
            assert!(
                r.offer(t(i as f64 * 0.05), jitter * 0.99)
                    .expect("jitter")
                    .is_none()
            );
        }
        assert_eq!(r.recorded(), 1);
        let p = r
            .offer(t(400.0), Point2::new(0.051, 0.0))
            .expect("step")
            .expect("recorded");
        assert_eq!(p.point, Point2::new(0.051, 0.0));
        assert_eq!(r.recorded(), 2);
    }

    #[test]
    fn bad_input_is_an_error() {
        let mut r = Recorder::new(RecorderParams::default()).expect("params");
        let t = Timestamp::from_secs_f64(1.0);
        r.offer(t, Point2::new(0.0, 0.0)).expect("first");
        assert!(matches!(
            r.offer(t, Point2::new(1.0, 0.0)),
            Err(PathError::TimeNotIncreasing { .. })
        ));
        assert!(matches!(
            r.offer(t.add_secs(1.0), Point2::new(f64::NAN, 0.0)),
            Err(PathError::NonFinite { .. })
        ));
        assert!(Recorder::new(RecorderParams { min_distance: -1.0 }).is_err());
    }
}
