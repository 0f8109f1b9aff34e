//! Output helpers shared by the subcommands: stdout that tolerates a closed pipe, and
//! atomic file writes.

use std::io::{self, Write};
use std::path::Path;

/// Error type of the subcommands.
pub type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// Writes `text` to stdout; a reader that closed the pipe early (`| head`) is not an error.
pub fn print_stdout(text: &str) -> Result<(), BoxError> {
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != io::ErrorKind::BrokenPipe => {
            Err(format!("cannot write to stdout: {e}").into())
        }
        _ => Ok(()),
    }
}

/// Writes `bytes` to `path` atomically (temporary file in the same directory, synced, renamed:
/// a reader never sees a half-written file), with the path in the error.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), BoxError> {
    softdyn_scene::write_atomic_bytes(path, bytes)
        .map_err(|e| format!("cannot write '{}': {e}", path.display()).into())
}

/// `x` in `%.4e` style (`1.0234e-5`), or `0` for an exact zero.
pub fn sci(x: f64) -> String {
    if x == 0.0 {
        "0".to_owned()
    } else {
        format!("{x:.4e}")
    }
}

/// A log10 value with two decimals, or `-` when undefined (zero time).
pub fn log10_text(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_owned(), |v| format!("{v:.2}"))
}

/// Writes `warning: {msg}` on stderr (a closed stderr is ignored).
pub fn warn(msg: &str) {
    let _ = writeln!(io::stderr(), "warning: {msg}");
}

/// A number with 4 significant digits, plain between 1e-3 and 1e5, else scientific (`-` for
/// NaN: an undefined value).
pub fn num(x: f64) -> String {
    if x.is_nan() {
        return "-".to_owned();
    }
    let a = x.abs();
    if x == 0.0 {
        "0".to_owned()
    } else if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}
