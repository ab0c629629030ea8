//! Hypervolume against independent references: hand-computed values,
//! brute-force inclusion–exclusion, and counting unit cells of a grid.

use d3po_train::eval::MetricError;
use d3po_train::eval::hypervolume::{
    ExactAlgorithm, HvMethod, HvOptions, HvStrategy, exact_work, hypervolume,
    hypervolume_monte_carlo, hypervolume_with,
};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Σ over non-empty subsets S of (−1)^{|S|+1} λ([r, min S]): the textbook
/// inclusion–exclusion formula (exponential; n ≤ 10).
fn inclusion_exclusion(points: &[Vec<f64>], r: &[f64]) -> f64 {
    let n = points.len();
    let mut total = 0.0;
    for mask in 1u32..(1 << n) {
        let mut corner: Vec<f64> = vec![f64::INFINITY; r.len()];
        for (i, p) in points.iter().enumerate() {
            if mask & (1 << i) != 0 {
                corner.iter_mut().zip(p).for_each(|(c, x)| *c = c.min(*x));
            }
        }
        let vol: f64 = corner
            .iter()
            .zip(r)
            .map(|(c, ri)| (c - ri).max(0.0))
            .product();
        let sign = if mask.count_ones() % 2 == 1 {
            1.0
        } else {
            -1.0
        };
        total += sign * vol;
    }
    total
}

/// Number of unit cells `[c, c+1]^d`, `0 ≤ c < side`, whose upper corner is
/// weakly dominated by some point (reference at the origin, integer points).
fn grid_count(points: &[Vec<f64>], d: usize, side: usize) -> f64 {
    let cells = side.pow(d as u32);
    let mut count = 0;
    let mut corner = vec![0.0; d];
    for cell in 0..cells {
        let mut c = cell;
        for x in corner.iter_mut() {
            *x = (c % side) as f64 + 1.0;
            c /= side;
        }
        if points
            .iter()
            .any(|p| p.iter().zip(&corner).all(|(a, b)| a >= b))
        {
            count += 1;
        }
    }
    count as f64
}

/// Exact union volume by coordinate compression: the distinct coordinates
/// cut each axis into intervals, and a cell of the resulting grid is inside
/// the union iff its upper corner is weakly dominated by some point
/// (reference at the origin, positive points). Independent of every sweep;
/// O(nᵈ⁺¹), so small n only.
fn compressed_grid_volume(points: &[Vec<f64>], d: usize) -> f64 {
    let axes: Vec<Vec<f64>> = (0..d)
        .map(|k| {
            let mut a: Vec<f64> = points.iter().map(|p| p[k]).collect();
            a.push(0.0);
            a.sort_by(f64::total_cmp);
            a.dedup();
            a
        })
        .collect();
    let sizes: Vec<usize> = axes.iter().map(|a| a.len() - 1).collect();
    let cells: usize = sizes.iter().product();
    let mut volume = 0.0;
    let mut corner = vec![0.0; d];
    for cell in 0..cells {
        let (mut c, mut size) = (cell, 1.0);
        for k in 0..d {
            let i = c % sizes[k];
            c /= sizes[k];
            corner[k] = axes[k][i + 1];
            size *= axes[k][i + 1] - axes[k][i];
        }
        if points
            .iter()
            .any(|p| p.iter().zip(&corner).all(|(a, b)| a >= b))
        {
            volume += size;
        }
    }
    volume
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs())
}

/// `n` points on the positive unit sphere (|N(0, I)| normalised): mutually
/// non-dominated, the benchmarks' front.
fn sphere_front(rng: &mut ChaCha8Rng, n: usize, d: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|_| {
            let v: Vec<f64> = (0..d)
                .map(|_| {
                    let (u1, u2) = (1.0 - rng.random::<f64>(), rng.random::<f64>());
                    ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()).abs()
                })
                .collect();
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            v.iter().map(|x| x / norm).collect()
        })
        .collect()
}

fn random_front(rng: &mut ChaCha8Rng, n: usize, d: usize, lo: f64, hi: f64) -> Vec<Vec<f64>> {
    (0..n)
        .map(|_| (0..d).map(|_| rng.random_range(lo..hi)).collect())
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn hand_computed_2d() {
    let front = [[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]];
    assert_eq!(hypervolume(&front, &[0.0, 0.0]).unwrap(), 6.0);
    // Shifted reference: boxes 2×4, 3×3, 4×2 → union 2·4 + 1·3 + 1·2 = 13.
    assert_eq!(hypervolume(&front, &[-1.0, -1.0]).unwrap(), 13.0);
    // One point, negative reference.
    assert_eq!(hypervolume(&[[0.0, 0.0]], &[-1.0, -2.0]).unwrap(), 2.0);
}

#[test]
fn hand_computed_3d() {
    let unit = [[1.0, 1.0, 1.0]];
    assert_eq!(hypervolume(&unit, &[0.0; 3]).unwrap(), 1.0);
    // Three 2×1×1 bars through a common unit cube: 3·2 − 3·1 + 1 = 4.
    let bars = [[2.0, 1.0, 1.0], [1.0, 2.0, 1.0], [1.0, 1.0, 2.0]];
    assert_eq!(hypervolume(&bars, &[0.0; 3]).unwrap(), 4.0);
    // A staircase: boxes 3×1×1, 2×2×1 … computed by slabs: z∈(0,1]: area of
    // {(3,1),(2,2),(1,3)} = 6; z∈(1,2]: {(1,1)} = 1 → 7.
    let stair = [
        [3.0, 1.0, 1.0],
        [2.0, 2.0, 1.0],
        [1.0, 3.0, 1.0],
        [1.0, 1.0, 2.0],
    ];
    assert_eq!(hypervolume(&stair, &[0.0; 3]).unwrap(), 7.0);
}

#[test]
fn points_not_strictly_beyond_the_reference_add_nothing() {
    // (5, −1) is below the reference in y; (0, 7) sits on it in x.
    let front = [[3.0, 3.0], [5.0, -1.0], [0.0, 7.0]];
    assert_eq!(hypervolume(&front, &[0.0, 0.0]).unwrap(), 9.0);
    let only_outside = [[-1.0, 4.0, 4.0, 4.0]];
    assert_eq!(hypervolume(&only_outside, &[0.0; 4]).unwrap(), 0.0);
}

#[test]
fn empty_front_is_zero() {
    let empty: [[f64; 3]; 0] = [];
    assert_eq!(hypervolume(&empty, &[0.0; 3]).unwrap(), 0.0);
}

#[test]
fn wrong_reference_length_and_nan_are_errors() {
    let front = [[1.0, 2.0], [2.0, 1.0]];
    assert!(matches!(
        hypervolume(&front, &[0.0, 0.0, 0.0]),
        Err(MetricError::DimensionMismatch {
            expected: 3,
            found: 2,
            index: 0,
            ..
        })
    ));
    assert!(matches!(
        hypervolume(&[[1.0, f64::NAN]], &[0.0, 0.0]),
        Err(MetricError::NonFinite {
            index: 0,
            coordinate: 1,
            ..
        })
    ));
    assert!(matches!(
        hypervolume(&front, &[f64::NAN, 0.0]),
        Err(MetricError::NonFinite { .. })
    ));
    let none: [[f64; 0]; 0] = [];
    assert!(matches!(
        hypervolume(&none, &[]),
        Err(MetricError::ZeroDimension { .. })
    ));
}

#[test]
fn small_random_fronts_match_inclusion_exclusion() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for d in 2..=5 {
        for n in 1..=8 {
            for _ in 0..20 {
                let front = random_front(&mut rng, n, d, -1.0, 3.0);
                let r: Vec<f64> = (0..d).map(|_| rng.random_range(-1.5..0.0)).collect();
                let got = hypervolume(&front, &r).unwrap();
                let want = inclusion_exclusion(&front, &r);
                assert!(close(got, want), "d={d} n={n}: {got} vs {want}");
            }
        }
    }
}

#[test]
fn integer_fronts_match_grid_counting() {
    // Ties and duplicates are frequent on a small grid; n goes well beyond
    // what inclusion–exclusion can check, exercising WFG's recursion.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for (d, side, max_n) in [(2, 12, 60), (3, 8, 60), (4, 6, 40), (5, 5, 30)] {
        for n in [1, 2, 3, 5, 10, max_n] {
            for _ in 0..5 {
                let front: Vec<Vec<f64>> = (0..n)
                    .map(|_| (0..d).map(|_| rng.random_range(0..=side) as f64).collect())
                    .collect();
                let got = hypervolume(&front, &vec![0.0; d]).unwrap();
                assert_eq!(got, grid_count(&front, d, side), "d={d} n={n}");
            }
        }
    }
}

#[test]
fn invariant_under_order_and_dominated_points() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for d in 2..=6 {
        let mut front = random_front(&mut rng, 25, d, 1.0, 10.0);
        let r = vec![0.0; d];
        let base = hypervolume(&front, &r).unwrap();
        front.shuffle(&mut rng);
        assert!(
            close(hypervolume(&front, &r).unwrap(), base),
            "order, d={d}"
        );
        // Dominated copies (each coordinate shrunk) and exact duplicates.
        let extra: Vec<Vec<f64>> = front
            .iter()
            .take(10)
            .map(|p| p.iter().map(|x| x * rng.random_range(0.3..1.0)).collect())
            .collect();
        front.extend(extra);
        front.extend(front[..5].to_vec());
        front.shuffle(&mut rng);
        assert!(
            close(hypervolume(&front, &r).unwrap(), base),
            "dominated, d={d}"
        );
    }
}

#[test]
fn one_dimension_is_the_largest_gain() {
    assert_eq!(hypervolume(&[[2.0], [5.0], [-3.0]], &[1.0]).unwrap(), 4.0);
}

#[test]
fn threads_do_not_change_the_value() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let front = random_front(&mut rng, 60, 6, 1.0, 10.0);
    let r = vec![0.0; 6];
    let one = hypervolume(&front, &r).unwrap();
    let opts = HvOptions {
        strategy: HvStrategy::Exact,
        threads: 2,
        ..HvOptions::default()
    };
    let two = hypervolume_with(&front, &r, &opts).unwrap();
    assert_eq!(two.value, one);
    assert_eq!(
        two.method,
        HvMethod::Exact {
            algorithm: ExactAlgorithm::Wfg
        }
    );
}

#[test]
fn monte_carlo_interval_covers_the_exact_value() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for d in [2, 4, 6] {
        let front = random_front(&mut rng, 30, d, 1.0, 10.0);
        let r = vec![0.0; d];
        let exact = hypervolume(&front, &r).unwrap();
        let mut covered = 0;
        for seed in 0..20 {
            let est = hypervolume_monte_carlo(&front, &r, 20_000, seed).unwrap();
            let HvMethod::MonteCarlo { ci95, samples, .. } = est.method else {
                panic!("not labelled Monte-Carlo")
            };
            assert_eq!(samples, 20_000);
            assert!(ci95[0] <= est.value && est.value <= ci95[1]);
            covered += usize::from(ci95[0] <= exact && exact <= ci95[1]);
        }
        // A calibrated 95% interval misses about 1 in 20; 16 of 20 leaves
        // room for chance but fails a badly calibrated or biased estimate.
        assert!(
            covered >= 16,
            "d={d}: exact value covered {covered}/20 times"
        );
    }
}

#[test]
fn monte_carlo_is_reproducible_and_seeded() {
    let front = [[1.0, 3.0, 2.0], [2.0, 2.0, 2.0], [3.0, 1.0, 1.0]];
    let a = hypervolume_monte_carlo(&front, &[0.0; 3], 5000, 1).unwrap();
    let b = hypervolume_monte_carlo(&front, &[0.0; 3], 5000, 1).unwrap();
    let c = hypervolume_monte_carlo(&front, &[0.0; 3], 5000, 2).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.value, c.value);
    assert!(hypervolume_monte_carlo(&front, &[0.0; 3], 0, 1).is_err());
}

#[test]
fn auto_falls_back_to_monte_carlo_when_the_budget_runs_out() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let front = random_front(&mut rng, 80, 6, 1.0, 10.0);
    let r = vec![0.0; 6];
    let tight = HvOptions {
        strategy: HvStrategy::Auto { work_budget: 10 },
        samples: 10_000,
        ..HvOptions::default()
    };
    let est = hypervolume_with(&front, &r, &tight).unwrap();
    assert!(!est.is_exact());
    let HvMethod::MonteCarlo { reason, .. } = &est.method else {
        unreachable!()
    };
    assert!(reason.contains("budget"), "{reason}");
    let generous = HvOptions {
        strategy: HvStrategy::Auto {
            work_budget: u64::MAX,
        },
        ..tight
    };
    let exact = hypervolume_with(&front, &r, &generous).unwrap();
    assert!(exact.is_exact());
    assert_eq!(exact.value, hypervolume(&front, &r).unwrap());
}

/// `n` points on the unit simplex (Dirichlet(1): normalised exponentials),
/// so no point dominates another: the worst case for a filter or a
/// dominance check that scans the kept points.
fn simplex_front(rng: &mut ChaCha8Rng, n: usize, d: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|_| {
            let e: Vec<f64> = (0..d).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
            let s: f64 = e.iter().sum();
            e.iter().map(|x| x / s).collect()
        })
        .collect()
}

#[test]
fn monte_carlo_is_within_four_sigma_of_the_exact_value_on_large_fronts() {
    // Exact is cheap in 2-d and 3-d at any size, and in 4-d for a few
    // hundred points: the estimate must land within 4 binomial standard
    // deviations of it (a 1-in-15 000 event per case if unbiased; seeded,
    // so the test is stable), and its 95% interval must be ±1.96σ wide.
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let samples = 200_000u64;
    for (d, n) in [(2, 100_000), (3, 100_000), (3, 2_000), (4, 300), (5, 60)] {
        let front = simplex_front(&mut rng, n, d);
        let r = vec![0.0; d];
        let exact = hypervolume(&front, &r).unwrap();
        let upper: Vec<f64> = (0..d)
            .map(|k| front.iter().map(|p| p[k]).fold(0.0, f64::max))
            .collect();
        let box_vol: f64 = upper.iter().product();
        let p = exact / box_vol;
        let sigma = box_vol * (p * (1.0 - p) / samples as f64).sqrt();
        let est = hypervolume_monte_carlo(&front, &r, samples, 5).unwrap();
        let HvMethod::MonteCarlo { ci95, .. } = est.method else {
            panic!("not labelled Monte-Carlo")
        };
        assert!(
            (est.value - exact).abs() <= 4.0 * sigma,
            "d={d} n={n}: estimate {} vs exact {exact}, σ {sigma}",
            est.value
        );
        let half = (ci95[1] - ci95[0]) / 2.0;
        assert!(
            (half / (1.96 * sigma) - 1.0).abs() < 0.05,
            "d={d} n={n}: interval half-width {half}, 1.96σ = {}",
            1.96 * sigma
        );
        assert!(ci95[0] <= est.value && est.value <= ci95[1]);
    }
}

#[test]
fn wfg_work_is_at_least_the_auto_floor() {
    // The rule `auto` uses to skip WFG (d ≥ 5): on n non-dominated points
    // its work counter reaches n(n-1)/2. Checked against the counter itself.
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for (d, n) in [(5, 2), (5, 120), (6, 40), (9, 30)] {
        let front = simplex_front(&mut rng, n, d);
        let floor = (n * (n - 1) / 2) as u64;
        let work = exact_work(&front, &vec![0.0; d]).unwrap();
        assert!(
            work >= floor,
            "d={d} n={n}: work {work} < n(n-1)/2 = {floor}"
        );
    }
}

#[test]
fn auto_skips_exact_when_its_floor_exceeds_the_budget() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let front = simplex_front(&mut rng, 200, 5);
    let r = vec![0.0; 5];
    let floor = 200 * 199 / 2;
    let with_budget = |work_budget| HvOptions {
        strategy: HvStrategy::Auto { work_budget },
        samples: 20_000,
        ..HvOptions::default()
    };
    let skipped = hypervolume_with(&front, &r, &with_budget(floor - 1)).unwrap();
    let HvMethod::MonteCarlo { reason, .. } = &skipped.method else {
        panic!("a budget below n(n-1)/2 must give the estimate")
    };
    assert!(reason.contains("n(n-1)/2 = 19900"), "{reason}");
    // The same estimate as asking for Monte-Carlo directly.
    let asked = hypervolume_monte_carlo(&front, &r, 20_000, 0).unwrap();
    assert_eq!(skipped.value, asked.value);
    // At the floor WFG is tried; it needs more, so it runs out on the way.
    let tried = hypervolume_with(&front, &r, &with_budget(floor)).unwrap();
    let HvMethod::MonteCarlo { reason, .. } = &tried.method else {
        panic!("WFG needs more than the floor here")
    };
    assert!(reason.contains("exceeded"), "{reason}");
    // With its exact work as the budget, the value is exact.
    let work = exact_work(&front, &r).unwrap();
    let exact = hypervolume_with(&front, &r, &with_budget(work)).unwrap();
    assert!(exact.is_exact());
    assert_eq!(exact.value, hypervolume(&front, &r).unwrap());
}

#[test]
fn random_real_fronts_match_the_compressed_grid() {
    // Beyond inclusion–exclusion's reach, with real coordinates and some
    // exact ties (coordinates drawn from a short list half of the time), in
    // the dimensions with dedicated sweeps and the first WFG one.
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let shared = [0.5, 1.0, 1.5, 2.0];
    for (d, max_n) in [(2, 60), (3, 30), (4, 18), (5, 9)] {
        for n in [2, 3, 5, max_n / 2, max_n] {
            for _ in 0..6 {
                let front: Vec<Vec<f64>> = (0..n)
                    .map(|_| {
                        (0..d)
                            .map(|_| {
                                if rng.random_bool(0.5) {
                                    shared[rng.random_range(0..shared.len())]
                                } else {
                                    rng.random_range(0.1..2.0)
                                }
                            })
                            .collect()
                    })
                    .collect();
                let got = hypervolume(&front, &vec![0.0; d]).unwrap();
                let want = compressed_grid_volume(&front, d);
                assert!(rel_close(got, want, 1e-12), "d={d} n={n}: {got} vs {want}");
            }
        }
    }
}

#[test]
fn permuting_the_objectives_does_not_change_the_value() {
    // Each sweep treats its coordinates differently (sort axis, rank axis,
    // clipped axis, slicing axis), so every permutation takes another path.
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for (d, n) in [(3, 300), (4, 200), (5, 60)] {
        let front = sphere_front(&mut rng, n, d);
        let r = vec![0.0; d];
        let base = hypervolume(&front, &r).unwrap();
        let mut perm: Vec<usize> = (0..d).collect();
        for _ in 0..12 {
            perm.shuffle(&mut rng);
            let permuted: Vec<Vec<f64>> = front
                .iter()
                .map(|p| perm.iter().map(|&k| p[k]).collect())
                .collect();
            let v = hypervolume(&permuted, &r).unwrap();
            assert!(rel_close(v, base, 1e-12), "d={d} {perm:?}: {v} vs {base}");
        }
    }
}

#[test]
fn a_constant_objective_scales_the_lower_dimensional_value() {
    // HV_d of points sharing one objective c (reference 0) is c · HV_{d−1}
    // of the others, whichever objective is the constant one: checks the
    // 4-d sweep against the 3-d one and the 3-d against the 2-d, with every
    // tie that a constant column makes.
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    for d in [3, 4, 5] {
        let low = random_front(&mut rng, 150, d - 1, 0.1, 1.0);
        let want = 1.75 * hypervolume(&low, &vec![0.0; d - 1]).unwrap();
        for at in 0..d {
            let lifted: Vec<Vec<f64>> = low
                .iter()
                .map(|p| {
                    let mut q = p.clone();
                    q.insert(at, 1.75);
                    q
                })
                .collect();
            let got = hypervolume(&lifted, &vec![0.0; d]).unwrap();
            assert!(
                rel_close(got, want, 1e-12),
                "d={d}, constant at {at}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn four_d_counts_the_non_dominated_points_it_used() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let mut front = sphere_front(&mut rng, 120, 4);
    let r = vec![0.0; 4];
    let base = hypervolume_with(&front, &r, &HvOptions::default()).unwrap();
    assert_eq!(base.points_used, 120);
    assert_eq!(
        base.method,
        HvMethod::Exact {
            algorithm: ExactAlgorithm::Sweep4d
        }
    );
    // Duplicates, dominated copies and points outside the reference add
    // neither volume nor used points.
    let extra: Vec<Vec<f64>> = front
        .iter()
        .take(30)
        .map(|p| p.iter().map(|x| x * 0.9).collect())
        .collect();
    front.extend(extra);
    front.extend(front[..20].to_vec());
    front.push(vec![2.0, 2.0, 2.0, -1.0]);
    front.shuffle(&mut rng);
    let more = hypervolume_with(&front, &r, &HvOptions::default()).unwrap();
    assert_eq!(more.points_used, 120);
    assert!(rel_close(more.value, base.value, 1e-12));
}

#[test]
fn auto_falls_back_in_4d_when_the_sweep_runs_out() {
    // No floor in 4-d: the sweep starts and its counter runs out.
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let front = sphere_front(&mut rng, 300, 4);
    let r = vec![0.0; 4];
    let work = exact_work(&front, &r).unwrap();
    assert!(work > 300, "work {work}");
    let with_budget = |work_budget| HvOptions {
        strategy: HvStrategy::Auto { work_budget },
        samples: 20_000,
        ..HvOptions::default()
    };
    let est = hypervolume_with(&front, &r, &with_budget(work - 1)).unwrap();
    let HvMethod::MonteCarlo { reason, .. } = &est.method else {
        panic!("a budget below the sweep's work must give the estimate")
    };
    assert!(reason.contains("4-d sweep exceeded"), "{reason}");
    assert_eq!(est.points_used, 300);
    let exact = hypervolume_with(&front, &r, &with_budget(work)).unwrap();
    assert!(exact.is_exact());
    assert_eq!(exact.value, hypervolume(&front, &r).unwrap());
}
