//! One module per subcommand: each parses its own arguments and calls the library crates.

pub mod demo;
pub mod detect;
pub mod engine;
pub mod eval;
pub mod eval_random;
pub mod eval_vision;
pub mod figures;
pub mod identify;
pub mod interrupt;
pub mod node;
pub mod parallel;
pub mod path;
pub mod progress;
pub mod recording;
pub mod reid;
pub mod repeat;
pub mod replay;
pub mod sim;
pub mod track;
