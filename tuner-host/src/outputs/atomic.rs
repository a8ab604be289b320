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

/// Checks, before any work is done, that a file can be created at `path`: as
/// [`check_writable_file`], and a probe file is created in its directory and removed (a
/// read-only or special file system, or a directory without write permission, is found
/// here rather than after the run).
///
/// # Errors
/// The reason, naming the path.
pub fn probe_writable_file(path: &Path) -> Result<(), OutputError> {
    check_writable_file(path)?;
    probe_dir(&parent_dir(path)).map_err(|e| err(path, e))
}

/// As [`probe_writable_file`], for a file the run writes after it has made `run_dir`
/// (`--emit runs/new/gains.rs --out runs/new`): a file directly in `run_dir` is checked
/// with the directory, which need not exist yet.
///
/// # Errors
/// The reason, naming the path.
pub fn probe_file_of_run(path: &Path, run_dir: &Path) -> Result<(), OutputError> {
    let (file, dir) = (lexical(path), lexical(run_dir));
    // The run makes `run_dir` before it writes the file: one cannot be in the other's way.
    if dir.starts_with(&file) {
        return Err(err(
            path,
            io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("it is, or holds, the run's folder {}", run_dir.display()),
            ),
        ));
    }
    if file.parent() == Some(dir.as_path()) && !is_there(path) {
        return probe_output_dir(run_dir).map_err(|e| {
            err(
                path,
                io::Error::new(
                    e.source.kind(),
                    format!("its folder {}: {}", run_dir.display(), e.source),
                ),
            )
        });
    }
    probe_writable_file(path)
}

/// `path` without its `.` components (`./runs/new/` is `runs/new`), absolute when
/// `path` is and the working directory is known: two spellings of one place compare
/// equal. `..` is kept (it may cross a link).
fn lexical(path: &Path) -> PathBuf {
    let whole = if path.is_relative() {
        std::env::current_dir().map_or_else(|_| path.to_path_buf(), |cwd| cwd.join(path))
    } else {
        path.to_path_buf()
    };
    whole
        .components()
        .filter(|c| !matches!(c, std::path::Component::CurDir))
        .collect()
}

/// Whether anything (a file, a directory, a link, even a dangling one) is at `path`.
fn is_there(path: &Path) -> bool {
    fs::symlink_metadata(path).is_ok()
}

/// Checks, before any work is done, that `path` can become an output directory: it is a
/// directory, or its nearest existing ancestor is, and a probe file can be created there
/// and removed. Nothing is left behind: the directory itself is made when the run's
/// files are written ([`create_dir`]).
///
/// # Errors
/// The reason, naming the path.
pub fn probe_output_dir(path: &Path) -> Result<(), OutputError> {
    let mut existing = path;
    while !is_there(existing) {
        match existing.parent() {
            Some(p) if !p.as_os_str().is_empty() => existing = p,
            // A relative path's first component is made in the working directory.
            _ if path.is_relative() => {
                existing = Path::new(".");
                break;
            }
            _ => {
                return Err(err(
                    path,
                    io::Error::new(io::ErrorKind::NotFound, "no part of it exists"),
                ))
            }
        }
    }
    // `is_dir` follows links: a link to a directory is one, a dangling link is not.
    if !existing.is_dir() {
        let link = fs::symlink_metadata(existing).is_ok_and(|m| m.file_type().is_symlink());
        let kind = if link {
            "a link to no directory"
        } else {
            "a file, not a directory"
        };
        let what = if existing == path {
            format!("it is {kind}")
        } else {
            format!("{} is {kind}", existing.display())
        };
        return Err(err(
            path,
            io::Error::new(io::ErrorKind::NotADirectory, what),
        ));
    }
    probe_dir(existing).map_err(|e| err(path, e))
}

/// Creates and removes a new file in `dir`: whether files can be made there. The file is
/// made with `create_new` (never an existing file, never through a link), under a name no
/// other probe of this process uses; the error names the directory.
fn probe_dir(dir: &Path) -> io::Result<()> {
    static PROBES: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let in_dir = |e: io::Error| {
        let shown = if dir == Path::new(".") {
            "the working directory".to_string()
        } else {
            dir.display().to_string()
        };
        // The directory is there: "not found" is the OS saying it takes no new files
        // (`/proc`, `/sys`).
        let why = if e.kind() == io::ErrorKind::NotFound {
            format!("it takes no new files ({e})")
        } else {
            e.to_string()
        };
        io::Error::new(e.kind(), format!("cannot create files in {shown}: {why}"))
    };
    let mut tries = 0;
    loop {
        let n = PROBES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let probe = dir.join(format!(".evopid-probe.{}.{n}.tmp", std::process::id()));
        match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&probe)
        {
            Ok(file) => {
                drop(file);
                return match fs::remove_file(&probe) {
                    // Someone else's clean-up got there first: the file could be made.
                    Err(e) if e.kind() != io::ErrorKind::NotFound => Err(in_dir(e)),
                    _ => Ok(()),
                };
            }
            // Another process's probe of the same name (a shared volume): try another.
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && tries < 8 => tries += 1,
            Err(e) => return Err(in_dir(e)),
        }
    }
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
    fn probes_find_what_cannot_be_written_and_leave_nothing() {
        let dir = tempfile::tempdir().expect("tempdir");
        let file = dir.path().join("a.txt");
        fs::write(&file, "x").expect("write");
        // A new directory two levels down is fine, and is not made by the probe.
        let new = dir.path().join("runs/new");
        probe_output_dir(&new).expect("new directory");
        assert!(!dir.path().join("runs").exists());
        probe_output_dir(dir.path()).expect("existing directory");
        probe_writable_file(&dir.path().join("b.rs")).expect("new file");
        assert_eq!(fs::read_dir(dir.path()).expect("ls").count(), 1);
        // A file in the way, at the path or above it.
        let e = probe_output_dir(&file).expect_err("a file");
        assert!(e.to_string().contains("a.txt"), "{e}");
        let e = probe_output_dir(&file.join("sub")).expect_err("a file above");
        assert!(e.to_string().contains("is a file, not a directory"), "{e}");
        assert!(probe_writable_file(&file.join("b.rs")).is_err());
        // A file of the run in its directory-to-be: checked with that directory.
        let run = dir.path().join("runs/new");
        probe_file_of_run(&run.join("gains.rs"), &run).expect("in the run's new directory");
        assert!(probe_file_of_run(&run.join("sub/gains.rs"), &run).is_err());
        assert!(probe_file_of_run(&file.join("gains.rs"), &file).is_err());
        // Two spellings of the same folder; a gains file that is the run's folder.
        let spelled = dir.path().join("./runs/new/");
        probe_file_of_run(&run.join("gains.rs"), &spelled).expect("./ and trailing /");
        let e = probe_file_of_run(&run, &run).expect_err("the folder itself");
        assert!(
            e.to_string().contains("is, or holds, the run's folder"),
            "{e}"
        );
        assert!(probe_file_of_run(&run, &run.join("x")).is_err());
        // A file system that takes no new files, even for root.
        if Path::new("/proc/self").is_dir() {
            let e = probe_output_dir(Path::new("/proc/evopid/run")).expect_err("/proc");
            let text = e.to_string();
            assert!(text.contains("/proc/evopid/run"), "{e}");
            assert!(
                text.contains("cannot create files in /proc: it takes no new files"),
                "{e}"
            );
            assert!(probe_writable_file(Path::new("/proc/gains.rs")).is_err());
        }
        // A dangling link where the directory would be: found now, not after the run.
        #[cfg(unix)]
        {
            let link = dir.path().join("gone");
            std::os::unix::fs::symlink(dir.path().join("nowhere"), &link).expect("symlink");
            let e = probe_output_dir(&link.join("run")).expect_err("dangling link");
            assert!(e.to_string().contains("a link to no directory"), "{e}");
            fs::remove_file(&link).expect("rm link");
        }
        assert_eq!(fs::read_dir(dir.path()).expect("ls").count(), 1);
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
