//! CDR framing: the 4-byte encapsulation header and (de)serialisation through
//! `cdr-encoding`.

use super::error::Ros2Error;
use super::schema::RosMessage;
use byteorder::{BigEndian, LittleEndian};
use serde::Serialize;
use serde::de::DeserializeOwned;

/// The encapsulation header of little-endian plain CDR (`CDR_LE`), as ROS 2 writes it.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Serialises a message as little-endian CDR, header included.
pub fn encode<T: RosMessage + Serialize>(msg: &T) -> Result<Vec<u8>, Ros2Error> {
    let mut out = CDR_LE_HEADER.to_vec();
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut out, msg).map_err(|e| {
        Ros2Error::Encode {
            type_name: T::TYPE_NAME,
            reason: e.to_string(),
        }
    })?;
    Ok(out)
}

/// Deserialises a message from CDR with its encapsulation header (either byte order).
///
/// Up to 3 bytes may follow the message (the final alignment padding some writers
/// add); more than that means the payload is another type and is an error.
pub fn decode<T: RosMessage + DeserializeOwned>(payload: &[u8]) -> Result<T, Ros2Error> {
    let type_name = T::TYPE_NAME;
    let Some((header, body)) = payload.split_first_chunk::<4>() else {
        return Err(Ros2Error::Encapsulation {
            type_name,
            found: payload.to_vec(),
        });
    };
    let decoded = match header {
        [0x00, 0x01, _, _] => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        [0x00, 0x00, _, _] => cdr_encoding::from_bytes::<T, BigEndian>(body),
        _ => {
            return Err(Ros2Error::Encapsulation {
                type_name,
                found: header.to_vec(),
            });
        }
    };
    let (msg, used) = decoded.map_err(|e| Ros2Error::Decode {
        type_name,
        reason: e.to_string(),
    })?;
    let left = body.len().saturating_sub(used);
    if left > 3 {
        return Err(Ros2Error::TrailingBytes {
            type_name,
            left,
            len: payload.len(),
        });
    }
    Ok(msg)
}
