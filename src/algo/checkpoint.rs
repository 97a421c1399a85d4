//! The model file: everything needed to deploy or continue a trained model, checksummed.
//!
//! Layout (integers little-endian):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `TGAILMDL` |
//! | 4 | format version (2; 1 is read too) |
//! | 4 | header length H |
//! | H | header: JSON with the training config, the task spec, the state normaliser, the dataset fingerprint, the iteration count, the sampling RNG's state and the length of every section |
//! | ... | sections in header order: burn records (burnpack) of the policy, value net, selector and discriminator, then their Adam states |
//! | 32 | SHA-256 of everything before it |
//!
//! A truncated or corrupted file fails the checksum and is refused before anything is parsed;
//! a well-checksummed file whose contents do not fit (section bounds, names, network shapes) is
//! refused with the section named.

use burn::module::Module;
use burn::optim::ModuleOptimizer;
use burn::tensor::{Bytes, Device};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::config::TrainConfig;
use super::players::{adam, Optimisers, Players};
use super::records;
use crate::error::{Error, ModelFault, Result};
use crate::nn::Normaliser;
use crate::sim::SimRng;
use crate::task::TaskSpec;

/// File magic.
pub const MAGIC: &[u8; 8] = b"TGAILMDL";
/// Current format version: 2 adds the selector's temperature and the onset head (a header a
/// version-1 reader refuses by its version rather than by an unknown field).
pub const VERSION: u32 = 2;
/// The oldest version this build reads: a version-1 file has neither, and reads as temperature
/// 1 and its own head.
pub const OLDEST_VERSION: u32 = 1;

/// The file's JSON header.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Header {
    /// Training configuration.
    pub config: TrainConfig,
    /// The task's sizes and scales.
    pub spec: TaskSpec,
    /// State normaliser.
    pub normaliser: Normaliser,
    /// Fingerprint of the expert data (the demo set's checksum).
    pub fingerprint: String,
    /// Iterations trained.
    pub iteration: usize,
    /// Environment steps trained.
    pub env_steps: u64,
    /// Position of the trainer's sampling RNG.
    pub rng: RngState,
    /// `(name, byte length)` of each section, in order.
    pub sections: Vec<(String, usize)>,
    /// The temperature the deployed selector's probabilities are taken at (fitted on the
    /// validation demonstrations; 1 in files that predate it).
    #[serde(default = "one")]
    pub selector_temperature: f64,
}

fn one() -> f64 {
    1.0
}

/// The state of a ChaCha8 RNG: seed (hex), stream and word position (decimal, a u128).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct RngState {
    /// 32-byte seed as 64 hex digits.
    pub seed: String,
    /// Stream id.
    pub stream: u64,
    /// Word position, as a decimal string.
    pub word_pos: String,
}

impl RngState {
    /// The state of `rng`.
    pub fn of(rng: &SimRng) -> RngState {
        RngState {
            seed: rng.get_seed().iter().map(|b| format!("{b:02x}")).collect(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos().to_string(),
        }
    }

    /// The RNG at this state.
    pub fn restore(&self) -> Result<SimRng> {
        use rand::SeedableRng;
        let bad = || {
            Error::model(
                ModelFault::Corrupt,
                "the RNG state in the header is malformed",
            )
        };
        if self.seed.len() != 64 || !self.seed.is_ascii() {
            return Err(bad());
        }
        let mut seed = [0u8; 32];
        for (i, b) in seed.iter_mut().enumerate() {
            *b = u8::from_str_radix(&self.seed[2 * i..2 * i + 2], 16).map_err(|_| bad())?;
        }
        let mut rng = SimRng::from_seed(seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(self.word_pos.parse::<u128>().map_err(|_| bad())?);
        Ok(rng)
    }
}

/// A model file's sections: name and bytes, in file order.
pub type Sections<'a> = Vec<(String, &'a [u8])>;

/// Serialise `header` (whose `sections` are filled in here) and the section bytes.
pub fn encode(mut header: Header, sections: Vec<(&str, Vec<u8>)>) -> Vec<u8> {
    header.sections = sections
        .iter()
        .map(|(n, b)| (n.to_string(), b.len()))
        .collect();
    let json = serde_json::to_vec(&header).expect("the header serialises");
    let mut out = Vec::with_capacity(
        16 + json.len() + sections.iter().map(|s| s.1.len()).sum::<usize>() + 32,
    );
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    for (_, b) in &sections {
        out.extend_from_slice(b);
    }
    let digest = Sha256::digest(&out);
    out.extend_from_slice(&digest);
    out
}

/// Check and split a model file into its header and sections.
pub fn decode(bytes: &[u8]) -> Result<(Header, Sections<'_>)> {
    let bad = |m: String| Err(Error::model(ModelFault::Corrupt, m));
    if bytes.len() < 16 + 32 {
        return bad(format!(
            "{} bytes is too short for a model file",
            bytes.len()
        ));
    }
    if &bytes[..8] != MAGIC {
        return bad("not a triple-gail model (wrong magic bytes)".into());
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if !(OLDEST_VERSION..=VERSION).contains(&version) {
        return Err(Error::model(
            ModelFault::Version,
            format!(
                "format version {version} is not supported (this build reads versions {OLDEST_VERSION} to {VERSION})"
            ),
        ));
    }
    let (body, digest) = bytes.split_at(bytes.len() - 32);
    if Sha256::digest(body).as_slice() != digest {
        return bad("checksum mismatch: the file is truncated or corrupted".into());
    }
    let h = u32::from_le_bytes(body[12..16].try_into().expect("4 bytes")) as usize;
    if 16 + h > body.len() {
        return bad(format!("header length {h} runs past the end of the file"));
    }
    let header: Header = serde_json::from_slice(&body[16..16 + h])
        .map_err(|e| Error::model(ModelFault::Corrupt, format!("unreadable header: {e}")))?;
    let mut at = 16 + h;
    let mut sections = Vec::new();
    for (name, len) in &header.sections {
        let end = match at.checked_add(*len) {
            Some(end) if end <= body.len() => end,
            _ => return bad(format!("section `{name}` runs past the end of the file")),
        };
        sections.push((name.clone(), &body[at..end]));
        at = end;
    }
    if at != body.len() {
        return bad(format!(
            "{} unexplained bytes after the sections",
            body.len() - at
        ));
    }
    Ok((header, sections))
}

/// The sections of a model file, in order: the four networks' burn records, then their Adam
/// states.
pub const SECTIONS: [&str; 8] = [
    "policy",
    "value",
    "selector",
    "discriminator",
    "policy.adam",
    "value.adam",
    "selector.adam",
    "discriminator.adam",
];

fn optim_bytes(o: &ModuleOptimizer) -> Result<Vec<u8>> {
    Ok(o.into_bytes()
        .map_err(|e| {
            Error::model(
                ModelFault::Encode,
                format!("cannot serialise the optimiser state: {e:?}"),
            )
        })?
        .to_vec())
}

/// An Adam state from a section that [`ModelFile::read`] has checked.
fn load_optim(name: &str, bytes: &[u8]) -> Result<ModuleOptimizer> {
    adam()
        .from_bytes(Bytes::from_bytes_vec(bytes.to_vec()))
        .map_err(|e| Error::model(ModelFault::Corrupt, format!("section `{name}`: {e:?}")))
}

fn record_bytes<M: Module>(m: &M) -> Result<Vec<u8>> {
    let bytes = m.clone().into_record().into_bytes().map_err(|e| {
        Error::model(
            ModelFault::Encode,
            format!("cannot serialise the networks: {e:?}"),
        )
    })?;
    Ok(bytes.to_vec())
}

/// `m` with the record of section `name`, once the record is checked against `m`'s own.
fn load_record<M: Module>(m: M, name: &str, bytes: &[u8]) -> Result<M> {
    records::check_network(name, bytes, &record_bytes(&m)?)?;
    let record = burn::store::ModuleRecord::from_bytes(Bytes::from_bytes_vec(bytes.to_vec()))
        .map_err(|e| Error::model(ModelFault::Corrupt, format!("section `{name}`: {e:?}")))?;
    m.try_load_record(record).map_err(|e| {
        Error::model(
            ModelFault::Mismatch,
            format!("section `{name}` does not fit the configured network: {e:?}"),
        )
    })
}

/// The whole model file of `header` (whose `sections` are filled in here), the networks and their
/// Adam states.
pub fn save(header: Header, nets: &Players, opts: &Optimisers) -> Result<Vec<u8>> {
    let sections = vec![
        (SECTIONS[0], record_bytes(&nets.policy)?),
        (SECTIONS[1], record_bytes(&nets.value)?),
        (SECTIONS[2], record_bytes(&nets.selector)?),
        (SECTIONS[3], record_bytes(&nets.disc)?),
        (SECTIONS[4], optim_bytes(&opts.policy)?),
        (SECTIONS[5], optim_bytes(&opts.value)?),
        (SECTIONS[6], optim_bytes(&opts.selector)?),
        (SECTIONS[7], optim_bytes(&opts.disc)?),
    ];
    Ok(encode(header, sections))
}

/// A checked model file: its header, with a valid config, a normaliser of the task's size and
/// the expected sections.
pub struct ModelFile<'a> {
    /// The header.
    pub header: Header,
    sections: Sections<'a>,
}

impl<'a> ModelFile<'a> {
    /// Check and split `bytes`.
    pub fn read(bytes: &'a [u8]) -> Result<Self> {
        let (header, sections) = decode(bytes)?;
        header
            .config
            .validate()
            .map_err(|e| Error::model(ModelFault::Invalid, e.to_string()))?;
        let n = header.spec.state_size;
        if header.normaliser.mean.len() != n || header.normaliser.std.len() != n {
            return Err(Error::model(
                ModelFault::Corrupt,
                format!(
                    "normaliser has {} features, the task {n}",
                    header.normaliser.mean.len()
                ),
            ));
        }
        let names: Vec<&str> = sections.iter().map(|(n, _)| n.as_str()).collect();
        if names != SECTIONS {
            return Err(Error::model(
                ModelFault::Corrupt,
                format!("expected sections {SECTIONS:?}, found {names:?}"),
            ));
        }
        // Before any network is built: a network section holds 4 bytes a parameter, so a small
        // file cannot make the reader build (allocate) a large network.
        let sizes = Players::parameters(&header.config, &header.spec);
        for ((name, bytes), n) in sections.iter().zip(sizes) {
            if bytes.len() / 4 < n {
                return Err(Error::model(
                    ModelFault::Mismatch,
                    format!(
                    "section `{name}` holds {} bytes; the configured network has {n} parameters",
                    bytes.len()
                ),
                ));
            }
        }
        // Every Adam state against the parameters its network's section holds (the networks'
        // sections are checked against the configured networks when they are built).
        for k in 0..4 {
            let params = records::params_of(SECTIONS[k], sections[k].1)?;
            records::check_optimiser(SECTIONS[k + 4], sections[k + 4].1, &params)?;
        }
        Ok(ModelFile { header, sections })
    }

    /// The networks, loaded into `nets` (built for the header's config and task).
    pub fn players(&self, nets: Players) -> Result<Players> {
        let s = &self.sections;
        Ok(Players {
            policy: load_record(nets.policy, SECTIONS[0], s[0].1)?,
            value: load_record(nets.value, SECTIONS[1], s[1].1)?,
            selector: load_record(nets.selector, SECTIONS[2], s[2].1)?,
            disc: load_record(nets.disc, SECTIONS[3], s[3].1)?,
        })
    }

    /// The networks on `device`, for inference.
    pub fn players_on(&self, device: &Device) -> Result<Players> {
        self.players(Players::new(&self.header.config, &self.header.spec, device))
    }

    /// The Adam states.
    pub fn optimisers(&self) -> Result<Optimisers> {
        let s = &self.sections;
        Ok(Optimisers {
            policy: load_optim(SECTIONS[4], s[4].1)?,
            value: load_optim(SECTIONS[5], s[5].1)?,
            selector: load_optim(SECTIONS[6], s[6].1)?,
            disc: load_optim(SECTIONS[7], s[7].1)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rehash(mut body: Vec<u8>) -> Vec<u8> {
        let d = Sha256::digest(&body);
        body.extend_from_slice(&d);
        body
    }

    #[test]
    fn a_well_checksummed_but_inconsistent_file_is_refused_without_panicking() {
        // a valid header that claims a section far longer than the file (or one that overflows)
        for len in [1_000_000usize, usize::MAX] {
            let header = Header {
                config: TrainConfig::preset(crate::algo::config::Preset::Quick),
                spec: TaskSpec {
                    name: "t".into(),
                    state_size: 1,
                    action_size: 1,
                    labels: 2,
                    action_scale: vec![1.0],
                    action_range: vec![[-1.0, 1.0]],
                    head: crate::task::Head::Gaussian,
                    primitive: false,
                    selector_inputs: None,
                },
                selector_temperature: 1.0,
                normaliser: Normaliser {
                    mean: vec![0.0],
                    std: vec![1.0],
                },
                fingerprint: "x".into(),
                iteration: 0,
                env_steps: 0,
                rng: RngState {
                    seed: "00".repeat(32),
                    stream: 0,
                    word_pos: "0".into(),
                },
                sections: vec![("policy".into(), len)],
            };
            let json = serde_json::to_vec(&header).unwrap();
            let mut body = MAGIC.to_vec();
            body.extend_from_slice(&VERSION.to_le_bytes());
            body.extend_from_slice(&(json.len() as u32).to_le_bytes());
            body.extend_from_slice(&json);
            body.extend_from_slice(&[7u8; 64]);
            let err = decode(&rehash(body)).unwrap_err().to_string();
            assert!(err.contains("section `policy` runs past the end"), "{err}");
        }
        // header length past the end
        let mut body = MAGIC.to_vec();
        body.extend_from_slice(&VERSION.to_le_bytes());
        body.extend_from_slice(&u32::MAX.to_le_bytes());
        body.extend_from_slice(&[0u8; 40]);
        assert!(decode(&rehash(body))
            .unwrap_err()
            .to_string()
            .contains("header length"));
        // a future version
        let mut body = MAGIC.to_vec();
        body.extend_from_slice(&9u32.to_le_bytes());
        body.extend_from_slice(&[0u8; 40]);
        assert!(decode(&rehash(body))
            .unwrap_err()
            .to_string()
            .contains("version 9"));
    }
}
