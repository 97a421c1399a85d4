//! Where the networks run: burn's CPU backend (`flex`, the default everywhere) or, in a build with
//! the `gpu` cargo feature, burn's wgpu backend (Vulkan, Metal or DX12 natively, WebGPU in a
//! browser). The choice is made at run time, per trainer; nothing in the core calls
//! `Device::default()`, which would prefer a compiled-in GPU and obey `BURN_DEVICE`.

use std::fmt;
use std::str::FromStr;

use burn::tensor::Device;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Whether this build has the GPU backend (the `gpu` cargo feature).
pub const GPU_COMPILED: bool = cfg!(feature = "gpu");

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
}

crate::choice::choice!(Compute { Cpu => "cpu", Gpu => "gpu" });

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
        for c in [Compute::Cpu, Compute::Gpu] {
            assert_eq!(c.name().parse::<Compute>().unwrap(), c);
        }
        let e = "tpu".parse::<Compute>().unwrap_err().to_string();
        assert!(
            e.contains("compute must be one of cpu, gpu, got \"tpu\""),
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

    #[cfg(not(feature = "gpu"))]
    #[test]
    fn a_build_without_the_feature_says_how_to_get_the_gpu() {
        let e = Compute::Gpu.device().unwrap_err().to_string();
        assert!(e.contains("--features gpu"), "{e}");
    }
}
