//! One module per subcommand; each parses, calls the library, and formats.

pub mod analyze;
pub mod prepare;
pub mod rheometer;
pub mod run;
pub mod scene;
pub mod shear;
pub mod tile;
pub mod timescales;
pub mod two_body;

/// What a subcommand returns: the text for stdout, or an error for `error: ...`.
pub type CmdResult = Result<String, crate::output::BoxError>;
