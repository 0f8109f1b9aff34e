//! Replacing an earlier run only once the new one has something to show (`run --force`,
//! `shear --force`).
//!
//! The new run is written aside, into the staging folder [`STAGING`] inside the target
//! folder, while the earlier run stays where it was, whole. Only when the new run has finished
//! is it swapped in ([`swap_in`]): the earlier run's entries are moved into [`REPLACED`], the
//! new ones up into the target, and [`REPLACED`] is removed. A new run that fails or is killed
//! leaves the earlier run untouched (`shear --resume` continues a killed replacement). Only the
//! entries a run writes are moved: other files in the folder are left alone.

use crate::output::{BoxError, warn};
use std::path::{Path, PathBuf};

/// The staging folder of a replacement, inside the target folder.
pub const STAGING: &str = ".replacement";
/// Where the earlier run's entries wait during a swap, inside the target folder.
pub const REPLACED: &str = ".replaced";

/// Refuses a folder in which a swap was interrupted (a kill between its renames): the earlier
/// run's entries are then in [`REPLACED`], and the user decides which run to keep.
pub fn check_no_interrupted_swap(dir: &Path) -> Result<(), BoxError> {
    let replaced = dir.join(REPLACED);
    if replaced.exists() {
        return Err(format!(
            "'{}' holds the earlier run that an interrupted replacement (--force) was removing: \
             move the files you want to keep out of it (the new run's files are in '{}'), then \
             remove '{}' and run the command again",
            replaced.display(),
            dir.display(),
            replaced.display()
        )
        .into());
    }
    Ok(())
}

/// A fresh staging folder `dir/`[`STAGING`] (a stale one, left by a replacement that failed
/// or was killed, is removed with a note).
pub fn stage(dir: &Path) -> Result<PathBuf, BoxError> {
    let staging = dir.join(STAGING);
    if staging.exists() {
        warn(&format!(
            "removing '{}', the unfinished replacement run of an earlier --force",
            staging.display()
        ));
        std::fs::remove_dir_all(&staging)
            .map_err(|e| format!("cannot remove '{}': {e}", staging.display()))?;
    }
    Ok(staging)
}

/// Swaps the entries `names` of `staged` into `dir`: those of the earlier run in `dir` are
/// moved aside into `dir/`[`REPLACED`] first, then the new ones are moved in, then the earlier
/// ones are deleted and `staged` is removed if it is empty. Returns the names replaced.
pub fn swap_in(dir: &Path, staged: &Path, names: &[&str]) -> Result<Vec<String>, BoxError> {
    let aside = dir.join(REPLACED);
    let rename = |from: &Path, to: &Path| {
        std::fs::rename(from, to).map_err(|e| {
            BoxError::from(format!(
                "cannot move '{}' to '{}': {e}",
                from.display(),
                to.display()
            ))
        })
    };
    let old: Vec<&str> = names
        .iter()
        .copied()
        .filter(|n| dir.join(n).symlink_metadata().is_ok())
        .collect();
    if !old.is_empty() {
        std::fs::create_dir_all(&aside)
            .map_err(|e| format!("cannot create '{}': {e}", aside.display()))?;
        for n in &old {
            rename(&dir.join(n), &aside.join(n))?;
        }
    }
    for n in names {
        let from = staged.join(n);
        if from.symlink_metadata().is_ok() {
            rename(&from, &dir.join(n))?;
        }
    }
    if aside.exists() {
        std::fs::remove_dir_all(&aside)
            .map_err(|e| format!("cannot remove '{}': {e}", aside.display()))?;
    }
    // Empty now unless it held something a run does not write (kept then).
    let _ = std::fs::remove_dir(staged);
    Ok(old.iter().map(|s| (*s).to_owned()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swap_replaces_only_the_named_entries() {
        let dir = std::env::temp_dir().join(format!("softdyn-swap-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let staged = dir.join(STAGING);
        std::fs::create_dir_all(staged.join("vtk")).unwrap();
        std::fs::create_dir_all(dir.join("vtk")).unwrap();
        std::fs::write(dir.join("series.csv"), "old").unwrap();
        std::fs::write(dir.join("final.json"), "old").unwrap();
        std::fs::write(dir.join("vtk/old.vtu"), "old").unwrap();
        std::fs::write(dir.join("notes.txt"), "mine").unwrap();
        std::fs::write(staged.join("series.csv"), "new").unwrap();
        std::fs::write(staged.join("vtk/new.vtu"), "new").unwrap();
        let replaced = swap_in(&dir, &staged, &["series.csv", "final.json", "vtk"]).unwrap();
        assert_eq!(replaced, ["series.csv", "final.json", "vtk"]);
        assert_eq!(
            std::fs::read_to_string(dir.join("series.csv")).unwrap(),
            "new"
        );
        assert!(!dir.join("final.json").exists());
        assert!(dir.join("vtk/new.vtu").exists() && !dir.join("vtk/old.vtu").exists());
        assert_eq!(
            std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
            "mine"
        );
        assert!(!staged.exists() && !dir.join(REPLACED).exists());
        check_no_interrupted_swap(&dir).unwrap();
        std::fs::create_dir_all(dir.join(REPLACED)).unwrap();
        assert!(check_no_interrupted_swap(&dir).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
