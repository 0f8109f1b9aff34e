//! Error values of this crate: every error names the file (or the command-line option), the key
//! or field, and the reason, so that a user can fix the input without reading the code.

use std::fmt;

/// A semantic problem with one key of a [`Scene`](crate::Scene), found by
/// [`Scene::validate`](crate::Scene::validate). Its `Display` reads like
/// `material.h0 must be positive, got -0.001`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ValidationError {
    /// Dotted key path of the offending value, e.g. `material.h0` or `system.aspect`.
    pub key: String,
    /// What is wrong, phrased to follow the key: `must be positive, got -0.001`.
    pub reason: String,
}

impl ValidationError {
    /// A problem with `key`, described by `reason` (which follows the key in the message).
    pub fn new(key: impl Into<String>, reason: impl Into<String>) -> Self {
        ValidationError {
            key: key.into(),
            reason: reason.into(),
        }
    }
}

impl fmt::Display for ValidationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}", self.key, self.reason)
    }
}

impl std::error::Error for ValidationError {}

/// 1-based line and column of a position in a scene file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Position {
    /// Line number, counted from 1.
    pub line: usize,
    /// Column number (in characters), counted from 1.
    pub column: usize,
}

/// Why a scene could not be read, parsed, validated or have overrides applied.
///
/// `Display` gives `FILE[:LINE:COLUMN]: KEY REASON`, e.g.
/// `s.toml:3:6: material.h0 must be positive, got -0.001`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SceneError {
    /// The file could not be read.
    Io {
        /// The file name as given.
        file: String,
        /// The operating system's message.
        message: String,
    },
    /// The text is not valid TOML (syntax error, duplicate key, ...).
    Syntax {
        /// The file name as given.
        file: String,
        /// Where the parser stopped, when it says.
        position: Option<Position>,
        /// The parser's message.
        message: String,
    },
    /// A key is unknown, has the wrong type, or has a value out of range.
    Invalid {
        /// The file name, or `command-line option --NAME` for an override.
        file: String,
        /// Where the key is in the file, when it is in the file.
        position: Option<Position>,
        /// Dotted key path, e.g. `material.h0`.
        key: String,
        /// What is wrong, phrased to follow the key.
        reason: String,
    },
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let at = |f: &mut fmt::Formatter<'_>, file: &str, p: &Option<Position>| match p {
            Some(p) => write!(f, "{file}:{}:{}", p.line, p.column),
            None => write!(f, "{file}"),
        };
        match self {
            SceneError::Io { file, message } => write!(f, "{file}: cannot read scene: {message}"),
            SceneError::Syntax {
                file,
                position,
                message,
            } => {
                at(f, file, position)?;
                write!(f, ": TOML syntax error: {message}")
            }
            SceneError::Invalid {
                file,
                position,
                key,
                reason,
            } => {
                at(f, file, position)?;
                write!(f, ": {key} {reason}")
            }
        }
    }
}

impl std::error::Error for SceneError {}

/// Why a state file (packing, checkpoint, final state) could not be read or written.
///
/// `Display` names the file, and the field, particle or pair involved, e.g.
/// `packing.json: particles[12].radius must be positive, got -0.5`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StateError {
    /// Reading, writing, syncing or renaming failed.
    Io {
        /// The file name.
        file: String,
        /// The operating system's message.
        message: String,
    },
    /// The file ends before the JSON document does: an interrupted write or a cut copy.
    Truncated {
        /// The file name.
        file: String,
        /// 1-based line where the text ends.
        line: usize,
        /// 1-based column where the text ends.
        column: usize,
    },
    /// The file is not JSON, or is JSON of the wrong shape (a missing or unknown field, a
    /// string or `null` where a number belongs, ...).
    Malformed {
        /// The file name.
        file: String,
        /// Dotted path of the field involved (`particles[3].radius`), empty when unknown.
        field: String,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// serde_json's message.
        message: String,
    },
    /// `format` is not `"softdyn-state"`: this is not a softdyn state file.
    Format {
        /// The file name.
        file: String,
        /// What the file has in its `format` field (or a description of its absence).
        found: String,
    },
    /// `format_version` is not one this build reads.
    Version {
        /// The file name.
        file: String,
        /// The version in the file.
        found: u64,
        /// The version this build writes and reads.
        supported: u32,
    },
    /// The JSON is well formed but a value is not acceptable (negative radius, pair index out of
    /// range, duplicate pair, particle outside the cell, non-finite number, invalid scene, ...).
    Invalid {
        /// The file name.
        file: String,
        /// Dotted path of the field: `particles[12].radius`, `pairs[3]`, `scene.material.h0`.
        field: String,
        /// What is wrong, phrased to follow the field.
        reason: String,
    },
}

impl fmt::Display for StateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StateError::Io { file, message } => write!(f, "{file}: {message}"),
            StateError::Truncated { file, line, column } => write!(
                f,
                "{file}: truncated state file: the JSON ends early (line {line}, column {column}); \
                 the write was probably interrupted"
            ),
            StateError::Malformed {
                file,
                field,
                line,
                column,
                message,
            } => {
                if field.is_empty() {
                    write!(
                        f,
                        "{file}:{line}:{column}: not a valid state file: {message}"
                    )
                } else {
                    write!(
                        f,
                        "{file}:{line}:{column}: not a valid state file: {field}: {message}"
                    )
                }
            }
            StateError::Format { file, found } => write!(
                f,
                "{file}: not a softdyn state file: format is {found}, expected \"softdyn-state\""
            ),
            StateError::Version {
                file,
                found,
                supported,
            } => write!(
                f,
                "{file}: state file format_version {found} is not supported (this softdyn reads \
                 version {supported})"
            ),
            StateError::Invalid {
                file,
                field,
                reason,
            } => write!(f, "{file}: {field} {reason}"),
        }
    }
}

impl std::error::Error for StateError {}
