//! Output files that are never half-written and never replace what is not a regular file:
//! checked before any work starts, written to a temporary file in the same folder and
//! renamed into place.
//!
//! Policy (issue 13): an output path must be a regular file or not exist yet. A folder, a
//! character or block device (`/dev/null`), a FIFO or a socket is refused, with `--force`
//! too — modik would replace it by a regular file (as root, `/dev/null` itself); to discard
//! or pipe the results, leave out the output option and redirect stdout. A symbolic link is
//! replaced by the new file, never written through: the link's target is left alone.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// An output path that passed [`OutputFile::check`].
#[derive(Debug, Clone)]
pub(crate) struct OutputFile {
    path: PathBuf,
    force: bool,
    /// The option that named it, for messages (`--out`).
    what: String,
    /// Canonical folder + file name: two spellings of one file compare equal.
    identity: PathBuf,
}

fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Refuses an existing directory entry that is no regular file (nor a symbolic link, which
/// the rename replaces without following); whether there is one.
pub(crate) fn check_replaceable(path: &Path, what: &str) -> Result<bool> {
    match std::fs::symlink_metadata(path) {
        Err(_) => Ok(false),
        Ok(m) if m.is_file() || m.file_type().is_symlink() => Ok(true),
        Ok(m) if m.is_dir() => bail!("{what} {}: is a folder", path.display()),
        Ok(m) => bail!(
            "{what} {}: is a {}: modik writes regular files only, also with --force \
             (to discard or pipe the output, leave out {what} and redirect stdout)",
            path.display(),
            modik_io::describe(m.file_type())
        ),
    }
}

impl OutputFile {
    /// Checks that `path` can be written: its folder exists, it is not there yet (unless
    /// `force`), and it is no folder, device, FIFO or socket. `what` names the option in
    /// messages, e.g. `--out`.
    pub(crate) fn check(path: &Path, force: bool, what: &str) -> Result<OutputFile> {
        let folder = folder_of(path);
        if !folder.is_dir() {
            bail!(
                "{what} {}: folder {} does not exist",
                path.display(),
                folder.display()
            );
        }
        let Some(name) = path.file_name() else {
            bail!("{what} {}: is a folder, not a file name", path.display());
        };
        if check_replaceable(path, what)? && !force {
            bail!(
                "{what} {}: file exists (use --force to overwrite it)",
                path.display()
            );
        }
        let identity = folder
            .canonicalize()
            .with_context(|| format!("{what}: cannot resolve folder {}", folder.display()))?
            .join(name);
        Ok(OutputFile {
            path: path.to_path_buf(),
            force,
            what: what.to_string(),
            identity,
        })
    }

    /// The path.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// Fails when two of the outputs are one file (compared as canonical folder + name, so
    /// `m.ron` and `./m.ron` are the same), naming both options.
    pub(crate) fn check_distinct<'a>(
        files: impl IntoIterator<Item = &'a OutputFile>,
    ) -> Result<()> {
        let files: Vec<&OutputFile> = files.into_iter().collect();
        for (i, a) in files.iter().enumerate() {
            if let Some(b) = files[..i].iter().find(|b| b.identity == a.identity) {
                bail!(
                    "{} {} and {} {} are the same file: give them different names",
                    b.what,
                    b.path.display(),
                    a.what,
                    a.path.display()
                );
            }
        }
        Ok(())
    }

    /// Writes `bytes` to a temporary file beside the target and renames it into place, so
    /// an interrupted run leaves either the old file or the complete new one. Without
    /// `--force` the rename refuses to replace a file that appeared since the check.
    pub(crate) fn write(&self, bytes: &[u8]) -> Result<()> {
        // something other than a regular file may have appeared since the check
        check_replaceable(&self.path, &self.what)?;
        let persisted = write_temp(&self.path, bytes, self.force)?;
        persisted.map_err(|e| {
            if e.kind() == std::io::ErrorKind::AlreadyExists {
                anyhow::anyhow!(
                    "{}: file appeared while solving (use --force to overwrite it)",
                    self.path.display()
                )
            } else {
                anyhow::Error::new(e).context(format!("cannot write {}", self.path.display()))
            }
        })
    }
}

/// Writes `bytes` as `path` through a temporary file in its folder renamed over it: an
/// existing file is replaced whole, a symbolic link is replaced, never followed (a link
/// planted in an output folder cannot redirect the write outside it). Folders, devices and
/// FIFOs are refused. For files in an output folder that `--force` may overwrite.
pub(crate) fn replace_file(path: &Path, bytes: &[u8], what: &str) -> Result<()> {
    check_replaceable(path, what)?;
    write_temp(path, bytes, true)?
        .map_err(|e| anyhow::Error::new(e).context(format!("cannot write {}", path.display())))
}

/// The temporary file written and synced; the rename's own result separately, so callers
/// can tell "appeared meanwhile" from other failures.
fn write_temp(path: &Path, bytes: &[u8], replace: bool) -> Result<std::io::Result<()>> {
    let folder = folder_of(path);
    let name = path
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
    // rename(2) replaces the directory entry: a symbolic link there is replaced, not followed
    let persisted = if replace {
        tmp.persist(path).map(drop)
    } else {
        tmp.persist_noclobber(path).map(drop)
    };
    Ok(persisted.map_err(|e| e.error))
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

    #[test]
    fn issue_13_9_two_spellings_of_one_file_are_the_same_output() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let a = OutputFile::check(&dir.path().join("r.json"), false, "--out").unwrap();
        let b = OutputFile::check(&dir.path().join("sub/../r.json"), false, "--picture").unwrap();
        let c = OutputFile::check(&dir.path().join("sub/r.json"), false, "--picture").unwrap();
        let e = format!("{:#}", OutputFile::check_distinct([&a, &b]).unwrap_err());
        assert!(
            e.contains("--out") && e.contains("--picture") && e.contains("same file"),
            "{e}"
        );
        OutputFile::check_distinct([&a, &c]).unwrap();
    }

    #[test]
    fn issue_13_11_devices_are_refused_also_with_force() {
        for force in [false, true] {
            let e = format!(
                "{:#}",
                OutputFile::check(Path::new("/dev/null"), force, "--out").unwrap_err()
            );
            assert!(
                e.contains("character device") && e.contains("regular files"),
                "{e}"
            );
        }
    }

    #[cfg(unix)]
    #[test]
    fn issue_13_12_a_symlink_is_replaced_not_followed() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim.txt");
        std::fs::write(&victim, b"keep").unwrap();
        let out = dir.path().join("out");
        std::fs::create_dir(&out).unwrap();
        let link = out.join("a000001.urdf");
        std::os::unix::fs::symlink("../victim.txt", &link).unwrap();
        replace_file(&link, b"<robot/>", "--out").unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"keep");
        assert!(
            !std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(&link).unwrap(), b"<robot/>");
    }
}
