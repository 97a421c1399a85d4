//! A demonstration set as bytes, and a chosen subset of one. Bytes are what a page's Worker builds and hands to the main thread (or a
//! program saves to skip regenerating the benchmark). The layout is the magic `TGDEMOS3`, the
//! SHA-256 of the payload, then the payload: the name, the scenes and the demonstrations in
//! postcard (serde's compact binary format). Reading checks the magic, the digest and that every
//! demonstration fits its scene, so corrupted bytes are an error that names what is wrong.

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::demo::{Demo, DemoSet};
use crate::error::{DataFault, Error, Result};
use crate::sim::intent::IntentLaw;
use crate::sim::observe::OBS_SIZE;
use crate::sim::vehicle::ACTION_SIZE;
use crate::sim::ReplayScene;

/// Version 3: demonstrations may record an intent; version 2 had none; version 1 held whole
/// scenes.
const MAGIC: &[u8; 8] = b"TGDEMOS3";

#[derive(Serialize)]
struct Out<'a> {
    name: &'a str,
    scenes: Vec<&'a ReplayScene>,
    demos: &'a [Demo],
    intent_law: &'a Option<IntentLaw>,
}

#[derive(Deserialize)]
struct In {
    name: String,
    scenes: Vec<ReplayScene>,
    demos: Vec<Demo>,
    intent_law: Option<IntentLaw>,
}

impl DemoSet {
    /// The set as bytes ([`from_bytes`](Self::from_bytes) reads them back, equal).
    pub fn to_bytes(&self) -> Vec<u8> {
        let payload = postcard::to_allocvec(&Out {
            name: &self.name,
            scenes: self.scenes.iter().map(|s| s.as_ref()).collect(),
            demos: &self.demos,
            intent_law: &self.intent_law,
        })
        .expect("a demonstration set serialises");
        let mut out = Vec::with_capacity(40 + payload.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&Sha256::digest(&payload));
        out.extend_from_slice(&payload);
        out
    }

    /// The demonstrations `indices` (in that order, each at most once, keeping their splits)
    /// with only the scenes they are cut from: what a user keeps of an uploaded file.
    ///
    /// # Errors
    /// [`Error::Data`]: `Empty` for no index, `OutOfRange` for one past the set or picked twice.
    pub fn subset(&self, indices: &[usize]) -> Result<DemoSet> {
        if indices.is_empty() {
            return Err(Error::data(
                DataFault::Empty,
                "pick at least one demonstration",
            ));
        }
        let mut seen = vec![false; self.demos.len()];
        let mut scene_map = vec![usize::MAX; self.scenes.len()];
        let mut out = DemoSet {
            name: self.name.clone(),
            scenes: Vec::new(),
            demos: Vec::with_capacity(indices.len()),
            intent_law: self.intent_law.clone(),
        };
        for &i in indices {
            let mut d = self.get(i)?.clone();
            if std::mem::replace(&mut seen[i], true) {
                return Err(Error::data(
                    DataFault::OutOfRange,
                    format!("demonstration {i} is picked twice"),
                ));
            }
            if scene_map[d.scene] == usize::MAX {
                scene_map[d.scene] = out.scenes.len();
                out.scenes.push(self.scenes[d.scene].clone());
            }
            d.scene = scene_map[d.scene];
            out.demos.push(d);
        }
        Ok(out)
    }

    /// A set from [`to_bytes`](Self::to_bytes)'s bytes; anything else is a [`Error::Data`] that
    /// says what is wrong.
    ///
    /// # Errors
    /// [`Error::Data`] of kind `Malformed` naming what is wrong (magic, version, checksum, a
    /// truncated or inconsistent part).
    pub fn from_bytes(bytes: &[u8]) -> Result<DemoSet> {
        let bad = |m: String| {
            Error::data(
                DataFault::Malformed,
                format!("demonstration set bytes: {m}"),
            )
        };
        if bytes.len() >= 8 && (&bytes[..8] == b"TGDEMOS1" || &bytes[..8] == b"TGDEMOS2") {
            return Err(bad(format!(
                "an older format ({}): build the set again with this version",
                String::from_utf8_lossy(&bytes[..8])
            )));
        }
        if bytes.len() < 40 || &bytes[..8] != MAGIC {
            return Err(bad(
                "not a demonstration set (no TGDEMOS3 header; was it made by DemoSet.toBytes?)"
                    .into(),
            ));
        }
        let payload = &bytes[40..];
        if Sha256::digest(payload).as_slice() != &bytes[8..40] {
            return Err(bad(
                "the checksum does not match: the bytes are truncated or corrupted".into(),
            ));
        }
        let set: In = postcard::from_bytes(payload)
            .map_err(|e| bad(format!("the contents do not decode ({e})")))?;
        if let Some(law) = &set.intent_law {
            law.validate()
                .map_err(|e| bad(format!("its intent law: {e}")))?;
        }
        for (k, s) in set.scenes.iter().enumerate() {
            s.check().map_err(|m| bad(format!("scene {k}: {m}")))?;
        }
        for (i, d) in set.demos.iter().enumerate() {
            let what = |m: &str| bad(format!("demonstration {i}: {m}"));
            let scene = set
                .scenes
                .get(d.scene)
                .ok_or_else(|| what(&format!("scene {} of {}", d.scene, set.scenes.len())))?;
            let n = d.frames as usize;
            if n < 2 || d.obs.len() != n * OBS_SIZE {
                return Err(what("observations do not match its frames"));
            }
            if d.actions.len() != n * ACTION_SIZE || d.positions.len() != n * 2 {
                return Err(what("actions or positions do not match its frames"));
            }
            let last = u64::from(d.start_frame) + u64::from(d.frames) - 1;
            if d.start_frame < scene.first_frame || last > u64::from(scene.last_frame) {
                return Err(what("its frames are outside its scene's"));
            }
            if let Some(it) = &d.intent {
                let p = it.probabilities;
                if !(p.iter().all(|x| x.is_finite() && *x >= 0.0)
                    && (p.iter().sum::<f32>() - 1.0).abs() < 1e-4
                    && it.destination_m.is_finite()
                    && (1..=6).contains(&it.start_lane))
                {
                    return Err(what("its intent record is not valid"));
                }
            }
            let s = &d.start;
            if ![s.x, s.y, s.speed, s.heading, s.length, s.width]
                .iter()
                .all(|v| v.is_finite())
            {
                return Err(what("its start state is not finite"));
            }
        }
        Ok(DemoSet {
            name: set.name,
            scenes: set.scenes.into_iter().map(Arc::new).collect(),
            demos: set.demos,
            intent_law: set.intent_law,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::synthetic::{generate, SyntheticConfig};

    fn small() -> DemoSet {
        let config = SyntheticConfig {
            per_skill: 2,
            validation_per_skill: 1,
            test_per_skill: 1,
            ..Default::default()
        };
        generate(&config, &mut |_, _| {}).unwrap()
    }

    #[test]
    fn bytes_round_trip_and_corruption_is_named() {
        let set = small();
        let bytes = set.to_bytes();
        let back = DemoSet::from_bytes(&bytes).unwrap();
        assert_eq!(back.demos, set.demos);
        assert_eq!(back.scenes.len(), set.scenes.len());
        assert!(back.scenes.iter().zip(&set.scenes).all(|(a, b)| a == b));
        assert_eq!(back.checksum(), set.checksum());

        let err = |b: &[u8]| DemoSet::from_bytes(b).unwrap_err().to_string();
        assert!(err(b"nonsense").contains("TGDEMOS3"));
        let mut old = bytes.clone();
        old[..8].copy_from_slice(b"TGDEMOS1");
        assert!(err(&old).contains("older format"), "{}", err(&old));
        assert!(err(&bytes[..bytes.len() - 7]).contains("checksum"));
        let mut flipped = bytes.clone();
        flipped[bytes.len() / 2] ^= 0x10;
        assert!(err(&flipped).contains("checksum"));
        // a valid digest over contents that do not decode
        let mut junk = MAGIC.to_vec();
        let payload = vec![0xffu8; 64];
        junk.extend_from_slice(&Sha256::digest(&payload));
        junk.extend_from_slice(&payload);
        assert!(err(&junk).contains("do not decode"), "{}", err(&junk));
        // a valid digest over a demonstration pointing outside the scenes
        let mut broken = set.clone();
        broken.demos[0].scene = 999;
        assert!(err(&broken.to_bytes()).contains("demonstration 0: scene 999"));
        // ... over a store that is not one (a quantum that is not a number)
        let mut broken = set.clone();
        std::sync::Arc::make_mut(&mut broken.scenes[0]).axes[1].quantum = f64::NAN;
        assert!(
            err(&broken.to_bytes()).contains("scene 0: axis 1"),
            "{}",
            err(&broken.to_bytes())
        );
        // ... over a demonstration outside its scene's frames, or with a start that is not finite
        let mut broken = set.clone();
        broken.demos[1].start_frame = u32::MAX / 2;
        assert!(err(&broken.to_bytes()).contains("demonstration 1: its frames are outside"));
        let mut broken = set.clone();
        broken.demos[2].start.speed = f64::INFINITY;
        assert!(err(&broken.to_bytes()).contains("demonstration 2: its start state"));
    }

    #[test]
    fn a_subset_keeps_the_picked_demonstrations_and_their_scenes() {
        let set = small();
        let last = set.demos.len() - 1;
        let sub = set.subset(&[last, 0]).unwrap();
        assert_eq!(sub.demos.len(), 2);
        for (k, i) in [last, 0].into_iter().enumerate() {
            let (a, b) = (&sub.demos[k], &set.demos[i]);
            assert_eq!(
                (a.vehicle, a.start_frame, a.split, &a.obs),
                (b.vehicle, b.start_frame, b.split, &b.obs)
            );
            assert_eq!(sub.scenes[a.scene], set.scenes[b.scene]);
        }
        assert!(sub.scenes.len() <= 2);
        let err = |ix: &[usize]| set.subset(ix).unwrap_err().to_string();
        assert!(err(&[]).contains("at least one"));
        assert!(err(&[0, 0]).contains("picked twice"));
        assert!(err(&[10_000]).contains("10000"), "{}", err(&[10_000]));
    }
}
