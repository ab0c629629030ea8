//! Preference sets against independent references: the lattice count from
//! Pascal's triangle and a brute-force enumeration, simplex membership,
//! seeded reproducibility, spacing compared with the Das–Dennis lattice and
//! with random points, and the Dirichlet(1) marginal law Beta(1, m−1).

use std::collections::BTreeSet;

use d3po_train::eval::MetricError;
use d3po_train::eval::weights::{
    PreferenceSet, das_dennis, das_dennis_count, dirichlet_weights, energy_weights,
};

/// C(n, k) from Pascal's triangle (additions only, independent of the
/// library's multiplicative formula).
fn binomial(n: usize, k: usize) -> usize {
    let mut row = vec![1usize];
    for _ in 0..n {
        let mut next = vec![1usize; row.len() + 1];
        for i in 1..row.len() {
            next[i] = row[i - 1] + row[i];
        }
        row = next;
    }
    row[k]
}

/// Minimum pairwise distance of pymoo 0.6.2's
/// `get_reference_directions("energy", d, n, seed=42)`, recorded here
/// (`scipy.spatial.distance.pdist(w).min()`): the quality our
/// re-implementation must reach (the random streams differ, so the points do).
const PYMOO_3D_91: f64 = 0.1129;
const PYMOO_9D_100: f64 = 0.4400;

fn on_simplex(w: &[f64]) -> bool {
    w.iter().all(|&x| (0.0..=1.0).contains(&x)) && (w.iter().sum::<f64>() - 1.0).abs() < 1e-12
}

fn min_pairwise_distance(points: &[Vec<f64>]) -> f64 {
    let mut best = f64::INFINITY;
    for i in 0..points.len() {
        for j in i + 1..points.len() {
            let d: f64 = points[i]
                .iter()
                .zip(&points[j])
                .map(|(a, b)| (a - b) * (a - b))
                .sum();
            best = best.min(d.sqrt());
        }
    }
    best
}

/// Nearest-neighbour distance of every point.
fn nearest_neighbour(points: &[Vec<f64>]) -> Vec<f64> {
    (0..points.len())
        .map(|i| {
            (0..points.len())
                .filter(|&j| j != i)
                .map(|j| {
                    points[i]
                        .iter()
                        .zip(&points[j])
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                        .sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

#[test]
fn das_dennis_count_is_the_binomial() {
    for m in 1..=9 {
        for h in 0..=12 {
            assert_eq!(
                das_dennis_count(m, h),
                Some(binomial(h + m - 1, m - 1)),
                "m {m} h {h}"
            );
        }
    }
    // Values everyone quotes: pymoo's 3-objective, 12-partition set has 91.
    assert_eq!(das_dennis_count(3, 12), Some(91));
    assert_eq!(das_dennis_count(9, 3), Some(165));
    assert_eq!(das_dennis_count(usize::MAX, 2), None);
}

#[test]
fn das_dennis_is_exactly_the_simplex_lattice() {
    for (m, h) in [(2, 1), (2, 7), (3, 12), (4, 5), (6, 3), (9, 2)] {
        let lattice = das_dennis(m, h).unwrap();
        assert_eq!(lattice.len(), binomial(h + m - 1, m - 1), "m {m} h {h}");
        // Brute force: every k ∈ {0..h}^m with Σk = h, by counting in base h+1.
        let mut expected = BTreeSet::new();
        let total = (h + 1).pow(m as u32);
        for code in 0..total {
            let mut c = code;
            let k: Vec<usize> = (0..m)
                .map(|_| {
                    let d = c % (h + 1);
                    c /= h + 1;
                    d
                })
                .collect();
            if k.iter().sum::<usize>() == h {
                expected.insert(k);
            }
        }
        let got: BTreeSet<Vec<usize>> = lattice
            .iter()
            .map(|w| {
                assert!(on_simplex(w), "{w:?}");
                w.iter()
                    .map(|&x| {
                        let k = (x * h as f64).round();
                        assert!((x * h as f64 - k).abs() < 1e-9, "{x} is not k/{h}");
                        k as usize
                    })
                    .collect()
            })
            .collect();
        assert_eq!(got.len(), lattice.len(), "duplicates for m {m} h {h}");
        assert_eq!(got, expected, "m {m} h {h}");
    }
    // h = 0 is the centroid (pymoo's convention).
    assert_eq!(das_dennis(4, 0).unwrap(), vec![vec![0.25; 4]]);
}

#[test]
fn das_dennis_refuses_huge_lattices_and_bad_dims() {
    assert!(matches!(
        das_dennis(9, 1000),
        Err(MetricError::InvalidArgument(_))
    ));
    assert!(matches!(
        das_dennis(0, 3),
        Err(MetricError::ZeroDimension { .. })
    ));
}

#[test]
fn energy_weights_are_on_the_simplex_reproducible_and_well_spaced() {
    // 91 points in 3-d: the Das–Dennis lattice with h = 12 has exactly that
    // many, with minimum distance √2/12 ≈ 0.118 (the best a lattice gives).
    let a = energy_weights(3, 91, 42).unwrap();
    let b = energy_weights(3, 91, 42).unwrap();
    let c = energy_weights(3, 91, 7).unwrap();
    assert_eq!(a.len(), 91);
    assert_eq!(a, b, "same seed, same weights (bit for bit)");
    assert_ne!(a, c, "another seed gives another set");
    assert!(a.iter().all(|w| on_simplex(w)));
    // Every corner of the simplex is kept (energy sets include the extremes).
    for k in 0..3 {
        let corner: Vec<f64> = (0..3).map(|j| if j == k { 1.0 } else { 0.0 }).collect();
        assert!(
            a.iter()
                .any(|w| w.iter().zip(&corner).all(|(x, y)| (x - y).abs() < 1e-9)),
            "corner {k} missing"
        );
    }
    let lattice = min_pairwise_distance(&das_dennis(3, 12).unwrap());
    let energy = min_pairwise_distance(&a);
    let random = min_pairwise_distance(&dirichlet_weights(3, 91, 42).unwrap());
    eprintln!(
        "3-d, 91 points: min distance lattice {lattice:.4}, energy {energy:.4}, pymoo {PYMOO_3D_91:.4}, dirichlet {random:.4}"
    );
    assert!(
        energy > 0.85 * PYMOO_3D_91,
        "energy {energy} vs pymoo {PYMOO_3D_91}"
    );
    assert!(
        energy > 0.8 * lattice,
        "energy {energy} vs lattice {lattice}"
    );
    assert!(energy > 3.0 * random, "energy {energy} vs random {random}");
    // Evenness: nearest-neighbour distances vary little.
    let nn = nearest_neighbour(&a);
    let (lo, hi) = (
        nn.iter().cloned().fold(f64::INFINITY, f64::min),
        nn.iter().cloned().fold(0.0, f64::max),
    );
    eprintln!("3-d, 91 points: energy nearest-neighbour distance {lo:.4}..{hi:.4}");
    assert!(hi / lo < 1.5, "nearest-neighbour spread {lo}..{hi}");
}

#[test]
fn energy_weights_in_nine_dimensions() {
    // The default EU set for Building-9d: 100 weights in 9-d. No lattice
    // has 100 points there (h = 2 gives 45, h = 3 gives 165), so compare with
    // both neighbours and with random points.
    let w = energy_weights(9, 100, 42).unwrap();
    assert_eq!(w.len(), 100);
    assert!(w.iter().all(|x| on_simplex(x)));
    assert_eq!(w, energy_weights(9, 100, 42).unwrap());
    let energy = min_pairwise_distance(&w);
    let h3 = min_pairwise_distance(&das_dennis(9, 3).unwrap());
    let random = min_pairwise_distance(&dirichlet_weights(9, 100, 42).unwrap());
    eprintln!(
        "9-d, 100 points: min distance energy {energy:.4}; pymoo {PYMOO_9D_100:.4}; lattice h=3 (165 pts) {h3:.4}; dirichlet {random:.4}"
    );
    assert!(
        energy > 0.95 * PYMOO_9D_100,
        "energy {energy} vs pymoo {PYMOO_9D_100}"
    );
    assert!(energy > 0.9 * h3, "energy {energy} vs h=3 lattice {h3}");
    assert!(energy > 4.0 * random, "energy {energy} vs random {random}");
}

#[test]
fn energy_weights_in_two_dimensions_are_evenly_spaced() {
    // 100 points on a segment of length √2: the best spacing is √2/99.
    let w = energy_weights(2, 100, 42).unwrap();
    let ideal = 2f64.sqrt() / 99.0;
    let nn = nearest_neighbour(&w);
    let (lo, hi) = (
        nn.iter().cloned().fold(f64::INFINITY, f64::min),
        nn.iter().cloned().fold(0.0, f64::max),
    );
    eprintln!("2-d, 100 points: nearest-neighbour {lo:.5}..{hi:.5}, ideal {ideal:.5}");
    assert!(
        lo > 0.9 * ideal && hi < 1.1 * ideal,
        "{lo}..{hi} vs {ideal}"
    );
}

#[test]
fn small_energy_sets() {
    assert_eq!(energy_weights(1, 5, 0).unwrap(), vec![vec![1.0]]);
    assert_eq!(energy_weights(3, 1, 0).unwrap(), vec![vec![1.0 / 3.0; 3]]);
    // Two weights in 2-d: the two extremes, as far apart as possible.
    let two = energy_weights(2, 2, 42).unwrap();
    assert_eq!(two.len(), 2);
    assert!(min_pairwise_distance(&two) > 2f64.sqrt() - 1e-6, "{two:?}");
    assert!(matches!(
        energy_weights(3, 10_001, 0),
        Err(MetricError::InvalidArgument(_))
    ));
    // A huge count is refused before anything is allocated.
    assert!(matches!(
        dirichlet_weights(3, usize::MAX, 0),
        Err(MetricError::InvalidArgument(_))
    ));
    assert!(matches!(
        energy_weights(3, 0, 0),
        Err(MetricError::InvalidArgument(_))
    ));
    assert!(matches!(
        energy_weights(0, 3, 0),
        Err(MetricError::ZeroDimension { .. })
    ));
}

#[test]
fn dirichlet_is_uniform_on_the_simplex() {
    let m = 4;
    let n = 20_000;
    let w = dirichlet_weights(m, n, 123).unwrap();
    assert_eq!(w, dirichlet_weights(m, n, 123).unwrap());
    assert_ne!(w, dirichlet_weights(m, n, 124).unwrap());
    assert!(w.iter().all(|x| on_simplex(x)));
    // Dirichlet(1,…,1): each coordinate ~ Beta(1, m−1): mean 1/m, variance
    // (m−1)/(m²(m+1)) = 3/80, and P(wⱼ > x) = (1−x)^{m−1}.
    let sd_mean = (3.0 / 80.0 / n as f64).sqrt();
    for j in 0..m {
        let mean = w.iter().map(|x| x[j]).sum::<f64>() / n as f64;
        assert!(
            (mean - 0.25).abs() < 5.0 * sd_mean,
            "coordinate {j}: mean {mean}"
        );
        for x in [0.1, 0.3, 0.5, 0.7] {
            let p = (1.0f64 - x).powi(m as i32 - 1);
            let freq = w.iter().filter(|v| v[j] > x).count() as f64 / n as f64;
            let sd = (p * (1.0 - p) / n as f64).sqrt();
            assert!(
                (freq - p).abs() < 5.0 * sd,
                "coordinate {j}: P(w > {x}) = {freq}, expected {p}"
            );
        }
    }
}

#[test]
fn preference_sets_generate_what_they_name() {
    assert_eq!(
        PreferenceSet::DasDennis { partitions: 4 }
            .generate(3)
            .unwrap(),
        das_dennis(3, 4).unwrap()
    );
    assert_eq!(
        PreferenceSet::Dirichlet { count: 10, seed: 5 }
            .generate(3)
            .unwrap(),
        dirichlet_weights(3, 10, 5).unwrap()
    );
    assert_eq!(
        PreferenceSet::Energy { count: 10, seed: 5 }
            .generate(3)
            .unwrap(),
        energy_weights(3, 10, 5).unwrap()
    );
    // Reports record the set by name.
    let json = serde_json::to_string(&PreferenceSet::Energy {
        count: 100,
        seed: 42,
    })
    .unwrap();
    assert_eq!(json, r#"{"kind":"energy","count":100,"seed":42}"#);
}

/// A stop request ends an energy-set computation (minutes for thousands of
/// weights) at its next iteration, and caches nothing: the same set asked
/// for again afterwards is the full one.
#[test]
fn an_energy_set_computation_stops_when_asked() {
    use d3po_train::eval::weights::energy_weights_until;
    let asked = std::cell::Cell::new(0);
    let stop = || {
        asked.set(asked.get() + 1);
        asked.get() > 20
    };
    assert_eq!(
        energy_weights_until(3, 60, 9_191, &stop),
        Err(MetricError::Stopped)
    );
    assert_eq!(asked.get(), 21, "asked once per iteration until it stopped");
    let full = energy_weights_until(3, 60, 9_191, &|| false).unwrap();
    assert_eq!(full.len(), 60);
    assert_eq!(full, energy_weights(3, 60, 9_191).unwrap());
}
