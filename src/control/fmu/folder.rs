//! The folders FMUs are unpacked in (`testbench-fmu-*` in the temporary directory): each
//! holds a lock file its process keeps locked for the folder's life, so that the folders
//! of a run killed outright, whose locks the system released, are removed by the next
//! unpack, and no live run's folder ever is (whatever process namespace it runs in).

use std::fs::File;
use std::io;
use std::path::Path;

const PREFIX: &str = "testbench-fmu-";
const LOCK: &str = ".testbench-lock";

/// A folder of its own for an unpacked FMU, removed when dropped.
#[derive(Debug)]
pub struct Folder {
    dir: tempfile::TempDir,
    _lock: File,
}

impl Folder {
    /// A new folder, locked, after removing the folders whose runs have ended.
    pub fn new() -> io::Result<Self> {
        let temp = std::env::temp_dir();
        remove_abandoned(&temp);
        let dir = tempfile::Builder::new().prefix(PREFIX).tempdir_in(&temp)?;
        // locked under another name, then renamed: another process never finds the lock
        // file unlocked while this one lives
        let staged = dir.path().join(".testbench-lock-new");
        let lock = File::create(&staged)?;
        // where the file system has no locks, no other process can take this one either
        // (its try_lock fails too): the folder is then only ever removed by its own run
        let _ = lock.lock();
        std::fs::rename(&staged, dir.path().join(LOCK))?;
        Ok(Self { dir, _lock: lock })
    }

    /// Where it is.
    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

/// Removes the FMU folders in `temp` whose lock no process holds; leaves alone the
/// others, and any it cannot read.
fn remove_abandoned(temp: &Path) {
    let Ok(entries) = std::fs::read_dir(temp) else {
        return;
    };
    let folders = (entries.filter_map(Result::ok))
        .filter(|e| e.file_name().to_string_lossy().starts_with(PREFIX))
        .map(|e| e.path());
    for folder in folders {
        if let Some(lock) = abandoned(&folder) {
            let _ = std::fs::remove_dir_all(&folder);
            drop(lock);
        }
    }
}

/// The lock of `folder`, held, when no other process holds it.
fn abandoned(folder: &Path) -> Option<File> {
    let lock = File::open(folder.join(LOCK)).ok()?;
    lock.try_lock().ok()?;
    Some(lock)
}
