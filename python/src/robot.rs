//! `modik.Robot`: a serial chain loaded from a URDF file, URDF text or a module assembly,
//! with its forward kinematics and Jacobian. IK, collision and dynamics are methods too
//! (in their own modules).

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use modik_collision::CollisionChecker as Checker;
use modik_dynamics::Dynamics as Model;
use modik_kinematics::Chain;
use modik_kinematics::nalgebra::Matrix6xX;
use modik_kinematics::urdf_rs;
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, ToPyArray};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::convert;
use crate::errors;

/// A serial chain of a robot, from base link to tip link.
///
/// ``Robot(source, base=None, tip=None, package_path=None)``: ``source`` is a URDF file, a
/// module assembly (``.ron``, exported to URDF in memory) or URDF text; ``base`` and ``tip``
/// choose the chain (default: the root link and the single leaf link); ``package_path``
/// lists folders searched for ``package://`` meshes (``ROS_PACKAGE_PATH`` is searched after
/// them).
///
/// >>> robot = modik.Robot("tests/data/cases/ur5/robot.urdf")
/// >>> robot.dof, robot.family
/// (6, '3-parallel+2-intersecting')
/// >>> T = robot.fk([0.1, -1.2, 1.0, 0.3, 0.5, -0.2])
/// >>> len(robot.ik(T))
/// 8
#[pyclass(module = "modik", frozen)]
pub(crate) struct Robot {
    /// How errors and `repr` name the robot: its file, or `<URDF text>`.
    pub(crate) source: String,
    /// Relative mesh names resolve against this folder.
    pub(crate) folder: PathBuf,
    pub(crate) urdf: urdf_rs::Robot,
    pub(crate) chain: Arc<Chain>,
    /// `package_path`, then `ROS_PACKAGE_PATH`.
    pub(crate) package_paths: Vec<PathBuf>,
    /// The closed-form family of the whole chain, when it has one.
    family: Option<String>,
    /// The default dynamics model (gravity −9.81 z), built on first use.
    pub(crate) dynamics: OnceLock<Arc<Model>>,
    /// The default collision checker (the CLI's defaults), built on first use.
    pub(crate) checker: Mutex<Option<Arc<Checker>>>,
}

/// One closed-form solve at a generic pose, a few microseconds: the first `ik` of a process
/// then does not pay the ≈ 50 µs of cold code and data, nor the first of a robot its
/// classification. The configuration sits at fractions of each joint's range spread by the
/// golden ratio, away from the aligned axes of the zero or mid configuration, where a solve
/// takes another path (a singular pose's continuum) and milliseconds. Its result is not
/// needed: a solve that fails costs nothing later.
fn warm_up(chain: &Chain) {
    let opts = modik_solver::SolveOptions {
        mode: modik_solver::Mode::Analytic,
        ..modik_solver::SolveOptions::default()
    };
    let q: Vec<f64> = chain
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let f = (0.5 + 0.618_034 * (i + 1) as f64).fract();
            j.lower + f * (j.upper - j.lower)
        })
        .collect();
    if let Ok(target) = chain.fk(&q)
        && let Ok(problem) = modik_solver::Problem::new(chain, target)
    {
        let _ = modik_solver::solve(&problem, &opts);
    }
}

/// Whether a `str` source is URDF text rather than a file name.
fn is_urdf_text(s: &str) -> bool {
    s.trim_start().starts_with('<')
}

/// Reads and parses a URDF file; errors name the file, as the CLI's do.
fn read_urdf(path: &Path) -> PyResult<urdf_rs::Robot> {
    let text = modik_io::read_text(path, modik_io::FileKind::Urdf).map_err(|e| errors::read(&e))?;
    parse_urdf(&text, &path.display().to_string())
}

/// Parses URDF text; `what` names it in errors.
fn parse_urdf(text: &str, what: &str) -> PyResult<urdf_rs::Robot> {
    modik_kinematics::parse_urdf(text).map_err(|e| match e {
        modik_kinematics::Error::Urdf(m) => {
            errors::RobotError::new_err(format!("{what}: not a valid URDF: {m}"))
        }
        e => errors::kinematics(what, &e),
    })
}

/// Exports a module assembly to URDF in memory (its catalog: `catalog`, or the one it names).
fn assembly_urdf(path: &Path, catalog: Option<&Path>) -> PyResult<urdf_rs::Robot> {
    let what = path.display().to_string();
    let (assembly, catalog) =
        modik_catalog::load_assembly(path, catalog).map_err(|e| errors::catalog("", &e))?;
    let robot = assembly
        .assemble(&catalog)
        .map_err(|e| errors::catalog(&what, &e))?;
    robot.to_urdf().map_err(|e| errors::catalog(&what, &e))
}

/// `dirs` (each must be a folder), then the entries of `ROS_PACKAGE_PATH` (the library's
/// search path, as the CLI's `--package-path`).
pub(crate) fn package_paths(dirs: Vec<PathBuf>) -> PyResult<Vec<PathBuf>> {
    modik_collision::package_search_path(&dirs)
        .map_err(|e| errors::input(format!("package_path {e}")))
}

impl Robot {
    /// The chain of `urdf` from `base` to `tip`; `source` and `folder` as for [`Robot`].
    pub(crate) fn build(
        source: String,
        folder: PathBuf,
        urdf: urdf_rs::Robot,
        base: Option<&str>,
        tip: Option<&str>,
        package_path: Vec<PathBuf>,
    ) -> PyResult<Robot> {
        let chain =
            Chain::from_urdf(&urdf, base, tip).map_err(|e| errors::kinematics(&source, &e))?;
        let family = modik_analytic::Analytic::try_new(&chain, &[]).map(|a| a.name());
        if family.is_some() {
            warm_up(&chain);
        }
        Ok(Robot {
            source,
            folder,
            urdf,
            chain: Arc::new(chain),
            package_paths: package_paths(package_path)?,
            family,
            dynamics: OnceLock::new(),
            checker: Mutex::new(None),
        })
    }

    /// A robot from a file: an assembly (`assembly`, or a `.ron` file) or a URDF.
    fn from_file(
        path: &Path,
        catalog: Option<&Path>,
        assembly: bool,
        base: Option<&str>,
        tip: Option<&str>,
        package_path: Vec<PathBuf>,
    ) -> PyResult<Robot> {
        let urdf = if assembly || path.extension().is_some_and(|e| e == "ron") {
            assembly_urdf(path, catalog)?
        } else {
            read_urdf(path)?
        };
        Robot::build(
            path.display().to_string(),
            crate::catalog::folder_of(path),
            urdf,
            base,
            tip,
            package_path,
        )
    }
}

#[pymethods]
impl Robot {
    #[new]
    #[pyo3(signature = (source, base = None, tip = None, package_path = Vec::new()))]
    fn new(
        source: &Bound<'_, PyAny>,
        base: Option<&str>,
        tip: Option<&str>,
        package_path: Vec<PathBuf>,
    ) -> PyResult<Robot> {
        if let Ok(s) = source.cast::<PyString>() {
            let s = s.to_cow()?;
            if is_urdf_text(&s) {
                let urdf = parse_urdf(&s, "URDF text")?;
                return Robot::build(
                    "<URDF text>".into(),
                    PathBuf::from("."),
                    urdf,
                    base,
                    tip,
                    package_path,
                );
            }
        }
        let path: PathBuf = source.extract().map_err(|_| {
            errors::input("source: expected a file path (str or os.PathLike) or URDF text")
        })?;
        Robot::from_file(&path, None, false, base, tip, package_path)
    }

    /// A robot from a module assembly file (RON), with its modules from ``catalog`` (default:
    /// the catalog the assembly names, relative to the assembly's folder).
    ///
    /// >>> arm = modik.Robot.from_assembly("assemblies/puma_like.ron")
    #[staticmethod]
    #[pyo3(signature = (path, catalog = None, base = None, tip = None, package_path = Vec::new()))]
    fn from_assembly(
        path: PathBuf,
        catalog: Option<PathBuf>,
        base: Option<&str>,
        tip: Option<&str>,
        package_path: Vec<PathBuf>,
    ) -> PyResult<Robot> {
        Robot::from_file(&path, catalog.as_deref(), true, base, tip, package_path)
    }

    /// The robot's name (from the URDF).
    #[getter]
    fn name(&self) -> &str {
        self.chain.name()
    }

    /// The base link of the chain.
    #[getter]
    fn base_link(&self) -> &str {
        self.chain.base_link()
    }

    /// The tip link of the chain.
    #[getter]
    fn tip_link(&self) -> &str {
        self.chain.tip_link()
    }

    /// Number of movable joints: the length of every joint vector.
    #[getter]
    fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// Joint names in chain order: the order of every joint vector.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// Lower joint limits (rad or m; continuous joints: −π).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.chain.joints().iter().map(|j| j.lower).collect();
        convert::vector(py, &v)
    }

    /// Upper joint limits (rad or m; continuous joints: π).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.chain.joints().iter().map(|j| j.upper).collect();
        convert::vector(py, &v)
    }

    /// The joint types in chain order: ``"revolute"``, ``"continuous"`` or ``"prismatic"``.
    #[getter]
    fn joint_types(&self) -> Vec<String> {
        self.chain
            .joints()
            .iter()
            .map(|j| format!("{:?}", j.kind).to_lowercase())
            .collect()
    }

    /// The closed-form IK family of the chain (``ik`` then solves in closed form), or
    /// ``None`` when it has none and ``ik`` searches numerically.
    #[getter]
    fn family(&self) -> Option<&str> {
        self.family.as_deref()
    }

    /// The closed-form family with joints locked, e.g. ``robot.family_with_lock({"j3": 0.4})``
    /// for a 7-DOF arm reduced to 6 (``None``: no closed form).
    fn family_with_lock(&self, lock: &Bound<'_, PyAny>) -> PyResult<Option<String>> {
        let locks = convert::locks(Some(lock))?
            .iter()
            .map(|(name, v)| {
                self.chain
                    .joint_index(name)
                    .map(|i| (i, *v))
                    .ok_or_else(|| {
                        errors::input(format!(
                            "lock: the chain has no joint `{name}` (joints: {})",
                            self.chain.joint_names().join(", ")
                        ))
                    })
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok(modik_analytic::Analytic::try_new(&self.chain, &locks).map(|a| a.name()))
    }

    /// The tip pose in the base frame as a ``(4, 4)`` homogeneous matrix; for ``(k, dof)``
    /// joint vectors a ``(k, 4, 4)`` array.
    ///
    /// >>> robot.fk(np.zeros(robot.dof))[:3, 3]   # tip position at the zero configuration
    fn fk<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (rows, single) = convert::joint_vectors(q, "q", &self.chain)?;
        let poses = rows
            .iter()
            .map(|q| self.chain.fk(q).map_err(|e| errors::kinematics("q", &e)))
            .collect::<PyResult<Vec<_>>>()?;
        Ok(match (single, poses.as_slice()) {
            (true, [t]) => convert::matrix4(py, t).into_any(),
            _ => convert::matrices4(py, &poses).into_any(),
        })
    }

    /// The geometric Jacobian of the tip, ``(6, dof)`` in the base frame: rows 0–2 the linear
    /// velocity of the tip origin, rows 3–5 the angular velocity (Pinocchio's
    /// ``LOCAL_WORLD_ALIGNED`` Jacobian of the tip frame).
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = convert::joint_vector(q, "q", &self.chain)?;
        let mut jac = Matrix6xX::zeros(self.chain.dof());
        self.chain
            .jacobian(&q, &mut jac)
            .map_err(|e| errors::kinematics("q", &e))?;
        Ok(Array2::from_shape_fn((6, self.chain.dof()), |(r, c)| jac[(r, c)]).to_pyarray(py))
    }

    /// Whether every joint value lies within its limits (to ``tol``).
    #[pyo3(signature = (q, tol = 1e-9))]
    fn within_limits(&self, q: &Bound<'_, PyAny>, tol: f64) -> PyResult<bool> {
        let q = convert::joint_vector(q, "q", &self.chain)?;
        Ok(self.chain.within_limits(&q, tol))
    }

    /// The exported URDF text of the robot (useful for a module assembly).
    fn urdf(&self) -> PyResult<String> {
        urdf_rs::write_to_string(&self.urdf)
            .map_err(|e| errors::other(format!("{}: cannot write URDF: {e}", self.source)))
    }

    fn __repr__(&self) -> String {
        let family = self
            .family
            .as_deref()
            .map_or("None".to_string(), |f| format!("'{f}'"));
        format!(
            "Robot('{}', {} -> {}, dof={}, family={family}, source='{}')",
            self.chain.name(),
            self.chain.base_link(),
            self.chain.tip_link(),
            self.chain.dof(),
            self.source
        )
    }
}
