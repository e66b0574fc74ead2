//! Bounded reading of modik's input files.
//!
//! Every file modik reads (URDF, targets JSON, RON catalogs, inventories, assemblies, solver
//! parameters, obstacles, allowed-collision matrices, STL and OBJ meshes) goes through
//! [`read_text`] or [`read_bytes`], which
//! - refuse anything that is not a regular file (a folder, `/dev/zero`, a FIFO, a socket),
//!   saying what it is, before opening it — opening a FIFO would block, reading a device
//!   would never end;
//! - stop at the documented cap of the file's [`FileKind`] (see [`FileKind::cap`]), so a
//!   huge or endless file costs at most that much memory, and say which cap was hit.
//!
//! The caps are far above any real robot file (the largest shipped URDF is a few kB; a
//! 20 000-joint URDF is 5 MB) and low enough that a parser's working memory stays a few GiB.
//!
//! ```
//! use modik_io::{FileKind, ReadError, read_text};
//! let dir = tempfile::tempdir()?;
//! let path = dir.path().join("robot.urdf");
//! std::fs::write(&path, "<robot name=\"r\"/>")?;
//! assert_eq!(read_text(&path, FileKind::Urdf)?, "<robot name=\"r\"/>");
//! // a folder where a file is expected
//! let e = read_text(dir.path(), FileKind::Urdf).unwrap_err();
//! assert!(matches!(e, ReadError::NotAFile { what: "folder", .. }));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fs::{File, FileType};
use std::io::Read;
use std::path::{Path, PathBuf};

use thiserror::Error;

const MIB: u64 = 1 << 20;

/// The kinds of input file, each with its own size cap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum FileKind {
    /// A URDF robot description (cap 256 MiB).
    Urdf,
    /// A targets file, JSON (cap 256 MiB).
    Targets,
    /// An STL or OBJ mesh of a collision element (cap 256 MiB).
    Mesh,
    /// A ground-truth case file, JSON (cap 256 MiB).
    Cases,
    /// An obstacles file, RON (cap 64 MiB).
    Obstacles,
    /// An allowed-collision matrix, RON (cap 64 MiB).
    AllowedPairs,
    /// A module catalog, RON (cap 16 MiB).
    Catalog,
    /// A module inventory, RON (cap 16 MiB).
    Inventory,
    /// A module assembly, RON (cap 16 MiB).
    Assembly,
    /// Solver parameters (`solve --params`), RON (cap 1 MiB).
    Params,
}

impl FileKind {
    /// The largest file of this kind that is read, in bytes.
    ///
    /// 256 MiB for URDF, targets, meshes and case files (the bulky formats); 64 MiB for
    /// obstacle lists and allowed-collision matrices (a million entries); 16 MiB for
    /// catalogs, inventories and assemblies; 1 MiB for solver parameters.
    #[must_use]
    pub const fn cap(self) -> u64 {
        match self {
            FileKind::Urdf | FileKind::Targets | FileKind::Mesh | FileKind::Cases => 256 * MIB,
            FileKind::Obstacles | FileKind::AllowedPairs => 64 * MIB,
            FileKind::Catalog | FileKind::Inventory | FileKind::Assembly => 16 * MIB,
            FileKind::Params => MIB,
        }
    }

    /// What the kind is called in messages (`"URDF"`, `"targets"`, ...).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            FileKind::Urdf => "URDF",
            FileKind::Targets => "targets",
            FileKind::Mesh => "mesh",
            FileKind::Cases => "ground-truth case",
            FileKind::Obstacles => "obstacles",
            FileKind::AllowedPairs => "allowed-collision matrix",
            FileKind::Catalog => "catalog",
            FileKind::Inventory => "inventory",
            FileKind::Assembly => "assembly",
            FileKind::Params => "solver parameters",
        }
    }
}

/// Why an input file could not be read.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The operating system refused (missing file, no permission, I/O error).
    // the OS message is the error's source: printed once by whoever prints the chain
    #[error("cannot read {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The path names a folder, device, FIFO or socket where a file is expected.
    #[error("cannot read {}: it is a {what}, not a regular file", path.display())]
    NotAFile {
        /// The path.
        path: PathBuf,
        /// What it is instead (`"folder"`, `"character device"`, `"FIFO"`, ...).
        what: &'static str,
    },
    /// The file is larger than the cap of its kind.
    #[error(
        "cannot read {}: it is larger than {} MiB, the limit for {kind} files",
        path.display(),
        cap / MIB
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its kind's name (see [`FileKind::name`]).
        kind: &'static str,
        /// The cap that was hit, in bytes.
        cap: u64,
    },
    /// A text file that is not UTF-8.
    #[error("cannot read {}: it is not UTF-8 text", path.display())]
    NotUtf8 {
        /// The file.
        path: PathBuf,
    },
}

impl ReadError {
    /// The file the error is about.
    #[must_use]
    pub fn path(&self) -> &Path {
        match self {
            ReadError::Io { path, .. }
            | ReadError::NotAFile { path, .. }
            | ReadError::TooLarge { path, .. }
            | ReadError::NotUtf8 { path } => path,
        }
    }

    /// The file and an [`std::io::Error`] saying what is wrong with it (the operating
    /// system's error as it is, the others as text without the path), for crates whose error
    /// types carry a path and an I/O error.
    #[must_use]
    pub fn into_parts(self) -> (PathBuf, std::io::Error) {
        use std::io::{Error, ErrorKind};
        match self {
            ReadError::Io { path, source } => (path, source),
            ReadError::NotAFile { path, what } => (
                path,
                Error::new(
                    ErrorKind::InvalidInput,
                    format!("it is a {what}, not a regular file"),
                ),
            ),
            ReadError::TooLarge { path, kind, cap } => (
                path,
                Error::new(
                    ErrorKind::FileTooLarge,
                    format!(
                        "it is larger than {} MiB, the limit for {kind} files",
                        cap / MIB
                    ),
                ),
            ),
            ReadError::NotUtf8 { path } => (
                path,
                Error::new(ErrorKind::InvalidData, "it is not UTF-8 text"),
            ),
        }
    }
}

/// What a file type is called in messages: `"file"`, `"folder"`, `"symbolic link"`,
/// `"character device"`, `"block device"`, `"FIFO"`, `"socket"`.
#[must_use]
pub fn describe(file_type: FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_char_device() {
            return "character device";
        }
        if file_type.is_block_device() {
            return "block device";
        }
        if file_type.is_fifo() {
            return "FIFO";
        }
        if file_type.is_socket() {
            return "socket";
        }
    }
    if file_type.is_dir() {
        "folder"
    } else if file_type.is_symlink() {
        "symbolic link"
    } else if file_type.is_file() {
        "file"
    } else {
        "special file"
    }
}

/// Checks that `path` (after following symbolic links) is a regular file, without opening it.
pub fn check_regular(path: &Path) -> Result<(), ReadError> {
    let meta = std::fs::metadata(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    if meta.is_file() {
        Ok(())
    } else {
        Err(ReadError::NotAFile {
            path: path.to_path_buf(),
            what: describe(meta.file_type()),
        })
    }
}

/// Reads a whole regular file of at most `kind.cap()` bytes.
pub fn read_bytes(path: &Path, kind: FileKind) -> Result<Vec<u8>, ReadError> {
    let io = |source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let too_large = || ReadError::TooLarge {
        path: path.to_path_buf(),
        kind: kind.name(),
        cap: kind.cap(),
    };
    // stat before open: opening a FIFO blocks until someone writes to it
    check_regular(path)?;
    let file = File::open(path).map_err(io)?;
    // the path may have been swapped since the stat; the open file is what counts
    let meta = file.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile {
            path: path.to_path_buf(),
            what: describe(meta.file_type()),
        });
    }
    let cap = kind.cap();
    if meta.len() > cap {
        return Err(too_large());
    }
    // the length is a hint only (files under /proc say 0, a file may grow while read):
    // reading one byte past the cap tells a file at the cap from a larger one
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    file.take(cap + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > cap {
        return Err(too_large());
    }
    Ok(bytes)
}

/// Reads a whole regular UTF-8 text file of at most `kind.cap()` bytes.
pub fn read_text(path: &Path, kind: FileKind) -> Result<String, ReadError> {
    String::from_utf8(read_bytes(path, kind)?).map_err(|_| ReadError::NotUtf8 {
        path: path.to_path_buf(),
    })
}
