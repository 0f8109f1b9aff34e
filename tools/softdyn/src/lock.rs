//! An exclusive lock on a run folder, so that two `shear` (or `run`, or `--resume`) processes
//! never write into one folder at once.
//!
//! The lock is the file [`LOCK_FILE`] in the folder, created with `create_new` (atomic: of two
//! processes racing, one wins) and holding who took it: process id, host, the process's start
//! tick (so that a reused process id is not mistaken for the holder), the time and the
//! command line. It is removed when the [`RunLock`] is dropped. A lock left behind by a process
//! that no longer exists (killed with SIGKILL, a crash) is taken over, with a note on stderr; a
//! lock of a live process, or of a process on another host (which cannot be checked from
//! here), is refused with who holds it.

use crate::output::{BoxError, warn};
use serde::{Deserialize, Serialize};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// File name of the lock inside a run folder.
pub const LOCK_FILE: &str = ".softdyn.lock";

/// Who holds a lock, as written in the lock file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Holder {
    /// Process id.
    pub pid: u32,
    /// Host name.
    pub host: String,
    /// Start tick of the process (field 22 of `/proc/PID/stat`; `None` where unknown).
    #[serde(default)]
    pub start_tick: Option<u64>,
    /// When the lock was taken, seconds since the Unix epoch.
    pub since: u64,
    /// The command line of the holder.
    #[serde(default)]
    pub command: String,
}

impl Holder {
    /// This process.
    fn me() -> Holder {
        let pid = std::process::id();
        Holder {
            pid,
            host: host_name(),
            start_tick: start_tick(pid),
            since: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
            command: std::env::args().collect::<Vec<_>>().join(" "),
        }
    }

    /// `pid P on host H since DATE (softdyn ...)`.
    pub fn describe(&self) -> String {
        let command = if self.command.is_empty() {
            String::new()
        } else {
            format!(": {}", self.command)
        };
        format!(
            "pid {} on host {} since {}{command}",
            self.pid,
            self.host,
            utc_text(self.since)
        )
    }

    /// Whether the holder is known to be gone: same host and no such process, or a process of
    /// that id started at another tick (the id was reused).
    fn is_gone(&self) -> bool {
        if self.host != host_name() || !Path::new("/proc/self").exists() {
            return false;
        }
        let Some(stat) = proc_stat(self.pid) else {
            return true;
        };
        // A killed process that its parent has not reaped yet (a zombie) is gone too.
        if matches!(stat.first().map(String::as_str), Some("Z" | "X" | "x")) {
            return true;
        }
        match (
            self.start_tick,
            stat.get(19).and_then(|t| t.parse::<u64>().ok()),
        ) {
            (Some(then), Some(now)) => then != now,
            _ => false,
        }
    }
}

/// A held lock on a run folder; dropping it removes the lock file (and the folder, when
/// taking the lock created it and nothing else was written there).
#[derive(Debug)]
pub struct RunLock {
    path: PathBuf,
    dir: PathBuf,
    created_dir: bool,
    holder: Holder,
}

impl RunLock {
    /// Takes the lock on `dir` (created if missing), or refuses with who holds it. A stale lock (its process gone) is taken over with a note.
    pub fn acquire(dir: &Path) -> Result<RunLock, BoxError> {
        let created_dir = !dir.exists();
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create the folder '{}': {e}", dir.display()))?;
        let path = dir.join(LOCK_FILE);
        let holder = Holder::me();
        let mut bytes = serde_json::to_vec_pretty(&holder)?;
        bytes.push(b'\n');
        // Two tries: the second after removing a stale lock.
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    f.write_all(&bytes)
                        .and_then(|()| f.sync_all())
                        .map_err(|e| format!("cannot write the lock '{}': {e}", path.display()))?;
                    return Ok(RunLock {
                        path,
                        dir: dir.to_path_buf(),
                        created_dir,
                        holder,
                    });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let text = std::fs::read_to_string(&path).unwrap_or_default();
                    let Ok(other) = serde_json::from_str::<Holder>(&text) else {
                        return Err(format!(
                            "'{}' is locked by '{}', which cannot be read as a softdyn lock: if no \
                             softdyn process works in this folder, remove that file",
                            dir.display(),
                            path.display()
                        )
                        .into());
                    };
                    if !other.is_gone() {
                        let remote = if other.host == host_name() {
                            String::new()
                        } else {
                            format!(
                                " (another host: if that process is gone, remove '{}')",
                                path.display()
                            )
                        };
                        return Err(format!(
                            "'{}' is in use by another softdyn process, {}{remote}: wait for it \
                             to finish, or choose another folder",
                            dir.display(),
                            other.describe()
                        )
                        .into());
                    }
                    warn(&format!(
                        "'{}': taking over the lock of a softdyn process that is gone ({})",
                        dir.display(),
                        other.describe()
                    ));
                    std::fs::remove_file(&path).map_err(|e| {
                        format!("cannot remove the stale lock '{}': {e}", path.display())
                    })?;
                }
                Err(e) => {
                    return Err(format!("cannot create the lock '{}': {e}", path.display()).into());
                }
            }
        }
        Err(format!(
            "'{}': another softdyn process took the lock while a stale one was being removed",
            dir.display()
        )
        .into())
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        // Only our own lock is removed (never one that another process has taken over since).
        let ours = std::fs::read_to_string(&self.path)
            .ok()
            .and_then(|t| serde_json::from_str::<Holder>(&t).ok())
            .is_some_and(|h| h == self.holder);
        if ours {
            let _ = std::fs::remove_file(&self.path);
        }
        if self.created_dir {
            // Fails, as it should, unless the folder is empty.
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
}

/// The holder of the lock on `dir` when it is a live process (or one that cannot be checked,
/// on another host); `None` when there is no lock or its process is gone.
pub fn live_holder(dir: &Path) -> Option<Holder> {
    let text = std::fs::read_to_string(dir.join(LOCK_FILE)).ok()?;
    let holder: Holder = serde_json::from_str(&text).ok()?;
    (!holder.is_gone()).then_some(holder)
}

/// The host name (from the kernel, else `$HOSTNAME`, else `unknown`).
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_owned())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".to_owned())
}

/// The fields of `/proc/PID/stat` after the parenthesised command name (field 3, the state,
/// first; field 22, the start tick, at index 19); `None` when there is no such process.
fn proc_stat(pid: u32) -> Option<Vec<String>> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let after = &stat[stat.rfind(')')? + 1..];
    Some(after.split_whitespace().map(str::to_owned).collect())
}

/// Field 22 (`starttime`) of `/proc/PID/stat`.
fn start_tick(pid: u32) -> Option<u64> {
    proc_stat(pid)?.get(19)?.parse().ok()
}

/// Seconds since the epoch as `YYYY-MM-DD HH:MM:SS UTC`.
fn utc_text(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_text_of_known_instants() {
        assert_eq!(utc_text(0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc_text(951_782_400), "2000-02-29 00:00:00 UTC");
        assert_eq!(utc_text(1_700_000_000), "2023-11-14 22:13:20 UTC");
    }

    #[test]
    fn a_killed_child_not_yet_reaped_is_gone() {
        if !Path::new("/proc/self").exists() {
            return;
        }
        let mut child = std::process::Command::new("sleep")
            .arg("30")
            .spawn()
            .expect("spawn sleep");
        let holder = Holder {
            pid: child.id(),
            start_tick: start_tick(child.id()),
            ..Holder::me()
        };
        assert!(!holder.is_gone(), "a live process holds its lock");
        child.kill().expect("kill");
        // Not reaped yet: a zombie, still in /proc.
        std::thread::sleep(std::time::Duration::from_millis(200));
        assert!(holder.is_gone(), "a zombie holds nothing");
        child.wait().expect("reap");
        assert!(holder.is_gone());
    }

    #[test]
    fn this_process_is_not_gone_and_a_dead_one_is() {
        let me = Holder::me();
        assert!(!me.is_gone());
        if Path::new("/proc/self").exists() {
            let dead = Holder {
                pid: u32::MAX - 1,
                ..me.clone()
            };
            assert!(dead.is_gone());
            let reused = Holder {
                start_tick: me.start_tick.map(|t| t + 1),
                ..me
            };
            assert!(reused.is_gone());
        }
    }
}
