//! The `.ssa` decoder on arbitrary bytes: a typed error or an animation, never a panic or
//! an allocation by a header's claims. The input is tried as is, and with the magic,
//! version and every chunk's checksum made valid, so that mutations reach the payload
//! parsers (faces, predictors, the range decoder) instead of stopping at a checksum.
#![no_main]

use libfuzzer_sys::fuzz_target;
use shapespace::anim::decompress;
use shapespace::anim::stream::{read_prefix, MAGIC, VERSION};

/// `data` behind a valid file header, with each chunk's CRC-32 recomputed.
fn with_valid_framing(data: &[u8]) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&[0, 0]);
    out.extend_from_slice(data);
    let mut at = 12;
    while at + 8 <= out.len() {
        let len = u32::from_le_bytes(out[at + 4..at + 8].try_into().expect("4 bytes")) as usize;
        let end = at + 8 + len;
        if end + 4 > out.len() {
            break;
        }
        let mut h = crc32fast::Hasher::new();
        h.update(&out[at..at + 4]);
        h.update(&out[at + 8..end]);
        out[end..end + 4].copy_from_slice(&h.finalize().to_le_bytes());
        at = end + 4;
    }
    out
}

fuzz_target!(|data: &[u8]| {
    for bytes in [data.to_vec(), with_valid_framing(data)] {
        if let Ok(p) = read_prefix(&bytes, None) {
            assert!(p.quantized.bases.len() <= p.announced);
            let frames = p.quantized.model(usize::MAX).play();
            assert_eq!(frames.len(), p.quantized.frames);
        }
        if let Ok(set) = decompress(&bytes, None) {
            assert!(!set.is_empty());
        }
    }
});
