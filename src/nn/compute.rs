//! Where the networks run: burn's CPU backend (`flex`, the default everywhere), in a build with
//! the `ndarray` cargo feature burn's older `ndarray` CPU backend (for comparison: `bench train`
//! measures both in one run), or in a build with the `gpu` feature burn's wgpu backend (Vulkan,
//! Metal or DX12 natively, WebGPU in a browser). The choice is made at run time, per trainer;
//! nothing in the core calls `Device::default()`, which would prefer a compiled-in GPU and obey
//! `BURN_DEVICE`.

use std::fmt;
use std::str::FromStr;

use burn::tensor::Device;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Whether this build has the GPU backend (the `gpu` cargo feature).
pub const GPU_COMPILED: bool = cfg!(feature = "gpu");

/// Whether this build has burn's `ndarray` CPU backend (the `ndarray` cargo feature).
pub const NDARRAY_COMPILED: bool = cfg!(feature = "ndarray");

/// A compute backend, chosen at run time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "lowercase")]
pub enum Compute {
    /// burn's `flex` CPU backend (SIMD; natively also rayon). Results are deterministic per
    /// platform for a seed.
    #[default]
    Cpu,
    /// burn's wgpu backend on the first high-performance adapter; needs the `gpu` feature (and in
    /// a browser WebGPU, initialised once by `initGpu()`).
    Gpu,
    /// burn's `ndarray` CPU backend (single-threaded, no SIMD kernels of its own): the baseline
    /// `flex` replaced; needs the `ndarray` feature.
    Ndarray,
}

crate::choice::choice!(Compute { Cpu => "cpu", Gpu => "gpu", Ndarray => "ndarray" });

impl Compute {
    /// The backend's name, as the CLI and JS spell it.
    pub fn name(self) -> &'static str {
        crate::choice::Choice::name(self)
    }

    /// The device to build networks on (without autodiff). The GPU device is acquired on first
    /// use and shared afterwards; a build without the `gpu` feature, or a machine without an
    /// adapter, gets an error saying so.
    pub fn device(self) -> Result<Device> {
        match self {
            Compute::Cpu => Ok(Device::flex()),
            Compute::Gpu => gpu::device(),
            Compute::Ndarray => ndarray_device(),
        }
    }
}

impl fmt::Display for Compute {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Compute {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        crate::choice::parse(s, "compute")
    }
}

// burn 0.22 deprecates burn-ndarray in favour of flex; it stays here, behind its feature, as the
// baseline the speed of flex is measured against (`bench train --against ndarray`).
#[cfg(feature = "ndarray")]
#[allow(deprecated)]
fn ndarray_device() -> Result<Device> {
    Ok(Device::ndarray())
}

#[cfg(not(feature = "ndarray"))]
fn ndarray_device() -> Result<Device> {
    Err(Error::config(
        "compute",
        "'ndarray' needs a build with the `ndarray` cargo feature (cargo build --release \
         --features ndarray)",
    ))
}

/// Initialise the GPU device asynchronously (what a browser must do, since WebGPU cannot be
/// acquired synchronously there); natively [`Compute::device`] does it on first use. Calling it
/// again returns the device already acquired.
pub async fn init_gpu() -> Result<()> {
    gpu::init_async().await
}

#[cfg(not(feature = "gpu"))]
mod gpu {
    use super::*;

    fn missing() -> Error {
        Error::config(
            "compute",
            "'gpu' needs a build with the `gpu` cargo feature (cargo build --release \
             --features gpu; for the wasm package, wasm-pack build -- --features gpu)",
        )
    }

    pub fn device() -> Result<Device> {
        Err(missing())
    }

    pub async fn init_async() -> Result<()> {
        Err(missing())
    }
}

#[cfg(feature = "gpu")]
mod gpu {
    use std::sync::OnceLock;

    use super::*;

    /// The one wgpu device (burn's runtime cannot be initialised twice), or why there is none.
    static GPU: OnceLock<std::result::Result<Device, String>> = OnceLock::new();

    fn failed(e: impl fmt::Display) -> String {
        format!("'gpu': no GPU device could be initialised ({e})")
    }

    fn get() -> Option<Result<Device>> {
        GPU.get()
            .map(|r| r.clone().map_err(|e| Error::config("compute", e)))
    }

    #[cfg(not(target_family = "wasm"))]
    pub fn device() -> Result<Device> {
        GPU.get_or_init(|| Device::wgpu_options().init().map_err(failed))
            .clone()
            .map_err(|e| Error::config("compute", e))
    }

    #[cfg(target_family = "wasm")]
    pub fn device() -> Result<Device> {
        get().unwrap_or_else(|| {
            Err(Error::config(
                "compute",
                "'gpu' in a browser needs `await initGpu()` first (WebGPU is acquired \
                 asynchronously)",
            ))
        })
    }

    pub async fn init_async() -> Result<()> {
        if let Some(r) = get() {
            return r.map(|_| ());
        }
        let r = Device::wgpu_options().init_async().await.map_err(failed);
        let _ = GPU.set(r);
        get().expect("just set").map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_the_cpu_backend_whatever_is_compiled_in() {
        assert_eq!(Compute::default(), Compute::Cpu);
        assert!(Compute::Cpu.device().unwrap() == Device::flex());
        assert_eq!(serde_json::to_string(&Compute::Cpu).unwrap(), "\"cpu\"");
        assert_eq!(
            serde_json::from_str::<Compute>("\"gpu\"").unwrap(),
            Compute::Gpu
        );
    }

    #[test]
    fn names_parse_back_and_anything_else_is_refused() {
        for c in [Compute::Cpu, Compute::Gpu, Compute::Ndarray] {
            assert_eq!(c.name().parse::<Compute>().unwrap(), c);
        }
        let e = "tpu".parse::<Compute>().unwrap_err().to_string();
        assert!(
            e.contains("compute must be one of cpu, gpu, ndarray, got \"tpu\""),
            "{e}"
        );
    }

    /// With the feature, a machine without an adapter (these) gets an error, never a panic; the
    /// device, once acquired or refused, stays so.
    #[cfg(feature = "gpu")]
    #[test]
    fn the_gpu_is_a_device_or_an_error_that_says_why() {
        match Compute::Gpu.device() {
            Ok(d) => assert!(Compute::Gpu.device().unwrap() == d),
            Err(e) => {
                let e = e.to_string();
                assert!(e.contains("no GPU device"), "{e}");
                assert_eq!(Compute::Gpu.device().unwrap_err().to_string(), e);
            }
        }
        assert!(Compute::Cpu.device().unwrap() == Device::flex());
    }

    // tests/node.rs checks these messages in the wasm build too
    #[cfg(not(feature = "gpu"))]
    #[test]
    fn a_build_without_the_feature_says_how_to_get_the_gpu() {
        let e = Compute::Gpu.device().unwrap_err().to_string();
        assert!(e.contains("--features gpu"), "{e}");
    }

    #[cfg(not(feature = "ndarray"))]
    #[test]
    fn a_build_without_the_feature_says_how_to_get_ndarray() {
        let e = Compute::Ndarray.device().unwrap_err().to_string();
        assert!(e.contains("--features ndarray"), "{e}");
    }

    /// The same network on both CPU backends: the same outputs and, after one Adam step on the
    /// same loss, the same weights (within float rounding: the backends sum in different orders).
    #[cfg(feature = "ndarray")]
    #[test]
    fn ndarray_computes_what_flex_computes() {
        use burn::module::Module;
        use burn::nn::{Linear, LinearConfig};
        use burn::optim::{AdamConfig, GradientsParams};
        use burn::tensor::{Tensor, TensorData};
        let flex = Compute::Cpu.device().unwrap().autodiff();
        let nd = Compute::Ndarray.device().unwrap().autodiff();
        let x = |d: &Device| {
            let v = vec![0.1f32, -0.2, 0.3, 0.5, -1.0, 1.0, 0.0, 2.0, -0.5, 0.25];
            Tensor::<2>::from_data(TensorData::new(v, [2, 5]), d)
        };
        let values = |t: Tensor<2>| t.into_data().try_to_vec::<f32>().unwrap();
        let close = |a: &[f32], b: &[f32]| {
            a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (p - q).abs() < 1e-5)
        };
        let a: Linear = LinearConfig::new(5, 3).init(&flex);
        // fork, not to_device: the copy must stay a leaf of its own graph, with gradients
        let b = a.clone().fork(&nd);
        assert!(close(
            &values(a.forward(x(&flex))),
            &values(b.forward(x(&nd)))
        ));
        let step = |net: Linear, d: &Device| {
            let loss = net.forward(x(d)).powi_scalar(2).mean();
            let g = GradientsParams::from_grads(loss.backward(), &net);
            let mut opt = AdamConfig::new().init();
            opt.step(1e-2, net, g)
        };
        let w = |n: &Linear| values(n.weight.val());
        let before = w(&a);
        let (a, b) = (step(a, &flex), step(b, &nd));
        assert!(!close(&before, &w(&a)), "the step moves the weights");
        assert!(close(&w(&a), &w(&b)), "{:?} against {:?}", w(&a), w(&b));
    }
}
