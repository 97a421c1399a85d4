//! Parameters and gradients of a module as one flat `f32` vector, in the module's visit order:
//! what TRPO's conjugate gradient and line search work on.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::{Tensor, TensorData};

struct Params<'a>(&'a mut Vec<f32>);

impl ModuleVisitor for Params<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let v = param.val().into_data().try_to_vec::<f32>();
        self.0.extend(v.expect("f32 parameter"));
    }
}

struct Grads<'a> {
    grads: &'a GradientsParams,
    out: &'a mut Vec<f32>,
}

impl ModuleVisitor for Grads<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let n = param.val().shape().num_elements();
        match self.grads.get::<D>(param.id) {
            Some(g) => {
                let v = g.into_data().try_to_vec::<f32>();
                self.out.extend(v.expect("f32 gradient"));
            }
            None => self.out.extend(std::iter::repeat_n(0.0, n)),
        }
    }
}

struct Assign<'a> {
    flat: &'a [f32],
    offset: usize,
}

impl ModuleMapper for Assign<'_> {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let (id, tensor, mapper) = param.consume();
        let shape = tensor.shape();
        let n = shape.num_elements();
        let device = tensor.device();
        let require_grad = tensor.is_require_grad();
        let values = self.flat[self.offset..self.offset + n].to_vec();
        self.offset += n;
        let mut t = Tensor::<D>::from_data(TensorData::new(values, shape), &device);
        if require_grad {
            t = t.require_grad();
        }
        Param::from_mapped_value(id, t, mapper)
    }
}

/// All float parameters of `m`, flattened.
pub fn params<M: Module>(m: &M) -> Vec<f32> {
    let mut out = Vec::with_capacity(m.num_params());
    m.visit(&mut Params(&mut out));
    out
}

/// The gradients of `m`'s parameters in `grads` (zero where a parameter has none), flattened.
pub fn grads<M: Module>(m: &M, grads: &GradientsParams) -> Vec<f32> {
    let mut out = Vec::with_capacity(m.num_params());
    m.visit(&mut Grads {
        grads,
        out: &mut out,
    });
    out
}

/// `m` with its parameters replaced by `flat` (same order and length as [`params`]); parameter
/// ids and gradient requirements are kept, so optimiser state still matches.
pub fn assign<M: Module>(m: M, flat: &[f32]) -> M {
    assert_eq!(flat.len(), m.num_params(), "flat parameter length");
    m.map(&mut Assign { flat, offset: 0 })
}

/// Dot product.
pub fn dot(a: &[f32], b: &[f32]) -> f64 {
    a.iter().zip(b).map(|(x, y)| *x as f64 * *y as f64).sum()
}
