//! The one error type of the catalog crate.

use std::path::PathBuf;

use thiserror::Error;

/// Everything that can go wrong when reading catalogs, assemblies and inventories, mating
/// modules, exporting URDF or enumerating assemblies.
///
/// Variants carry the offending file, module, part and connector names and values, so the
/// CLI can print a message a user can act on.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read.
    // the OS message is the error's source: printed once by whoever prints the chain
    #[error("cannot read {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A RON file (catalog, assembly or inventory) is malformed.
    #[error("{}:{line}:{column}: malformed {what}: {message}", path.display())]
    Ron {
        /// The file (or a name such as `<string>` for in-memory text).
        path: PathBuf,
        /// `"catalog"`, `"assembly"` or `"inventory"`.
        what: &'static str,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// A catalog file whose content is invalid (the file, and what is wrong in it).
    #[error("{}: {error}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// What is wrong in it.
        error: Box<Error>,
    },
    /// A module name that the catalog does not contain.
    #[error("unknown module `{name}` in catalog `{catalog}` (modules: {known})")]
    UnknownModule {
        /// The name that was asked for.
        name: String,
        /// Catalog name.
        catalog: String,
        /// Comma-separated module names of the catalog.
        known: String,
    },
    /// Two modules of a catalog share a name.
    #[error("catalog `{catalog}` defines module `{name}` twice")]
    DuplicateModule {
        /// Catalog name.
        catalog: String,
        /// The repeated module name.
        name: String,
    },
    /// A module description is inconsistent (bodies, joint, connectors, numbers).
    #[error("module `{module}`: {reason}")]
    InvalidModule {
        /// Module name.
        module: String,
        /// What is wrong, with the offending values.
        reason: String,
    },
    /// A declared module symmetry does not map the module onto itself.
    #[error("module `{module}`: symmetry {index} is not a symmetry of the module: {reason}")]
    InvalidSymmetry {
        /// Module name.
        module: String,
        /// Index of the declared symmetry in the module's `symmetries` list.
        index: usize,
        /// What does not map onto itself.
        reason: String,
    },
    /// A connector name the module does not have.
    #[error("module `{module}` has no connector `{connector}` (connectors: {known})")]
    UnknownConnector {
        /// Module name.
        module: String,
        /// The name that was asked for.
        connector: String,
        /// Comma-separated connector names of the module.
        known: String,
    },
    /// Two connectors cannot mate: interface family or size differ, or polarities do not fit.
    #[error("{0}")]
    InvalidMating(Box<MatingMismatch>),
    /// No free connector of the parent mates with any connector of the child.
    #[error(
        "no free connector of `{parent}` (module `{parent_module}`) mates with `{child}` (module `{child_module}`)"
    )]
    NoMatingConnector {
        /// Parent part name.
        parent: String,
        /// Parent module name.
        parent_module: String,
        /// Child part name.
        child: String,
        /// Child module name.
        child_module: String,
    },
    /// A connector that already carries a module.
    #[error("connector `{connector}` of part `{part}` is already in use")]
    ConnectorInUse {
        /// Part name.
        part: String,
        /// Connector name.
        connector: String,
    },
    /// A clocking turn that the mating does not allow.
    #[error("part `{part}`: turn {turn} is not allowed by the mating's clocking ({clocking})")]
    InvalidTurn {
        /// Part name.
        part: String,
        /// The requested turn, as written (e.g. `Step(5)` or `Degrees(30)`).
        turn: String,
        /// The mating's clocking, e.g. `4 discrete orientations`.
        clocking: String,
    },
    /// A part refers to a parent part that does not come before it.
    #[error(
        "part `{part}` refers to parent `{parent}`, which is not an earlier part (parts: {known})"
    )]
    UnknownPart {
        /// The part.
        part: String,
        /// The parent name it gives.
        parent: String,
        /// Comma-separated names of the earlier parts.
        known: String,
    },
    /// Two parts share a name.
    #[error("assembly `{assembly}` has two parts named `{part}`")]
    DuplicatePart {
        /// Assembly name.
        assembly: String,
        /// The repeated part name.
        part: String,
    },
    /// The first part of an assembly names a parent, connectors or a turn.
    #[error(
        "part `{part}` is the first part (the root): it cannot have a parent, `at`, `via` or `turn`"
    )]
    RootWithParent {
        /// The root part.
        part: String,
    },
    /// An assembly with no parts.
    #[error("assembly `{assembly}` has no parts")]
    EmptyAssembly {
        /// Assembly name.
        assembly: String,
    },
    /// An assembly does not say which catalog it uses and none was given.
    #[error(
        "{}: assembly `{assembly}` names no catalog: add `catalog: \"FILE.ron\"`",
        path.display()
    )]
    NoCatalog {
        /// The assembly file.
        path: PathBuf,
        /// Assembly name.
        assembly: String,
    },
    /// The catalog an assembly names failed to load; the source says why (and names the
    /// catalog file).
    #[error("catalog of {}", assembly.display())]
    CatalogOfAssembly {
        /// The assembly file that names the catalog.
        assembly: PathBuf,
        /// Why the catalog did not load.
        #[source]
        error: Box<Error>,
    },
    /// An inventory with no modules (or only zero counts).
    #[error("inventory {origin} is empty: it must give at least one module a count ≥ 1")]
    EmptyInventory {
        /// File name or `<inventory>` for in-memory inventories.
        origin: String,
    },
    /// Joint values of the wrong length.
    #[error("expected {expected} joint values, got {got}")]
    DofMismatch {
        /// The assembly's DOF.
        expected: usize,
        /// The number given.
        got: usize,
    },
    /// An operation that needs a serial assembly (one chain from root to tool) got a tree.
    #[error("assembly `{assembly}` is not serial: part `{part}` carries {children} modules")]
    NotSerial {
        /// Assembly name.
        assembly: String,
        /// The branching part.
        part: String,
        /// How many children it has.
        children: usize,
    },
    /// The exported URDF did not parse (a bug in the exporter if it ever happens).
    #[error("assembly `{assembly}`: exported URDF does not parse: {message}")]
    Urdf {
        /// Assembly name.
        assembly: String,
        /// The URDF parser's message.
        message: String,
    },
    /// The robot has no free end with a tool frame or free connector.
    #[error("assembly `{assembly}` has no free end with a tool frame or a free connector")]
    NoToolFrame {
        /// Assembly name.
        assembly: String,
    },
    /// Enumeration rules that contradict each other.
    #[error("invalid enumeration rules: {reason}")]
    InvalidRules {
        /// What contradicts what.
        reason: String,
    },
    /// A `Degrees(..)` turn beyond ±[`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE) rad, the bound
    /// of every number in the model (NaN and infinity included).
    #[error(
        "part `{part}`: turn Degrees({degrees:e}) is beyond ±{max:e} rad: a typo?",
        max = crate::MAX_MAGNITUDE
    )]
    TurnTooLarge {
        /// Part name.
        part: String,
        /// The turn as written, in degrees.
        degrees: crate::Real,
    },
}

/// Why two named connectors do not mate (boxed in [`Error::InvalidMating`]).
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error(
    "cannot mate `{parent}`.`{parent_connector}` ({parent_interface}) with \
     `{child}`.`{child_connector}` ({child_interface}): {reason}"
)]
pub struct MatingMismatch {
    /// Parent part name.
    pub parent: String,
    /// Parent connector name.
    pub parent_connector: String,
    /// Parent connector interface and polarity, e.g. `wmrr/90 male`.
    pub parent_interface: String,
    /// Child part name.
    pub child: String,
    /// Child connector name.
    pub child_connector: String,
    /// Child connector interface and polarity.
    pub child_interface: String,
    /// Why they do not mate.
    pub reason: String,
}

/// `Result` with the catalog [`enum@Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Wraps a RON parser error with the file it came from.
    pub(crate) fn ron(
        path: impl Into<PathBuf>,
        what: &'static str,
        e: &ron::error::SpannedError,
    ) -> Self {
        Error::Ron {
            path: path.into(),
            what,
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        }
    }
}
