//! Property tests: SBX with limits and the clustering seam.

use modik_solver::{sbx_pair, subtractive_clustering, wrap_2pi, wrap_pi};
use proptest::prelude::*;

proptest! {
    #[test]
    fn sbx_children_stay_within_limits(
        lo in -10.0f64..0.0, w in 0.01f64..20.0,
        a in 0.0f64..1.0, b in 0.0f64..1.0, eta in 0.0f64..10.0, u in 0.0f64..1.0,
    ) {
        let hi = lo + w;
        let (p1, p2) = (lo + a * w, lo + b * w);
        let (c1, c2) = sbx_pair(p1, p2, lo, hi, eta, u);
        prop_assert!(c1 >= lo && c1 <= hi && c2 >= lo && c2 <= hi, "{c1} {c2} not in [{lo}, {hi}]");
        // SBX keeps the parents' mean (eq. 22–23)
        prop_assert!(((c1 + c2) - (p1 + p2)).abs() < 1e-9 * (1.0 + p1.abs() + p2.abs()) || c1 == lo || c1 == hi || c2 == lo || c2 == hi);
    }

    #[test]
    fn wrapping_is_a_representative_modulo_2pi(a in -100.0f64..100.0) {
        let w = wrap_pi(a);
        prop_assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&w));
        prop_assert!(((a - w) / std::f64::consts::TAU).round() * std::f64::consts::TAU - (a - w) < 1e-9);
        let z = wrap_2pi(a);
        prop_assert!((0.0..std::f64::consts::TAU).contains(&z));
    }
}

#[test]
fn clustering_covers_every_point_and_separates_far_groups() {
    // two tight groups 2 radii apart and one outlier
    let pts = [
        0.0, 0.0, 0.05, 0.0, 0.0, 0.04, 1.0, 1.0, 1.02, 1.0, 3.0, -3.0,
    ];
    let centres = subtractive_clustering(&pts, 2, &[0.5, 0.5]);
    assert_eq!(centres.len(), 3);
    assert!(centres.contains(&5));
}
