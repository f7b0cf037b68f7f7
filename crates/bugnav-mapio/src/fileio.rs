//! Reading map files with bounded memory, writing them so that a crash never leaves a
//! half-written one, and telling whether two paths are the same file.
//!
//! Why: a map path is typed by a user or written in a YAML file by someone else. A
//! mistaken `image: /dev/zero` would otherwise be read until the memory runs out, a FIFO
//! would block for ever, and a multi-gigabyte file would be read whole before the image
//! decoder's own size check could refuse it. So every file is checked to be a regular
//! file of bounded size before a byte is read.

use std::ffi::OsString;
use std::fs::File;
use std::io::{BufWriter, Read as _, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::EnvError;

/// Largest map image file (PNG or PGM), bytes: 256 MiB. The largest image allowed
/// ([`crate::image::MAX_PIXELS`] = 2^26 pixels) takes 64 MiB as 8-bit binary PGM, 128 MiB
/// at 16 bits, and about 256 MiB as ASCII PGM at 8 bits ("255 " per pixel).
pub const MAX_IMAGE_FILE_BYTES: u64 = 256 << 20;

/// Largest map_server YAML file, bytes: 1 MiB (real ones are a few hundred bytes).
pub const MAX_YAML_FILE_BYTES: u64 = 1 << 20;

/// Reads a whole file that must be a regular file of at most `max` bytes; `what` says
/// what the file is for in the message ("map image", ...). Errors name the file.
///
/// ```
/// use bugnav_mapio::fileio::read_regular_file;
/// let e = read_regular_file("/dev/zero".as_ref(), 1024, "map image").unwrap_err();
/// assert_eq!(e.to_string(), "/dev/zero: cannot read: not a regular file (a map image must be one)");
/// ```
pub fn read_regular_file(path: &Path, max: u64, what: &str) -> Result<Vec<u8>, EnvError> {
    read_capped(path, max, what).map_err(|m| EnvError::new(path.display(), m))
}

/// [`read_regular_file`] with the bare message (without the file name).
pub(crate) fn read_capped(path: &Path, max: u64, what: &str) -> Result<Vec<u8>, String> {
    let check = |m: &std::fs::Metadata| {
        if !m.is_file() {
            return Err(format!(
                "cannot read: not a regular file (a {what} must be one)"
            ));
        }
        if m.len() > max {
            return Err(format!(
                "cannot read: the file is {} bytes, more than the limit of {max} bytes for a {what}",
                m.len()
            ));
        }
        Ok(())
    };
    // Checked before opening, since opening a FIFO waits for a writer.
    check(&std::fs::metadata(path).map_err(|e| format!("cannot read: {e}"))?)?;
    let f = File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    check(&f.metadata().map_err(|e| format!("cannot read: {e}"))?)?;
    let mut bytes = Vec::new();
    // One byte more than allowed, so that a file that grew since the check is caught.
    f.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read: {e}"))?;
    if bytes.len() as u64 > max {
        return Err(format!(
            "cannot read: the file grew past the limit of {max} bytes for a {what}"
        ));
    }
    Ok(bytes)
}

/// True when `a` and `b` name the same existing file (the same device and inode on Unix,
/// the same canonical path elsewhere), whatever the spelling: `./m.pgm`, `m.pgm`, a
/// symbolic or a hard link. False when either does not exist.
///
/// ```
/// use bugnav_mapio::fileio::same_file;
/// assert!(same_file("/etc/../etc/hostname".as_ref(), "/etc/hostname".as_ref())
///     || !std::path::Path::new("/etc/hostname").exists());
/// assert!(!same_file("/no/such/file".as_ref(), "/no/such/file".as_ref()));
/// ```
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (a.canonicalize(), b.canonicalize()) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// A file written as a stream and put in place atomically: the bytes go to a temporary
/// file beside `path` (`.NAME.PID.N.tmp`), which [`AtomicWriter::commit`] syncs, renames
/// onto `path` and makes durable by syncing the folder. Until then `path` keeps its old
/// content (or stays absent), whatever happens: a kill at any moment leaves the old file
/// or the new one. Dropped without a commit (an error on the way), the temporary file is
/// removed.
///
/// ```
/// use std::io::Write;
/// use bugnav_mapio::fileio::AtomicWriter;
/// let path = std::env::temp_dir().join(format!("bugnav-doc-atomic-{}.csv", std::process::id()));
/// let mut w = AtomicWriter::create(&path).unwrap();
/// writeln!(w, "a,b").unwrap();
/// assert!(!path.exists()); // not yet in place
/// w.commit().unwrap();
/// assert_eq!(std::fs::read_to_string(&path).unwrap(), "a,b\n");
/// # std::fs::remove_file(&path).unwrap();
/// ```
#[derive(Debug)]
pub struct AtomicWriter {
    path: PathBuf,
    dir: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<File>>,
}

impl AtomicWriter {
    /// Starts writing `path` (its folder must exist).
    pub fn create(path: &Path) -> Result<AtomicWriter, EnvError> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let Some(name) = path.file_name() else {
            return Err(EnvError::new(
                path.display(),
                "cannot write: the path has no file name",
            ));
        };
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let mut tmp_name = OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(
            ".{}.{}.tmp",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let tmp = dir.join(tmp_name);
        let f = File::create(&tmp).map_err(|e| {
            EnvError::new(
                path.display(),
                format!("cannot write (temporary file): {e}"),
            )
        })?;
        Ok(AtomicWriter {
            path: path.to_path_buf(),
            dir,
            tmp,
            out: Some(BufWriter::new(f)),
        })
    }

    /// Hands what is written so far to the disk without waiting for it (on Linux,
    /// `sync_file_range` with `SYNC_FILE_RANGE_WRITE`; elsewhere it only writes out the
    /// buffer): a file written over a while (a trajectory, row by row) is then mostly on
    /// disk when it is synced, and the sync waits for its last part only. The sync is
    /// what makes it durable; this changes when the disk works, not what it holds.
    ///
    /// ```
    /// use std::io::Write;
    /// use bugnav_mapio::fileio::AtomicWriter;
    /// let path = std::env::temp_dir().join(format!("bugnav-doc-writeback-{}", std::process::id()));
    /// let mut w = AtomicWriter::create(&path).unwrap();
    /// w.write_all(b"first rows\n").unwrap();
    /// w.start_writeback().unwrap();
    /// w.write_all(b"last rows\n").unwrap();
    /// w.commit().unwrap();
    /// assert_eq!(std::fs::read(&path).unwrap(), b"first rows\nlast rows\n");
    /// # std::fs::remove_file(&path).unwrap();
    /// ```
    pub fn start_writeback(&mut self) -> Result<(), EnvError> {
        let out = self.out.as_mut().expect("not committed");
        out.flush().map_err(|e| {
            EnvError::new(
                self.path.display(),
                format!("cannot write (temporary file): {e}"),
            )
        })?;
        #[cfg(target_os = "linux")]
        {
            use std::os::fd::AsRawFd as _;
            // SAFETY: the descriptor is this writer's open file, and the call takes no
            // memory. A failure is left to the sync, which writes every page anyway
            // and reports what went wrong.
            let _ = unsafe {
                libc::sync_file_range(out.get_ref().as_raw_fd(), 0, 0, libc::SYNC_FILE_RANGE_WRITE)
            };
        }
        Ok(())
    }

    /// Syncs the bytes written, renames the temporary file onto the path and syncs the
    /// folder.
    pub fn commit(self) -> Result<(), EnvError> {
        self.written()?.commit()
    }

    /// Writes out what is buffered, leaving the sync and the rename to
    /// [`WrittenFile::commit`]: a thread of its own can wait on the disk while this one
    /// goes on (`bugnav run` renders its pictures meanwhile).
    ///
    /// ```
    /// use std::io::Write;
    /// use bugnav_mapio::fileio::AtomicWriter;
    /// let path = std::env::temp_dir().join(format!("bugnav-doc-written-{}.txt", std::process::id()));
    /// let mut w = AtomicWriter::create(&path).unwrap();
    /// w.write_all(b"done").unwrap();
    /// let written = w.written().unwrap();
    /// assert!(!path.exists()); // not yet in place
    /// std::thread::spawn(move || written.commit()).join().unwrap().unwrap();
    /// assert_eq!(std::fs::read(&path).unwrap(), b"done");
    /// # std::fs::remove_file(&path).unwrap();
    /// ```
    pub fn written(mut self) -> Result<WrittenFile, EnvError> {
        let out = self.out.take().expect("committed once");
        let file = match out.into_inner() {
            Ok(file) => file,
            Err(e) => {
                let _ = std::fs::remove_file(&self.tmp);
                return Err(EnvError::new(
                    self.path.display(),
                    format!("cannot write (temporary file): {}", e.into_error()),
                ));
            }
        };
        Ok(WrittenFile {
            path: std::mem::take(&mut self.path),
            dir: std::mem::take(&mut self.dir),
            tmp: std::mem::take(&mut self.tmp),
            file: Some(file),
            synced: false,
        })
    }
}

/// An [`AtomicWriter`]'s temporary file with every byte written, not yet synced or in
/// place. Dropped without a commit, the temporary file is removed.
#[derive(Debug)]
pub struct WrittenFile {
    path: PathBuf,
    dir: PathBuf,
    tmp: PathBuf,
    file: Option<File>,
    /// Whether [`WrittenFile::sync`] has put the temporary file on disk already.
    synced: bool,
}

impl WrittenFile {
    /// Syncs the temporary file now, so that [`WrittenFile::commit`] has only the rename
    /// and the folder left: the disk's wait for the data taken early, beside other work
    /// (`bugnav run` syncs its trajectory while the pictures are drawn).
    ///
    /// ```
    /// use bugnav_mapio::fileio::AtomicWriter;
    /// use std::io::Write;
    /// let path = std::env::temp_dir().join(format!("bugnav-doc-sync-{}", std::process::id()));
    /// let mut w = AtomicWriter::create(&path).unwrap();
    /// w.write_all(b"early").unwrap();
    /// let mut written = w.written().unwrap();
    /// written.sync().unwrap();
    /// assert!(!path.exists(), "not in place before the commit");
    /// written.commit().unwrap();
    /// assert_eq!(std::fs::read(&path).unwrap(), b"early");
    /// # std::fs::remove_file(&path).unwrap();
    /// ```
    pub fn sync(&mut self) -> Result<(), EnvError> {
        if !self.synced {
            let f = self.file.as_ref().expect("not committed");
            f.sync_all().map_err(|e| {
                EnvError::new(
                    self.path.display(),
                    format!("cannot write (temporary file): {e}"),
                )
            })?;
            self.synced = true;
        }
        Ok(())
    }

    /// Syncs the temporary file (unless [`WrittenFile::sync`] did), renames it onto the
    /// path and syncs the folder: the rest of [`AtomicWriter::commit`].
    pub fn commit(self) -> Result<(), EnvError> {
        self.place()?.sync_folder()
    }

    /// [`WrittenFile::commit`] short of the folder's sync: the file synced (unless
    /// [`WrittenFile::sync`] did) and renamed onto its path, its content on disk. The
    /// rename itself is durable once the folder is synced ([`sync_folders`]: once for
    /// several files; a file renamed after that sync is never in place before them).
    ///
    /// ```
    /// use std::io::Write;
    /// use bugnav_mapio::fileio::{AtomicWriter, sync_folders};
    /// let path = std::env::temp_dir().join(format!("bugnav-doc-place-{}", std::process::id()));
    /// let mut w = AtomicWriter::create(&path).unwrap();
    /// w.write_all(b"placed").unwrap();
    /// let placed = w.written().unwrap().place().unwrap();
    /// assert_eq!(std::fs::read(&path).unwrap(), b"placed"); // in place
    /// sync_folders([placed]).unwrap(); // and the rename durable
    /// # std::fs::remove_file(&path).unwrap();
    /// ```
    pub fn place(mut self) -> Result<Placed, EnvError> {
        self.sync()?;
        drop(self.file.take());
        if let Err(e) = std::fs::rename(&self.tmp, &self.path) {
            let _ = std::fs::remove_file(&self.tmp);
            return Err(EnvError::new(
                self.path.display(),
                format!("cannot write (renaming the temporary file): {e}"),
            ));
        }
        Ok(Placed {
            path: std::mem::take(&mut self.path),
            dir: std::mem::take(&mut self.dir),
        })
    }
}

/// A file synced and renamed into place ([`WrittenFile::place`]) whose folder is not yet
/// synced: after a power cut the rename might not have happened until it is.
#[derive(Debug)]
#[must_use = "the rename is durable only once the folder is synced"]
pub struct Placed {
    path: PathBuf,
    dir: PathBuf,
}

impl Placed {
    /// Syncs the file's folder, which makes its rename durable.
    pub fn sync_folder(self) -> Result<(), EnvError> {
        File::open(&self.dir)
            .and_then(|d| d.sync_all())
            .map_err(|e| {
                EnvError::new(
                    self.path.display(),
                    format!("cannot write (syncing the folder): {e}"),
                )
            })
    }
}

/// Syncs the folders of `placed`, each once: the renames of all of them durable.
pub fn sync_folders(placed: impl IntoIterator<Item = Placed>) -> Result<(), EnvError> {
    let mut dirs: Vec<PathBuf> = Vec::new();
    for p in placed {
        if !dirs.contains(&p.dir) {
            dirs.push(p.dir.clone());
            p.sync_folder()?;
        }
    }
    Ok(())
}

/// `bytes` in a temporary file beside `path`, not yet synced or in place: what
/// [`crate::write_atomic`], [`crate::write_synced`] and [`write_atomic_all`] start from.
pub(crate) fn write_unsynced(path: &Path, bytes: &[u8]) -> Result<WrittenFile, EnvError> {
    let mut w = AtomicWriter::create(path)?;
    w.write_all(bytes).map_err(|e| {
        EnvError::new(
            path.display(),
            format!("cannot write (temporary file): {e}"),
        )
    })?;
    w.written()
}

/// Writes every `(path, bytes)` as [`crate::write_atomic`] writes one, but waits on the
/// disk once instead of twice a file: the temporary files are written, then
/// [`commit_all`] syncs them side by side, renames them into place and syncs each folder
/// once at the end. Each path holds its old content or its new one whatever happens, as
/// with one file at a time; a report of fifty files is written in the time of a few syncs.
///
/// ```
/// use bugnav_mapio::fileio::write_atomic_all;
/// let dir = std::env::temp_dir().join(format!("bugnav-doc-all-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let files = [(dir.join("a.csv"), b"a\n".to_vec()), (dir.join("b.csv"), b"b\n".to_vec())];
/// write_atomic_all(&files).unwrap();
/// assert_eq!(std::fs::read(dir.join("b.csv")).unwrap(), b"b\n");
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_atomic_all(files: &[(PathBuf, Vec<u8>)]) -> Result<(), EnvError> {
    let mut written = Vec::with_capacity(files.len());
    for (path, bytes) in files {
        written.push(write_unsynced(path, bytes)?);
    }
    commit_all(written)
}

/// Commits every file as [`WrittenFile::commit`] commits one, waiting on the disk for
/// each folder once instead of once a file: the files are synced (unless they were) and
/// renamed into place side by side, on up to eight threads (the disk takes the syncs
/// together), and then each of their folders is synced once. Each path holds its
/// old content or its new one whatever happens; a file committed after this returns
/// (`bugnav run`'s `summary.json`) is never in place before these are.
///
/// ```
/// use std::io::Write;
/// use bugnav_mapio::fileio::{AtomicWriter, commit_all};
/// let dir = std::env::temp_dir().join(format!("bugnav-doc-commit-all-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let mut files = Vec::new();
/// for name in ["a.txt", "b.txt"] {
///     let mut w = AtomicWriter::create(&dir.join(name)).unwrap();
///     w.write_all(name.as_bytes()).unwrap();
///     files.push(w.written().unwrap());
/// }
/// assert!(!dir.join("a.txt").exists()); // not yet in place
/// commit_all(files).unwrap();
/// assert_eq!(std::fs::read(dir.join("b.txt")).unwrap(), b"b.txt");
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn commit_all(written: Vec<WrittenFile>) -> Result<(), EnvError> {
    let chunk = written.len().div_ceil(8).max(1);
    let mut files = written.into_iter();
    let placed = std::thread::scope(|scope| {
        let threads: Vec<_> = std::iter::from_fn(|| {
            let part: Vec<WrittenFile> = files.by_ref().take(chunk).collect();
            (!part.is_empty()).then(|| {
                scope.spawn(move || -> Result<Vec<Placed>, EnvError> {
                    part.into_iter().map(WrittenFile::place).collect()
                })
            })
        })
        .collect();
        let mut placed = Vec::new();
        for t in threads {
            placed.extend(t.join().expect("a sync does not panic")?);
        }
        Ok::<_, EnvError>(placed)
    })?;
    sync_folders(placed)
}

impl Drop for WrittenFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

impl Write for AtomicWriter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.as_mut().expect("not committed").write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.out.as_mut().expect("not committed").flush()
    }
}

impl Drop for AtomicWriter {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("bugnav-fileio-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn all_files_land_in_several_folders_or_none_and_no_temporary_stays() {
        let d = dir("all");
        std::fs::create_dir_all(d.join("sub")).unwrap();
        std::fs::write(d.join("a.txt"), b"old").unwrap();
        let files = [
            (d.join("a.txt"), b"new a".to_vec()),
            (d.join("sub/b.txt"), b"new b".to_vec()),
            (d.join("c.txt"), Vec::new()),
        ];
        write_atomic_all(&files).unwrap();
        assert_eq!(std::fs::read(d.join("a.txt")).unwrap(), b"new a");
        assert_eq!(std::fs::read(d.join("sub/b.txt")).unwrap(), b"new b");
        assert_eq!(std::fs::read(d.join("c.txt")).unwrap(), b"");
        // A file that cannot be created: an error naming it, nothing replaced, no
        // temporary left behind.
        let bad = [
            (d.join("a.txt"), b"newer".to_vec()),
            (d.join("missing/x.txt"), b"x".to_vec()),
        ];
        let e = write_atomic_all(&bad).unwrap_err();
        assert!(e.origin.ends_with("x.txt"), "{e}");
        assert_eq!(std::fs::read(d.join("a.txt")).unwrap(), b"new a");
        let names: Vec<String> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn only_regular_files_within_the_limit_are_read() {
        let d = dir("read");
        let f = d.join("a.pgm");
        std::fs::write(&f, b"12345").unwrap();
        assert_eq!(read_regular_file(&f, 5, "map image").unwrap(), b"12345");
        let e = read_regular_file(&f, 4, "map image").unwrap_err();
        assert_eq!(e.origin, f.display().to_string());
        assert!(
            e.message.contains("5 bytes") && e.message.contains("limit of 4"),
            "{e}"
        );
        let e = read_regular_file(&d, 4, "map image").unwrap_err();
        assert!(e.message.contains("not a regular file"), "{e}");
        let e = read_regular_file(&d.join("none"), 4, "map image").unwrap_err();
        assert!(e.message.starts_with("cannot read: "), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn same_file_sees_through_spellings_and_links() {
        let d = dir("same");
        let a = d.join("a.pgm");
        std::fs::write(&a, b"x").unwrap();
        let dotted = d.join(".").join("a.pgm");
        assert!(same_file(&a, &dotted));
        std::fs::hard_link(&a, d.join("hard.pgm")).unwrap();
        assert!(same_file(&a, &d.join("hard.pgm")));
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(&a, d.join("soft.pgm")).unwrap();
            assert!(same_file(&d.join("soft.pgm"), &a));
        }
        std::fs::write(d.join("b.pgm"), b"x").unwrap();
        assert!(!same_file(&a, &d.join("b.pgm")));
        assert!(!same_file(&a, &d.join("missing.pgm")));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn atomic_writer_replaces_only_on_commit() {
        let d = dir("atomic");
        let p = d.join("t.csv");
        std::fs::write(&p, b"old").unwrap();
        let mut w = AtomicWriter::create(&p).unwrap();
        w.write_all(b"new").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        drop(w); // no commit: the old file stays, the temporary file goes
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        let mut w = AtomicWriter::create(&p).unwrap();
        w.write_all(b"new").unwrap();
        w.commit().unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        assert!(AtomicWriter::create(&d.join("no/such/dir.csv")).is_err());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
