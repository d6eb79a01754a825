//! The opened scene file reloads when it changes on disk, for people editing its TOML beside
//! the viewer.
//!
//! The file's modification time and length are looked at every [`EVERY`] from the UI thread:
//! one `stat` costs microseconds, it sees a file that an editor replaces by renaming a new one
//! over it (which a watch on the file itself loses), and it needs no crate or watcher thread.
//! A change starts an ordinary background load ([`super::loading`]); the reload is one undo
//! step, and a file that does not load (an editor mid-save, a typo) leaves the scene as it is
//! and says why.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

/// How often the file is looked at.
pub const EVERY: Duration = Duration::from_secs(1);

/// What identifies one version of a file.
type Stamp = Option<(SystemTime, u64)>;

fn stamp(path: &Path) -> Stamp {
    let m = std::fs::metadata(path).ok()?;
    Some((m.modified().ok()?, m.len()))
}

/// The file the scene came from, as last seen.
#[derive(Debug)]
pub struct Watch {
    pub path: PathBuf,
    seen: Stamp,
    looked: Instant,
}

impl Watch {
    /// Watches `path` if it is a scene file (`.toml`). A design, a mesh or an image opened on
    /// its own makes a fresh scene around it, so reloading one would throw the edits away.
    pub fn scene(path: &Path) -> Option<Self> {
        path.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
            .then(|| Self::new(path))
    }

    /// Starts watching `path` as it is now.
    pub fn new(path: &Path) -> Self {
        Self {
            path: path.to_path_buf(),
            seen: stamp(path),
            looked: Instant::now(),
        }
    }

    /// True once when the file has changed since it was last seen (looked at no more often
    /// than [`EVERY`]). A file that disappears is not a change: an editor saving by rename
    /// removes it for a moment, and the viewer keeps the scene it has.
    pub fn changed(&mut self) -> bool {
        if self.looked.elapsed() < EVERY {
            return false;
        }
        self.looked = Instant::now();
        let now = stamp(&self.path);
        if now.is_none() || now == self.seen {
            return false;
        }
        self.seen = now;
        true
    }

    /// Takes the file as it is now as seen (after the viewer itself wrote it).
    pub fn refresh(&mut self) {
        self.seen = stamp(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_change_is_seen_once_and_a_missing_file_is_not_a_change() {
        let dir = std::env::temp_dir().join(format!("gemscope-watch-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let p = dir.join("a.toml");
        std::fs::write(&p, "a").expect("write");
        let mut w = Watch::new(&p);
        w.looked -= EVERY;
        assert!(!w.changed());
        std::fs::write(&p, "ab").expect("write");
        w.looked -= EVERY;
        assert!(w.changed());
        w.looked -= EVERY;
        assert!(!w.changed());
        std::fs::remove_file(&p).expect("rm");
        w.looked -= EVERY;
        assert!(!w.changed());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
