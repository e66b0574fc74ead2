//! The Python extension `modik._modik` (imported as `modik`): numpy arrays in and out
//! around the modik crates, which stay the one implementation. This crate only converts:
//! arrays and keyword arguments into the crates' types (refusing bad shapes, NaN and
//! non-rigid matrices with the CLI's messages), their results into numpy arrays and small
//! classes, and their typed errors into the `modik.ModikError` exceptions. Every solve runs
//! with the GIL released; `Robot.ik_batch` solves on every core (rayon).
//!
//! Built by maturin (`pip install ./python`); tested by `pytest python/tests`.
//!
//! ```python
//! import modik
//! robot = modik.Robot("tests/data/cases/puma560/robot.urdf")
//! T = robot.fk([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
//! result = robot.ik(T)          # all 8 solutions, result.q is (8, 6)
//! ```

// `multiple-pymethods` lets each module hold the `Robot` methods of its topic; the
// registration macro it expands to (the `inventory` crate's) tests `target_os = "qnx"`, a
// value this compiler's cfg check does not list
#![allow(unexpected_cfgs)]

mod catalog;
mod collision;
mod convert;
mod dynamics;
mod errors;
mod ik;
mod params;
mod plan;
mod robot;
mod sweep;

use pyo3::prelude::*;

/// The allocator of the extension's own allocations (see the manifest for why).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The compiled part of the `modik` package; import `modik`, which re-exports it.
#[pymodule]
fn _modik(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<ik::IkResult>()?;
    m.add_class::<ik::Solution>()?;
    m.add_class::<collision::CollisionChecker>()?;
    m.add_class::<collision::CollisionResult>()?;
    m.add_class::<dynamics::Dynamics>()?;
    m.add_class::<catalog::Catalog>()?;
    m.add_class::<catalog::Enumeration>()?;
    m.add_class::<catalog::Assembly>()?;
    m.add_function(wrap_pyfunction!(ik::pose_seed, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    // wrapped by `modik.sweep` (modik/sweep.py), which names the tables
    m.add("_sweep", wrap_pyfunction!(sweep::sweep, m)?)?;
    Ok(())
}
