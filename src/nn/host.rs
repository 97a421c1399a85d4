//! Moving data between host vectors and burn tensors.

use burn::tensor::{Device, Tensor, TensorData};

/// A `[len / cols, cols]` matrix of row-major `v` on `device`.
pub fn matrix(v: &[f32], cols: usize, device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(v.to_vec(), [v.len() / cols, cols]), device)
}

/// A tensor's values, row-major.
pub fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().expect("f32 tensor")
}

/// The first value of a tensor (a loss, a mean).
pub fn scalar(t: Tensor<1>) -> f64 {
    values(t)[0] as f64
}
