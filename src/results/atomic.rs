//! The one way anything in a results folder (and any file uq writes for a user) is written: to a
//! temporary name in the same folder, synced, then renamed over the target. A reader sees the old
//! file or the new one, never half of one, and a crash leaves the old one in place.

use anyhow::{Context, Result};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Whether a file is synced to disk before its rename: results are, claims (which guard work
/// and are rewritten every few seconds) are not.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Durability {
    Synced,
    Unsynced,
}

/// A temporary name beside `path`, private to this process and thread (two writers of one name
/// never share a temporary file).
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}-{:?}", std::process::id(), std::thread::current().id()).replace(['(', ')'], ""))
}

/// Writes `bytes` as `path`, replacing it at once.
pub fn write(path: &Path, bytes: &[u8], durability: Durability) -> Result<()> {
    let tmp = temporary_path(path);
    let result = (|| -> Result<()> {
        let mut f = fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        f.write_all(bytes).with_context(|| format!("writing {}", tmp.display()))?;
        if durability == Durability::Synced {
            f.sync_all().with_context(|| format!("syncing {}", tmp.display()))?;
        }
        fs::rename(&tmp, path).with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Writes a file through `fill` (for writers that stream, such as Parquet's), then renames it
/// over `path`.
pub fn write_with(path: &Path, fill: impl FnOnce(&mut fs::File) -> Result<()>) -> Result<()> {
    write_with_failpoint(path, None, fill)
}

/// [`write_with`], passing the failpoint `at` (if any) once the temporary file is synced and
/// before it is renamed.
pub fn write_with_failpoint(path: &Path, at: Option<&'static str>, fill: impl FnOnce(&mut fs::File) -> Result<()>) -> Result<()> {
    let tmp = temporary_path(path);
    let result = (|| -> Result<()> {
        let mut f = fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        fill(&mut f).with_context(|| format!("writing {}", tmp.display()))?;
        f.sync_all().with_context(|| format!("syncing {}", tmp.display()))?;
        if let Some(at) = at {
            crate::failpoint::hit(at);
        }
        fs::rename(&tmp, path).with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Whether `name` is a temporary file of this module's writers or of the claims
/// (`.<name>.tmp-<writer>`).
pub fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && name.contains(".tmp-")
}

/// Removes the temporary files in `dir` last modified more than `older_than` ago: what writers
/// killed between a write and its rename left behind. A live writer's temporary lives for the
/// length of one write, far below any `stale_after`. Returns how many were removed.
pub fn remove_stale_temporaries(dir: &Path, older_than: std::time::Duration) -> std::io::Result<usize> {
    let mut removed = 0;
    let now = std::time::SystemTime::now();
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        if !is_temporary(&entry.file_name().to_string_lossy()) {
            continue;
        }
        let age = entry.metadata()?.modified().ok().and_then(|m| now.duration_since(m).ok());
        if age.is_some_and(|a| a > older_than) {
            match fs::remove_file(entry.path()) {
                Ok(()) => removed += 1,
                // Another worker swept it first.
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(e),
            }
        }
    }
    Ok(removed)
}

/// Writes `files` (paths relative to the folder, their parents made as needed) as the folder
/// `target`, replacing what was there at once: the new folder is built beside it and renamed
/// into place, the old one moved aside first and put back if the new one did not make it.
pub fn write_dir(target: &Path, files: &[(String, Vec<u8>)]) -> Result<PathBuf> {
    let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
    let old = parent.join(format!(".{name}.old-{}", std::process::id()));
    let result = (|| -> Result<()> {
        if tmp.exists() {
            fs::remove_dir_all(&tmp)?;
        }
        fs::create_dir_all(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        for (name, bytes) in files {
            let path = tmp.join(name);
            if let Some(dir) = path.parent() {
                fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
            }
            let mut f = fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?;
            f.write_all(bytes).with_context(|| format!("writing {}", path.display()))?;
            f.sync_all().with_context(|| format!("syncing {}", path.display()))?;
        }
        if target.exists() {
            fs::rename(target, &old).with_context(|| format!("moving the old {} aside", target.display()))?;
        }
        fs::rename(&tmp, target).with_context(|| format!("renaming {} to {}", tmp.display(), target.display()))?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = fs::remove_dir_all(&tmp);
        if old.exists() && !target.exists() {
            let _ = fs::rename(&old, target);
        }
        return Err(e);
    }
    if old.exists() {
        fs::remove_dir_all(&old).with_context(|| format!("removing {}", old.display()))?;
    }
    Ok(target.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("uq-atomic-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_file_is_replaced_whole_and_no_temporary_is_left() {
        let d = scratch("file");
        let p = d.join("a.json");
        write(&p, b"old", Durability::Synced).unwrap();
        write(&p, b"new", Durability::Unsynced).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"new");
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1, "only the target remains");
        // A failed write (its folder is gone) leaves nothing behind and reports the path.
        let e = write(&d.join("missing/b.json"), b"x", Durability::Synced).unwrap_err();
        assert!(format!("{e:#}").contains("missing"), "{e:#}");
    }

    #[test]
    fn a_folder_is_replaced_whole() {
        let d = scratch("dir");
        let t = d.join("summary");
        write_dir(&t, &[("a.md".into(), b"1".to_vec()), ("figures/f.svg".into(), b"2".to_vec())]).unwrap();
        write_dir(&t, &[("b.md".into(), b"3".to_vec())]).unwrap();
        assert!(!t.join("a.md").exists() && !t.join("figures").exists());
        assert_eq!(fs::read(t.join("b.md")).unwrap(), b"3");
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1, "no temporary or old folder left");
    }
}
