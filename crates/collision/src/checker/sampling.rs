//! The sampled side of the allowed-collision matrix: which link pairs of a checker collide
//! always, in the default configuration only, or never, over seeded random configurations.
//! It runs the checker's own pair tests, so it lives with the checker; `acm.rs` holds the
//! matrix itself.

use std::collections::HashMap;

use modik_kinematics::urdf_rs;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::{CollisionChecker, CollisionOptions, Other, Placed};
use crate::Real;
use crate::acm::{AllowedPairs, Reason};
use crate::error::{Error, Result};

/// Configurations drawn at a time when sampling: memory stays bounded however many samples
/// are asked for.
const SAMPLE_BLOCK: usize = 1 << 16;

impl AllowedPairs {
    /// The matrix of `checker`'s links (built without one): the structural pairs, then
    /// either the pairs of `options.allowed` or, when `options.acm_samples > 0`, the sampled
    /// `Always`, `Default` and `Never` pairs; sorted in chain order.
    ///
    /// `always_only` (with `disable_never_colliding` off, where only the `Always` pairs are
    /// skipped): the sampling looks for the `Always` pairs alone and drops a pair at its first
    /// sample without contact, so the `Default` and `Never` entries are not recorded; the
    /// checked pairs are the same.
    pub(crate) fn build(
        checker: &CollisionChecker,
        robot: &urdf_rs::Robot,
        options: &CollisionOptions,
        always_only: bool,
    ) -> Result<AllowedPairs> {
        let links = &checker.links;
        let index: HashMap<&str, usize> = links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.as_str(), i))
            .collect();
        let mut acm = AllowedPairs {
            robot: checker.chain().name().to_string(),
            samples: 0,
            seed: options.acm_seed,
            safety_margin: options.safety_margin,
            pairs: Vec::new(),
        };
        acm.insert_structural(checker, robot, &index);
        match &options.allowed {
            Some(given) => {
                for p in &given.pairs {
                    for l in [&p.a, &p.b] {
                        if !index.contains_key(l.as_str()) {
                            return Err(Error::UnknownLink {
                                context: "the allowed-collision matrix".to_string(),
                                link: l.clone(),
                                known: links.join(", "),
                            });
                        }
                    }
                    acm.insert(&p.a, &p.b, p.reason);
                }
                acm.samples = given.samples;
                acm.seed = given.seed;
                acm.safety_margin = given.safety_margin;
            }
            None if options.acm_samples > 0 && always_only && !options.disable_never_colliding => {
                acm.insert_always(checker, options)?;
            }
            None if options.acm_samples > 0 => acm.insert_sampled(checker, options)?,
            None => {}
        }
        // chain order, so equal-depth contacts come out deterministically
        acm.pairs
            .sort_by_key(|p| (index[p.a.as_str()], index[p.b.as_str()]));
        Ok(acm)
    }

    /// Adjacent pairs and pairs with a geometry-less link.
    fn insert_structural(
        &mut self,
        checker: &CollisionChecker,
        robot: &urdf_rs::Robot,
        index: &HashMap<&str, usize>,
    ) {
        let links = &checker.links;
        let n = links.len();
        let mut adjacent = vec![vec![false; n]; n];
        for j in &robot.joints {
            if let (Some(&p), Some(&c)) = (
                index.get(j.parent.link.as_str()),
                index.get(j.child.link.as_str()),
            ) {
                adjacent[p][c] = true;
                adjacent[c][p] = true;
            }
        }
        // As MoveIt: a link without geometry joins its neighbours to each other, so the
        // links on either side of a bare frame (a flange, a tool0) count as adjacent.
        for l in 0..n {
            if checker.has_geometry(l) {
                continue;
            }
            let neighbours: Vec<usize> = (0..n).filter(|&k| adjacent[l][k]).collect();
            for &x in &neighbours {
                for &y in &neighbours {
                    if x != y {
                        adjacent[x][y] = true;
                    }
                }
            }
        }
        for (a, adjacent_to_a) in adjacent.iter().enumerate() {
            for (b, &is_adjacent) in adjacent_to_a.iter().enumerate().skip(a + 1) {
                let reason = if !checker.has_geometry(a) || !checker.has_geometry(b) {
                    Reason::NoGeometry
                } else if is_adjacent {
                    Reason::Adjacent
                } else {
                    continue;
                };
                self.insert(&links[a], &links[b], reason);
            }
        }
    }

    /// Link pairs not (yet) in the matrix.
    fn open_pairs(&self, links: &[String]) -> Vec<(usize, usize)> {
        let n = links.len();
        let mut out = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                if !self.contains(&links[a], &links[b]) {
                    out.push((a, b));
                }
            }
        }
        out
    }

    /// The seeded random configurations of the matrix, block by block (drawn from one RNG
    /// stream: the same samples as drawing all at once).
    fn sample_block(
        rng: &mut ChaCha8Rng,
        joints: &[modik_kinematics::Joint],
        n: usize,
    ) -> Vec<Vec<Real>> {
        (0..n)
            .map(|_| {
                joints
                    .iter()
                    .map(|j| {
                        if j.upper > j.lower {
                            rng.random_range(j.lower..=j.upper)
                        } else {
                            j.lower
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// Adds the `Always` pairs of [`AllowedPairs::insert_sampled`]'s samples, and only them:
    /// a pair stops being a candidate at its first sample without contact, so a matrix whose
    /// pairs all move apart somewhere costs a few samples, not all of them.
    fn insert_always(
        &mut self,
        checker: &CollisionChecker,
        options: &CollisionOptions,
    ) -> Result<()> {
        let links = &checker.links;
        let mut alive = self.open_pairs(links);
        let mut rng = ChaCha8Rng::seed_from_u64(options.acm_seed);
        let joints = checker.chain().joints();
        let n_samples = options.acm_samples;
        let margin = checker.margin;
        // in contact exactly as insert_sampled counts `touching`
        let touching = |placed: &Placed<'_>, a: usize, b: usize| -> Result<bool> {
            Ok(checker.pair_hits(placed, a, Other::Link(b))?
                && (margin <= 0.0 || checker.pair_hits_within(placed, a, Other::Link(b), 0.0)?))
        };
        let mut drawn = 0;
        while drawn < n_samples && !alive.is_empty() {
            // the first blocks small, growing: most pairs leave at the first sample and
            // nearly all within a few, so drawing the rest at once would be wasted (the
            // blocks come from one RNG stream: the same samples as drawing all at once)
            let block = (16 * drawn).clamp(1, SAMPLE_BLOCK).min(n_samples - drawn);
            drawn += block;
            let samples = Self::sample_block(&mut rng, joints, block);
            let keep = samples
                .par_chunks(256)
                .map(|chunk| -> Result<Vec<bool>> {
                    let mut keep = vec![true; alive.len()];
                    for q in chunk {
                        // every pair of the chunk has left: the rest cannot bring one back
                        if !keep.contains(&true) {
                            break;
                        }
                        checker.place(q, |placed| -> Result<()> {
                            for (k, &(a, b)) in alive.iter().enumerate() {
                                if keep[k] && !touching(placed, a, b)? {
                                    keep[k] = false;
                                }
                            }
                            Ok(())
                        })??;
                    }
                    Ok(keep)
                })
                .try_reduce(
                    || vec![true; alive.len()],
                    |x, y| Ok(x.iter().zip(y).map(|(a, b)| *a && b).collect()),
                )?;
            let mut k = 0;
            alive.retain(|_| {
                k += 1;
                keep[k - 1]
            });
        }
        for &(a, b) in &alive {
            self.insert(&links[a], &links[b], Reason::Always);
        }
        self.samples = n_samples;
        self.seed = options.acm_seed;
        self.safety_margin = options.safety_margin;
        Ok(())
    }

    /// Adds the `Always`, `Default` and `Never` pairs over seeded random configurations.
    fn insert_sampled(
        &mut self,
        checker: &CollisionChecker,
        options: &CollisionOptions,
    ) -> Result<()> {
        let links = &checker.links;
        let candidates = self.open_pairs(links);
        let mut rng = ChaCha8Rng::seed_from_u64(options.acm_seed);
        let joints = checker.chain().joints();
        let n_samples = options.acm_samples;
        let margin = checker.margin;
        let mut counts = vec![(0usize, 0usize); candidates.len()];
        let mut drawn = 0;
        // drawn block by block from one RNG stream: the same samples as drawing all at once
        while drawn < n_samples {
            let block = SAMPLE_BLOCK.min(n_samples - drawn);
            drawn += block;
            let samples = Self::sample_block(&mut rng, joints, block);
            // Counts are sums over samples, so the result does not depend on the thread count.
            // per pair: samples in real contact (margin 0) and samples within the margin.
            // "Always" must mean touching in every sample: a pair that is merely within a
            // large safety margin everywhere could still penetrate, and would go unchecked.
            let block_counts = samples
                .par_chunks(256)
                .map(|chunk| -> Result<Vec<(usize, usize)>> {
                    let mut counts = vec![(0usize, 0usize); candidates.len()];
                    for q in chunk {
                        checker.place(q, |placed| -> Result<()> {
                            for (k, &(a, b)) in candidates.iter().enumerate() {
                                if checker.pair_hits(placed, a, Other::Link(b))? {
                                    counts[k].1 += 1;
                                    if margin <= 0.0
                                        || checker.pair_hits_within(
                                            placed,
                                            a,
                                            Other::Link(b),
                                            0.0,
                                        )?
                                    {
                                        counts[k].0 += 1;
                                    }
                                }
                            }
                            Ok(())
                        })??;
                    }
                    Ok(counts)
                })
                .try_reduce(
                    || vec![(0usize, 0usize); candidates.len()],
                    |mut x, y| {
                        x.iter_mut().zip(y).for_each(|(a, b)| {
                            a.0 += b.0;
                            a.1 += b.1;
                        });
                        Ok(x)
                    },
                )?;
            counts.iter_mut().zip(block_counts).for_each(|(a, b)| {
                a.0 += b.0;
                a.1 += b.1;
            });
        }
        // MoveIt's default state: every joint at 0, or mid-range when 0 is outside the limits
        let default: Vec<Real> = joints
            .iter()
            .map(|j| {
                if (j.lower..=j.upper).contains(&0.0) {
                    0.0
                } else {
                    0.5 * (j.lower + j.upper)
                }
            })
            .collect();
        let at_default = checker.place(&default, |placed| -> Result<Vec<bool>> {
            candidates
                .iter()
                .map(|&(a, b)| checker.pair_hits_within(placed, a, Other::Link(b), 0.0))
                .collect()
        })??;
        for ((&(a, b), &(touching, near)), &default_hit) in
            candidates.iter().zip(&counts).zip(&at_default)
        {
            let reason = if touching == n_samples {
                Reason::Always
            } else if default_hit {
                Reason::Default
            } else if near == 0 {
                Reason::Never
            } else {
                continue;
            };
            self.insert(&links[a], &links[b], reason);
        }
        self.samples = n_samples;
        self.seed = options.acm_seed;
        self.safety_margin = options.safety_margin;
        Ok(())
    }
}
