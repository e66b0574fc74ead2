//! The adaptive niching GA via coevolutionary sharing (paper section 5, Table IV).
//!
//! Split like an argmin solver: [`Niching::new`] (steps 1–2), [`Niching::next_iter`]
//! (steps 3–7 and step 2 of the next generation) and [`Niching::terminated`] (step 8), so a
//! caller can observe every generation.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::Real;
use crate::params::GaParams;
use crate::problem::Problem;
use crate::sbx::sbx;

/// Populations this large are evaluated with rayon; results do not depend on threads.
const PAR_THRESHOLD: usize = 1024;

/// Why the GA stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// Eq. 16: the businessmen's mean fitness fell to μ·F_limit.
    Converged,
    /// t reached t_max.
    MaxGenerations,
}

/// State of one GA run over a [`Problem`].
#[derive(Debug)]
pub struct Niching<'p, 'c> {
    problem: &'p Problem<'c>,
    params: GaParams,
    rng: ChaCha8Rng,
    m: usize,
    lo: Vec<Real>,
    hi: Vec<Real>,
    customers: Vec<Real>,
    cust_f: Vec<Real>,
    assign: Vec<u32>,
    counts: Vec<u32>,
    businessmen: Vec<Real>,
    bus_f: Vec<Real>,
    d_min_start: Real,
    d_min: Real,
    t: usize,
    f_limit: Real,
    fk_evals: u64,
    // scratch, reused every generation
    pool: Vec<usize>,
    next: Vec<Real>,
    best: Vec<Option<usize>>,
    elites: Vec<usize>,
}

impl<'p, 'c> Niching<'p, 'c> {
    /// Step 1 (random customers and businessmen in the extended range [q_min − ψ, q_max + ψ],
    /// d_min,start of eq. 13) and step 2 for generation 0.
    pub fn new(problem: &'p Problem<'c>, params: GaParams, seed: u64) -> Niching<'p, 'c> {
        let m = problem.dim();
        let joints = problem.chain().joints();
        let (mut lo, mut hi) = (Vec::with_capacity(m), Vec::with_capacity(m));
        let mut width = 0.0;
        for &i in problem.free_joints() {
            let j = &joints[i];
            let psi = if j.kind.is_rotational() {
                params.psi
            } else {
                0.0
            };
            lo.push(j.lower - psi);
            hi.push(j.upper + psi);
            width += j.upper - j.lower;
        }
        let width = width / m as Real;
        let b = params.businessmen;
        let c = params.customers;
        // eq. 13, with (q_max − q_min) the mean limit width when joints differ
        let d_min_start = params.kappa * width / (1.0 + (b as Real).powf(1.0 / m as Real));
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let sample = |count: usize, rng: &mut ChaCha8Rng| {
            let mut v = Vec::with_capacity(count * m);
            for _ in 0..count {
                for k in 0..m {
                    v.push(rng.random_range(lo[k]..=hi[k]));
                }
            }
            v
        };
        let customers = sample(c, &mut rng);
        let businessmen = sample(b, &mut rng);
        let mut ga = Niching {
            problem,
            f_limit: problem.f_limit(),
            params,
            rng,
            m,
            lo,
            hi,
            customers,
            cust_f: vec![0.0; c],
            assign: vec![0; c],
            counts: vec![0; b],
            bus_f: vec![0.0; b],
            businessmen,
            d_min_start,
            d_min: d_min_start,
            t: 0,
            fk_evals: 0,
            pool: Vec::with_capacity(c),
            next: Vec::with_capacity(c * m),
            best: Vec::with_capacity(b),
            elites: Vec::with_capacity(b + 1),
        };
        evaluate(problem, &ga.businessmen, m, &mut ga.bus_f);
        ga.fk_evals += b as u64;
        ga.evaluate_customers();
        ga
    }

    /// Step 2: raw fitness of the customers, assignment to the nearest businessman and the
    /// counts m_b that give the shared fitness f'(c) = f(c)·m_b (eq. 14).
    fn evaluate_customers(&mut self) {
        self.cust_f.resize(self.customers.len() / self.m, 0.0);
        evaluate(self.problem, &self.customers, self.m, &mut self.cust_f);
        self.fk_evals += self.cust_f.len() as u64;
        self.assign_customers();
    }

    fn assign_customers(&mut self) {
        let m = self.m;
        let bus = &self.businessmen;
        let nearest = |x: &[Real]| nearest(bus, m, x) as u32;
        if self.customers.len() >= PAR_THRESHOLD {
            self.customers
                .par_chunks(m)
                .map(nearest)
                .collect_into_vec(&mut self.assign);
        } else {
            self.assign.clear();
            self.assign.extend(self.customers.chunks(m).map(nearest));
        }
        self.counts.iter_mut().for_each(|c| *c = 0);
        for &a in &self.assign {
            self.counts[a as usize] += 1;
        }
    }

    fn shared_fitness(&self, i: usize) -> Real {
        self.cust_f[i] * self.counts[self.assign[i] as usize] as Real
    }

    /// One generation: selection (3), niche elitism (4), SBX (5), businessman imprint (6),
    /// d_min update (7), then evaluation of the new generation (2).
    pub fn next_iter(&mut self) {
        let m = self.m;
        let c = self.params.customers;
        let b = self.params.businessmen;
        let t_max = self.params.t_max as Real;
        let progress = (self.t as Real / t_max).min(1.0);

        // (4) niche elitism: the best customer of every businessman that has customers
        let mut best = std::mem::take(&mut self.best);
        best.clear();
        best.resize(b, None);
        for (i, &a) in self.assign.iter().enumerate() {
            let slot = &mut best[a as usize];
            if slot.is_none_or(|k| self.cust_f[i] < self.cust_f[k]) {
                *slot = Some(i);
            }
        }
        let mut elites = std::mem::take(&mut self.elites);
        elites.clear();
        elites.extend(best.iter().flatten());
        self.best = best;
        if elites.len() % 2 == 1 {
            elites.push(self.rng.random_range(0..c));
        }
        elites.truncate(c);
        let n_children = c - elites.len();
        self.elites = elites;

        // (3) tournament selection on the shared fitness into the parent pool
        self.pool.clear();
        for _ in 0..n_children.div_ceil(2) * 2 {
            let mut win = self.rng.random_range(0..c);
            for _ in 1..self.params.tournament {
                let other = self.rng.random_range(0..c);
                if self.shared_fitness(other) < self.shared_fitness(win) {
                    win = other;
                }
            }
            self.pool.push(win);
        }

        // (5) SBX on l = 0.5n joints, η rising linearly from eta_start to eta_end
        let eta = self.params.eta_start + (self.params.eta_end - self.params.eta_start) * progress;
        let l = ((self.params.crossover_fraction * m as Real).round() as usize).clamp(1, m);
        self.next.clear();
        for &e in &self.elites {
            self.next
                .extend_from_slice(&self.customers[e * m..(e + 1) * m]);
        }
        for pair in self.pool.chunks_exact(2) {
            let (a, bb) = (pair[0], pair[1]);
            // children are bred straight into the next generation's buffer
            let len = self.next.len();
            self.next.resize(len + 2 * m, 0.0);
            let (c1, c2) = self.next[len..].split_at_mut(m);
            sbx(
                &self.customers[a * m..(a + 1) * m],
                &self.customers[bb * m..(bb + 1) * m],
                c1,
                c2,
                &self.lo,
                &self.hi,
                l,
                eta,
                &mut self.rng,
            );
        }
        self.next.truncate(c * m);

        // (6) businessman imprint from the parent pool: accept a candidate that improves on
        // the businessman and keeps d_min from every other businessman
        let d2_min = self.d_min * self.d_min;
        let imprints = if self.pool.is_empty() { 0 } else { b };
        for k in 0..imprints {
            for _ in 0..self.params.n_limit {
                let cand = self.pool[self.rng.random_range(0..self.pool.len())];
                if self.cust_f[cand] >= self.bus_f[k] {
                    continue;
                }
                let x = &self.customers[cand * m..(cand + 1) * m];
                let far = (0..b)
                    .all(|o| o == k || dist2(&self.businessmen[o * m..(o + 1) * m], x) >= d2_min);
                if far {
                    self.businessmen[k * m..(k + 1) * m].copy_from_slice(x);
                    self.bus_f[k] = self.cust_f[cand];
                    break;
                }
            }
        }

        // (7) d_min shrinks linearly (eq. 15)
        self.t += 1;
        self.d_min =
            self.d_min_start * (1.0 - self.params.lambda * (self.t as Real / t_max).min(1.0));

        std::mem::swap(&mut self.customers, &mut self.next);
        self.evaluate_customers();
    }

    /// Step 8: eq. 16 or t_max.
    #[must_use]
    pub fn terminated(&self) -> Option<Termination> {
        if self.mean_businessman_fitness() <= self.params.mu * self.f_limit {
            Some(Termination::Converged)
        } else if self.t >= self.params.t_max {
            Some(Termination::MaxGenerations)
        } else {
            None
        }
    }

    /// Runs generations until [`Niching::terminated`].
    pub fn run(&mut self) -> Termination {
        loop {
            if let Some(t) = self.terminated() {
                return t;
            }
            self.next_iter();
        }
    }

    /// Runs at most `generations` more generations, stopping early on termination.
    pub fn run_for(&mut self, generations: usize) -> Option<Termination> {
        for _ in 0..generations {
            if let Some(t) = self.terminated() {
                return Some(t);
            }
            self.next_iter();
        }
        self.terminated()
    }

    /// Search-space dimension.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.m
    }

    /// Current generation t.
    #[must_use]
    pub fn generation(&self) -> usize {
        self.t
    }

    /// Current d_min.
    #[must_use]
    pub fn d_min(&self) -> Real {
        self.d_min
    }

    /// F_limit of eq. 16.
    #[must_use]
    pub fn f_limit(&self) -> Real {
        self.f_limit
    }

    /// Customers, one row of `dim()` values each.
    #[must_use]
    pub fn customers(&self) -> &[Real] {
        &self.customers
    }

    /// Raw fitness of each customer.
    #[must_use]
    pub fn customer_fitness(&self) -> &[Real] {
        &self.cust_f
    }

    /// Businessmen, one row of `dim()` values each.
    #[must_use]
    pub fn businessmen(&self) -> &[Real] {
        &self.businessmen
    }

    /// Raw fitness of each businessman.
    #[must_use]
    pub fn businessman_fitness(&self) -> &[Real] {
        &self.bus_f
    }

    /// f_(b)avg,t of eq. 16.
    #[must_use]
    pub fn mean_businessman_fitness(&self) -> Real {
        self.bus_f.iter().sum::<Real>() / self.bus_f.len() as Real
    }

    /// The extended search box [q_min − ψ, q_max + ψ] per free joint.
    #[must_use]
    pub fn bounds(&self) -> (&[Real], &[Real]) {
        (&self.lo, &self.hi)
    }

    /// FK evaluations so far.
    #[must_use]
    pub fn fk_evaluations(&self) -> u64 {
        self.fk_evals
    }
}

/// Fitness of every row of `xs`, written into `out` (one value per row). Rows are taken
/// in fixed-size blocks, so the work split, and every value, is independent of the thread
/// count; each block reuses one joint-vector buffer.
fn evaluate(problem: &Problem<'_>, xs: &[Real], m: usize, out: &mut [Real]) {
    const BLOCK: usize = 256;
    let eval_block = |(x, f): (&[Real], &mut [Real])| {
        let mut full = problem.full_buffer();
        for (row, v) in x.chunks_exact(m).zip(f.iter_mut()) {
            *v = problem.fitness_at(row, &mut full);
        }
    };
    if out.len() >= PAR_THRESHOLD {
        xs.par_chunks(BLOCK * m)
            .zip(out.par_chunks_mut(BLOCK))
            .for_each(eval_block);
    } else {
        eval_block((xs, out));
    }
}

#[inline]
fn dist2(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Index of the row of `rows` nearest to `x`, with partial-distance early exit.
#[inline]
fn nearest(rows: &[Real], m: usize, x: &[Real]) -> usize {
    let mut best = 0;
    let mut best_d = Real::INFINITY;
    for (k, r) in rows.chunks_exact(m).enumerate() {
        let mut d = 0.0;
        for (a, b) in r.iter().zip(x) {
            d += (a - b) * (a - b);
            if d >= best_d {
                break;
            }
        }
        if d < best_d {
            best_d = d;
            best = k;
        }
    }
    best
}
