//! burn modules: the paper's label-conditioned network and the four Triple-GAIL networks built
//! from it, plus flat parameter vectors for TRPO.

pub mod flat;
pub mod host;
pub mod models;
pub mod net;
