//! burn modules. So far the paper's label-conditioned network, shared by the generator, value,
//! selector and discriminator shapes.

pub mod net;
