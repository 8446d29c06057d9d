//! Run reports: following-error statistics and their presentation.

pub mod error_stats;
