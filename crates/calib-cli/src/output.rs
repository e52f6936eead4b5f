//! Output files: never onto an input, never onto anything but a regular file or a new path (a
//! device, a FIFO, a directory: an atomic rename would replace the node itself, `/dev/null`
//! included when run as root), and atomically (a temporary file in the target's directory,
//! flushed to disk, then renamed onto the target), so a failed or interrupted command leaves the
//! target as it was. A symbolic link to a regular file is followed: the file it points to is
//! replaced, the link kept.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::CliError;

/// Refuses an output path that designates one of the input files (after resolving `.`, `..` and
/// symbolic links). Inputs that do not exist as files (e.g. `builtin:NAME`) cannot be overwritten
/// and are skipped.
pub(crate) fn ensure_not_input(output: &Path, inputs: &[&Path]) -> Result<(), CliError> {
    // checked before any work, so that a long run does not end on a path it cannot write
    let real = target(output)?;
    existing_dir(output, &real)?;
    let Some(out) = resolve(output) else {
        return Ok(());
    };
    for input in inputs {
        if let Ok(inp) = fs::canonicalize(input)
            && inp == out
        {
            return Err(CliError::WouldOverwriteInput {
                output: output.display().to_string(),
                input: input.display().to_string(),
            });
        }
    }
    Ok(())
}

/// The absolute, symlink-free path a (possibly not yet existing) file would have.
fn resolve(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = fs::canonicalize(path) {
        return Some(p);
    }
    let name = path.file_name()?;
    let dir = fs::canonicalize(parent_dir(path)).ok()?;
    Some(dir.join(name))
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The file an output path designates: the path itself when it does not exist or is a regular
/// file, the file a symbolic link points to when that is a regular file; refused otherwise.
fn target(path: &Path) -> Result<PathBuf, CliError> {
    let refuse = |what: &str| CliError::Write {
        path: path.display().to_string(),
        source: std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{what}: outputs are only written to regular files or new paths"),
        ),
    };
    match fs::symlink_metadata(path) {
        Err(_) => Ok(path.to_path_buf()),
        Ok(m) if m.file_type().is_symlink() => match fs::canonicalize(path) {
            Ok(real) if real.is_file() => Ok(real),
            Ok(_) => Err(refuse("a link to something that is not a regular file")),
            // a dangling link (or one into a pipe, as /dev/stdout may be): writing would
            // replace the link by a file
            Err(_) => Err(refuse(
                "a link that leads to no file (dangling, or into a pipe)",
            )),
        },
        Ok(m) if m.is_file() => Ok(path.to_path_buf()),
        Ok(m) if m.is_dir() => Err(refuse("a directory")),
        Ok(_) => Err(refuse("not a regular file (a device, FIFO or socket)")),
    }
}

/// The directory the output `real` (the target of `path`) goes to, which must exist.
fn existing_dir<'a>(path: &Path, real: &'a Path) -> Result<&'a Path, CliError> {
    let dir = parent_dir(real);
    if dir.is_dir() {
        return Ok(dir);
    }
    Err(CliError::Write {
        path: path.display().to_string(),
        source: std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!("directory {} does not exist", dir.display()),
        ),
    })
}

/// Whether two output paths designate the same file (after resolving `.`, `..` and links).
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    a == b || matches!((resolve(a), resolve(b)), (Some(x), Some(y)) if x == y)
}

/// Writes `contents` to `path` atomically: the target is either untouched or holds all of
/// `contents`. An existing target keeps its permissions; a new one is created `rw-r--r--` on Unix.
/// Only a regular file or a new path is written (see the module documentation).
pub(crate) fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), CliError> {
    let err = |source| CliError::Write {
        path: path.display().to_string(),
        source,
    };
    let real = target(path)?;
    let dir = existing_dir(path, &real)?;
    let path = real.as_path();
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(err)?;
    tmp.write_all(contents).map_err(err)?;
    let permissions = match fs::metadata(path) {
        Ok(m) => Some(m.permissions()),
        Err(_) => default_permissions(),
    };
    if let Some(p) = permissions {
        tmp.as_file().set_permissions(p).map_err(err)?;
    }
    tmp.as_file().sync_all().map_err(err)?;
    tmp.persist(path).map_err(|e| err(e.error))?;
    sync_dir(dir);
    Ok(())
}

#[cfg(unix)]
fn default_permissions() -> Option<fs::Permissions> {
    use std::os::unix::fs::PermissionsExt;
    Some(fs::Permissions::from_mode(0o644))
}

#[cfg(not(unix))]
fn default_permissions() -> Option<fs::Permissions> {
    None
}

/// Makes the rename durable. Best effort: the file itself is already complete on disk.
fn sync_dir(dir: &Path) {
    #[cfg(unix)]
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    #[cfg(not(unix))]
    let _ = dir;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporaries() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.toml");
        write_atomic(&target, b"first").unwrap();
        write_atomic(&target, b"second").unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"second");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn write_into_missing_directory_fails_and_names_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("no-such-dir").join("out.toml");
        let e = write_atomic(&target, b"x").unwrap_err();
        assert!(e.to_string().contains("no-such-dir"), "{e}");
        assert_eq!(e.exit_code(), 2);
    }

    #[test]
    fn output_onto_input_is_refused_through_dot_dot_and_links() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.toml");
        fs::write(&input, "x").unwrap();
        let sub = dir.path().join("sub");
        fs::create_dir(&sub).unwrap();
        let devious = sub.join("..").join("in.toml");
        assert!(matches!(
            ensure_not_input(&devious, &[&input]),
            Err(CliError::WouldOverwriteInput { .. })
        ));
        #[cfg(unix)]
        {
            let link = dir.path().join("link.toml");
            std::os::unix::fs::symlink(&input, &link).unwrap();
            assert!(ensure_not_input(&link, &[&input]).is_err());
        }
        assert!(ensure_not_input(&dir.path().join("new.toml"), &[&input]).is_ok());
        assert!(ensure_not_input(&input, &[Path::new("builtin:x")]).is_ok());
    }

    #[test]
    fn outputs_onto_devices_directories_and_dangling_links_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        for (path, what) in [
            (Path::new("/dev/null").to_path_buf(), "device"),
            (dir.path().to_path_buf(), "directory"),
        ] {
            let e = write_atomic(&path, b"x").unwrap_err();
            assert!(e.to_string().contains(what), "{e}");
            assert_eq!(e.exit_code(), 2);
            assert!(ensure_not_input(&path, &[]).is_err());
        }
        assert!(Path::new("/dev/null").exists(), "the device is left alone");
        #[cfg(unix)]
        {
            // a FIFO
            let fifo = dir.path().join("fifo");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if made.is_ok_and(|s| s.success()) {
                let e = write_atomic(&fifo, b"x").unwrap_err();
                assert!(e.to_string().contains("FIFO"), "{e}");
                use std::os::unix::fs::FileTypeExt;
                assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
            }
            // a dangling link is not replaced by a file
            let dangling = dir.path().join("dangling.toml");
            std::os::unix::fs::symlink(dir.path().join("nowhere"), &dangling).unwrap();
            assert!(write_atomic(&dangling, b"x").is_err());
            assert!(
                fs::symlink_metadata(&dangling)
                    .unwrap()
                    .file_type()
                    .is_symlink()
            );
            // a link to a regular file: the file is written, the link kept
            let file = dir.path().join("real.toml");
            fs::write(&file, "old").unwrap();
            let link = dir.path().join("link.toml");
            std::os::unix::fs::symlink(&file, &link).unwrap();
            write_atomic(&link, b"new").unwrap();
            assert_eq!(fs::read(&file).unwrap(), b"new");
            assert!(
                fs::symlink_metadata(&link)
                    .unwrap()
                    .file_type()
                    .is_symlink()
            );
        }
    }
}
