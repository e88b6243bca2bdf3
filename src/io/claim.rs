//! An output folder that holds one run whole: the run takes the folder's lock, writes
//! everything into a staging folder beside it, and only when every file is complete puts
//! its entries in place of the previous run's, removing those of the previous run's that
//! it did not write. A second run on the same folder is refused while the first holds
//! it; a run that fails, or is killed, leaves the folder as it was.

use super::{create_dir, WriteError};
use std::fs::File;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// Why a folder could not be claimed.
#[derive(Debug, thiserror::Error)]
pub enum ClaimError {
    /// Another process holds it.
    #[error(
        "{}: another testbench run (process {pid}) is writing this folder; wait for it, or give another --out",
        dir.display()
    )]
    Busy {
        /// The folder.
        dir: PathBuf,
        /// The holder's process id, as it wrote it (`?` when unreadable).
        pid: String,
    },
    /// The lock or the staging folder could not be made.
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// Folder `dir`, held by this run: its files go to [`Claim::staging`] and into `dir` at
/// [`Claim::commit`]; dropped before, the staging folder is removed and `dir` is left as
/// it was.
pub struct Claim {
    dir: PathBuf,
    staging: PathBuf,
    /// The entries of `dir` a run of this kind owns: replaced, or removed when the run
    /// did not write them.
    owned: Vec<String>,
    committed: bool,
    /// The parent folder, when this claim made it (removed again if left empty).
    made_parent: Option<PathBuf>,
    lock_path: PathBuf,
    /// Last: let go after the lock file is removed.
    _lock: File,
}

impl Claim {
    /// Takes folder `dir` for a run that owns the entries `owned` in it (others, such as
    /// a nested run's folder, are left alone), or says which process holds it. Leftovers
    /// of runs that were killed (a staging folder, temporary files) are removed.
    pub fn take(dir: &Path, owned: Vec<String>) -> Result<Self, ClaimError> {
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let made_parent = !parent.is_dir();
        create_dir(&parent)?;
        let lock_path = parent.join(format!(".{name}.testbench-lock"));
        let mut lock = loop {
            let mut lock = File::options()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&lock_path)
                .map_err(|e| WriteError::at(&lock_path, e))?;
            match lock.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    let mut pid = String::new();
                    let _ = lock.read_to_string(&mut pid);
                    let pid = match pid.trim() {
                        "" => "?".to_string(),
                        p => p.to_string(),
                    };
                    return Err(ClaimError::Busy {
                        dir: dir.to_path_buf(),
                        pid,
                    });
                }
                // a file system without locks: the run goes on unguarded
                Err(std::fs::TryLockError::Error(_)) => break lock,
            }
            // the holder before removes the file as it lets go: a lock on the file it
            // removed holds nothing, and the next try opens the file that is there now
            if same_file(&lock, &lock_path) {
                break lock;
            }
        };
        let _ = lock.set_len(0);
        let _ = lock.rewind();
        let _ = write!(lock, "{}", std::process::id());
        let _ = lock.flush();
        let staging = parent.join(format!(".{name}.testbench-staging"));
        // a killed run's staging folder, and temporary files of older versions
        remove(&staging);
        if let Ok(entries) = std::fs::read_dir(dir) {
            for e in entries.filter_map(Result::ok) {
                if e.file_name().to_string_lossy().starts_with(".testbench") {
                    remove(&e.path());
                }
            }
        }
        create_dir(&staging)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            staging,
            owned,
            committed: false,
            made_parent: made_parent.then_some(parent),
            lock_path,
            _lock: lock,
        })
    }

    /// Where the run writes its files.
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    /// Puts the staged entries in `dir` in place of the previous run's owned entries,
    /// which go whether or not this run wrote them again; entries it does not own stay.
    /// Should a rename fail, the entries already moved go back: `dir` is as it was.
    pub fn commit(mut self) -> Result<(), WriteError> {
        create_dir(&self.dir)?;
        let old = self.staging.join(".testbench-replaced");
        create_dir(&old)?;
        // (from, to) of every rename done, to undo them in reverse on a failure
        let mut done: Vec<(PathBuf, PathBuf)> = Vec::new();
        let moves = self
            .owned
            .iter()
            .map(|n| (self.dir.join(n), old.join(n)))
            .chain(
                self.owned
                    .iter()
                    .map(|n| (self.staging.join(n), self.dir.join(n))),
            );
        for (from, to) in moves {
            if from.symlink_metadata().is_err() {
                continue;
            }
            if let Err(e) = std::fs::rename(&from, &to) {
                for (f, t) in done.iter().rev() {
                    let _ = std::fs::rename(t, f);
                }
                return Err(WriteError::at(&to, e));
            }
            done.push((from, to));
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for Claim {
    fn drop(&mut self) {
        remove(&self.staging);
        let _ = std::fs::remove_file(&self.lock_path);
        if let (false, Some(parent)) = (self.committed, &self.made_parent) {
            // only an empty folder goes
            let _ = std::fs::remove_dir(parent);
        }
    }
}

/// Whether `file` is the file at `path`.
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Removes a file or a folder with everything in it, if it is there.
fn remove(path: &Path) {
    match path.symlink_metadata() {
        Ok(m) if m.is_dir() => {
            let _ = std::fs::remove_dir_all(path);
        }
        Ok(_) => {
            let _ = std::fs::remove_file(path);
        }
        Err(_) => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn owned() -> Vec<String> {
        vec!["a.txt".into(), "plots".into(), "gone.txt".into()]
    }

    #[test]
    fn a_commit_replaces_the_owned_entries_and_leaves_the_rest() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("run");
        std::fs::create_dir_all(dir.join("plots")).unwrap();
        std::fs::create_dir_all(dir.join("case_0001")).unwrap();
        std::fs::write(dir.join("a.txt"), "old").unwrap();
        std::fs::write(dir.join("plots/old.png"), "old").unwrap();
        std::fs::write(dir.join("gone.txt"), "old").unwrap();
        std::fs::write(dir.join(".testbench-x"), "killed run's").unwrap();
        let claim = Claim::take(&dir, owned()).unwrap();
        assert!(!dir.join(".testbench-x").exists());
        std::fs::write(claim.staging().join("a.txt"), "new").unwrap();
        std::fs::create_dir_all(claim.staging().join("plots")).unwrap();
        std::fs::write(claim.staging().join("plots/new.png"), "new").unwrap();
        // unchanged until the commit
        assert_eq!(std::fs::read_to_string(dir.join("a.txt")).unwrap(), "old");
        let staging = claim.staging().to_path_buf();
        claim.commit().unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("a.txt")).unwrap(), "new");
        assert!(dir.join("plots/new.png").exists());
        assert!(!dir.join("plots/old.png").exists());
        assert!(
            !dir.join("gone.txt").exists(),
            "an owned entry not written again goes"
        );
        assert!(dir.join("case_0001").is_dir(), "an entry not owned stays");
        assert!(!staging.exists());
    }

    #[test]
    fn a_dropped_claim_leaves_the_folder_as_it_was_and_frees_it() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("run");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.txt"), "old").unwrap();
        let claim = Claim::take(&dir, owned()).unwrap();
        std::fs::write(claim.staging().join("a.txt"), "half").unwrap();
        let staging = claim.staging().to_path_buf();
        drop(claim);
        assert_eq!(std::fs::read_to_string(dir.join("a.txt")).unwrap(), "old");
        assert!(!staging.exists());
        Claim::take(&dir, owned()).unwrap().commit().unwrap();
        assert!(!dir.join("a.txt").exists());
    }

    #[test]
    fn a_held_folder_is_refused_with_its_holder() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("run");
        let _held = Claim::take(&dir, owned()).unwrap();
        // a lock is per open file: a second open in this process is refused like
        // another process's
        let e = Claim::take(&dir, owned()).err().expect("refused");
        let text = e.to_string();
        assert!(
            text.contains(&format!("process {}", std::process::id())),
            "{text}"
        );
    }
}
