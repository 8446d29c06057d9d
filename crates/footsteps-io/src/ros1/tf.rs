//! A `tf`-like transform buffer: the frame tree of a recording, queried for the
//! transform between any two frames at any time.

use super::geometry::Transform3;
use super::msgs::{TransformStamped, normalize_frame};
use footsteps_core::{Pose2, Timestamp};
use std::collections::BTreeMap;
use thiserror::Error;

/// Parameters of a [`TfBuffer`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TfParams {
    /// How far (s) outside a moving edge's recorded time span a lookup may hold the
    /// nearest sample instead of failing. Default 0.1 s: about one odometry period,
    /// enough for a scan stamped just before the first odometry message. Raise it for
    /// sparse transforms; 0 makes lookups as strict as `tf2`.
    pub max_extrapolation_s: f64,
}

impl Default for TfParams {
    fn default() -> Self {
        Self {
            max_extrapolation_s: 0.1,
        }
    }
}

/// A failed transform lookup.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TfError {
    /// A frame appears in no transform.
    #[error("frame `{frame}` is not in the transform tree (frames: {known})")]
    UnknownFrame {
        /// The frame asked for.
        frame: String,
        /// The known frames, comma-separated, sorted.
        known: String,
    },
    /// Both frames exist but lie in different trees.
    #[error("frames `{target}` and `{source_frame}` are not connected")]
    NotConnected {
        /// The target frame.
        target: String,
        /// The source frame.
        source_frame: String,
    },
    /// The time is outside a moving edge's recorded span by more than the tolerance.
    #[error("transform {parent} -> {child} at {time} is outside its data [{first}, {last}]")]
    Extrapolation {
        /// The edge's parent frame.
        parent: String,
        /// The edge's child frame.
        child: String,
        /// The requested time.
        time: Timestamp,
        /// The edge's first sample.
        first: Timestamp,
        /// The edge's last sample.
        last: Timestamp,
    },
}

#[derive(Debug, Clone)]
struct Edge {
    parent: String,
    /// `parent_from_child` samples sorted by time, one per distinct stamp.
    samples: Vec<(Timestamp, Transform3)>,
    /// Published as static, or never changed: valid at every time.
    is_static: bool,
    constant: bool,
}

impl Edge {
    fn at(&self, child: &str, time: Timestamp, tolerance_s: f64) -> Result<Transform3, TfError> {
        // An edge always holds at least one sample: it is created with one.
        let (first, last) = match (self.samples.first(), self.samples.last()) {
            (Some(a), Some(b)) => (*a, *b),
            _ => return Ok(Transform3::IDENTITY),
        };
        if self.is_static || self.constant {
            return Ok(last.1);
        }
        let too_far = |edge_t: Timestamp| (time.secs_since(edge_t)).abs() > tolerance_s;
        if time <= first.0 {
            if too_far(first.0) {
                return Err(self.extrapolation(child, time, first.0, last.0));
            }
            return Ok(first.1);
        }
        if time >= last.0 {
            if too_far(last.0) {
                return Err(self.extrapolation(child, time, first.0, last.0));
            }
            return Ok(last.1);
        }
        let i = self.samples.partition_point(|(t, _)| *t <= time);
        let (t0, a) = self.samples[i - 1];
        let (t1, b) = self.samples[i];
        let s = time.secs_since(t0) / t1.secs_since(t0);
        Ok(a.interpolate(&b, s))
    }

    fn extrapolation(
        &self,
        child: &str,
        time: Timestamp,
        first: Timestamp,
        last: Timestamp,
    ) -> TfError {
        TfError::Extrapolation {
            parent: self.parent.clone(),
            child: child.to_owned(),
            time,
            first,
            last,
        }
    }
}

/// The frame tree of a recording: every child frame has one parent and a time series of
/// `parent_from_child` transforms. Frame names are stored without a leading `/`.
///
/// Lookups interpolate each edge at the requested time (linear translation, spherical
/// rotation). Static edges (from `/tf_static`, or whose value never changed, like
/// `robot_state_publisher`'s fixed joints) hold at all times.
#[derive(Debug, Clone, Default)]
pub struct TfBuffer {
    params: TfParams,
    edges: BTreeMap<String, Edge>,
}

impl TfBuffer {
    /// An empty buffer.
    pub fn new(params: TfParams) -> Self {
        Self {
            params,
            edges: BTreeMap::new(),
        }
    }

    /// Adds one transform. A child that gets a new parent keeps only the new edge's data.
    pub fn insert(&mut self, t: &TransformStamped, is_static: bool) {
        let parent = normalize_frame(&t.parent_frame).to_owned();
        let child = normalize_frame(&t.child_frame).to_owned();
        let edge = self.edges.entry(child).or_insert_with(|| Edge {
            parent: parent.clone(),
            samples: Vec::new(),
            is_static,
            constant: true,
        });
        if edge.parent != parent {
            *edge = Edge {
                parent,
                samples: Vec::new(),
                is_static,
                constant: true,
            };
        }
        edge.is_static |= is_static;
        if let Some((_, first)) = edge.samples.first()
            && !near(first, &t.transform)
        {
            edge.constant = false;
        }
        let i = edge.samples.partition_point(|(s, _)| *s < t.stamp);
        match edge.samples.get_mut(i) {
            Some(slot) if slot.0 == t.stamp => slot.1 = t.transform,
            _ => edge.samples.insert(i, (t.stamp, t.transform)),
        }
    }

    /// Adds several transforms.
    pub fn insert_all(&mut self, transforms: &[TransformStamped], is_static: bool) {
        transforms.iter().for_each(|t| self.insert(t, is_static));
    }

    /// All frame names, sorted.
    pub fn frames(&self) -> Vec<String> {
        let mut f: Vec<String> = self
            .edges
            .iter()
            .flat_map(|(c, e)| [c.clone(), e.parent.clone()])
            .collect();
        f.sort();
        f.dedup();
        f
    }

    /// Whether a frame is known.
    pub fn has_frame(&self, frame: &str) -> bool {
        let frame = normalize_frame(frame);
        self.edges.contains_key(frame) || self.edges.values().any(|e| e.parent == frame)
    }

    /// The parent of a frame, if it has one.
    pub fn parent_of(&self, frame: &str) -> Option<&str> {
        self.edges
            .get(normalize_frame(frame))
            .map(|e| e.parent.as_str())
    }

    /// The frames from `frame` up to its root, `frame` first.
    fn ancestors(&self, frame: &str) -> Vec<String> {
        let mut chain = vec![frame.to_owned()];
        // A well-formed tree has no path longer than its edge count; stop a cycle there.
        for _ in 0..self.edges.len() {
            let Some(edge) = chain.last().and_then(|f| self.edges.get(f)) else {
                break;
            };
            chain.push(edge.parent.clone());
        }
        chain
    }

    /// `ancestor_from_frame` at `time`, composing the edges from `frame` up to `ancestor`
    /// (which must be one of its ancestors).
    fn up_to(&self, frame: &str, ancestor: &str, time: Timestamp) -> Result<Transform3, TfError> {
        let mut acc = Transform3::IDENTITY;
        let mut current = frame.to_owned();
        while current != ancestor {
            let Some(edge) = self.edges.get(&current) else {
                break;
            };
            acc = edge
                .at(&current, time, self.params.max_extrapolation_s)?
                .compose(&acc);
            current = edge.parent.clone();
        }
        Ok(acc)
    }

    /// `target_from_source` at `time`: maps points in `source` to `target`. Only the
    /// edges between the two frames and their closest common ancestor are evaluated.
    pub fn lookup(
        &self,
        target: &str,
        source: &str,
        time: Timestamp,
    ) -> Result<Transform3, TfError> {
        let (target, source) = (normalize_frame(target), normalize_frame(source));
        for f in [target, source] {
            if !self.has_frame(f) {
                return Err(TfError::UnknownFrame {
                    frame: f.to_owned(),
                    known: self.frames().join(", "),
                });
            }
        }
        let up_source = self.ancestors(source);
        let up_target = self.ancestors(target);
        let Some(common) = up_source.iter().find(|f| up_target.contains(f)) else {
            return Err(TfError::NotConnected {
                target: target.to_owned(),
                source_frame: source.to_owned(),
            });
        };
        let common_from_source = self.up_to(source, common, time)?;
        let common_from_target = self.up_to(target, common, time)?;
        Ok(common_from_target.inverse().compose(&common_from_source))
    }

    /// The planar part of [`TfBuffer::lookup`]: x, y and yaw of `target_from_source`.
    pub fn lookup_pose2(
        &self,
        target: &str,
        source: &str,
        time: Timestamp,
    ) -> Result<Pose2, TfError> {
        self.lookup(target, source, time).map(|t| t.to_pose2())
    }

    /// The recorded time span of the edge into `child`.
    pub fn time_range(&self, child: &str) -> Option<(Timestamp, Timestamp)> {
        let e = self.edges.get(normalize_frame(child))?;
        Some((e.samples.first()?.0, e.samples.last()?.0))
    }
}

fn near(a: &Transform3, b: &Transform3) -> bool {
    let t = a
        .translation
        .iter()
        .zip(&b.translation)
        .all(|(x, y)| (x - y).abs() < 1e-9);
    let (p, q) = (a.rotation, b.rotation);
    t && (p.x - q.x).abs() < 1e-9
        && (p.y - q.y).abs() < 1e-9
        && (p.z - q.z).abs() < 1e-9
        && (p.w - q.w).abs() < 1e-9
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn tf(parent: &str, child: &str, t_s: f64, pose: Pose2) -> TransformStamped {
        TransformStamped {
            stamp: Timestamp::from_secs_f64(t_s),
            parent_frame: parent.into(),
            child_frame: child.into(),
            transform: Transform3::from_pose2(pose),
        }
    }

    fn buffer() -> TfBuffer {
        let mut b = TfBuffer::new(TfParams::default());
        b.insert(
            &tf("/odom", "/base_link", 0.0, Pose2::new(0.0, 0.0, 0.0)),
            false,
        );
        b.insert(
            &tf("/odom", "/base_link", 1.0, Pose2::new(1.0, 0.0, 1.0)),
            false,
        );
        b.insert(
            &tf("base_link", "laser", 5.0, Pose2::new(0.5, 0.2, 0.3)),
            false,
        );
        b
    }

    #[test]
    fn chains_interpolate_and_strip_leading_slashes() {
        let b = buffer();
        let got = b
            .lookup_pose2("odom", "laser", Timestamp::from_secs_f64(0.5))
            .unwrap();
        let expected = Pose2::new(0.5, 0.0, 0.5) * Pose2::new(0.5, 0.2, 0.3);
        assert!(
            (got.x - expected.x).abs() < 1e-12 && (got.y - expected.y).abs() < 1e-12,
            "{got:?}"
        );
        assert!((got.theta - expected.theta).abs() < 1e-12);
        let inv = b
            .lookup_pose2("/laser", "odom", Timestamp::from_secs_f64(0.5))
            .unwrap();
        let id = got * inv;
        assert!(id.x.abs() < 1e-12 && id.y.abs() < 1e-12 && id.theta.abs() < 1e-12);
    }

    #[test]
    fn far_extrapolation_fails_but_constant_edges_hold_forever() {
        let b = buffer();
        let err = b
            .lookup("odom", "base_link", Timestamp::from_secs_f64(2.0))
            .unwrap_err();
        assert!(matches!(err, TfError::Extrapolation { .. }), "{err}");
        assert!(
            b.lookup("odom", "base_link", Timestamp::from_secs_f64(1.05))
                .is_ok()
        );
        // The laser edge was published once at t = 5 s but never changed.
        assert!(
            b.lookup("base_link", "laser", Timestamp::from_secs_f64(-100.0))
                .is_ok()
        );
    }

    #[test]
    fn unknown_and_disconnected_frames_are_named() {
        let mut b = buffer();
        let err = b.lookup("odom", "camera", Timestamp::ZERO).unwrap_err();
        assert!(err.to_string().contains("camera"), "{err}");
        b.insert(&tf("world", "tree2", 0.0, Pose2::IDENTITY), true);
        assert!(matches!(
            b.lookup("odom", "tree2", Timestamp::ZERO),
            Err(TfError::NotConnected { .. })
        ));
    }
}
