//! ROS 2 messages as plain serde structs, (de)serialised as CDR with the 4-byte
//! encapsulation header (`00 01 00 00`, little-endian), with their `.msg` definitions
//! for MCAP's `ros2msg` schemas and conversions to and from footsteps' types.
//!
//! ```
//! use footsteps_io::ros2::{self, msgs::geometry_msgs::Twist, RosMessage};
//! let cmd = Twist::from_core(footsteps_core::Twist::new(0.5, -0.1));
//! let bytes = ros2::encode(&cmd).unwrap();
//! assert_eq!(&bytes[..4], &[0, 1, 0, 0]);
//! let back: Twist = ros2::decode(&bytes).unwrap();
//! assert_eq!(back, cmd);
//! assert_eq!(Twist::TYPE_NAME, "geometry_msgs/msg/Twist");
//! assert!(Twist::schema_text().contains("MSG: geometry_msgs/Vector3"));
//! ```
//!
//! Decoding is strict: a payload with a bad header, too few bytes, or more bytes than
//! the type explains is a [`Ros2Error`] naming the type.

mod cdr;
pub mod convert;
mod error;
pub mod msgs;
mod schema;

pub use cdr::{CDR_LE_HEADER, decode, encode};
pub use error::Ros2Error;
pub use schema::{RosMessage, SEPARATOR, concatenated_definition, defined_types, definition};
