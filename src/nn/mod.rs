//! burn modules and their helpers: where they run (`compute`), the paper's label-conditioned network, the Gaussian policy,
//! the discriminator, the state normaliser, flat parameter vectors for TRPO and host/tensor
//! conversions.

pub mod compute;
pub mod discriminator;
pub mod flat;
pub mod host;
pub mod net;
pub mod normalise;
pub mod policy;

pub use compute::Compute;
pub use discriminator::{DiscShape, Discriminator};
pub use net::{ConditionedNet, NetShape};
pub use normalise::Normaliser;
pub use policy::GaussianPolicy;
