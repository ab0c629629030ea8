//! EU, SP (both forms), IGD, maximum utility loss, cardinality, the paper's
//! conditioned EU and crowding distance, each against values computed by
//! hand in the comments (formulas: docs/METRICS.md).

use d3po_train::eval::MetricError;
use d3po_train::eval::crowding::{crowding_cut, crowding_distances};
use d3po_train::eval::pareto::pareto_front;
use d3po_train::eval::sparsity::{sparsity_morl, sparsity_paper};
use d3po_train::eval::utility::{
    cardinality, conditioned_utility, expected_utility, igd, maximum_utility_loss,
};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

const AXES_AND_MIDDLE: [[f64; 2]; 3] = [[1.0, 0.0], [0.0, 1.0], [0.5, 0.5]];

#[test]
fn expected_utility_hand_computed() {
    // max w·v over {(1,3),(2,2),(3,1)}: w=(1,0) → 3, w=(0,1) → 3,
    // w=(½,½) → 2 (every point) ⇒ EU = 8/3.
    let front = [[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]];
    assert!(close(
        expected_utility(&front, &AXES_AND_MIDDLE).unwrap(),
        8.0 / 3.0
    ));
    // Negative values: {(−1,−4),(−3,−2)}, w=(¼,¾): −3.25 vs −2.25 → −2.25;
    // w=(1,0): −1 ⇒ EU = (−2.25 − 1)/2.
    let neg = [[-1.0, -4.0], [-3.0, -2.0]];
    let w = [[0.25, 0.75], [1.0, 0.0]];
    assert!(close(expected_utility(&neg, &w).unwrap(), -1.625));
    // Adding a dominated point changes nothing.
    let more = [[1.0, 3.0], [2.0, 2.0], [3.0, 1.0], [0.5, 0.5]];
    assert!(close(
        expected_utility(&more, &AXES_AND_MIDDLE).unwrap(),
        8.0 / 3.0
    ));
}

#[test]
fn expected_utility_rejects_bad_input() {
    let front = [[1.0, 3.0]];
    let none: [[f64; 2]; 0] = [];
    assert_eq!(
        expected_utility(&none, &AXES_AND_MIDDLE),
        Err(MetricError::Empty { what: "front" })
    );
    assert_eq!(
        expected_utility(&front, &none),
        Err(MetricError::Empty { what: "weight set" })
    );
    assert!(matches!(
        expected_utility(&front, &[[1.0, 0.0, 0.0]]),
        Err(MetricError::DimensionMismatch {
            expected: 2,
            found: 3,
            ..
        })
    ));
    assert!(matches!(
        expected_utility(&[[1.0, f64::NAN]], &AXES_AND_MIDDLE),
        Err(MetricError::NonFinite { coordinate: 1, .. })
    ));
}

#[test]
fn sparsity_both_forms_hand_computed() {
    // {(1,3),(2,2),(3,1)}: per objective the sorted gaps are 1,1 → squares
    // 2 + 2 = 4, /(N−1) = 2. Paper: consecutive distances √2, √2 → √2.
    let front = [[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]];
    assert!(close(sparsity_morl(&front).unwrap(), 2.0));
    assert!(close(sparsity_paper(&front).unwrap(), 2f64.sqrt()));

    // Uneven 2-d front {(0,4),(1,3.5),(3,1),(4,0)}:
    // morl: x gaps 1,2,1 → 6; y sorted 0,1,3.5,4 → gaps 1,2.5,0.5 → 7.5; 13.5/3 = 4.5.
    // paper: √1.25 + √10.25 + √2, /3.
    let uneven = [[3.0, 1.0], [0.0, 4.0], [4.0, 0.0], [1.0, 3.5]];
    assert!(close(sparsity_morl(&uneven).unwrap(), 4.5));
    let paper = (1.25f64.sqrt() + 10.25f64.sqrt() + 2f64.sqrt()) / 3.0;
    assert!(close(sparsity_paper(&uneven).unwrap(), paper));

    // 3-d, where per-objective sorting differs from any walk through the
    // points: {(0,0,2),(1,2,0),(2,1,1)}.
    // morl: every objective sorts to 0,1,2 → 2 per objective, 6/2 = 3.
    // paper, lexicographic order (0,0,2),(1,2,0),(2,1,1): distances 3 and √3.
    // (A squared-distance walk would give (9+3)/2 = 6, not 3.)
    let three = [[2.0, 1.0, 1.0], [0.0, 0.0, 2.0], [1.0, 2.0, 0.0]];
    assert!(close(sparsity_morl(&three).unwrap(), 3.0));
    assert!(close(
        sparsity_paper(&three).unwrap(),
        (3.0 + 3f64.sqrt()) / 2.0
    ));
}

#[test]
fn sparsity_small_and_bad_fronts() {
    let none: [[f64; 2]; 0] = [];
    assert_eq!(sparsity_morl(&none).unwrap(), 0.0);
    assert_eq!(sparsity_paper(&none).unwrap(), 0.0);
    assert_eq!(sparsity_morl(&[[5.0, 1.0]]).unwrap(), 0.0);
    assert_eq!(sparsity_paper(&[[5.0, 1.0]]).unwrap(), 0.0);
    // Used as given (morl-baselines does not filter): a duplicate adds a
    // zero gap but raises N − 1. {(0,1),(1,0),(1,0)}: morl (1+1)/2 = 1,
    // paper (√2 + 0)/2.
    let dup = [[0.0, 1.0], [1.0, 0.0], [1.0, 0.0]];
    assert!(close(sparsity_morl(&dup).unwrap(), 1.0));
    assert!(close(sparsity_paper(&dup).unwrap(), 2f64.sqrt() / 2.0));
    let ragged: Vec<Vec<f64>> = vec![vec![1.0, 2.0], vec![3.0]];
    assert!(matches!(
        sparsity_morl(&ragged),
        Err(MetricError::DimensionMismatch { index: 1, .. })
    ));
    assert!(matches!(
        sparsity_paper(&[[1.0, f64::INFINITY], [0.0, 0.0]]),
        Err(MetricError::NonFinite { index: 0, .. })
    ));
}

#[test]
fn igd_against_a_known_front() {
    let known = [[0.0, 1.0], [1.0, 0.0]];
    // Found one of two: distances 0 and √2 → √2/2.
    assert!(close(
        igd(&known, &[[0.0, 1.0]]).unwrap(),
        2f64.sqrt() / 2.0
    ));
    // The midpoint: both at √½.
    assert!(close(igd(&known, &[[0.5, 0.5]]).unwrap(), 0.5f64.sqrt()));
    // Everything found (plus an extra point, which IGD ignores) → 0.
    assert_eq!(
        igd(&known, &[[5.0, 5.0], [1.0, 0.0], [0.0, 1.0]]).unwrap(),
        0.0
    );
    // 3-d: known {(3,0,0),(0,4,0)}, estimate {(0,0,0)} → (3 + 4)/2.
    assert!(close(
        igd(&[[3.0, 0.0, 0.0], [0.0, 4.0, 0.0]], &[[0.0; 3]]).unwrap(),
        3.5
    ));
    let none: [[f64; 2]; 0] = [];
    assert!(matches!(igd(&known, &none), Err(MetricError::Empty { .. })));
    assert!(matches!(igd(&none, &known), Err(MetricError::Empty { .. })));
    assert!(matches!(
        igd(&known, &[[1.0, 2.0, 3.0]]),
        Err(MetricError::DimensionMismatch { .. })
    ));
}

#[test]
fn maximum_utility_loss_against_a_known_front() {
    let known = [[0.0, 1.0], [1.0, 0.0]];
    // Best of the known front per weight: 1, 1, ½; of {(½,½)}: ½, ½, ½.
    // Losses ½, ½, 0 → ½.
    assert!(close(
        maximum_utility_loss(&[[0.5, 0.5]], &known, &AXES_AND_MIDDLE).unwrap(),
        0.5
    ));
    // The known front itself loses nothing.
    assert_eq!(
        maximum_utility_loss(&known, &known, &AXES_AND_MIDDLE).unwrap(),
        0.0
    );
    // A front that beats it everywhere: losses 1−2, 1−2, ½−2 → −1.
    assert!(close(
        maximum_utility_loss(&[[2.0, 2.0]], &known, &AXES_AND_MIDDLE).unwrap(),
        -1.0
    ));
    assert!(matches!(
        maximum_utility_loss(&[[1.0, 1.0, 1.0]], &known, &[[0.2, 0.3, 0.5]]),
        Err(MetricError::DimensionMismatch { .. })
    ));
}

#[test]
fn cardinality_counts_the_filtered_front() {
    // Two dominated points and a duplicate: 6 rows, 3 on the front.
    let rows = [
        [1.0, 3.0],
        [2.0, 2.0],
        [1.0, 1.0],
        [3.0, 1.0],
        [2.0, 2.0],
        [0.0, 3.0],
    ];
    let front = pareto_front(&rows).unwrap();
    assert_eq!(cardinality(&front), 3);
    assert_eq!(front, vec![vec![1.0, 3.0], vec![2.0, 2.0], vec![3.0, 1.0]]);
    assert_eq!(cardinality(&rows), 6);
}

#[test]
fn conditioned_utility_is_the_paper_eu() {
    // Paper App. B: mean of ωᵢ·Gᵢ (own return), here (2 + 3)/2 = 2.5; the
    // morl-baselines EU of the same points and weights takes the best point
    // per weight: (7 + 5)/2 = 6.
    let prefs = [[1.0, 0.0], [0.0, 1.0]];
    let returns = [[2.0, 5.0], [7.0, 3.0]];
    assert!(close(conditioned_utility(&prefs, &returns).unwrap(), 2.5));
    assert!(close(expected_utility(&returns, &prefs).unwrap(), 6.0));
    assert!(matches!(
        conditioned_utility(&prefs, &returns[..1]),
        Err(MetricError::InvalidArgument(_))
    ));
}

#[test]
fn crowding_distance_hand_computed() {
    // {(0,4),(1,3.5),(3,1),(4,0)}, ranges 4 and 4.
    // (1,3.5): x neighbours 0,3 → ¾; y neighbours 1,4 → ¾; mean ¾.
    // (3,1):   x neighbours 1,4 → ¾; y neighbours 0,3.5 → ⅞; mean 13/16.
    let front = [[0.0, 4.0], [1.0, 3.5], [3.0, 1.0], [4.0, 0.0]];
    let d = crowding_distances(&front).unwrap();
    assert_eq!(d[0], f64::INFINITY);
    assert_eq!(d[3], f64::INFINITY);
    assert!(close(d[1], 0.75));
    assert!(close(d[2], 13.0 / 16.0));
    // Cutting to 3 drops the most crowded point, (1,3.5).
    assert_eq!(crowding_cut(&front, 3).unwrap(), vec![0, 2, 3]);
    assert_eq!(crowding_cut(&front, 10).unwrap(), vec![0, 1, 2, 3]);
}
