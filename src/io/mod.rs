//! File formats, and what to tell a user whose file could not be written.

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
