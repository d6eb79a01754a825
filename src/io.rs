//! Writing the files a user keeps (images, charts, scene and material files, designs): one
//! atomic writer for all of them, so a reader sees the old file or the whole new one, never
//! half of it, and every file gets the permissions an ordinary file would.

use std::io::Write;
use std::path::{Path, PathBuf};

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
    let mut builder = tempfile::Builder::new();
    builder.prefix(".gemscope-").suffix(".part");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // Passed to open(2), so the umask applies, as for any new file.
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(dir).map_err(err)?;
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
