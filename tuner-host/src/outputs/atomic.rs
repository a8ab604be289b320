//! Files a run writes: every one through a temporary file in the target directory that is
//! renamed over the target, so a reader (or a crash of the tuner, or Ctrl-C) never sees a
//! half-written file; and, unless it can be made again by its command line, synced to the
//! disk before the rename, so that it also survives a power loss ([`Durability`]).

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Why an output could not be written: the path and the OS error, on one line.
#[derive(Debug)]
pub struct OutputError {
    /// The file or directory concerned.
    pub path: PathBuf,
    /// What went wrong.
    pub source: io::Error,
}

impl std::fmt::Display for OutputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot write {}: {}", self.path.display(), self.source)
    }
}

impl std::error::Error for OutputError {}

fn err(path: &Path, source: io::Error) -> OutputError {
    OutputError {
        path: path.to_path_buf(),
        source,
    }
}

/// Checks, before any work is done, that `path` can become a file: its directory exists
/// and `path` itself is not a directory.
///
/// # Errors
/// The reason, naming the path.
pub fn check_writable_file(path: &Path) -> Result<(), OutputError> {
    if path.is_dir() {
        return Err(err(
            path,
            io::Error::new(io::ErrorKind::IsADirectory, "it is a directory"),
        ));
    }
    let parent = parent_dir(path);
    if !parent.is_dir() {
        return Err(err(
            path,
            io::Error::new(
                io::ErrorKind::NotFound,
                format!("directory {} does not exist", parent.display()),
            ),
        ));
    }
    Ok(())
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Whether a file is synced to the disk before it is renamed into place. Either way the
/// rename is atomic: a reader, Ctrl-C or a crash of the tuner sees the old file or the
/// whole new one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Durability {
    /// Synced (`fsync` of the file before the rename, of its directory after): once the
    /// call returns, the file survives a power loss or an OS crash. The default: gains
    /// files, an identified plant, recorded episodes and bags, a live, interrupted or long
    /// run's files; and `compare`'s and `evaluate --csv`'s, which could be made again but
    /// whose syncs cost little beside their runs. (A directory made for the file by
    /// [`create_dir`] is not synced into its parent: after a power loss a new run
    /// directory may be gone as a whole, never half there.)
    Synced,
    /// Renamed without a sync: a power loss within the OS's write-back delay may lose the
    /// file or leave it empty. For the files of a short offline run that ran to its end
    /// (`generations.csv`, `summary.*`, `step_*.csv`, `report.md`, figures), which its
    /// command and seed, in `report.md`, write again byte for byte, in less than a second.
    /// A sync per file was a tenth of such a run (experiment 3 on `fopdt`: 6 syncs, 1.5 ms
    /// on an idle disk and 5 ms or more on a busy one, against 10 ms of computing).
    Reproducible,
}

/// Writes `path` atomically: `fill` writes into a temporary sibling file, which is flushed,
/// synced if `durability` says so, and renamed over `path`. On any error the temporary file
/// is removed and `path` is untouched.
///
/// # Errors
/// Creating, writing, syncing or renaming failed, or `fill` failed.
pub fn write_atomic<F>(path: &Path, durability: Durability, fill: F) -> Result<(), OutputError>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    check_writable_file(path)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = parent_dir(path).join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let file = File::create(&tmp)?;
        // 64 KiB a write: generations.csv of experiment 3 is 230 KB.
        let mut w = BufWriter::with_capacity(1 << 16, file);
        fill(&mut w)?;
        w.flush()?;
        if durability == Durability::Synced {
            w.get_ref().sync_all()?;
        }
        drop(w);
        fs::rename(&tmp, path)?;
        if durability == Durability::Synced {
            sync_dir(&parent_dir(path))?;
        }
        Ok(())
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(err(path, e));
    }
    Ok(())
}

/// Syncs a directory, so that a rename or a new name in it survives a power loss (Unix: a
/// directory opened read-only can be synced; elsewhere there is nothing to do).
fn sync_dir(dir: &Path) -> io::Result<()> {
    if cfg!(unix) {
        File::open(dir)?.sync_all()?;
    }
    Ok(())
}

/// Writes `text` to `path` atomically.
///
/// # Errors
/// As [`write_atomic`].
pub fn write_text(path: &Path, durability: Durability, text: &str) -> Result<(), OutputError> {
    write_atomic(path, durability, |w| w.write_all(text.as_bytes()))
}

/// Writes a CSV file atomically: `header`, then `rows`, through the `csv` crate.
///
/// # Errors
/// As [`write_atomic`].
pub fn write_csv<R, I>(
    path: &Path,
    durability: Durability,
    header: &[&str],
    rows: I,
) -> Result<(), OutputError>
where
    I: IntoIterator<Item = R>,
    R: IntoIterator,
    R::Item: AsRef<[u8]>,
{
    write_atomic(path, durability, |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(header)?;
        for row in rows {
            csv.write_record(row)?;
        }
        csv.flush()
    })
}

/// Creates the output directory (and its parents).
///
/// # Errors
/// The directory cannot be created, or the path is a file.
pub fn create_dir(path: &Path) -> Result<(), OutputError> {
    fs::create_dir_all(path).map_err(|e| err(path, e))
}

#[cfg(test)]
#[allow(clippy::expect_used, clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_fill_leaves_the_old_file_and_no_temporary() {
        for durability in [Durability::Synced, Durability::Reproducible] {
            let dir = tempfile::tempdir().expect("tempdir");
            let path = dir.path().join("a.csv");
            write_text(&path, durability, "old").expect("first write");
            let result = write_atomic(&path, durability, |w| {
                w.write_all(b"half")?;
                Err(io::Error::other("boom"))
            });
            assert!(result.is_err());
            assert_eq!(fs::read_to_string(&path).expect("read"), "old");
            assert_eq!(fs::read_dir(dir.path()).expect("ls").count(), 1);
            write_text(&path, durability, "new").expect("second write");
            assert_eq!(fs::read_to_string(&path).expect("read"), "new");
            assert_eq!(fs::read_dir(dir.path()).expect("ls").count(), 1);
        }
    }

    #[test]
    fn refuses_a_directory_or_a_missing_parent() {
        let dir = tempfile::tempdir().expect("tempdir");
        for durability in [Durability::Synced, Durability::Reproducible] {
            assert!(write_text(dir.path(), durability, "x").is_err());
            assert!(write_text(&dir.path().join("no/such/file"), durability, "x").is_err());
        }
    }
}
