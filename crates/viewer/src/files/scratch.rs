//! A folder of its own for one test or one throwaway run: made empty under the system's temporary folder,
//! removed when dropped, and kept (with its path printed) when dropped while the thread panics, so that a
//! failing test leaves what it wrote to be looked at and a passing one leaves nothing.

use std::ffi::OsStr;
use std::ops::Deref;
use std::path::{Path, PathBuf};

#[derive(Debug)]
pub struct Scratch(PathBuf);

impl Scratch {
    /// `<temp>/ao-viewer-<name>-<process id>`, emptied if it is there from an earlier run.
    ///
    /// # Panics
    /// When the folder cannot be made: a test cannot go on without it.
    #[must_use]
    pub fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("ao-viewer-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        if let Err(e) = std::fs::create_dir_all(&dir) {
            panic!("cannot make the scratch folder {}: {e}", dir.display());
        }
        Self(dir)
    }

    #[must_use]
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<OsStr> for Scratch {
    fn as_ref(&self) -> &OsStr {
        self.0.as_os_str()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept for a look: {}", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_folder_is_there_empty_and_gone_after_the_drop() {
        let scratch = Scratch::new("scratch-self");
        std::fs::write(scratch.join("a.txt"), b"x").unwrap();
        let path = scratch.path().to_path_buf();
        drop(scratch);
        assert!(!path.exists(), "{} is still there", path.display());
        let again = Scratch::new("scratch-self");
        assert_eq!(std::fs::read_dir(&*again).unwrap().count(), 0);
    }

    #[test]
    fn a_panicking_test_keeps_its_folder() {
        let path = std::thread::spawn(|| {
            let scratch = Scratch::new("scratch-kept");
            let path = scratch.path().to_path_buf();
            let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || {
                let _held = scratch;
                panic!("on purpose");
            }));
            path
        })
        .join()
        .unwrap();
        assert!(path.is_dir(), "the folder of a panicking test was removed");
        let _ = std::fs::remove_dir_all(&path);
    }
}
