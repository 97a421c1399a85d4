//! Inputs tampered with under valid checksums, shared by `tests/fuzz.rs` (native) and
//! `tests/node.rs` (wasm, where a panic aborts the instance instead of unwinding): model files
//! whose burn records are changed and re-sealed, and demonstration sets with their digest
//! recomputed.

use rand::Rng;
use sha2::{Digest, Sha256};
use triple_gail::sim::SimRng;

/// A model file's header JSON and its sections' bytes.
pub fn split_model(b: &[u8]) -> (serde_json::Value, Vec<Vec<u8>>) {
    let h = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(&b[16..16 + h]).unwrap();
    let mut at = 16 + h;
    let sections = header["sections"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let n = s[1].as_u64().unwrap() as usize;
            at += n;
            b[at - n..at].to_vec()
        })
        .collect();
    (header, sections)
}

/// A model file of `header` (its section lengths updated) and `sections`, sealed.
pub fn join_model(mut header: serde_json::Value, sections: &[Vec<u8>]) -> Vec<u8> {
    for (i, s) in sections.iter().enumerate() {
        header["sections"][i][1] = s.len().into();
    }
    let json = serde_json::to_vec(&header).unwrap();
    let mut out = b"TGAILMDL".to_vec();
    out.extend_from_slice(&1u32.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    for s in sections {
        out.extend_from_slice(s);
    }
    let d = Sha256::digest(&out);
    out.extend_from_slice(&d);
    out
}

/// The length of a burnpack's header and metadata, the part that says what its tensors are.
fn metadata_end(section: &[u8]) -> usize {
    if section.len() < 10 {
        return section.len();
    }
    (10 + u32::from_le_bytes(section[6..10].try_into().unwrap()) as usize).min(section.len())
}

/// `good` (a model file) with its burn records tampered with and the file re-sealed: 1-8 bytes
/// of one section's metadata or data changed, one section replaced by another's (a well-formed
/// record of another network or optimiser), or one cut short.
pub fn tampered_records(rng: &mut SimRng, good: &[u8]) -> Vec<u8> {
    let (header, mut sections) = split_model(good);
    let n = sections.len();
    let k = rng.random_range(0..n);
    match rng.random_range(0..4) {
        0 | 1 => {
            let s = &mut sections[k];
            let end = if rng.random_range(0..3) > 0 {
                metadata_end(s)
            } else {
                s.len()
            };
            for _ in 0..rng.random_range(1..=8) {
                if end > 0 {
                    let i = rng.random_range(0..end);
                    s[i] = if rng.random() {
                        rng.random()
                    } else {
                        s[i] ^ (1 << rng.random_range(0..8))
                    };
                }
            }
        }
        2 => {
            let j = rng.random_range(0..n);
            sections[k] = sections[j].clone();
        }
        _ => {
            let cut = rng.random_range(0..=sections[k].len());
            sections[k].truncate(cut);
        }
    }
    join_model(header, &sections)
}

/// A demonstration set's bytes with the digest (bytes 8..40) recomputed over the payload.
pub fn rehash_demo_set(mut b: Vec<u8>) -> Vec<u8> {
    let digest = Sha256::digest(&b[40..]);
    b[8..40].copy_from_slice(&digest);
    b
}

/// A demonstration set's bytes with 1-8 payload bytes changed under a valid digest, or cut
/// short under one.
pub fn tampered_demo_set(rng: &mut SimRng, good: &[u8]) -> Vec<u8> {
    let mut b = good.to_vec();
    if rng.random_range(0..4) == 0 {
        let cut = rng.random_range(41..b.len());
        b.truncate(cut);
    } else {
        for _ in 0..rng.random_range(1..=8) {
            let i = rng.random_range(40..b.len());
            b[i] = rng.random();
        }
    }
    rehash_demo_set(b)
}
