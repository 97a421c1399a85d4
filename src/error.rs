//! The core error type; the CLI and the wasm boundary convert it at their edges.

/// Errors of the core library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An invalid configuration value.
    #[error("invalid config: {0}")]
    Config(String),
    /// Malformed input data (file contents, shapes, values).
    #[error("{0}")]
    Data(String),
    /// A non-finite loss, gradient or step during training.
    #[error("numerical failure: {0}")]
    Numeric(String),
    /// A model file that cannot be read.
    #[error("invalid model file: {0}")]
    Model(String),
    /// An I/O failure.
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// Result with the core error.
pub type Result<T> = std::result::Result<T, Error>;
