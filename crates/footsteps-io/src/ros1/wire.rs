//! ROS 1 serialisation: little-endian scalars, `time` as two u32 (s, ns), strings and
//! variable-length arrays prefixed by a u32 count, fixed-size arrays with no prefix.

use super::error::WireError;
use footsteps_core::Timestamp;

/// A bounds-checked reader over one serialised message.
pub struct WireReader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> WireReader<'a> {
    /// A reader at the start of `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Self { data, pos: 0 }
    }

    /// Current byte offset.
    pub fn pos(&self) -> usize {
        self.pos
    }

    /// Bytes not read yet.
    pub fn left(&self) -> usize {
        self.data.len() - self.pos
    }

    /// Takes `n` raw bytes.
    pub fn bytes(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], WireError> {
        if n > self.left() {
            return Err(WireError::Truncated {
                field,
                offset: self.pos,
                needed: n,
                left: self.left(),
            });
        }
        let out = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(out)
    }

    fn array<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], WireError> {
        let mut out = [0u8; N];
        out.copy_from_slice(self.bytes(N, field)?);
        Ok(out)
    }

    /// A `uint8`.
    pub fn u8(&mut self, field: &'static str) -> Result<u8, WireError> {
        Ok(self.array::<1>(field)?[0])
    }

    /// A `uint32`.
    pub fn u32(&mut self, field: &'static str) -> Result<u32, WireError> {
        Ok(u32::from_le_bytes(self.array(field)?))
    }

    /// A `float32`.
    pub fn f32(&mut self, field: &'static str) -> Result<f32, WireError> {
        Ok(f32::from_le_bytes(self.array(field)?))
    }

    /// A `float64`.
    pub fn f64(&mut self, field: &'static str) -> Result<f64, WireError> {
        Ok(f64::from_le_bytes(self.array(field)?))
    }

    /// A `time` (u32 seconds, u32 nanoseconds since the Unix epoch).
    pub fn time(&mut self, field: &'static str) -> Result<Timestamp, WireError> {
        let secs = self.u32(field)?;
        let nanos = self.u32(field)?;
        Ok(Timestamp::from_nanos(
            secs as i64 * 1_000_000_000 + nanos as i64,
        ))
    }

    /// A `string` (u32 length, UTF-8 bytes).
    pub fn string(&mut self, field: &'static str) -> Result<String, WireError> {
        let n = self.u32(field)? as usize;
        let offset = self.pos;
        let bytes = self.bytes(n, field)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| WireError::BadString { field, offset })
    }

    /// The u32 element count of a variable-length array whose elements take at least
    /// `min_element_bytes` each; a count the remaining bytes cannot hold is rejected
    /// before anything is allocated.
    pub fn count(
        &mut self,
        field: &'static str,
        min_element_bytes: usize,
    ) -> Result<usize, WireError> {
        let offset = self.pos;
        let n = self.u32(field)? as usize;
        let needed = n.saturating_mul(min_element_bytes);
        if needed > self.left() {
            return Err(WireError::Truncated {
                field,
                offset,
                needed,
                left: self.left(),
            });
        }
        Ok(n)
    }

    /// A `float32[]`.
    pub fn f32_vec(&mut self, field: &'static str) -> Result<Vec<f32>, WireError> {
        let n = self.count(field, 4)?;
        let bytes = self.bytes(4 * n, field)?;
        Ok(bytes
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }

    /// A fixed-size `float64[N]` (no length prefix).
    pub fn f64_fixed<const N: usize>(
        &mut self,
        field: &'static str,
    ) -> Result<[f64; N], WireError> {
        let mut out = [0.0; N];
        for v in &mut out {
            *v = self.f64(field)?;
        }
        Ok(out)
    }

    /// Fails unless every byte was consumed: leftover bytes mean a wrong type.
    pub fn finish(&self) -> Result<(), WireError> {
        if self.left() != 0 {
            return Err(WireError::TrailingBytes {
                left: self.left(),
                len: self.data.len(),
            });
        }
        Ok(())
    }
}

/// A writer producing ROS 1 serialised bytes (used by the bag writer and the tests).
#[derive(Debug, Default)]
pub struct WireWriter {
    buf: Vec<u8>,
}

impl WireWriter {
    /// An empty writer.
    pub fn new() -> Self {
        Self::default()
    }

    /// The bytes written so far.
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }

    /// Raw bytes.
    pub fn bytes(&mut self, b: &[u8]) {
        self.buf.extend_from_slice(b);
    }

    /// A `uint8`.
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    /// A `uint32`.
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float32`.
    pub fn f32(&mut self, v: f32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `time`; stamps before the epoch or after 2106 are clamped to the u32 range.
    pub fn time(&mut self, t: Timestamp) {
        let nanos = t
            .nanos()
            .clamp(0, u32::MAX as i64 * 1_000_000_000 + 999_999_999);
        self.u32((nanos / 1_000_000_000) as u32);
        self.u32((nanos % 1_000_000_000) as u32);
    }

    /// A `string`.
    pub fn string(&mut self, s: &str) {
        self.u32(s.len() as u32);
        self.bytes(s.as_bytes());
    }

    /// A `float32[]`.
    pub fn f32_slice(&mut self, v: &[f32]) {
        self.u32(v.len() as u32);
        for x in v {
            self.f32(*x);
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn scalars_strings_and_arrays_round_trip() {
        let mut w = WireWriter::new();
        w.u32(7);
        w.time(Timestamp::from_nanos(1_403_024_474_411_337_448));
        w.string("base_link");
        w.f32_slice(&[1.5, f32::INFINITY]);
        w.f64(-2.25);
        let bytes = w.into_bytes();
        let mut r = WireReader::new(&bytes);
        assert_eq!(r.u32("a").unwrap(), 7);
        assert_eq!(r.time("t").unwrap().nanos(), 1_403_024_474_411_337_448);
        assert_eq!(r.string("s").unwrap(), "base_link");
        assert_eq!(r.f32_vec("v").unwrap(), vec![1.5, f32::INFINITY]);
        assert_eq!(r.f64("d").unwrap(), -2.25);
        r.finish().unwrap();
    }

    #[test]
    fn huge_counts_are_rejected_before_allocating() {
        let mut w = WireWriter::new();
        w.u32(u32::MAX);
        let bytes = w.into_bytes();
        let err = WireReader::new(&bytes).f32_vec("ranges").unwrap_err();
        assert!(
            matches!(
                err,
                WireError::Truncated {
                    field: "ranges",
                    offset: 0,
                    ..
                }
            ),
            "{err}"
        );
    }
}
