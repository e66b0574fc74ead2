//! Torque and power costs of a sampled trajectory, per joint and in total (the paper's
//! Tables I–III), and the effort-limit check.

use serde::{Deserialize, Serialize};

use crate::Real;
use crate::error::{Error, Result};
use crate::model::Dynamics;
use crate::rnea::{DynamicsData, rnea_unchecked};
use crate::trajectory::Trajectory;

/// The largest number of intermediate samples per segment.
pub const MAX_SAMPLES: usize = 100_000;

/// Cost statistics of one joint over a segment (or a path), or their total over the joints.
///
/// Means are over the samples (both ends included), integrals by the trapezoid rule.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct JointCost {
    /// Mean |τ| (N·m or N). Total: the sum over joints.
    pub mean_abs_torque: Real,
    /// Max |τ| (N·m or N). Total: the largest over joints.
    pub max_abs_torque: Real,
    /// Mean |τ·q̇|, the average power (W). Total: the sum over joints.
    pub mean_power: Real,
    /// ∫|τ·q̇|dt (J). Total: ∫Σ|τ·q̇|dt.
    pub energy: Real,
    /// ∫τ²dt (N²·m²·s). Total: ∫Στ²dt.
    pub torque_squared: Real,
}

impl JointCost {
    /// The total over joints: sums, except the max torque, which is the largest.
    #[must_use]
    pub fn total(joints: &[JointCost]) -> JointCost {
        joints.iter().fold(JointCost::default(), |t, j| JointCost {
            mean_abs_torque: t.mean_abs_torque + j.mean_abs_torque,
            max_abs_torque: t.max_abs_torque.max(j.max_abs_torque),
            mean_power: t.mean_power + j.mean_power,
            energy: t.energy + j.energy,
            torque_squared: t.torque_squared + j.torque_squared,
        })
    }

    /// One joint over consecutive segments (`(duration, cost)`): means weighted by duration
    /// (plain means when no segment takes time), maxima the largest, integrals summed.
    #[must_use]
    pub fn over_segments(parts: &[(Real, JointCost)]) -> JointCost {
        let time: Real = parts.iter().map(|(t, _)| t).sum();
        let weight = |t: Real| {
            if time > 0.0 {
                t / time
            } else {
                1.0 / parts.len().max(1) as Real
            }
        };
        parts
            .iter()
            .fold(JointCost::default(), |a, (t, c)| JointCost {
                mean_abs_torque: a.mean_abs_torque + weight(*t) * c.mean_abs_torque,
                max_abs_torque: a.max_abs_torque.max(c.max_abs_torque),
                mean_power: a.mean_power + weight(*t) * c.mean_power,
                energy: a.energy + c.energy,
                torque_squared: a.torque_squared + c.torque_squared,
            })
    }
}

/// A joint whose torque exceeds its URDF effort limit somewhere along a segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EffortViolation {
    /// Joint index.
    pub joint: usize,
    /// Joint name.
    pub name: String,
    /// Peak |τ| (N·m or N).
    pub peak: Real,
    /// The URDF effort limit.
    pub limit: Real,
    /// Time of the peak from the segment start (s).
    pub time: Real,
    /// Samples above the limit.
    pub samples: usize,
}

/// The cost of one trajectory segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentCost {
    /// Duration (s).
    pub duration: Real,
    /// Per joint, base to tip.
    pub joints: Vec<JointCost>,
    /// Over all joints ([`JointCost::total`]).
    pub total: JointCost,
    /// Joints above their effort limit (joints without a limit are never listed).
    pub effort_violations: Vec<EffortViolation>,
}

/// What a plan minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CostKind {
    /// Average power Σ mean |τ·q̇| (W), summed over the segments of a path.
    Power,
    /// Energy ∫Σ|τ·q̇|dt (J), summed over segments.
    Energy,
    /// Σ mean |τ| (N·m), summed over segments.
    Torque,
    /// Peak |τ| over joints and time (N·m); a path's cost is its largest segment peak.
    MaxTorque,
    /// ∫Στ²dt (N²·m²·s), summed over segments.
    Effort2,
}

impl CostKind {
    /// The CLI spelling.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            CostKind::Power => "power",
            CostKind::Energy => "energy",
            CostKind::Torque => "torque",
            CostKind::MaxTorque => "max-torque",
            CostKind::Effort2 => "effort2",
        }
    }

    /// Unit of the cost value (revolute joints).
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            CostKind::Power => "W",
            CostKind::Energy => "J",
            CostKind::Torque | CostKind::MaxTorque => "N·m",
            CostKind::Effort2 => "N²·m²·s",
        }
    }

    /// The value of this cost for one segment.
    #[must_use]
    pub fn of(self, c: &SegmentCost) -> Real {
        let t = &c.total;
        match self {
            CostKind::Power => t.mean_power,
            CostKind::Energy => t.energy,
            CostKind::Torque => t.mean_abs_torque,
            CostKind::MaxTorque => t.max_abs_torque,
            CostKind::Effort2 => t.torque_squared,
        }
    }

    /// How segment costs make a path's cost: the sum, or (max-torque) the largest.
    #[must_use]
    pub fn combine(self, path: Real, segment: Real) -> Real {
        match self {
            CostKind::MaxTorque => path.max(segment),
            _ => path + segment,
        }
    }
}

/// Joint torques and power along one segment, for plots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentSamples {
    /// Sample times from the segment start (s).
    pub time: Vec<Real>,
    /// τ per sample, per joint.
    pub tau: Vec<Vec<Real>>,
    /// τ·q̇ per sample, per joint (W).
    pub power: Vec<Vec<Real>>,
}

fn check_samples(intermediate: usize) -> Result<()> {
    if intermediate == 0 || intermediate > MAX_SAMPLES {
        return Err(Error::BadSamples(intermediate));
    }
    Ok(())
}

/// Runs RNEA at every sample of `traj` and hands (time, τ, q̇) to `visit`.
fn for_each_sample(
    model: &Dynamics,
    data: &mut DynamicsData,
    traj: &Trajectory,
    intermediate: usize,
    mut visit: impl FnMut(usize, Real, &[Real], &[Real]),
) -> Result<()> {
    model.check_data(data)?;
    check_samples(intermediate)?;
    let n = model.dof();
    let mut buf = vec![0.0; 4 * n];
    let (q, rest) = buf.split_at_mut(n);
    let (qd, rest) = rest.split_at_mut(n);
    let (qdd, tau) = rest.split_at_mut(n);
    for (k, u) in Trajectory::sample_times(intermediate).enumerate() {
        traj.state_at(u, q, qd, qdd);
        rnea_unchecked(model, data, q, qd, qdd, tau);
        visit(k, u * traj.duration(), tau, qd);
    }
    Ok(())
}

/// The cost of `traj` sampled at `intermediate` interior points plus both ends.
pub fn segment_cost(
    model: &Dynamics,
    data: &mut DynamicsData,
    traj: &Trajectory,
    intermediate: usize,
) -> Result<SegmentCost> {
    let n = model.dof();
    let count = intermediate + 2;
    let dt = traj.duration() / (intermediate + 1) as Real;
    let mut joints = vec![JointCost::default(); n];
    let mut peak_time = vec![0.0; n];
    let mut over = vec![0usize; n];
    for_each_sample(model, data, traj, intermediate, |k, t, tau, qd| {
        // trapezoid weights: half at both ends
        let w = if k == 0 || k == count - 1 {
            0.5 * dt
        } else {
            dt
        };
        for (j, c) in joints.iter_mut().enumerate() {
            let a = tau[j].abs();
            let p = (tau[j] * qd[j]).abs();
            c.mean_abs_torque += a;
            if a > c.max_abs_torque {
                c.max_abs_torque = a;
                peak_time[j] = t;
            }
            c.mean_power += p;
            c.energy += w * p;
            c.torque_squared += w * tau[j] * tau[j];
            let limit = model.joints[j].effort;
            if limit > 0.0 && a > limit {
                over[j] += 1;
            }
        }
    })?;
    for c in &mut joints {
        c.mean_abs_torque /= count as Real;
        c.mean_power /= count as Real;
    }
    let effort_violations = model
        .joints()
        .iter()
        .enumerate()
        .filter(|(j, _)| over[*j] > 0)
        .map(|(j, info)| EffortViolation {
            joint: j,
            name: info.name.clone(),
            peak: joints[j].max_abs_torque,
            limit: info.effort,
            time: peak_time[j],
            samples: over[j],
        })
        .collect();
    Ok(SegmentCost {
        duration: traj.duration(),
        total: JointCost::total(&joints),
        joints,
        effort_violations,
    })
}

/// τ and τ·q̇ at every sample of `traj` (for plots).
pub fn segment_samples(
    model: &Dynamics,
    data: &mut DynamicsData,
    traj: &Trajectory,
    intermediate: usize,
) -> Result<SegmentSamples> {
    let mut out = SegmentSamples {
        time: Vec::with_capacity(intermediate + 2),
        tau: Vec::with_capacity(intermediate + 2),
        power: Vec::with_capacity(intermediate + 2),
    };
    for_each_sample(model, data, traj, intermediate, |_, t, tau, qd| {
        out.time.push(t);
        out.tau.push(tau.to_vec());
        out.power
            .push(tau.iter().zip(qd).map(|(a, b)| a * b).collect());
    })?;
    Ok(out)
}
