//! Clothoids: single segments, the G1 Hermite fit, G2 splines, and paths made of them.

pub(crate) mod g1;
pub(crate) mod path;
pub(crate) mod project;
pub(crate) mod segment;
pub(crate) mod spline;

#[cfg(test)]
mod tests;
