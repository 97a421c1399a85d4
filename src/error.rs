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
    /// Malformed input data (file contents, shapes, values): its kind, and a message that names
    /// the input (the file, line, field or argument) and what is wrong with it.
    #[error("{message}")]
    Data {
        /// What kind of fault.
        kind: DataFault,
        /// The message.
        message: String,
    },
    /// A non-finite loss, gradient, state or step during training.
    #[error("numerical failure{}: {what}", iteration.map_or(String::new(), |i| format!(" at iteration {i}")))]
    Numeric {
        /// The training iteration (1-based) it happened in, once known.
        iteration: Option<usize>,
        /// What was not finite.
        what: String,
    },
    /// A model file that cannot be read, or a model that does not fit what it is asked to do:
    /// its kind, the file where one is known, and what is wrong.
    #[error("invalid model file{}: {message}", file.as_ref().map_or(String::new(), |p| format!(" {}", p.display())))]
    Model {
        /// What kind of fault.
        kind: ModelFault,
        /// The file, where the caller read one.
        file: Option<PathBuf>,
        /// What is wrong.
        message: String,
    },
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

/// The kinds of [`Error::Data`], for a caller to match on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DataFault {
    /// A value, buffer or set of the wrong length, width or count.
    Shape,
    /// A NaN or infinite number.
    NotFinite,
    /// Text, bytes or JSON that do not parse, or parse into something inconsistent.
    Malformed,
    /// A set whose checksum is not the recorded one.
    Checksum,
    /// Nothing to work on: an empty set, file, split or selection.
    Empty,
    /// Something named or referenced that the input does not hold (a column, a vehicle's row,
    /// a location, a folder's record).
    Missing,
    /// An index or label out of range, or picked twice.
    OutOfRange,
    /// Data of another kind than the operation needs (driving without latent intents where an
    /// intent is needed).
    Unsupported,
    /// A call out of sequence (a step asked for an episode that was not followed).
    Sequence,
}

/// The kinds of [`Error::Model`], for a caller to match on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelFault {
    /// Not a model file, or a truncated or corrupted one (its bytes, header or sections).
    Corrupt,
    /// A format version this build does not read.
    Version,
    /// A model of another task, state layout, network or set of demonstrations than the one it
    /// is used with.
    Mismatch,
    /// A readable file whose configuration or values are invalid.
    Invalid,
    /// The networks or the optimiser state could not be encoded.
    Encode,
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

    /// [`Error::Data`] of `kind`.
    pub fn data(kind: DataFault, message: impl Into<String>) -> Self {
        Error::Data {
            kind,
            message: message.into(),
        }
    }

    /// [`Error::Model`] of `kind`, its file not yet known.
    pub fn model(kind: ModelFault, message: impl Into<String>) -> Self {
        Error::Model {
            kind,
            file: None,
            message: message.into(),
        }
    }

    /// This error with `path` as its model file, where it is an [`Error::Model`] without one
    /// (others unchanged).
    pub fn in_model_file(self, path: impl AsRef<std::path::Path>) -> Self {
        match self {
            Error::Model {
                kind,
                file: None,
                message,
            } => Error::Model {
                kind,
                file: Some(path.as_ref().to_path_buf()),
                message,
            },
            e => e,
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
