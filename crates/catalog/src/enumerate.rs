//! Enumeration of every distinct serial assembly an inventory can build.
//!
//! The enumeration is a depth-first walk over "which module comes next, through which
//! connectors, at which clocking step", run as an [`Iterator`] whose state is one stack
//! frame per part: memory does not grow with the number of assemblies.
//!
//! **Distinct.** Mounting a module whose symmetry group contains a motion S through
//! connector `v` at step `k` gives the same physical robot as mounting it through the
//! connector S maps `v` to, at the step shifted by S's turn (module docs of
//! [`Module::symmetries`](crate::Module::symmetries)). Since a rigid motion that fixes a
//! connector frame is the identity, the group acts freely on these (connector, step)
//! pairs, so each physical placement of a part has exactly one lexicographically smallest
//! description. The walk only generates those, part by part: each physical robot appears
//! once, and no list of seen robots is kept. The root's symmetries are not used: the root
//! module's frame is the robot's reference frame, so turning it changes every target.
//!
//! **Closed-form count.** For a catalog like `modules/wmrr.ron` — every module other than
//! the base and tool modules has one female input and one male output connector, a base
//! has one male and a tool one female connector, all of one interface with `c` clocking
//! steps — a part of type t can be mounted in `w_t = c / |G_t|` distinct ways (`|G_t|`
//! its symmetry group order: 1 when it declares none; the group must act on the steps).
//! With the base and tool required, an assembly is a root base, a word of middle modules
//! and a tool; with `c_t ≤ n_t` modules of middle type t (`n_t` in the inventory), `J` the
//! joint types and `Λ` the link types:
//!
//! ```text
//! N = B · W · Σ_{c : dof_min ≤ Σ_{t∈J} c_t ≤ dof_max}  A(c) · Π_t w_t^{c_t}
//!     B = number of base types in stock,  W = Σ_{tool types in stock} w_tool
//!     A(c) = (Σ_t c_t)! / Π_t c_t!                                 (arrangements)
//!     A(c) = C_J! / Π_{t∉Λ} c_t! · binom(C_J + 1, C_Λ) · C_Λ! / Π_{t∈Λ} c_t!
//!                                                 (no two links in a row)
//! ```
//!
//! where `C_J = Σ_{t∉Λ} c_t` and `C_Λ = Σ_{t∈Λ} c_t`: the non-link modules are arranged,
//! and the links go into distinct gaps among the `C_J + 1` gaps around them. With the tool
//! optional, `W` becomes `1 + W` (the word may also end without a tool). With
//! [`Rules::keep_symmetric_duplicates`] every `w_t` is `c`. The tests check the walk
//! against this formula for several inventories and rules.
//!
//! **Unranking.** [`Enumeration::seek`] jumps to the n-th assembly without walking the ones
//! before it: the number of assemblies below a part depends only on that part's module and
//! input connector, the modules still in stock and whether the root is a base, so those
//! counts are computed once per such state (memoised, at most [`MEMO_ENTRIES`] of them) and
//! whole subtrees are stepped over. A shard of a sweep starts at its own part of the stream.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::Real;
use crate::assembly::{AssembledRobot, Assembly, Mount, Part, PlacedPart, Turn};
use crate::catalog::Catalog;
use crate::error::{Error, Result};
use crate::module::{Clocking, MAX_CLOCKING_STEPS, Role};
use crate::names::numbered;

/// The most parts an enumerated assembly may have (root included), counted from the
/// inventory and the maximum DOF before the walk starts.
pub const MAX_PARTS: usize = 100;

/// The most subtree counts [`Enumeration::seek`] keeps (beyond it, counts are computed
/// again: slower, never more memory).
pub const MEMO_ENTRIES: usize = 1 << 20;

/// What the number of assemblies below a part depends on: the root is a base, the part's
/// module and input connector, its DOF and the stock left.
type StateKey = (bool, usize, Option<usize>, usize, Vec<u32>);

/// How many modules of each kind are available: a RON map `{ "rot": 3, "link_200": 2 }`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Inventory {
    /// Count per module name.
    pub counts: BTreeMap<String, u32>,
}

impl Inventory {
    /// Reads an inventory file; errors name the file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Inventory> {
        let path = path.as_ref();
        let text = crate::read_file(path, modik_io::FileKind::Inventory)?;
        Inventory::from_ron_str(&text, path)
    }

    /// Parses inventory RON text; `origin` names it in errors.
    pub fn from_ron_str(text: &str, origin: impl AsRef<Path>) -> Result<Inventory> {
        let inv = Inventory {
            counts: crate::ron_options()
                .from_str::<UniqueKeys>(text)
                .map_err(|e| Error::ron(origin.as_ref(), "inventory", &e))?
                .0,
        };
        if inv.counts.values().all(|&n| n == 0) {
            return Err(Error::EmptyInventory {
                origin: origin.as_ref().display().to_string(),
            });
        }
        Ok(inv)
    }

    /// Counts indexed like the catalog's modules; unknown names and empty inventories are
    /// errors.
    pub fn counts_for(&self, catalog: &Catalog) -> Result<Vec<u32>> {
        let mut counts = vec![0; catalog.modules().len()];
        for (name, &n) in &self.counts {
            counts[catalog.module_index(name)?] += n;
        }
        if counts.iter().all(|&n| n == 0) {
            return Err(Error::EmptyInventory {
                origin: "<inventory>".into(),
            });
        }
        Ok(counts)
    }
}

/// A RON map read with every key once: a module named twice is an error, not the last
/// count silently winning.
struct UniqueKeys(BTreeMap<String, u32>);

impl<'de> Deserialize<'de> for UniqueKeys {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = UniqueKeys;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a map from module name to count")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> std::result::Result<UniqueKeys, A::Error> {
                let mut counts = BTreeMap::new();
                while let Some((name, n)) = map.next_entry::<String, u32>()? {
                    if counts.insert(name.clone(), n).is_some() {
                        return Err(serde::de::Error::custom(format!(
                            "module `{name}` is listed twice"
                        )));
                    }
                }
                Ok(UniqueKeys(counts))
            }
        }
        d.deserialize_map(Visitor)
    }
}

/// Which assemblies an enumeration keeps (serde derives let RON files set them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Rules {
    /// Fewest joints (default: 1; a chain without a joint is no kinematic configuration).
    pub min_dof: usize,
    /// Most joints (default: no limit).
    pub max_dof: Option<usize>,
    /// The root must be a base module (default: true).
    pub require_base: bool,
    /// The last module must be a tool (default: true).
    pub require_tool: bool,
    /// No two link modules directly connected (default: false).
    pub no_adjacent_links: bool,
    /// Orientations tried for a continuous clocking, 2π/n apart (default: 4).
    pub continuous_steps: u32,
    /// Generate every description, also those that are the same physical robot as another
    /// under a module symmetry (default: false; for tests and diagnostics).
    pub keep_symmetric_duplicates: bool,
}

impl Default for Rules {
    fn default() -> Self {
        Rules {
            min_dof: 1,
            max_dof: None,
            require_base: true,
            require_tool: true,
            no_adjacent_links: false,
            continuous_steps: 4,
            keep_symmetric_duplicates: false,
        }
    }
}

/// One part of an enumerated serial assembly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SerialPart {
    /// Module index in the catalog.
    pub module: usize,
    /// Connector of the previous part it is mounted on (`None` for the root).
    pub at: Option<usize>,
    /// Own connector it is mounted through (`None` for the root).
    pub via: Option<usize>,
    /// Clocking step `k` of `steps`: a turn of 2πk/steps.
    pub step: u32,
    /// Number of clocking steps of the mating (1 for the root).
    pub steps: u32,
}

/// One assembly produced by [`Enumeration`].
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Candidate {
    /// 1-based position in the enumeration order.
    pub id: u64,
    /// Parts, root first.
    pub parts: Vec<SerialPart>,
    /// Number of joints.
    pub dof: usize,
}

impl Candidate {
    /// Module names, root first.
    #[must_use]
    pub fn module_names<'c>(&self, catalog: &'c Catalog) -> Vec<&'c str> {
        self.parts
            .iter()
            .map(|p| catalog.modules()[p.module].name.as_str())
            .collect()
    }

    /// The clocking step of every connection (parts after the root).
    #[must_use]
    pub fn clockings(&self) -> Vec<u32> {
        self.parts.iter().skip(1).map(|p| p.step).collect()
    }

    /// The assembled robot, named `name`.
    #[must_use]
    pub fn assemble<'c>(&self, catalog: &'c Catalog, name: &str) -> AssembledRobot<'c> {
        let parts = self
            .parts
            .iter()
            .enumerate()
            .map(|(i, p)| PlacedPart {
                name: numbered("p", i, &["_", &catalog.modules()[p.module].name]),
                module: p.module,
                mount: match (p.at, p.via) {
                    (Some(at), Some(via)) => Some(Mount {
                        parent: i - 1,
                        at,
                        via,
                        angle: std::f64::consts::TAU * Real::from(p.step) / Real::from(p.steps),
                    }),
                    _ => None,
                },
            })
            .collect();
        AssembledRobot::new(name.to_string(), catalog, parts)
    }

    /// The equivalent [`Assembly`] (explicit connectors and turns), e.g. to save as RON.
    #[must_use]
    pub fn to_assembly(&self, catalog: &Catalog, name: &str) -> Assembly {
        let parts = self
            .parts
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let module = &catalog.modules()[p.module];
                let mut part = Part::new(module.name.clone());
                if let (Some(at), Some(via)) = (p.at, p.via) {
                    let parent = &catalog.modules()[self.parts[i - 1].module];
                    let clocking = parent.connectors[at]
                        .clocking
                        .combine(module.connectors[via].clocking);
                    part.at = Some(parent.connectors[at].name.clone());
                    part.via = Some(module.connectors[via].name.clone());
                    part.turn = if clocking == Clocking::Continuous {
                        Turn::Degrees(360.0 * Real::from(p.step) / Real::from(p.steps))
                    } else {
                        Turn::Step(p.step)
                    };
                }
                part
            })
            .collect();
        Assembly {
            name: name.to_string(),
            catalog: None,
            parts,
        }
    }
}

/// One part on the walk's stack, with the next child option to try.
#[derive(Debug, Clone)]
struct Level {
    part: SerialPart,
    dof: usize,
    /// Next option: (own free connector, module, its connector, step).
    cursor: (usize, usize, usize, u32),
}

/// The iterator over every distinct serial assembly of an inventory (see the module docs).
///
/// ```
/// use modik_catalog::{Catalog, Enumeration, Inventory, Rules};
/// let catalog = Catalog::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../modules/wmrr.ron"))?;
/// let inventory = Inventory::from_ron_str(r#"{"base": 1, "rot": 1, "tool": 1}"#, "inline")?;
/// // base – rot – tool: the rot module is round (one way to mount it), the tool has 4
/// let n = Enumeration::new(&catalog, &inventory, Rules::default())?.count();
/// assert_eq!(n, 4);
/// # Ok::<(), modik_catalog::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Enumeration<'c> {
    catalog: &'c Catalog,
    rules: Rules,
    remaining: Vec<u32>,
    /// mating[pm][a][m][v]: clocking steps, `None` if they do not mate.
    mating: Vec<Vec<Vec<Vec<Option<u32>>>>>,
    roles: Vec<Role>,
    is_joint: Vec<bool>,
    stack: Vec<Level>,
    next_root: usize,
    emitted: u64,
    /// The top of the stack is an emitted assembly not yet returned (after a seek).
    pending: bool,
    /// Assemblies strictly below a part, per [`StateKey`].
    below: HashMap<StateKey, u64>,
}

impl<'c> Enumeration<'c> {
    /// Prepares the walk; unknown module names, empty inventories and contradictory rules
    /// are errors.
    pub fn new(
        catalog: &'c Catalog,
        inventory: &Inventory,
        rules: Rules,
    ) -> Result<Enumeration<'c>> {
        let remaining = inventory.counts_for(catalog)?;
        if let Some(max) = rules.max_dof
            && max < rules.min_dof
        {
            return Err(Error::InvalidRules {
                reason: format!("max DOF {max} is below min DOF {}", rules.min_dof),
            });
        }
        if rules.continuous_steps == 0 {
            return Err(Error::InvalidRules {
                reason: "continuous clockings need at least 1 step".into(),
            });
        }
        if rules.continuous_steps > MAX_CLOCKING_STEPS {
            return Err(Error::InvalidRules {
                reason: format!(
                    "{} steps for continuous clockings is more than {MAX_CLOCKING_STEPS}",
                    rules.continuous_steps
                ),
            });
        }
        let modules = catalog.modules();
        // the walk keeps one stack frame per part and goes depth first: an inventory of a
        // billion modules would grow the stack for ever before the first assembly. Bases
        // are only roots, and a module with one connector only ends an assembly, so the
        // longest assembly is a root, the modules that can pass the chain on, and one end.
        let count = |keep: &dyn Fn(&crate::Module) -> bool| -> usize {
            modules
                .iter()
                .zip(&remaining)
                .filter(|(m, _)| m.role != Role::Base && m.connectors.len() > 1 && keep(m))
                .map(|(_, &n)| n as usize)
                .fold(0, usize::saturating_add)
        };
        let joints = count(&|m| m.joint.is_some()).min(rules.max_dof.unwrap_or(usize::MAX));
        let links = count(&|m| m.joint.is_none() && m.role == Role::Link);
        // without two links side by side, links and joint modules alternate: one link more
        // than joints at most
        let links = if rules.no_adjacent_links {
            links.min(joints.saturating_add(1))
        } else {
            links
        };
        let others = links.saturating_add(count(&|m| m.joint.is_none() && m.role != Role::Link));
        let longest = 2usize.saturating_add(others).saturating_add(joints);
        if longest > MAX_PARTS {
            return Err(Error::InvalidRules {
                reason: format!(
                    "the inventory allows assemblies of up to {longest} parts (a root, \
                     {joints} joint modules, {others} other modules and an end); at most \
                     {MAX_PARTS} are supported: lower the counts or set a maximum DOF"
                ),
            });
        }
        let steps_of = |c: Clocking| c.steps().unwrap_or(rules.continuous_steps);
        let mating = (0..modules.len())
            .map(|pm| {
                (0..modules[pm].connectors.len())
                    .map(|a| {
                        (0..modules.len())
                            .map(|m| {
                                (0..modules[m].connectors.len())
                                    .map(|v| catalog.mating(pm, a, m, v).ok().map(steps_of))
                                    .collect()
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect();
        Ok(Enumeration {
            catalog,
            roles: modules.iter().map(|m| m.role).collect(),
            is_joint: modules.iter().map(|m| m.joint.is_some()).collect(),
            rules,
            remaining,
            mating,
            stack: Vec::new(),
            next_root: 0,
            emitted: 0,
            pending: false,
            below: HashMap::new(),
        })
    }

    /// Positions the walk so that the next assembly it yields is number `skip + 1` (ids
    /// from 1), without walking the `skip` before it; `false` (and the walk is over) when
    /// there are no more than `skip`. `seek(0)` restarts the walk.
    pub fn seek(&mut self, skip: u64) -> bool {
        while !self.stack.is_empty() {
            self.pop();
        }
        self.next_root = 0;
        self.emitted = 0;
        self.pending = false;
        let mut skip = skip;
        loop {
            let m = self.next_root;
            if m >= self.remaining.len() {
                return false;
            }
            self.next_root += 1;
            if !self.may_be_root(m) {
                continue;
            }
            self.push(Self::root_part(m));
            let size = self.subtree_size();
            if skip < size {
                break;
            }
            skip -= size;
            self.emitted += size;
            self.pop();
        }
        loop {
            if self.top_is_emittable() {
                self.emitted += 1;
                if skip == 0 {
                    self.pending = true;
                    return true;
                }
                skip -= 1;
            }
            loop {
                let Some(child) = self.next_child() else {
                    // counts and walk disagree: cannot happen, they share the rules
                    self.stack.clear();
                    self.next_root = self.remaining.len();
                    return false;
                };
                self.push(child);
                let size = self.subtree_size();
                if skip < size {
                    break;
                }
                skip -= size;
                self.emitted += size;
                self.pop();
            }
        }
    }

    /// The number of assemblies of the whole walk, from the memoised subtree counts (fast);
    /// restarts the walk.
    pub fn total(&mut self) -> u64 {
        self.seek(u64::MAX);
        let total = self.emitted;
        self.seek(0);
        total
    }

    /// The assemblies in the subtree of the top part, itself included.
    fn subtree_size(&mut self) -> u64 {
        u64::from(self.top_is_emittable()).saturating_add(self.count_below())
    }

    /// The assemblies strictly below the top part (memoised by [`StateKey`]).
    fn count_below(&mut self) -> u64 {
        if !self.subtree_can_emit() {
            return 0;
        }
        let top = self.stack.last().expect("called with a part on the stack");
        let key: StateKey = (
            self.roles[self.stack[0].part.module] == Role::Base,
            top.part.module,
            top.part.via,
            top.dof,
            self.remaining.clone(),
        );
        if let Some(&n) = self.below.get(&key) {
            return n;
        }
        let saved = std::mem::take(&mut self.stack.last_mut().expect("a part").cursor);
        let mut n: u64 = 0;
        while let Some(child) = self.next_child() {
            self.push(child);
            n = n.saturating_add(self.subtree_size());
            self.pop();
        }
        self.stack.last_mut().expect("a part").cursor = saved;
        if self.below.len() < MEMO_ENTRIES {
            self.below.insert(key, n);
        }
        n
    }

    fn may_be_root(&self, m: usize) -> bool {
        self.remaining[m] > 0 && (!self.rules.require_base || self.roles[m] == Role::Base)
    }

    fn root_part(m: usize) -> SerialPart {
        SerialPart {
            module: m,
            at: None,
            via: None,
            step: 0,
            steps: 1,
        }
    }

    /// The rules in force.
    #[must_use]
    pub fn rules(&self) -> &Rules {
        &self.rules
    }

    /// Whether mounting module `m` through `v` at step `k` of `n` is the smallest
    /// description of that placement under the module's symmetries.
    fn canonical(&self, m: usize, v: usize, k: u32, n: u32) -> bool {
        if self.rules.keep_symmetric_duplicates {
            return true;
        }
        let step = std::f64::consts::TAU / Real::from(n);
        self.catalog.data(m).symmetries.iter().skip(1).all(|s| {
            let (v2, delta) = s.connector_map[v];
            let shift = delta / step;
            if (shift - shift.round()).abs() > 1e-6 {
                // this symmetry's turn is not on the mating's step grid: it relates no two
                // descriptions of this mating
                return true;
            }
            let k2 = (i64::from(k) - shift.round() as i64).rem_euclid(i64::from(n)) as u32;
            (v2, k2) >= (v, k)
        })
    }

    fn joints_left(&self) -> usize {
        self.remaining
            .iter()
            .zip(&self.is_joint)
            .filter(|(_, j)| **j)
            .map(|(n, _)| *n as usize)
            .sum()
    }

    fn tools_left(&self) -> bool {
        self.remaining
            .iter()
            .zip(&self.roles)
            .any(|(n, r)| *n > 0 && *r == Role::Tool)
    }

    /// Whether anything in the subtree below the top of the stack can be emitted.
    fn subtree_can_emit(&self) -> bool {
        let top = self.stack.last().expect("called with a part on the stack");
        if top.dof + self.joints_left() < self.rules.min_dof {
            return false;
        }
        // every emission below the top ends with a tool that is still in stock
        !self.rules.require_tool || self.tools_left()
    }

    fn top_is_emittable(&self) -> bool {
        let top = self.stack.last().expect("called with a part on the stack");
        let root = &self.stack[0];
        top.dof >= self.rules.min_dof
            && self.rules.max_dof.is_none_or(|m| top.dof <= m)
            && (!self.rules.require_base || self.roles[root.part.module] == Role::Base)
            && (!self.rules.require_tool || self.roles[top.part.module] == Role::Tool)
    }

    /// The next child option of the top part at or after its cursor; advances the cursor.
    fn next_child(&mut self) -> Option<SerialPart> {
        let top = self.stack.last().expect("called with a part on the stack");
        let pm = top.part.module;
        let (mut a, mut m, mut v, mut k) = top.cursor;
        let modules = self.catalog.modules();
        let na = modules[pm].connectors.len();
        let found = loop {
            if a >= na {
                break None;
            }
            if top.part.via == Some(a) || m >= modules.len() {
                (a, m, v, k) = (a + 1, 0, 0, 0);
                continue;
            }
            let role = self.roles[m];
            let blocked = self.remaining[m] == 0
                || role == Role::Base
                || (self.rules.no_adjacent_links
                    && role == Role::Link
                    && self.roles[pm] == Role::Link)
                || (self.is_joint[m] && self.rules.max_dof.is_some_and(|max| top.dof + 1 > max));
            if blocked || v >= modules[m].connectors.len() {
                (m, v, k) = (m + 1, 0, 0);
                continue;
            }
            match self.mating[pm][a][m][v] {
                Some(n) if k < n => {
                    let cand = (a, m, v, k, n);
                    k += 1;
                    if self.canonical(m, v, cand.3, n) {
                        break Some(cand);
                    }
                }
                _ => (v, k) = (v + 1, 0),
            }
        };
        let top = self
            .stack
            .last_mut()
            .expect("called with a part on the stack");
        top.cursor = (a, m, v, k);
        found.map(|(a, m, v, k, n)| SerialPart {
            module: m,
            at: Some(a),
            via: Some(v),
            step: k,
            steps: n,
        })
    }

    fn push(&mut self, part: SerialPart) {
        let dof = self.stack.last().map_or(0, |l| l.dof) + usize::from(self.is_joint[part.module]);
        self.remaining[part.module] -= 1;
        self.stack.push(Level {
            part,
            dof,
            cursor: (0, 0, 0, 0),
        });
    }

    fn pop(&mut self) {
        let l = self.stack.pop().expect("called with a part on the stack");
        self.remaining[l.part.module] += 1;
    }

    /// Moves to the next state of the depth-first walk (one part more, or back up and the
    /// next option): every partial assembly, not only those the iterator yields. `false`
    /// when the walk is over.
    fn next_state(&mut self) -> bool {
        loop {
            if self.stack.is_empty() {
                let m = self.next_root;
                if m >= self.remaining.len() {
                    return false;
                }
                self.next_root += 1;
                if !self.may_be_root(m) {
                    continue;
                }
                self.push(Self::root_part(m));
            } else if !self.subtree_can_emit() {
                self.pop();
                continue;
            } else {
                match self.next_child() {
                    Some(child) => self.push(child),
                    None => {
                        self.pop();
                        continue;
                    }
                }
            }
            if self.top_is_emittable() {
                self.emitted += 1;
            }
            return true;
        }
    }

    /// Moves to the next emittable state; `false` when the walk is over.
    fn advance(&mut self) -> bool {
        while self.next_state() {
            if self.top_is_emittable() {
                return true;
            }
        }
        false
    }

    /// Steps the walk as a tree, for searches that bound whole subtrees: moves to the next
    /// partial assembly in depth-first order (a root, one part more, or back up and the
    /// next option) and returns its last part, or `None` when the walk is over; its depth
    /// (parts, root included) is [`Enumeration::node_depth`]. [`Enumeration::node_candidate`]
    /// is the assembly when the iterator would yield it, and [`Enumeration::skip_below`]
    /// leaves out everything below it. Ids stay those of the iterator.
    pub fn next_node(&mut self) -> Option<SerialPart> {
        self.pending = false;
        self.next_state()
            .then(|| self.stack.last().expect("a part").part)
    }

    /// The number of parts of the current state (0 before the walk and after it).
    #[must_use]
    pub fn node_depth(&self) -> usize {
        self.stack.len()
    }

    /// The current state as the assembly the iterator yields, if it is one.
    #[must_use]
    pub fn node_candidate(&self) -> Option<Candidate> {
        self.stack
            .last()
            .is_some_and(|_| self.top_is_emittable())
            .then(|| self.current())
    }

    /// The DOF of the current state.
    #[must_use]
    pub fn node_dof(&self) -> usize {
        self.stack.last().map_or(0, |l| l.dof)
    }

    /// The modules left in stock below the current state (indexed like the catalog's).
    #[must_use]
    pub fn stock(&self) -> &[u32] {
        &self.remaining
    }

    /// Leaves out the assemblies strictly below the current state (the walk goes on with
    /// the next option after it) and returns how many they are.
    pub fn skip_below(&mut self) -> u64 {
        if self.stack.is_empty() {
            return 0;
        }
        let n = self.count_below();
        self.emitted += n;
        self.stack.last_mut().expect("a part").cursor = (usize::MAX, 0, 0, 0);
        n
    }

    fn current(&self) -> Candidate {
        Candidate {
            id: self.emitted,
            parts: self.stack.iter().map(|l| l.part).collect(),
            dof: self.stack.last().map_or(0, |l| l.dof),
        }
    }
}

impl Iterator for Enumeration<'_> {
    type Item = Candidate;

    fn next(&mut self) -> Option<Candidate> {
        if std::mem::take(&mut self.pending) {
            return Some(self.current());
        }
        self.advance().then(|| self.current())
    }

    /// Counts without building the candidates.
    fn count(mut self) -> usize {
        let mut n = usize::from(std::mem::take(&mut self.pending));
        while self.advance() {
            n += 1;
        }
        n
    }
}
