//! What a model file's burn records must hold before burn reads them.
//!
//! burn's loaders trust a record's layout: an optimiser tensor without a parameter id, a rank or
//! shape the network does not have, or a float type it does not use makes them panic, natively
//! or later in a training step, and in wasm a panic aborts the instance. So every section is read
//! here first with burn-pack's checked reader and compared with what the configured networks
//! write: a network's record tensor by tensor (name, type, shape) against a fresh network's, an
//! Adam state against the parameters of the network it belongs to. Values must be finite.

use std::collections::BTreeMap;

use burn::tensor::{Bytes, DType};
use burn_pack::{Reader, Scalar};

use crate::error::{Error, ModelFault, Result};

/// Parameter id -> shape, of one network as its record in the file holds it.
pub(crate) type Params = BTreeMap<u64, Vec<usize>>;

/// One tensor of a record: name, type, shape, parameter id and bytes.
struct Entry {
    name: String,
    dtype: DType,
    shape: Vec<usize>,
    id: Option<u64>,
    data: Bytes,
}

/// A record's tensors (sorted by name), scalars and string metadata.
struct Layout {
    tensors: Vec<Entry>,
    scalars: BTreeMap<String, Scalar>,
    metadata: BTreeMap<String, String>,
}

fn bad(section: &str, what: String) -> Error {
    Error::model(
        ModelFault::Corrupt,
        format!("section `{section}` is malformed: {what}"),
    )
}

fn layout(section: &str, bytes: &[u8]) -> Result<Layout> {
    let reader = Reader::from_bytes(Bytes::from_bytes_vec(bytes.to_vec()))
        .map_err(|e| bad(section, format!("{e}")))?;
    let scalars = reader.scalars().clone();
    let metadata = reader.metadata().clone();
    let mut tensors = Vec::new();
    for t in reader
        .into_tensors()
        .map_err(|e| bad(section, format!("{e}")))?
    {
        let data = t.to_bytes().map_err(|e| bad(section, format!("{e}")))?;
        tensors.push(Entry {
            shape: t.shape.to_vec(),
            name: t.name,
            dtype: t.dtype,
            id: t.param_id,
            data,
        });
    }
    tensors.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(Layout {
        tensors,
        scalars,
        metadata,
    })
}

/// Refuse anything but finite f32 values.
fn finite(section: &str, e: &Entry) -> Result<()> {
    if e.dtype != DType::F32 {
        return Err(bad(
            section,
            format!("tensor `{}` is {:?}, not f32", e.name, e.dtype),
        ));
    }
    let n = e.shape.iter().try_fold(1usize, |n, &d| n.checked_mul(d));
    if n.and_then(|n| n.checked_mul(4)) != Some(e.data.len()) {
        return Err(bad(
            section,
            format!(
                "tensor `{}` has {} bytes for shape {:?}",
                e.name,
                e.data.len(),
                e.shape
            ),
        ));
    }
    let ok = e
        .data
        .chunks_exact(4)
        .all(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]).is_finite());
    if !ok {
        return Err(bad(
            section,
            format!("tensor `{}` holds a non-finite value", e.name),
        ));
    }
    Ok(())
}

/// Check a network's record `bytes` against `template`, the record of a fresh network of the
/// configured shape; the parameters (id -> shape) it holds.
pub(crate) fn check_network(section: &str, bytes: &[u8], template: &[u8]) -> Result<Params> {
    let got = layout(section, bytes)?;
    let want = layout(section, template)?;
    let names = |l: &Layout| l.tensors.iter().map(|e| e.name.clone()).collect::<Vec<_>>();
    if names(&got) != names(&want) {
        return Err(bad(
            section,
            format!(
                "it holds tensors {:?}, the configured network {:?}",
                names(&got),
                names(&want)
            ),
        ));
    }
    for (g, w) in got.tensors.iter().zip(&want.tensors) {
        if g.shape != w.shape {
            return Err(bad(
                section,
                format!(
                    "tensor `{}` has shape {:?}, the configured network {:?}",
                    g.name, g.shape, w.shape
                ),
            ));
        }
    }
    let params = params_in(section, &got)?;
    let keys = |m: &BTreeMap<String, Scalar>| m.keys().cloned().collect::<Vec<_>>();
    if keys(&got.scalars) != keys(&want.scalars) || got.metadata != want.metadata {
        return Err(bad(
            section,
            "its scalars or metadata are not a network's".into(),
        ));
    }
    Ok(params)
}

/// The parameter id that a name `{id}.{leaf}` of an optimiser record belongs to, if one of
/// `params`.
fn owner<'a>(name: &'a str, params: &Params) -> Option<(u64, &'a str)> {
    let (id, leaf) = name.split_once('.')?;
    let id = id.parse::<u64>().ok()?;
    params.contains_key(&id).then_some((id, leaf))
}

/// Check an Adam state's record against `params`, those of the network it optimises: every
/// state tensor belongs to one of them and has its shape, every scalar names one of them, and a
/// recorded rank is the parameter's.
pub(crate) fn check_optimiser(section: &str, bytes: &[u8], params: &Params) -> Result<()> {
    let l = layout(section, bytes)?;
    for e in &l.tensors {
        let id =
            e.id.ok_or_else(|| bad(section, format!("tensor `{}` has no parameter id", e.name)))?;
        let shape = params
            .get(&id)
            .ok_or_else(|| bad(section, format!("tensor `{}` is for no parameter", e.name)))?;
        if owner(&e.name, params).map(|o| o.0) != Some(id) || &e.shape != shape {
            return Err(bad(
                section,
                format!(
                    "tensor `{}` of shape {:?} does not fit its parameter's shape {shape:?}",
                    e.name, e.shape
                ),
            ));
        }
        finite(section, e)?;
    }
    for (name, value) in &l.scalars {
        let (id, leaf) = owner(name, params)
            .ok_or_else(|| bad(section, format!("scalar `{name}` is for no parameter")))?;
        let ok = match (leaf, value) {
            ("__rank", Scalar::UInt(r)) => *r as usize == params[&id].len(),
            ("__rank", Scalar::Int(r)) => *r >= 0 && *r as usize == params[&id].len(),
            ("__rank", _) => false,
            (_, Scalar::Float(x)) => x.is_finite(),
            _ => true,
        };
        if !ok {
            return Err(bad(section, format!("scalar `{name}` is {value:?}")));
        }
    }
    if let Some(k) = l
        .metadata
        .keys()
        .find(|k| !k.parse::<u64>().is_ok_and(|id| params.contains_key(&id)))
    {
        return Err(bad(section, format!("metadata `{k}` is for no parameter")));
    }
    Ok(())
}

/// The parameters of a network's record, read without a template (for the Adam states of a
/// file whose networks are checked when they are built).
pub(crate) fn params_of(section: &str, bytes: &[u8]) -> Result<Params> {
    params_in(section, &layout(section, bytes)?)
}

/// A record's parameters (id -> shape), each finite f32 with an id of its own.
fn params_in(section: &str, l: &Layout) -> Result<Params> {
    let mut params = Params::new();
    for e in &l.tensors {
        finite(section, e)?;
        let id =
            e.id.ok_or_else(|| bad(section, format!("tensor `{}` has no parameter id", e.name)))?;
        if params.insert(id, e.shape.clone()).is_some() {
            return Err(bad(section, format!("parameter id {id} is used twice")));
        }
    }
    Ok(params)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algo::checkpoint::{decode, SECTIONS};
    use crate::algo::tests::{burn_lock, line_config};
    use crate::algo::Trainer;
    use crate::task::line::LineTask;

    fn model() -> Vec<u8> {
        let _g = burn_lock();
        let mut t = Trainer::new(LineTask::default(), line_config()).unwrap();
        t.iterate().unwrap();
        t.save().unwrap()
    }

    /// The counts the reader checks section sizes against are the networks' own.
    #[test]
    fn parameter_counts_are_the_networks() {
        use crate::algo::players::Players;
        use burn::module::Module;
        let task = LineTask::default();
        let spec = crate::task::Task::spec(&task);
        for config in [
            line_config(),
            crate::algo::TrainConfig::preset(crate::algo::Preset::Paper),
        ] {
            let dev = crate::nn::Compute::Cpu.device().unwrap();
            let p = Players::new(&config, &spec, &dev);
            let real = [
                p.policy.num_params(),
                p.value.num_params(),
                p.selector.num_params(),
                p.disc.num_params(),
            ];
            assert_eq!(Players::parameters(&config, &spec), real);
        }
    }

    #[test]
    fn another_networks_records_and_non_finite_values_are_refused() {
        let bytes = model();
        let (_, s) = decode(&bytes).unwrap();
        let policy = params_of(SECTIONS[0], s[0].1).unwrap();
        let value = params_of(SECTIONS[1], s[1].1).unwrap();
        assert!(!policy.is_empty() && policy.keys().all(|k| !value.contains_key(k)));
        // each Adam state fits its own network and no other
        check_optimiser(SECTIONS[4], s[4].1, &policy).unwrap();
        let e = check_optimiser(SECTIONS[4], s[5].1, &policy)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`policy.adam`") && e.contains("no parameter"),
            "{e}"
        );
        // a network's record against another network's template
        let e = check_network(SECTIONS[1], s[1].1, s[2].1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`value`") && e.contains("shape"), "{e}");
        check_network(SECTIONS[1], s[1].1, s[1].1).unwrap();
        // a NaN as the first weight (the data section starts 256-byte aligned after the metadata)
        let mut nan = s[0].1.to_vec();
        let meta = u32::from_le_bytes(nan[6..10].try_into().unwrap()) as usize;
        let at = (10 + meta).div_ceil(256) * 256;
        nan[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        let e = check_network(SECTIONS[0], &nan, s[0].1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("non-finite"), "{e}");
        // not a record at all
        let e = params_of(SECTIONS[2], &[1, 2, 3]).unwrap_err().to_string();
        assert!(e.contains("`selector` is malformed"), "{e}");
    }
}
