//! Leader path reconstruction (§IV-A of the paper): from a time series of leader
//! positions to a curvature-continuous path a unicycle can follow.
//!
//! ```text
//!   leader positions ─▶ Recorder ─▶ LOESS x(t), y(t) ─▶ arc-length resampling ─▶ G2 clothoid spline
//!   (every estimate)    (moved > 5 cm?)  (incremental tail)   (uniform waypoints)      (ClothoidPath)
//! ```
//!
//! - [`ClothoidSegment`]: one clothoid arc, heading quadratic and curvature linear in arc length.
//! - [`ClothoidPath`]: a chain of segments with queries at arc length `s` (pose, curvature,
//!   remaining length, max curvature ahead) and [`ClothoidPath::project`] (closest point,
//!   signed lateral and heading errors) for the path follower.
//! - [`fit_g1`]: the G1 Hermite clothoid between two poses (Bertolazzi & Frego 2015).
//! - [`fresnel_cs`], [`generalized_fresnel`]: the Fresnel integrals the clothoids need.
//!
//! Units are SI: metres, radians, 1/m for curvature, 1/m² for its rate.

mod clothoid;
mod error;
mod file;
mod fresnel;
mod loess;
mod reconstructor;
mod recorder;
mod resample;

pub use clothoid::g1::{G1Derivatives, G1Fit, fit_g1, fit_g1_with_derivatives};
pub use clothoid::path::{ClothoidPath, PathSample};
pub use clothoid::project::Projection;
pub use clothoid::segment::ClothoidSegment;
pub use clothoid::spline::{
    IncrementalSpline, IncrementalSplineParams, SplineEnds, SplineFit, SplineParams, fit_spline,
    guess_angles,
};
pub use error::PathError;
pub use file::{PATH_FILE_FORMAT, PATH_FILE_VERSION, PathFile, PathMetadata};
pub use fresnel::{fresnel_cs, generalized_fresnel, generalized_fresnel_0};
pub use loess::{
    IncrementalLoess, IncrementalLoessParams, LoessParams, SmoothedPoint, lowess, lowess_xy,
    neighbour_count,
};
pub use reconstructor::{PathReconstructor, ReconstructorParams, ReconstructorUpdate};
pub use recorder::{Recorder, RecorderParams, TimedPoint};
pub use resample::{Resampler, ResamplerParams, resample_polyline};
