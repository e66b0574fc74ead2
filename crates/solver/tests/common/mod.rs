//! Case loading shared by the solver tests.
#![allow(dead_code)]

use std::path::PathBuf;

use modik_cases::CaseSet;
use modik_kinematics::Chain;

/// `tests/data/cases` of the repository.
pub(crate) fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/cases")
}

/// Case set and chain of `robot`.
pub(crate) fn load(robot: &str) -> (CaseSet, Chain) {
    CaseSet::load(&cases_dir().join(robot)).expect("case files load")
}
