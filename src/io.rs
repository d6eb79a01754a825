//! Writing the files a user keeps (images, charts, scene and material files, designs): one
//! atomic writer for all of them, so a reader sees the old file or the whole new one, never
//! half of it, and every file gets the permissions an ordinary file would.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// A file could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct WriteError {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

/// Writes `bytes` to `path` through a temporary file in the same folder (flushed to disk, then
/// renamed over `path`).
///
/// Permissions: an existing file keeps its own; a new one gets what `File::create` would give
/// (0666 less the umask on Unix). A temporary file alone would be 0600, readable by nobody
/// else, which is wrong for an image or a scene meant to be shared.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let err = |source| WriteError {
        path: path.to_path_buf(),
        source,
    };
    let dir = folder_of(path);
    sweep_stale(dir);
    let mut builder = tempfile::Builder::new();
    let prefix = part_prefix();
    builder.prefix(&prefix).suffix(PART_SUFFIX);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // Passed to open(2), so the umask applies, as for any new file.
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(dir).map_err(err)?;
    let _in_flight = InFlight::new(tmp.path());
    if let Ok(meta) = std::fs::metadata(path) {
        tmp.as_file()
            .set_permissions(meta.permissions())
            .map_err(err)?;
    }
    tmp.write_all(bytes).map_err(err)?;
    tmp.as_file().sync_all().map_err(err)?;
    tmp.persist(path).map_err(|e| err(e.error))?;
    Ok(())
}

/// Temporary files end in this, and start with `.gemscope-<pid>-`, so that a sweep can tell
/// whose they are.
const PART_SUFFIX: &str = ".part";

fn part_prefix() -> String {
    format!(".gemscope-{}-", std::process::id())
}

/// Temporary files being written, by path.
struct Registry(Mutex<Vec<PathBuf>>);

impl Registry {
    const fn new() -> Self {
        Registry(Mutex::new(Vec::new()))
    }

    fn add(&self, path: &Path) {
        if let Ok(mut v) = self.0.lock() {
            v.push(path.to_path_buf());
        }
    }

    fn forget(&self, path: &Path) {
        if let Ok(mut v) = self.0.lock() {
            v.retain(|p| p != path);
        }
    }

    fn remove_files(&self) {
        if let Ok(v) = self.0.lock() {
            for p in v.iter() {
                let _ = std::fs::remove_file(p);
            }
        }
    }
}

/// The temporary files this process is writing now, removed by [`remove_in_flight`] if it is
/// interrupted before it renames them.
static IN_FLIGHT: Registry = Registry::new();

/// Registers a temporary file for as long as it lives.
struct InFlight(PathBuf);

impl InFlight {
    fn new(path: &Path) -> Self {
        IN_FLIGHT.add(path);
        InFlight(path.to_path_buf())
    }
}

impl Drop for InFlight {
    fn drop(&mut self) {
        IN_FLIGHT.forget(&self.0);
    }
}

/// Removes every temporary file being written (an interrupt's last act).
pub fn remove_in_flight() {
    IN_FLIGHT.remove_files();
}

/// On SIGINT or SIGTERM: remove the temporary files being written, then exit with status 130
/// (the shell's code for an interrupt). Without this, a kill during a final write left its
/// hidden `.part` file beside the target.
pub fn remove_partial_files_on_interrupt() {
    // Fails only if a handler is already set, which then stays in charge.
    let _ = ctrlc::set_handler(|| {
        remove_in_flight();
        std::process::exit(130);
    });
}

/// Removes, from `dir`, the temporary files of writers that are gone: `.gemscope-<pid>-….part`
/// of a process that no longer runs (Linux: no `/proc/<pid>`), and any other
/// `.gemscope-….part` a day old. Returns how many it removed.
pub fn sweep_stale(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some(rest) = name
            .strip_prefix(".gemscope-")
            .and_then(|r| r.strip_suffix(PART_SUFFIX))
        else {
            continue;
        };
        let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
        let gone = match pid {
            Some(p) if p == std::process::id() => false,
            Some(p) if Path::new("/proc/self").exists() => {
                !Path::new(&format!("/proc/{p}")).exists()
            }
            _ => e
                .metadata()
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age.as_secs() > 86_400),
        };
        if gone && std::fs::remove_file(e.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// The folder a file at `path` goes in (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Whether [`write_atomic`] could write `path`, checked before the work that produces it (a
/// long render): the folder exists and takes a new file (created and removed at once).
pub fn check_writable(path: &Path) -> Result<(), WriteError> {
    let err = |source| WriteError {
        path: path.to_path_buf(),
        source,
    };
    tempfile::Builder::new()
        .prefix(".gemscope-check-")
        .tempfile_in(folder_of(path))
        .map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    fn mode(p: &Path) -> u32 {
        use std::os::unix::fs::PermissionsExt;
        std::fs::metadata(p).expect("metadata").permissions().mode() & 0o777
    }

    /// A sweep removes the temporary files of a process that is gone, keeps this process's
    /// own and everything else; an interrupt removes the files being written.
    #[test]
    fn stale_and_interrupted_part_files_are_removed() {
        let dir = tempfile::tempdir().expect("tmp");
        let touch = |name: &str| {
            let p = dir.path().join(name);
            std::fs::write(&p, b"x").expect("write");
            p
        };
        // Linux reserves no pid this large (pid_max is at most 2²²).
        let dead = touch(".gemscope-4000000000-abc.part");
        let ours = touch(&format!("{}abc{PART_SUFFIX}", part_prefix()));
        let other = touch("gemscope-image.png");
        if Path::new("/proc/self").exists() {
            assert_eq!(sweep_stale(dir.path()), 1);
            assert!(!dead.exists());
        }
        assert!(ours.exists() && other.exists());
        // A registry of its own: the process's one holds other tests' files in flight.
        let registry = Registry::new();
        registry.add(&ours);
        registry.remove_files();
        assert!(!ours.exists() && other.exists());
        registry.forget(&ours);
        assert!(registry.0.lock().expect("lock").is_empty());
    }

    #[test]
    fn writes_the_whole_file_and_leaves_nothing_beside_it() {
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("a.txt");
        write_atomic(&path, b"first").expect("write");
        write_atomic(&path, b"second").expect("overwrite");
        assert_eq!(std::fs::read(&path).expect("read"), b"second");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .expect("list")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(names, ["a.txt"]);
    }

    /// A new file is as readable as one `File::create` makes (not the temporary file's 0600),
    /// and overwriting keeps the permissions the file had.
    #[cfg(unix)]
    #[test]
    fn new_files_get_ordinary_permissions_and_overwrites_keep_theirs() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().expect("tmp");
        let plain = dir.path().join("plain");
        std::fs::File::create(&plain).expect("create");
        let path = dir.path().join("image.png");
        write_atomic(&path, b"x").expect("write");
        assert_eq!(mode(&path), mode(&plain));
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).expect("chmod");
        write_atomic(&path, b"y").expect("overwrite");
        assert_eq!(mode(&path), 0o640);
    }

    #[test]
    fn a_missing_folder_names_the_path() {
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("no/such/dir/out.png");
        let e = write_atomic(&path, b"x").expect_err("no folder");
        assert!(e.to_string().contains("out.png"), "{e}");
    }
}
