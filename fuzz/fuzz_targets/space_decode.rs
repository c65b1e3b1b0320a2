//! The `.ssp` decoder on arbitrary bytes: a typed error or a space, never a panic or an
//! allocation by a header's claims. The input is tried as is, and behind a valid magic
//! and version with every in-bounds section's CRC-32 and the trailing file CRC made
//! valid, so that mutations reach the section parsers instead of stopping at a checksum.
#![no_main]

use libfuzzer_sys::fuzz_target;
use shapespace::space::file::{MAGIC, VERSION};
use shapespace::space::Space;

/// `data` behind a valid header (its first four bytes as the section count's place),
/// with checksums recomputed.
fn with_valid_framing(data: &[u8]) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&[0, 0]);
    out.extend_from_slice(data);
    // Room for the trailer.
    out.extend_from_slice(&[0; 4]);
    if out.len() < 20 {
        return out;
    }
    let count = u32::from_le_bytes(out[12..16].try_into().expect("4 bytes")) as usize;
    let body_end = out.len() - 4;
    for i in 0..count.min(1 << 16) {
        let e = 16 + 24 * i;
        if e + 24 > body_end {
            break;
        }
        let offset = u64::from_le_bytes(out[e + 4..e + 12].try_into().expect("8 bytes"));
        let length = u64::from_le_bytes(out[e + 12..e + 20].try_into().expect("8 bytes"));
        let (Ok(o), Ok(l)) = (usize::try_from(offset), usize::try_from(length)) else {
            continue;
        };
        if let Some(end) = o.checked_add(l).filter(|&end| end <= body_end) {
            let crc = crc32fast::hash(&out[o..end]);
            out[e + 20..e + 24].copy_from_slice(&crc.to_le_bytes());
        }
    }
    let crc = crc32fast::hash(&out[..body_end]);
    out[body_end..].copy_from_slice(&crc.to_le_bytes());
    out
}

fuzz_target!(|data: &[u8]| {
    for bytes in [data.to_vec(), with_valid_framing(data)] {
        if let Ok(space) = Space::from_bytes(&bytes) {
            // A decoded space is valid: it encodes again, to a file that decodes to it.
            let again = space.to_bytes().expect("a decoded space encodes");
            assert_eq!(Space::from_bytes(&again).expect("re-decodes"), space);
        }
    }
});
