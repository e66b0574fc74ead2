//! Recursive Newton–Euler inverse dynamics, gravity torques and potential energy. Nothing
//! here allocates: every intermediate lives in a [`DynamicsData`] sized once per model.

use modik_kinematics::nalgebra::{Matrix3, Vector3};

use crate::Real;
use crate::error::{Error, Result};
use crate::model::{Body, Dynamics};

/// Scratch buffers of the dynamics algorithms (Pinocchio's `Data`): one per thread, made by
/// [`Dynamics::data`] and reused for any number of evaluations.
#[derive(Debug, Clone)]
pub struct DynamicsData {
    /// Rotation parent' ← body' of each body at the last configuration.
    pub(crate) rot: Vec<Matrix3<Real>>,
    /// Origin of each body' frame in its parent' frame.
    pub(crate) pos: Vec<Vector3<Real>>,
    /// Angular velocity, angular acceleration and origin acceleration, body' frame.
    w: Vec<Vector3<Real>>,
    dw: Vec<Vector3<Real>>,
    a: Vec<Vector3<Real>>,
    /// Force and moment (about the body' origin) that the parent exerts on each body.
    f: Vec<Vector3<Real>>,
    n: Vec<Vector3<Real>>,
    /// Composite bodies (CRBA): mass, first moment and inertia about the body' origin.
    pub(crate) c_mass: Vec<Real>,
    pub(crate) c_h: Vec<Vector3<Real>>,
    pub(crate) c_inertia: Vec<Matrix3<Real>>,
}

impl Dynamics {
    /// Scratch data for this model.
    #[must_use]
    pub fn data(&self) -> DynamicsData {
        let n = self.dof();
        let z = vec![Vector3::zeros(); n];
        DynamicsData {
            rot: vec![Matrix3::identity(); n],
            pos: z.clone(),
            w: z.clone(),
            dw: z.clone(),
            a: z.clone(),
            f: z.clone(),
            n: z.clone(),
            c_mass: vec![0.0; n],
            c_h: z,
            c_inertia: vec![Matrix3::zeros(); n],
        }
    }

    pub(crate) fn check_data(&self, data: &DynamicsData) -> Result<()> {
        if data.rot.len() != self.dof() {
            return Err(Error::DataMismatch {
                expected: self.dof(),
                got: data.rot.len(),
            });
        }
        Ok(())
    }

    pub(crate) fn check_vector(&self, what: &'static str, v: &[Real]) -> Result<()> {
        if v.len() != self.dof() {
            return Err(Error::DofMismatch {
                what,
                expected: self.dof(),
                got: v.len(),
            });
        }
        if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(Error::NonFiniteInput { what, index, value });
        }
        Ok(())
    }
}

/// `e_z × v` scaled by `s`, written out: the joint axis is z in every body' frame.
#[inline(always)]
fn z_cross(v: &Vector3<Real>, s: Real) -> Vector3<Real> {
    Vector3::new(-v.y * s, v.x * s, 0.0)
}

/// Rotation and origin of body `b` in its parent frame for joint value `q`.
#[inline(always)]
pub(crate) fn joint_transform(b: &Body, q: Real) -> (Matrix3<Real>, Vector3<Real>) {
    if b.prismatic {
        (b.rot, b.trans + b.rot.column(2) * q)
    } else {
        let (s, c) = q.sin_cos();
        let x = b.rot.column(0);
        let y = b.rot.column(1);
        let mut r = b.rot;
        r.set_column(0, &(x * c + y * s));
        r.set_column(1, &(y * c - x * s));
        (r, b.trans)
    }
}

/// Writes every body's transform for `q` into `data` (the kinematic part of the recursions).
pub(crate) fn update_transforms(model: &Dynamics, data: &mut DynamicsData, q: &[Real]) {
    for (i, b) in model.bodies.iter().enumerate() {
        let (r, p) = joint_transform(b, q[i]);
        data.rot[i] = r;
        data.pos[i] = p;
    }
}

/// Inverse dynamics: the joint torques (N·m; N for prismatic joints) that produce
/// accelerations `qdd` at configuration `q` and velocities `qd` under the model's gravity.
///
/// Checks lengths and finiteness; see [`rnea_unchecked`] for hot loops.
pub fn rnea(
    model: &Dynamics,
    data: &mut DynamicsData,
    q: &[Real],
    qd: &[Real],
    qdd: &[Real],
    tau: &mut [Real],
) -> Result<()> {
    model.check_data(data)?;
    model.check_vector("q", q)?;
    model.check_vector("qd", qd)?;
    model.check_vector("qdd", qdd)?;
    if tau.len() != model.dof() {
        return Err(Error::DofMismatch {
            what: "tau",
            expected: model.dof(),
            got: tau.len(),
        });
    }
    rnea_unchecked(model, data, q, qd, qdd, tau);
    Ok(())
}

/// [`rnea`] without argument checks (lengths are debug-asserted): for loops whose buffers
/// were sized once.
pub fn rnea_unchecked(
    model: &Dynamics,
    data: &mut DynamicsData,
    q: &[Real],
    qd: &[Real],
    qdd: &[Real],
    tau: &mut [Real],
) {
    let n = model.dof();
    debug_assert!(data.rot.len() == n && q.len() == n && qd.len() == n && qdd.len() == n);
    debug_assert_eq!(tau.len(), n);
    // the base is at rest and accelerates upwards at g: gravity acts on every body at once
    let mut w = Vector3::zeros();
    let mut dw = Vector3::zeros();
    let mut a = -model.gravity;
    for (i, b) in model.bodies.iter().enumerate() {
        let (r, p) = joint_transform(b, q[i]);
        // the parent's motion at this body's origin, in this body's frame
        let wp = r.tr_mul(&w);
        let dwp = r.tr_mul(&dw);
        let ap = r.tr_mul(&(a + dw.cross(&p) + w.cross(&w.cross(&p))));
        if b.prismatic {
            w = wp;
            dw = dwp;
            a = ap - z_cross(&w, 2.0 * qd[i]);
            a.z += qdd[i];
        } else {
            w = wp;
            w.z += qd[i];
            dw = dwp - z_cross(&wp, qd[i]);
            dw.z += qdd[i];
            a = ap;
        }
        let ac = a + dw.cross(&b.com) + w.cross(&w.cross(&b.com));
        let force = ac * b.mass;
        let moment = b.inertia * dw + w.cross(&(b.inertia * w)) + b.com.cross(&force);
        data.rot[i] = r;
        data.pos[i] = p;
        data.w[i] = w;
        data.dw[i] = dw;
        data.a[i] = a;
        data.f[i] = force;
        data.n[i] = moment;
    }
    let mut f_child = Vector3::zeros();
    let mut n_child = Vector3::zeros();
    for i in (0..n).rev() {
        let f = data.f[i] + f_child;
        let m = data.n[i] + n_child;
        tau[i] = if model.bodies[i].prismatic { f.z } else { m.z };
        // what this body passes to its parent, in the parent's frame
        f_child = data.rot[i] * f;
        n_child = data.rot[i] * m + data.pos[i].cross(&f_child);
    }
}

/// Gravity torques `g(q)`: what holds the chain still at `q`.
pub fn gravity_torques(
    model: &Dynamics,
    data: &mut DynamicsData,
    q: &[Real],
    tau: &mut [Real],
) -> Result<()> {
    model.check_vector("q", q)?;
    let zeros = [0.0; 64];
    if model.dof() <= zeros.len() {
        let z = &zeros[..model.dof()];
        return rnea(model, data, q, z, z, tau);
    }
    let z = vec![0.0; model.dof()];
    rnea(model, data, q, &z, &z, tau)
}

/// Potential energy `−Σ mᵢ·g·cᵢ(q)` of the moving bodies (J, zero at the base origin).
pub fn potential_energy(model: &Dynamics, data: &mut DynamicsData, q: &[Real]) -> Result<Real> {
    model.check_data(data)?;
    model.check_vector("q", q)?;
    update_transforms(model, data, q);
    let mut r = Matrix3::identity();
    let mut t = Vector3::zeros();
    let mut energy = 0.0;
    for (i, b) in model.bodies.iter().enumerate() {
        t += r * data.pos[i];
        r *= data.rot[i];
        energy -= b.mass * model.gravity.dot(&(t + r * b.com));
    }
    Ok(energy)
}
