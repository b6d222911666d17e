//! Writing outputs so that nothing is lost: every file is written whole
//! to a temporary file beside its target, every write and the final sync
//! checked, and only then renamed into place — so a failed run, a full
//! disk or two runs writing one path at once never leave a truncated or
//! spliced file, and an existing file is replaced only by a complete one.
//! A command stages all its outputs first and commits them together, after
//! every input was read and every parameter checked ([`Outputs`]).
//! Outputs that name an input, or each other, are refused before anything
//! is written ([`distinct`]).
//!
//! Special files (`/dev/null`, `/dev/full`, a FIFO) cannot be replaced by
//! a rename: they are written to directly, with every error reported.

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

use crate::error::{Error, Result};

/// Files prepared for their targets, moved into place by
/// [`Outputs::commit`]; whatever is not committed is removed when the
/// value is dropped.
#[derive(Debug, Default)]
pub struct Outputs {
    /// `(target, temporary file)`; no temporary file for a special file
    /// written in place.
    staged: Vec<(PathBuf, Option<PathBuf>)>,
}

/// Distinguishes the temporary files of one process.
static NEXT: AtomicU32 = AtomicU32::new(0);

impl Outputs {
    /// Nothing staged yet.
    pub fn new() -> Self {
        Outputs::default()
    }

    /// Writes `bytes` for `path`: into a temporary file in the same folder
    /// (synced to disk, so a full disk is an error here, not a truncated
    /// file later), or straight into a special file.
    pub fn stage(&mut self, path: &Path, bytes: &[u8]) -> Result<()> {
        let special = fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir());
        if special {
            let mut f = OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| Error::io(path, e))?;
            f.write_all(bytes)
                .and_then(|()| f.flush())
                .map_err(|e| Error::io(path, e))?;
            self.staged.push((path.to_path_buf(), None));
            return Ok(());
        }
        let name = path
            .file_name()
            .ok_or_else(|| Error::usage(format!("{}: not a file name", path.display())))?;
        let temp = path.with_file_name(format!(
            ".{}.{}-{}.tmp",
            name.to_string_lossy(),
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        let written = File::options()
            .write(true)
            .create_new(true)
            .open(&temp)
            .and_then(|mut f| {
                f.write_all(bytes)?;
                f.flush()?;
                f.sync_all()
            });
        if let Err(e) = written {
            let _ = fs::remove_file(&temp);
            return Err(Error::io(path, e));
        }
        self.staged.push((path.to_path_buf(), Some(temp)));
        Ok(())
    }

    /// Moves every staged file into place (each rename is atomic).
    pub fn commit(mut self) -> Result<()> {
        for (target, temp) in std::mem::take(&mut self.staged) {
            if let Some(temp) = temp {
                if let Err(e) = fs::rename(&temp, &target) {
                    let _ = fs::remove_file(&temp);
                    return Err(Error::io(&target, e));
                }
            }
        }
        Ok(())
    }
}

impl Drop for Outputs {
    fn drop(&mut self) {
        for (_, temp) in &self.staged {
            if let Some(temp) = temp {
                let _ = fs::remove_file(temp);
            }
        }
    }
}

/// Writes one file as [`Outputs`] does.
pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut out = Outputs::new();
    out.stage(path, bytes)?;
    out.commit()
}

/// What a path is, to compare it with others: its device and inode when
/// it exists (hard links and `a/../a` alike), else its folder's canonical
/// path and its name.
#[derive(PartialEq, Eq, Debug)]
enum Identity {
    Inode(u64, u64),
    Path(PathBuf),
}

fn identity(path: &Path) -> Identity {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let Ok(m) = fs::metadata(path) {
            return Identity::Inode(m.dev(), m.ino());
        }
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let dir = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    Identity::Path(dir.join(path.file_name().unwrap_or_default()))
}

/// Refuses an output that is the same file as an input or as another
/// output (each named with the flag it came from), before anything is
/// read or written. Special files (`/dev/null`) may be named twice.
pub fn distinct(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<()> {
    let special = |p: &Path| fs::metadata(p).is_ok_and(|m| !m.is_file() && !m.is_dir());
    for (i, (flag, out)) in outputs.iter().enumerate() {
        if special(out) {
            continue;
        }
        let id = identity(out);
        let clash = inputs
            .iter()
            .map(|(f, p)| (f, p, "reads"))
            .chain(outputs[..i].iter().map(|(f, p)| (f, p, "writes")))
            .find(|(_, p, _)| identity(p) == id);
        if let Some((other, p, what)) = clash {
            return Err(Error::usage(format!(
                "{flag} {} is the file {other} {} {what}: refusing to overwrite it",
                out.display(),
                p.display()
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("hisplat-out-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn staged_files_appear_only_on_commit_and_whole() {
        let d = dir("stage");
        let (a, b) = (d.join("a.png"), d.join("b.json"));
        fs::write(&a, b"old").unwrap();
        let mut out = Outputs::new();
        out.stage(&a, b"new image").unwrap();
        out.stage(&b, b"{}").unwrap();
        assert_eq!(
            fs::read(&a).unwrap(),
            b"old",
            "nothing replaced before commit"
        );
        assert!(!b.exists());
        out.commit().unwrap();
        assert_eq!(fs::read(&a).unwrap(), b"new image");
        assert_eq!(fs::read(&b).unwrap(), b"{}");
        // A failed stage leaves the targets as they were and no litter.
        let mut out = Outputs::new();
        out.stage(&a, b"newer").unwrap();
        assert!(out.stage(&d.join("missing/c.csv"), b"x").is_err());
        drop(out);
        assert_eq!(fs::read(&a).unwrap(), b"new image");
        assert_eq!(
            fs::read_dir(&d).unwrap().count(),
            2,
            "temporary files removed"
        );
        fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn write_errors_are_reported() {
        // /dev/full takes no byte: the error is the run's, not silence.
        if Path::new("/dev/full").exists() {
            let e = write(Path::new("/dev/full"), b"x").unwrap_err().to_string();
            assert!(e.contains("/dev/full"), "{e}");
        }
        assert!(write(Path::new("/nonexistent-dir/x.png"), b"x").is_err());
    }

    #[test]
    fn outputs_naming_an_input_or_each_other_are_refused() {
        let d = dir("distinct");
        let v = d.join("v.nii");
        fs::write(&v, b"volume").unwrap();
        let alias = d.join(".").join("v.nii");
        let link = d.join("hard.nii");
        fs::hard_link(&v, &link).unwrap();
        for out in [&v, &alias, &link] {
            let e = distinct(&[("--input", &v)], &[("--output", out)]).unwrap_err();
            assert!(e.to_string().contains("refusing"), "{e}");
        }
        let png = d.join("new.png");
        assert!(distinct(&[("--input", &v)], &[("--output", &png), ("--stats", &png)]).is_err());
        assert!(distinct(&[("--input", &v)], &[("--output", &png)]).is_ok());
        let null = Path::new("/dev/null");
        if null.exists() {
            assert!(distinct(&[], &[("--output", null), ("--stats", null)]).is_ok());
        }
        assert_eq!(fs::read(&v).unwrap(), b"volume");
        fs::remove_dir_all(&d).ok();
    }
}
