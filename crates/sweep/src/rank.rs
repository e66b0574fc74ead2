//! The ranking of KCs: a lexicographic order over columns of `kcs.parquet`.

use std::cmp::Ordering;
use std::collections::HashMap;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::table::KcRow;

/// One criterion of the ranking, each with its natural direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RankKey {
    /// `reached`: more task points with a collision-free solution first (so KCs that reach
    /// every point lead).
    Reached,
    /// `min-free`: more collision-free solutions at the worst task point first — the
    /// robust choice.
    MinFree,
    /// `total-free`: more collision-free solutions in total first.
    TotalFree,
    /// `dof`: fewer joints first.
    Dof,
    /// `modules`: fewer modules first.
    Modules,
    /// `mass`: lighter first.
    Mass,
    /// `min-torque-ok`: more solutions within the effort limits at the worst task point
    /// first (static-torque stage; equal for every KC without it).
    MinTorqueOk,
}

impl RankKey {
    /// Every key, with its name on the command line.
    pub const ALL: [(RankKey, &'static str); 7] = [
        (RankKey::Reached, "reached"),
        (RankKey::MinFree, "min-free"),
        (RankKey::TotalFree, "total-free"),
        (RankKey::Dof, "dof"),
        (RankKey::Modules, "modules"),
        (RankKey::Mass, "mass"),
        (RankKey::MinTorqueOk, "min-torque-ok"),
    ];

    fn compare(self, a: &Ranked, b: &Ranked) -> Ordering {
        match self {
            RankKey::Reached => b.points_reached.cmp(&a.points_reached),
            RankKey::MinFree => b.min_free.cmp(&a.min_free),
            RankKey::TotalFree => b.total_free.cmp(&a.total_free),
            RankKey::Dof => a.dof.cmp(&b.dof),
            RankKey::Modules => a.modules.cmp(&b.modules),
            RankKey::Mass => a.mass.total_cmp(&b.mass),
            RankKey::MinTorqueOk => b.min_torque_ok.cmp(&a.min_torque_ok),
        }
    }
}

impl fmt::Display for RankKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = RankKey::ALL
            .iter()
            .find(|(k, _)| k == self)
            .map_or("?", |(_, n)| n);
        f.write_str(name)
    }
}

/// A ranking order: keys compared in turn, then the KC id (smaller first), so every KC gets
/// a distinct rank.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Ranking(pub Vec<RankKey>);

impl Ranking {
    /// The default order with the static-torque stage: as [`Ranking::default`], with
    /// `min-torque-ok` right after `reached` (a KC that cannot hold the worst point against
    /// gravity comes after one that can).
    #[must_use]
    pub fn with_static_torque() -> Ranking {
        let mut keys = Ranking::default().0;
        keys.insert(1, RankKey::MinTorqueOk);
        Ranking(keys)
    }
}

impl Default for Ranking {
    /// All points reached first, then `min_collision_free` descending, then fewer DOF, fewer
    /// modules, lower mass.
    fn default() -> Self {
        Ranking(vec![
            RankKey::Reached,
            RankKey::MinFree,
            RankKey::Dof,
            RankKey::Modules,
            RankKey::Mass,
        ])
    }
}

impl fmt::Display for Ranking {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<String> = self.0.iter().map(ToString::to_string).collect();
        f.write_str(&names.join(","))
    }
}

impl FromStr for Ranking {
    type Err = Error;

    /// `reached,min-free,dof,modules,mass` (any subset, in any order, each at most once).
    fn from_str(s: &str) -> Result<Ranking, Error> {
        let mut keys = Vec::new();
        for name in s.split(',').map(str::trim) {
            let key = RankKey::ALL
                .iter()
                .find(|(_, n)| *n == name)
                .map(|(k, _)| *k)
                .ok_or_else(|| Error::InvalidOption {
                    option: "rank",
                    reason: format!(
                        "unknown key `{name}` (keys: {})",
                        RankKey::ALL.map(|(_, n)| n).join(", ")
                    ),
                })?;
            if keys.contains(&key) {
                return Err(Error::InvalidOption {
                    option: "rank",
                    reason: format!("key `{name}` given twice"),
                });
            }
            keys.push(key);
        }
        Ok(Ranking(keys))
    }
}

/// What the ranking looks at of one KC (compact: the whole sweep's KCs are sorted in memory).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ranked {
    pub(crate) kc: u64,
    pub(crate) total_free: u64,
    pub(crate) mass: f64,
    pub(crate) points_reached: u32,
    pub(crate) min_free: u32,
    pub(crate) min_torque_ok: u32,
    pub(crate) dof: u8,
    pub(crate) modules: u16,
}

impl Ranked {
    pub(crate) fn of(r: &KcRow) -> Ranked {
        Ranked {
            kc: r.kc,
            total_free: r.total_collision_free,
            mass: r.mass,
            points_reached: r.points_reached,
            min_free: r.min_collision_free,
            min_torque_ok: r.min_torque_ok.unwrap_or(0),
            dof: r.dof,
            modules: u16::try_from(r.module_count()).unwrap_or(u16::MAX),
        }
    }
}

/// The ranking of a stream of KCs in memory bounded by the number of distinct keys:
/// [`RankCounter::count`] every KC, [`RankCounter::settle`], then [`RankCounter::next_rank`]
/// every KC again in id order. The ranks are those of sorting all KCs with
/// [`Ranking::compare`] (ties by id).
#[derive(Debug)]
pub(crate) struct RankCounter {
    ranking: Ranking,
    /// Per key (the KC's fields the ranking looks at): a representative and its KC count,
    /// then, settled, the rank of its next KC minus 1.
    keys: HashMap<KeyBits, (Ranked, u64)>,
}

/// A [`Ranked`] without its id, as bits: equal exactly when the ranking sees no difference
/// (`mass` compares with `total_cmp`, equal only for equal bits).
type KeyBits = (u64, u64, u32, u32, u32, u8, u16);

impl RankCounter {
    pub(crate) fn new(ranking: &Ranking) -> RankCounter {
        RankCounter {
            ranking: ranking.clone(),
            keys: HashMap::new(),
        }
    }

    /// The fields the ranking looks at; the others zero.
    fn project(&self, r: &Ranked) -> Ranked {
        let mut p = Ranked {
            kc: 0,
            total_free: 0,
            mass: 0.0,
            points_reached: 0,
            min_free: 0,
            min_torque_ok: 0,
            dof: 0,
            modules: 0,
        };
        for k in &self.ranking.0 {
            match k {
                RankKey::Reached => p.points_reached = r.points_reached,
                RankKey::MinFree => p.min_free = r.min_free,
                RankKey::TotalFree => p.total_free = r.total_free,
                RankKey::Dof => p.dof = r.dof,
                RankKey::Modules => p.modules = r.modules,
                RankKey::Mass => p.mass = r.mass,
                RankKey::MinTorqueOk => p.min_torque_ok = r.min_torque_ok,
            }
        }
        p
    }

    fn bits(p: &Ranked) -> KeyBits {
        (
            p.total_free,
            p.mass.to_bits(),
            p.points_reached,
            p.min_free,
            p.min_torque_ok,
            p.dof,
            p.modules,
        )
    }

    /// Pass 1: one more KC.
    pub(crate) fn count(&mut self, r: &Ranked) {
        let p = self.project(r);
        self.keys.entry(Self::bits(&p)).or_insert((p, 0)).1 += 1;
    }

    /// Between the passes: each key's count becomes the number of KCs ranked before it.
    pub(crate) fn settle(&mut self) {
        let mut order: Vec<(KeyBits, Ranked)> =
            self.keys.iter().map(|(b, (p, _))| (*b, *p)).collect();
        order.sort_by(|a, b| self.ranking.compare(&a.1, &b.1));
        let mut before = 0;
        for (bits, _) in order {
            let entry = self.keys.get_mut(&bits).expect("a counted key");
            let n = entry.1;
            entry.1 = before;
            before += n;
        }
    }

    /// Pass 2, KCs in id order: the rank of this one (1 = best).
    pub(crate) fn next_rank(&mut self, r: &Ranked) -> u64 {
        let bits = Self::bits(&self.project(r));
        let entry = self
            .keys
            .get_mut(&bits)
            .expect("pass 2 meets the KCs of pass 1");
        entry.1 += 1;
        entry.1
    }
}

impl Ranking {
    pub(crate) fn compare(&self, a: &Ranked, b: &Ranked) -> Ordering {
        self.0
            .iter()
            .map(|k| k.compare(a, b))
            .find(|o| o.is_ne())
            .unwrap_or_else(|| a.kc.cmp(&b.kc))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(kc: u64, reached: u32, min_cf: u32, dof: u8, modules: &str, mass: f64) -> KcRow {
        KcRow {
            kc,
            modules: modules.into(),
            clockings: String::new(),
            dof,
            class: String::new(),
            points_reached: reached,
            min_collision_free: min_cf,
            total_collision_free: u64::from(min_cf) * 3,
            mass,
            min_torque_ok: None,
            rank: 0,
        }
    }

    #[test]
    fn default_order_is_reached_robust_small_light() {
        let rows = [
            row(1, 2, 4, 6, "a b c", 3.0),
            row(2, 3, 1, 6, "a b c", 3.0),
            row(3, 3, 2, 6, "a b c d", 3.0),
            row(4, 3, 2, 5, "a b c d e", 9.0),
            row(5, 3, 2, 5, "a b c d e", 8.0),
            row(6, 3, 2, 5, "a b c d e", 8.0),
        ];
        let mut r: Vec<Ranked> = rows.iter().map(Ranked::of).collect();
        let ranking = Ranking::default();
        r.sort_by(|a, b| ranking.compare(a, b));
        let order: Vec<u64> = r.iter().map(|x| x.kc).collect();
        assert_eq!(order, [5, 6, 4, 3, 2, 1]);
    }

    #[test]
    fn counted_ranks_equal_sorted_ranks() {
        // many ties, in every field, and rankings that ignore some fields
        let rows: Vec<KcRow> = (1..=400u64)
            .map(|kc| {
                let mut r = row(
                    kc,
                    (kc * 7 % 4) as u32,
                    (kc * 11 % 3) as u32,
                    (kc % 3) as u8 + 4,
                    ["a b", "a b c", "a"][(kc * 5 % 3) as usize],
                    [1.5, 2.0, 1.5, 3.25][(kc * 13 % 4) as usize],
                );
                r.total_collision_free = kc * 17 % 5;
                r.min_torque_ok = Some((kc * 3 % 2) as u32);
                r
            })
            .collect();
        for ranking in [
            Ranking::default(),
            Ranking::with_static_torque(),
            "mass".parse().unwrap(),
            "total-free,modules".parse().unwrap(),
        ] {
            let mut sorted: Vec<Ranked> = rows.iter().map(Ranked::of).collect();
            sorted.sort_by(|a, b| ranking.compare(a, b));
            let mut expected = vec![0u64; rows.len()];
            for (i, k) in sorted.iter().enumerate() {
                expected[(k.kc - 1) as usize] = i as u64 + 1;
            }
            let mut counter = RankCounter::new(&ranking);
            for r in &rows {
                counter.count(&Ranked::of(r));
            }
            counter.settle();
            let got: Vec<u64> = rows
                .iter()
                .map(|r| counter.next_rank(&Ranked::of(r)))
                .collect();
            assert_eq!(got, expected, "{ranking}");
        }
    }

    #[test]
    fn rank_orders_parse_and_print() {
        let r: Ranking = "mass, reached".parse().unwrap();
        assert_eq!(r.0, [RankKey::Mass, RankKey::Reached]);
        assert_eq!(
            Ranking::default().to_string(),
            "reached,min-free,dof,modules,mass"
        );
        assert!(
            "reach"
                .parse::<Ranking>()
                .unwrap_err()
                .to_string()
                .contains("unknown key `reach`")
        );
        assert!(
            "dof,dof"
                .parse::<Ranking>()
                .unwrap_err()
                .to_string()
                .contains("twice")
        );
    }
}
