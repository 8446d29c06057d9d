//! A structural check of an MCAP file's record framing, run before the `mcap` crate
//! parses it: every record (and every record inside an uncompressed chunk) must fit in
//! the bytes that contain it. The `mcap` crate's streaming reader can panic on some
//! inconsistent lengths inside chunks; checking the framing first turns those inputs
//! into errors.

const MAGIC: &[u8] = &[0x89, b'M', b'C', b'A', b'P', 0x30, b'\r', b'\n'];
const OP_FOOTER: u8 = 0x02;
const OP_CHUNK: u8 = 0x06;
/// Opcode (1 byte) and length (u64).
const RECORD_HEADER: usize = 9;

fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    b.get(at..at + 8)
        .map(|s| u64::from_le_bytes([s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7]]))
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    b.get(at..at + 4)
        .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

/// Walks a sequence of records, calling `inner` on each (opcode, body, offset).
fn walk(
    bytes: &[u8],
    base: usize,
    mut inner: impl FnMut(u8, &[u8], usize) -> Result<bool, String>,
) -> Result<usize, String> {
    let mut pos = 0;
    while pos < bytes.len() {
        let left = bytes.len() - pos;
        if left < RECORD_HEADER {
            return Err(format!(
                "record header at byte {} cut short ({left} bytes left)",
                base + pos
            ));
        }
        let opcode = bytes[pos];
        let len = u64_at(bytes, pos + 1).unwrap_or(u64::MAX);
        if len > (left - RECORD_HEADER) as u64 {
            return Err(format!(
                "record 0x{opcode:02x} at byte {} claims {len} bytes, only {} left",
                base + pos,
                left - RECORD_HEADER
            ));
        }
        let body = &bytes[pos + RECORD_HEADER..pos + RECORD_HEADER + len as usize];
        let stop = inner(opcode, body, base + pos)?;
        pos += RECORD_HEADER + len as usize;
        if stop {
            return Ok(pos);
        }
    }
    Ok(pos)
}

/// Checks a chunk body: fixed fields, then (when uncompressed) the records inside.
fn check_chunk(body: &[u8], offset: usize) -> Result<(), String> {
    let bad = |what: &str| format!("chunk at byte {offset}: {what}");
    // message_start_time, message_end_time, uncompressed_size (u64 each), uncompressed_crc (u32).
    let compression_len = u32_at(body, 28).ok_or_else(|| bad("header cut short"))? as usize;
    let after_name = 32usize
        .checked_add(compression_len)
        .ok_or_else(|| bad("compression name too long"))?;
    let compression = body
        .get(32..after_name)
        .ok_or_else(|| bad("compression name cut short"))?;
    let records_len = u64_at(body, after_name).ok_or_else(|| bad("records length cut short"))?;
    let records_start = after_name + 8;
    if records_len != (body.len() - records_start) as u64 {
        return Err(bad(&format!(
            "records claim {records_len} bytes, the chunk holds {}",
            body.len() - records_start
        )));
    }
    if !compression.is_empty() {
        // Compressed records are checked by the decompressor (which this build lacks).
        return Ok(());
    }
    walk(
        &body[records_start..],
        offset + RECORD_HEADER + records_start,
        |_, _, _| Ok(false),
    )
    .map(|_| ())
}

/// Checks the whole file's framing: magic, records that fit, a footer, end magic.
pub(crate) fn check(bytes: &[u8]) -> Result<(), String> {
    if !bytes.starts_with(MAGIC) {
        return Err("missing MCAP magic at the start".into());
    }
    let mut footer_seen = false;
    let end = walk(
        &bytes[MAGIC.len()..],
        MAGIC.len(),
        |opcode, body, offset| {
            match opcode {
                OP_CHUNK => check_chunk(body, offset)?,
                OP_FOOTER => {
                    footer_seen = true;
                    return Ok(true);
                }
                _ => {}
            }
            Ok(false)
        },
    );
    // The trailing magic would parse as a (short) record header, so a walk that runs
    // past the footer fails; report the missing footer instead of that artefact.
    match end {
        Ok(used) if footer_seen => {
            if &bytes[MAGIC.len() + used..] != MAGIC {
                return Err(
                    "no MCAP magic after the footer: file truncated or has trailing bytes".into(),
                );
            }
            Ok(())
        }
        Ok(_) => Err("no footer record: file truncated".into()),
        Err(e) if !footer_seen => Err(format!("{e} (file truncated or corrupt)")),
        Err(e) => Err(e),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn empty_and_magic_only_files_fail() {
        assert!(check(b"").is_err());
        assert!(check(MAGIC).unwrap_err().contains("no footer"));
        let mut b = MAGIC.to_vec();
        b.push(0x01);
        b.extend_from_slice(&u64::MAX.to_le_bytes());
        assert!(check(&b).unwrap_err().contains("claims"));
    }
}
