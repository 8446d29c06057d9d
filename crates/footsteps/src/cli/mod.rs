//! One module per subcommand: each parses its own arguments and calls the library crates.

pub mod path;
pub mod sim;
