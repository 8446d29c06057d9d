//! LOESS for a growing series: each append refits a fixed-size trailing window only.
//!
//! **Definition.** Let the series have `n` samples after an append, `W = window` and
//! `k = neighbours`. The incremental smoother runs the batch LOWESS (with this `k`, not
//! `frac·n`, and `it = iterations`) on the trailing window `[n − W, n)` (all samples while
//! `n ≤ W`). Sample `i = n − 1 − lag` is then **emitted**: its value from that window fit
//! is final and never changes. The still-open tail `(i, n)` is available as provisional
//! values from the same fit.
//!
//! **Relation to the batch form.**
//! - Every emitted value equals the batch LOWESS of its window at emission time
//!   (tested bit for bit), and while `n ≤ W` that is the batch LOWESS of the whole series.
//! - With `iterations = 0`, `lag ≥ k − 1` and `W ≥ lag + k`, every emitted value equals the
//!   batch LOWESS of the **whole** series with the same `k` (the k-nearest neighbours of
//!   `i` all lie inside the window and no future sample can enter them): tested exactly.
//! - With robustness iterations the batch form couples all samples through the median
//!   of the residuals, so no bounded-cost update can equal it; the incremental form uses
//!   the median of the window instead, which is also what makes it robust *locally*.
//!
//! **Cost.** One append costs one batch fit of `W` samples, O((it + 1)·W·k), whatever `n`.
//! Memory is O(W) plus the emitted output.

use super::lowess_k;
use crate::error::PathError;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Settings of the incremental LOESS.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IncrementalLoessParams {
    /// Neighbours in each local fit (the batch form's `frac·n`). Default 20 (the anchor's
    /// `frac = 0.1` on its 206-sample walk); larger is smoother, lags corners more.
    pub neighbours: usize,
    /// Robustness iterations. Default 3.
    pub iterations: usize,
    /// Samples in the refitted window, ≥ `neighbours`. Default 60. Larger makes the
    /// robustness median steadier; cost is linear in it.
    pub window: usize,
    /// Samples a value waits before it is emitted (final), < `window`. Default 10 (k/2:
    /// the neighbourhood is then complete on both sides). With `iterations = 0` and
    /// `lag ≥ neighbours − 1` emitted values equal the whole-series batch fit exactly.
    pub lag: usize,
}

impl Default for IncrementalLoessParams {
    fn default() -> Self {
        Self {
            neighbours: 20,
            iterations: 3,
            window: 60,
            lag: 10,
        }
    }
}

/// A smoothed sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SmoothedPoint {
    /// Index of the sample in the series.
    pub index: usize,
    /// Sample time, s.
    pub t: f64,
    /// Smoothed x, m.
    pub x: f64,
    /// Smoothed y, m.
    pub y: f64,
}

/// The incremental LOESS smoother of a 2-D track `(x(t), y(t))`.
#[derive(Debug, Clone)]
pub struct IncrementalLoess {
    params: IncrementalLoessParams,
    t: VecDeque<f64>,
    x: VecDeque<f64>,
    y: VecDeque<f64>,
    /// Number of samples appended so far.
    count: usize,
    /// Number of samples emitted so far.
    emitted: usize,
    /// Provisional values of the open tail (indices `emitted..count`).
    provisional: Vec<SmoothedPoint>,
}

impl IncrementalLoess {
    /// A new smoother; checks `2 ≤ neighbours ≤ window` and `lag < window`.
    pub fn new(params: IncrementalLoessParams) -> Result<Self, PathError> {
        if params.neighbours < 2 {
            return Err(PathError::InvalidParameter {
                name: "neighbours",
                value: params.neighbours as f64,
                reason: "must be at least 2",
            });
        }
        if params.window < params.neighbours {
            return Err(PathError::InvalidParameter {
                name: "window",
                value: params.window as f64,
                reason: "must be at least `neighbours`",
            });
        }
        if params.lag >= params.window {
            return Err(PathError::InvalidParameter {
                name: "lag",
                value: params.lag as f64,
                reason: "must be less than `window`",
            });
        }
        let cap = params.window;
        Ok(Self {
            params,
            t: VecDeque::with_capacity(cap),
            x: VecDeque::with_capacity(cap),
            y: VecDeque::with_capacity(cap),
            count: 0,
            emitted: 0,
            provisional: Vec::new(),
        })
    }

    /// Appends a sample (time strictly increasing, all finite) and returns the sample
    /// emitted by it, if any (at most one per append).
    pub fn push(&mut self, t: f64, x: f64, y: f64) -> Result<Option<SmoothedPoint>, PathError> {
        for (what, v) in [("t", t), ("x", x), ("y", y)] {
            if !v.is_finite() {
                return Err(PathError::NonFinite {
                    what,
                    index: self.count,
                    value: v,
                });
            }
        }
        if let Some(&last) = self.t.back()
            && t <= last
        {
            return Err(PathError::TimeNotIncreasing {
                index: self.count,
                previous: last,
                value: t,
            });
        }
        if self.t.len() == self.params.window {
            self.t.pop_front();
            self.x.pop_front();
            self.y.pop_front();
        }
        self.t.push_back(t);
        self.x.push_back(x);
        self.y.push_back(y);
        self.count += 1;
        self.refit();
        if self.count > self.params.lag {
            let index = self.count - 1 - self.params.lag;
            debug_assert_eq!(index, self.emitted);
            let point = self.provisional.remove(0);
            self.emitted += 1;
            return Ok(Some(point));
        }
        Ok(None)
    }

    /// Refits the window and refreshes the provisional tail.
    fn refit(&mut self) {
        let (t, x, y) = (
            self.t.make_contiguous(),
            self.x.make_contiguous(),
            self.y.make_contiguous(),
        );
        let k = self.params.neighbours;
        let sx = lowess_k(t, x, k, self.params.iterations);
        let sy = lowess_k(t, y, k, self.params.iterations);
        let first = self.count - t.len();
        self.provisional.clear();
        for j in (self.emitted - first)..t.len() {
            self.provisional.push(SmoothedPoint {
                index: first + j,
                t: t[j],
                x: sx[j],
                y: sy[j],
            });
        }
    }

    /// The not yet emitted samples' current values (they may still change).
    pub fn provisional(&self) -> &[SmoothedPoint] {
        &self.provisional
    }

    /// Samples appended so far.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether nothing was appended yet.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Samples emitted so far.
    pub fn emitted(&self) -> usize {
        self.emitted
    }

    /// The settings.
    pub fn params(&self) -> &IncrementalLoessParams {
        &self.params
    }
}
