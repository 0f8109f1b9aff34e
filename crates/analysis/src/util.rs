//! Atomic file output: write a temporary file in the destination's folder, then rename it over
//! the destination, so a reader never sees a half-written `analysis.json`, `sweep.csv` or PNG.

use crate::error::{AnalysisError, io_err};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A fresh temporary path beside `path` that keeps its extension (the PNG encoder picks the
/// format from it): `dir/.name.tmp-PID-N.ext`.
pub(crate) fn temp_path_beside(path: &Path) -> PathBuf {
    let dir = path.parent().unwrap_or_else(|| Path::new(""));
    let stem = path
        .file_stem()
        .map_or_else(|| "out".into(), |s| s.to_string_lossy().into_owned());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut name = format!(".{stem}.tmp-{}-{n}", std::process::id());
    if let Some(ext) = path.extension() {
        name.push('.');
        name.push_str(&ext.to_string_lossy());
    }
    dir.join(name)
}

/// Move a finished temporary file over `path`; removes the temporary file on failure.
pub(crate) fn commit_temp(tmp: &Path, path: &Path) -> Result<(), AnalysisError> {
    std::fs::rename(tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(tmp);
        io_err(path, e)
    })
}

/// Write `bytes` to `path` atomically (temporary file beside it, flushed, then renamed).
pub fn atomic_write(path: &Path, bytes: &[u8]) -> Result<(), AnalysisError> {
    let tmp = temp_path_beside(path);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(io_err(path, e));
    }
    commit_temp(&tmp, path)
}
