//! numpy arrays (or anything `numpy.asarray` takes) in, checked into the library's types,
//! and numpy arrays out. float64, row-major; every refusal names the argument and what is
//! wrong with it.

use modik_kinematics::Chain;
use modik_kinematics::nalgebra::{Isometry3, Vector3};
use numpy::ndarray::{Array2, Array3, ArrayD, ArrayView1, ArrayView2, ArrayViewD};
use numpy::{
    AllowTypeChange, PyArray1, PyArray2, PyArray3, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods,
    PyUntypedArrayMethods, ToPyArray,
};
use pyo3::prelude::*;

use crate::errors;

/// Where the tip should be: a pose (from a 4×4 matrix), a position (a 3-vector) or, with
/// `axis`, an axis target.
pub(crate) use modik_sweep::Target;

/// `targets` made axis targets: every one must be a position, `axis` is one direction
/// `(3,)` for all or one per target `(n, 3)`, `tool_axis` one `(3,)` (default the tip's z).
pub(crate) fn with_axis(
    targets: Vec<Target>,
    axis: Option<&Bound<'_, PyAny>>,
    tool_axis: Option<&Bound<'_, PyAny>>,
    what: &str,
) -> PyResult<Vec<Target>> {
    let Some(axis) = axis else {
        if tool_axis.is_some() {
            return Err(errors::input("tool_axis: needs an axis"));
        }
        return Ok(targets);
    };
    let direction = |v: [f64; 3], name: &dyn Fn() -> String| -> PyResult<Vector3<f64>> {
        let d = Vector3::from(v);
        let n = d.norm();
        if !n.is_finite() || n <= 1e-9 {
            return Err(errors::input(format!(
                "{}: {v:?} is no direction (zero or not finite)",
                name()
            )));
        }
        Ok(d)
    };
    let tool = match tool_axis {
        Some(t) => direction(three(t, "tool_axis")?, &|| "tool_axis".into())?,
        None => Vector3::z(),
    };
    let a = array(axis, "axis")?;
    let n = targets.len();
    let axes: Vec<[f64; 3]> = match a.shape() {
        [3] => vec![[a[[0]], a[[1]], a[[2]]]; n],
        [k, 3] if *k == n => a.outer_iter().map(|r| [r[0], r[1], r[2]]).collect(),
        shape => {
            return Err(errors::input(format!(
                "axis: expected 3 numbers or one row of 3 per target ({n}, 3), got shape {}",
                shape_text(shape)
            )));
        }
    };
    targets
        .into_iter()
        .zip(axes)
        .enumerate()
        .map(|(i, (t, a))| {
            let name = || {
                if n == 1 {
                    "axis".to_string()
                } else {
                    format!("axis[{i}]")
                }
            };
            match t {
                Target::Position(position) => Ok(Target::Axis {
                    position,
                    axis: direction(a, &name)?,
                    tool,
                }),
                _ => Err(errors::input(format!(
                    "{what}: with axis, a target is a position of 3 numbers (the rotation about \
                     the axis is free), not a 4×4 pose"
                ))),
            }
        })
        .collect()
}

/// `obj` as a float64 array of any shape, copied (lists and integer arrays are converted).
pub(crate) fn array(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<ArrayD<f64>> {
    // the common case, a float64 ndarray, is copied out at once: no conversion and no
    // borrow bookkeeping (that and `asarray` were most of a small call's time)
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(a.to_owned_array());
    }
    let a = obj
        .extract::<PyArrayLikeDyn<'_, f64, AllowTypeChange>>()
        .map_err(|e| errors::input(format!("{what}: expected an array of numbers ({e})")))?;
    Ok(a.as_array().to_owned())
}

/// The shape as Python prints it: `(4, 4)`, `(3,)`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The first NaN or infinite entry of `a` (its flat index and value).
fn first_non_finite(a: &ArrayViewD<'_, f64>) -> Option<(usize, f64)> {
    a.iter().copied().enumerate().find(|(_, v)| !v.is_finite())
}

/// A joint vector of `chain` (one value per joint, finite); the message lists the joints.
pub(crate) fn joint_vector(
    obj: &Bound<'_, PyAny>,
    what: &str,
    chain: &Chain,
) -> PyResult<Vec<f64>> {
    // a contiguous float64 vector (the common case) is read without a dynamic-shape copy
    if let Ok(a) = obj.cast::<PyArray1<f64>>()
        && let Ok(v) = a.to_vec()
    {
        return joint_vector_of(ArrayView1::from(&v[..]).into_dyn(), what, chain).map(|_| v);
    }
    joint_vector_of(array(obj, what)?.view(), what, chain)
}

/// [`joint_vector`] of an array already converted.
fn joint_vector_of(v: ArrayViewD<'_, f64>, what: &str, chain: &Chain) -> PyResult<Vec<f64>> {
    if v.ndim() != 1 || v.len() != chain.dof() {
        return Err(errors::input(format!(
            "{what}: expected {} joint values, got shape {} (joints: {})",
            chain.dof(),
            shape_text(v.shape()),
            chain.joint_names().join(", ")
        )));
    }
    if let Some((i, x)) = first_non_finite(&v) {
        return Err(errors::input(format!(
            "{what}: joint value {i} is not finite ({x})"
        )));
    }
    Ok(v.iter().copied().collect())
}

/// Joint vectors: one `(dof,)` vector, or `(n, dof)` rows; whether one was given.
pub(crate) fn joint_vectors(
    obj: &Bound<'_, PyAny>,
    what: &str,
    chain: &Chain,
) -> PyResult<(Vec<Vec<f64>>, bool)> {
    if obj.cast::<PyArray1<f64>>().is_ok() {
        return Ok((vec![joint_vector(obj, what, chain)?], true));
    }
    let a = array(obj, what)?;
    let v = a.view();
    let n = chain.dof();
    let rows: Vec<Vec<f64>> = match v.shape() {
        // one vector: the message of `joint_vector`
        [_] => vec![joint_vector_of(v.view(), what, chain)?],
        [_, k] if *k == n => v
            .rows()
            .into_iter()
            .map(|r| r.iter().copied().collect())
            .collect(),
        shape => {
            return Err(errors::input(format!(
                "{what}: expected {n} joint values (shape ({n},) or (k, {n})), got shape {} \
                 (joints: {})",
                shape_text(shape),
                chain.joint_names().join(", ")
            )));
        }
    };
    if let Some((i, x)) = first_non_finite(&v) {
        return Err(errors::input(format!(
            "{what}: entry {i} is not finite ({x})"
        )));
    }
    Ok((rows, v.ndim() == 1))
}

/// One target from a `(4, 4)` homogeneous matrix (rigid: checked as the targets file's
/// `matrix`) or a `(3,)` position.
/// `what` names it in errors (built only for one).
fn target_of(v: ArrayViewD<'_, f64>, what: &dyn Fn() -> String) -> PyResult<Target> {
    match v.shape() {
        [4, 4] => {
            let mut m = [[0.0; 4]; 4];
            match v.as_slice() {
                // row-major and contiguous (a batch's rows are): no per-entry index
                // arithmetic on the dynamic shape, which took microseconds per pose
                Some(s) => {
                    for (row, chunk) in m.iter_mut().zip(s.chunks_exact(4)) {
                        row.copy_from_slice(chunk);
                    }
                }
                None => {
                    for ((r, c), x) in v.indexed_iter().map(|(i, x)| ((i[0], i[1]), *x)) {
                        m[r][c] = x;
                    }
                }
            }
            let t = modik_kinematics::isometry_from_matrix(&m)
                .map_err(|e| errors::kinematics(&what(), &e))?;
            Ok(Target::Pose(t))
        }
        [3] => {
            if let Some((i, x)) = first_non_finite(&v) {
                return Err(errors::input(format!(
                    "{}: coordinate {i} is not finite ({x})",
                    what()
                )));
            }
            Ok(Target::Position(Vector3::new(v[[0]], v[[1]], v[[2]])))
        }
        shape => Err(errors::input(format!(
            "{}: expected a 4×4 pose matrix or a position of 3 numbers, got shape {}",
            what(),
            shape_text(shape)
        ))),
    }
}

/// One target: `(4, 4)` pose or `(3,)` position.
pub(crate) fn target(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Target> {
    // a contiguous float64 4×4 matrix (the common case) is read without a dynamic-shape copy
    if let Ok(a) = obj.cast::<PyArray2<f64>>()
        && a.shape() == [4, 4]
        && let Ok(v) = a.to_vec()
        && let Ok(m) = ArrayView2::from_shape((4, 4), &v[..])
    {
        return target_of(m.into_dyn(), &|| what.to_string());
    }
    target_of(array(obj, what)?.view(), &|| what.to_string())
}

/// Many targets: `(n, 4, 4)` poses or `(n, 3)` positions (a single `(4, 4)` or `(3,)` is
/// refused: it is one target, for `ik`).
pub(crate) fn targets(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Target>> {
    let a = array(obj, what)?;
    let v = a.view();
    match v.shape() {
        [_, 4, 4] | [_, 3] => v
            .outer_iter()
            .enumerate()
            .map(|(i, t)| target_of(t, &|| format!("{what}[{i}]")))
            .collect(),
        shape => Err(errors::input(format!(
            "{what}: expected n poses of shape (n, 4, 4) or n positions of shape (n, 3), got \
             shape {}",
            shape_text(shape)
        ))),
    }
}

/// A 3-vector option (gravity).
pub(crate) fn three(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 3]> {
    let v = array(obj, what)?;
    if v.shape() != [3] {
        return Err(errors::input(format!(
            "{what}: expected 3 numbers, got shape {}",
            shape_text(v.shape())
        )));
    }
    Ok([v[[0]], v[[1]], v[[2]]])
}

/// A pose as a `(4, 4)` row-major homogeneous matrix.
pub(crate) fn matrix4<'py>(py: Python<'py>, t: &Isometry3<f64>) -> Bound<'py, PyArray2<f64>> {
    let m = t.to_homogeneous();
    // `to_pyarray` copies into numpy's own memory; `into_pyarray` would wrap the Rust
    // buffer in one more Python object per array
    Array2::from_shape_fn((4, 4), |(r, c)| m[(r, c)]).to_pyarray(py)
}

/// Poses as an `(n, 4, 4)` array.
pub(crate) fn matrices4<'py>(py: Python<'py>, ts: &[Isometry3<f64>]) -> Bound<'py, PyArray3<f64>> {
    let ms: Vec<_> = ts.iter().map(Isometry3::to_homogeneous).collect();
    Array3::from_shape_fn((ts.len(), 4, 4), |(i, r, c)| ms[i][(r, c)]).to_pyarray(py)
}

/// Rows of equal length `width` as an `(n, width)` array (`(0, width)` when empty).
pub(crate) fn rows<'py>(
    py: Python<'py>,
    rows: &[&[f64]],
    width: usize,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows.len(), width), |(i, j)| rows[i][j]).to_pyarray(py)
}

/// A vector as a `(n,)` array.
pub(crate) fn vector<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// Joint locks from a `{"joint": value}` mapping, in its order; values finite and within
/// ±[`MAX_MAGNITUDE`](modik_kinematics::MAX_MAGNITUDE) (the solver checks names and limits).
pub(crate) fn locks(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(String, f64)>> {
    let Some(obj) = obj else {
        return Ok(Vec::new());
    };
    let dict = obj
        .cast::<pyo3::types::PyDict>()
        .map_err(|_| errors::input(r#"lock: expected a dict {"JOINT": value}"#))?;
    dict.iter()
        .map(|(k, v)| {
            let name: String = k
                .extract()
                .map_err(|_| errors::input(format!("lock: joint name {k} is not a str")))?;
            let value: f64 = v
                .extract()
                .map_err(|_| errors::input(format!("lock `{name}`: `{v}` is not a number")))?;
            let max = modik_kinematics::MAX_MAGNITUDE;
            if !value.is_finite() {
                return Err(errors::input(format!(
                    "lock `{name}`: `{value}` is not a finite number"
                )));
            }
            if value.abs() > max {
                return Err(errors::input(format!(
                    "lock `{name}`: value {value:e} rad or m is beyond ±{max:e} rad or m"
                )));
            }
            Ok((name, value))
        })
        .collect()
}
