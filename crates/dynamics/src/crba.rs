//! The joint-space mass matrix M(q) by the composite-rigid-body algorithm (Featherstone,
//! *Rigid Body Dynamics Algorithms*, §6.2), written with 3-vectors in the z-axis body frames.

use modik_kinematics::nalgebra::{DMatrix, Matrix3, Vector3};

use crate::Real;
use crate::error::{Error, Result};
use crate::model::{Dynamics, parallel_axis};
use crate::rnea::{DynamicsData, update_transforms};

/// Writes the joint-space mass matrix `M(q)` (symmetric, positive definite for a chain whose
/// bodies all have mass) into `m`, which must be `dof × dof`.
pub fn mass_matrix(
    model: &Dynamics,
    data: &mut DynamicsData,
    q: &[Real],
    m: &mut DMatrix<Real>,
) -> Result<()> {
    model.check_data(data)?;
    model.check_vector("q", q)?;
    let n = model.dof();
    if m.nrows() != n || m.ncols() != n {
        return Err(Error::DofMismatch {
            what: "mass matrix rows and columns",
            expected: n,
            got: if m.nrows() == n { m.ncols() } else { m.nrows() },
        });
    }
    update_transforms(model, data, q);
    // composite body i: body i and every body beyond it, in frame i
    for i in (0..n).rev() {
        let b = &model.bodies[i];
        let mut mass = b.mass;
        let mut h = b.com * b.mass;
        let mut inertia = b.inertia + parallel_axis(b.mass, &b.com);
        if i + 1 < n {
            let (r, p) = (&data.rot[i + 1], &data.pos[i + 1]);
            let cm = data.c_mass[i + 1];
            let rh = r * data.c_h[i + 1];
            mass += cm;
            h += rh + p * cm;
            // the child composite's inertia about this origin: rotate, then shift by p
            inertia += r * data.c_inertia[i + 1] * r.transpose()
                + parallel_axis(cm, p)
                + Matrix3::identity() * (2.0 * p.dot(&rh))
                - p * rh.transpose()
                - rh * p.transpose();
        }
        data.c_mass[i] = mass;
        data.c_h[i] = h;
        data.c_inertia[i] = inertia;
    }
    let ez = Vector3::z();
    for i in 0..n {
        // the force composite i needs for a unit acceleration of joint i alone
        let (mass, h, inertia) = (data.c_mass[i], data.c_h[i], &data.c_inertia[i]);
        let (mut f, mut moment) = if model.bodies[i].prismatic {
            (ez * mass, h.cross(&ez))
        } else {
            (ez.cross(&h), inertia * ez)
        };
        let pick = |j: usize, f: &Vector3<Real>, mo: &Vector3<Real>| {
            if model.bodies[j].prismatic { f.z } else { mo.z }
        };
        m[(i, i)] = pick(i, &f, &moment);
        for j in (0..i).rev() {
            f = data.rot[j + 1] * f;
            moment = data.rot[j + 1] * moment + data.pos[j + 1].cross(&f);
            let v = pick(j, &f, &moment);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
    Ok(())
}
