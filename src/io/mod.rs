//! File formats, the atomic writes every output goes through, and what to
//! tell a user whose file could not be written.

use std::io::Write as _;
use std::path::Path;

pub mod gif;
pub mod mp4;
pub mod png;

/// What to do about a failed write, for the end of its message ("" when
/// there is nothing to add). Every writer goes through a temporary file
/// beside the target and a rename, so a failure never leaves a half file
/// under the final name nor touches a file already there.
pub fn write_hint(error: &std::io::Error) -> &'static str {
    use std::io::ErrorKind;
    match error.kind() {
        ErrorKind::IsADirectory => "; that is a directory: give a file name inside it",
        ErrorKind::NotFound => "; its directory does not exist: create it or choose another",
        ErrorKind::PermissionDenied | ErrorKind::ReadOnlyFilesystem => {
            "; that directory cannot be written: choose another"
        }
        ErrorKind::StorageFull | ErrorKind::FileTooLarge | ErrorKind::QuotaExceeded => {
            "; the disk is full: free space or choose another disk (nothing was left there)"
        }
        _ => "",
    }
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut file = temporary_beside(path, ".part")?;
    file.write_all(bytes)?;
    file.persist(path).map_err(|error| error.error)?;
    Ok(())
}

/// A temporary file in `path`'s directory that becomes `path` when persisted,
/// with the permissions a normally created file gets: 0666 less the umask
/// (tempfile's own default, 0600, would make every written file private).
pub fn temporary_beside(path: &Path, suffix: &str) -> std::io::Result<tempfile::NamedTempFile> {
    // Refused before any work: the rename would fail on a directory, and would
    // replace a device, pipe or socket (`--out /dev/null` as root once turned
    // /dev/null into a regular file).
    if let Ok(metadata) = std::fs::metadata(path) {
        if metadata.is_dir() {
            return Err(std::io::Error::from(std::io::ErrorKind::IsADirectory));
        }
        if !metadata.is_file() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "it is not a regular file but a device, a pipe or a socket, which the rename \
                 that completes every write would replace; give the path of a file (or leave \
                 the option out to write nothing)",
            ));
        }
    }
    let directory = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".flockfield-").suffix(suffix);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        // open(2) applies the umask to this mode, as for any new file.
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder.tempfile_in(directory)
}
