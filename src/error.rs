//! The core error type; the CLI and the wasm boundary convert it at their edges.

use std::path::PathBuf;

/// Errors of the core library. Each variant carries its context as fields, so that a caller
/// matches on them instead of reading the message.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An invalid configuration value: the field (its camelCase path, such as `drivers.headway`,
    /// or the option, such as `--shard`; empty for the config as a whole) and what is wrong with
    /// it, said of the field ("must be in (0, 150], got -5"), so that the two read as a sentence.
    #[error("invalid config: {}", config_text(field, message))]
    Config {
        /// The field.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// Malformed input data (file contents, shapes, values).
    #[error("{0}")]
    Data(String),
    /// A non-finite loss, gradient, state or step during training.
    #[error("numerical failure{}: {what}", iteration.map_or(String::new(), |i| format!(" at iteration {i}")))]
    Numeric {
        /// The training iteration (1-based) it happened in, once known.
        iteration: Option<usize>,
        /// What was not finite.
        what: String,
    },
    /// A model file that cannot be read.
    #[error("invalid model file: {0}")]
    Model(String),
    /// A file that cannot be read or written.
    #[error("{}: {source}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// An I/O failure that concerns no one file (a child process, a pipe).
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

fn config_text(field: &str, message: &str) -> String {
    if field.is_empty() {
        message.to_string()
    } else {
        format!("{field} {message}")
    }
}

impl Error {
    /// [`Error::Config`] of `field`.
    pub fn config(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Config {
            field: field.into(),
            message: message.into(),
        }
    }

    /// [`Error::Numeric`] not yet placed in an iteration.
    pub fn numeric(what: impl Into<String>) -> Self {
        Error::Numeric {
            iteration: None,
            what: what.into(),
        }
    }

    /// [`Error::File`] of `path`.
    pub fn file(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        Error::File {
            path: path.as_ref().to_path_buf(),
            source,
        }
    }

    /// This error, a [`Error::Numeric`] without an iteration placed in `iteration` (others unchanged).
    pub fn at_iteration(self, iteration: usize) -> Self {
        match self {
            Error::Numeric {
                iteration: None,
                what,
            } => Error::Numeric {
                iteration: Some(iteration),
                what,
            },
            e => e,
        }
    }
}

/// Result with the core error.
pub type Result<T> = std::result::Result<T, Error>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_their_context_once() {
        let e = Error::numeric("non-finite policy gradient").at_iteration(3);
        assert_eq!(
            e.to_string(),
            "numerical failure at iteration 3: non-finite policy gradient"
        );
        // Placing it again keeps the first iteration.
        assert!(matches!(
            e.at_iteration(4),
            Error::Numeric {
                iteration: Some(3),
                ..
            }
        ));
        assert_eq!(
            Error::config("drivers.headway", "must be positive").to_string(),
            "invalid config: drivers.headway must be positive"
        );
        assert_eq!(
            Error::config("", "a training config must be a JSON object").to_string(),
            "invalid config: a training config must be a JSON object"
        );
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "not found");
        assert_eq!(
            Error::file("a/b.json", io).to_string(),
            "a/b.json: not found"
        );
    }
}
