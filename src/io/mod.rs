//! File output that never leaves a half-written file behind: everything is written to a
//! temporary file in the target's folder and renamed over the target when complete, and
//! a run's output folder is claimed whole ([`Claim`]).

mod claim;

pub use claim::{Claim, ClaimError};

use std::io::Write;
use std::path::{Path, PathBuf};

/// A file or folder that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
pub struct WriteError {
    /// The file or folder.
    pub path: PathBuf,
    /// What the system said.
    pub source: std::io::Error,
}

impl WriteError {
    /// The error `source` at `path`.
    pub fn at(path: &Path, source: std::io::Error) -> Self {
        Self {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// Creates folder `dir` and its parents.
pub fn create_dir(dir: &Path) -> Result<(), WriteError> {
    std::fs::create_dir_all(dir).map_err(|e| WriteError::at(dir, e))
}

/// Writes `bytes` to `path` atomically: readers see either the old file or the complete
/// new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// [`write_atomic`] for content written piece by piece into a buffered writer (no
/// whole-file copy in memory).
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let mut file = AtomicFile::create(path)?;
    write(&mut file).map_err(|e| WriteError::at(path, e))?;
    file.commit()
}

/// A file being written: a buffered temporary file beside `path`, renamed over it by
/// [`AtomicFile::commit`], and removed if dropped before.
pub struct AtomicFile {
    path: PathBuf,
    tmp: std::io::BufWriter<tempfile::NamedTempFile>,
}

impl AtomicFile {
    /// Starts the file that will be `path`.
    pub fn create(path: &Path) -> Result<Self, WriteError> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let mut builder = tempfile::Builder::new();
        builder.prefix(".testbench");
        // the mode a plain create gives (0666 less the umask), not the temporary file's
        // 0600, which the rename would keep
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let tmp = builder
            .tempfile_in(dir)
            .map_err(|e| WriteError::at(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp: std::io::BufWriter::new(tmp),
        })
    }

    /// The file's final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Everything written so far, from the start, as a reader (the file stays open).
    pub fn reread(&mut self) -> Result<impl std::io::Read + '_, WriteError> {
        use std::io::Seek;
        let path = &self.path;
        self.tmp.flush().map_err(|e| WriteError::at(path, e))?;
        let file = self.tmp.get_mut().as_file_mut();
        file.rewind().map_err(|e| WriteError::at(path, e))?;
        Ok(std::io::BufReader::new(file))
    }

    /// Writes the file out and renames it over its path.
    pub fn commit(self) -> Result<(), WriteError> {
        let fail = |e| WriteError::at(&self.path, e);
        let tmp = self.tmp.into_inner().map_err(|e| fail(e.into_error()))?;
        tmp.as_file().sync_all().map_err(fail)?;
        tmp.persist(&self.path).map_err(|e| fail(e.error))?;
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.tmp.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.tmp.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_atomic(&path, b"old").unwrap();
        let e = write_atomic_with(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(e.to_string().ends_with("a.txt: disk full"), "{e}");
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
