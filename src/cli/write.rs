//! Output files that are never half-written: checked before any work starts, written to a
//! temporary file in the same folder and renamed into place.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// An output path that passed [`OutputFile::check`].
#[derive(Debug, Clone)]
pub(crate) struct OutputFile {
    path: PathBuf,
    force: bool,
}

fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

impl OutputFile {
    /// Checks that `path` can be written: its folder exists and it is not there yet (unless
    /// `force`). `what` names the option in messages, e.g. `--out`.
    pub(crate) fn check(path: &Path, force: bool, what: &str) -> Result<OutputFile> {
        let folder = folder_of(path);
        if !folder.is_dir() {
            bail!(
                "{what} {}: folder {} does not exist",
                path.display(),
                folder.display()
            );
        }
        if path.is_dir() {
            bail!("{what} {}: is a folder", path.display());
        }
        if path.exists() && !force {
            bail!(
                "{what} {}: file exists (use --force to overwrite it)",
                path.display()
            );
        }
        Ok(OutputFile {
            path: path.to_path_buf(),
            force,
        })
    }

    /// The path.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// Writes `bytes` to a temporary file beside the target and renames it into place, so
    /// an interrupted run leaves either the old file or the complete new one. Without
    /// `--force` the rename refuses to replace a file that appeared since the check.
    pub(crate) fn write(&self, bytes: &[u8]) -> Result<()> {
        let folder = folder_of(&self.path);
        let name = self
            .path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let prefix = format!(".{name}.");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        // tempfile creates 0600 files; results are ordinary files others read
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        let mut tmp = builder
            .tempfile_in(folder)
            .with_context(|| format!("cannot create a temporary file in {}", folder.display()))?;
        tmp.write_all(bytes)
            .and_then(|()| tmp.as_file().sync_all())
            .with_context(|| format!("cannot write {}", tmp.path().display()))?;
        let persisted = if self.force {
            tmp.persist(&self.path).map(drop)
        } else {
            tmp.persist_noclobber(&self.path).map(drop)
        };
        persisted.map_err(|e| {
            if e.error.kind() == std::io::ErrorKind::AlreadyExists {
                anyhow::anyhow!(
                    "{}: file appeared while solving (use --force to overwrite it)",
                    self.path.display()
                )
            } else {
                anyhow::Error::new(e.error).context(format!("cannot write {}", self.path.display()))
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_missing_folder_and_existing_file() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("nope").join("r.json");
        let e = format!(
            "{:#}",
            OutputFile::check(&missing, true, "--out").unwrap_err()
        );
        assert!(e.contains("does not exist"), "{e}");
        let f = dir.path().join("r.json");
        let out = OutputFile::check(&f, false, "--out").unwrap();
        out.write(b"one").unwrap();
        assert_eq!(std::fs::read(&f).unwrap(), b"one");
        let e = format!("{:#}", OutputFile::check(&f, false, "--out").unwrap_err());
        assert!(e.contains("--force"), "{e}");
        // a file that appears between check and write is not clobbered
        let e = format!("{:#}", out.write(b"two").unwrap_err());
        assert!(e.contains("appeared"), "{e}");
        assert_eq!(std::fs::read(&f).unwrap(), b"one");
        OutputFile::check(&f, true, "--out")
            .unwrap()
            .write(b"three")
            .unwrap();
        assert_eq!(std::fs::read(&f).unwrap(), b"three");
        // no temporary files left behind
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
