//! The true fronts of Deep Sea Treasure and Fruit Tree against closed forms
//! and recorded pymoo values, and the policy-evaluation routine with
//! scripted optimal policies whose fronts are known in advance.

use d3po_train::env::deep_sea_treasure::{CONVEX_FRONT, DstMap, pareto_front as dst_front};
use d3po_train::env::fruit_tree::pareto_front as fruit_front;
use d3po_train::env::{EnvOptions, MoEnv, make};
use d3po_train::eval::hypervolume::{hypervolume, hypervolume_monte_carlo};
use d3po_train::eval::policy_eval::{
    PreferencePolicy, Protocol, ProtocolName, evaluate, evaluate_protocol,
};
use d3po_train::eval::utility::expected_utility;
use d3po_train::eval::weights::{PreferenceSet, das_dennis};

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// HV of a 2-d front w.r.t. `r` by the staircase formula: sort by the first
/// objective ascending; each point adds (x − previous x) · (y − r_y). Valid
/// when the second objective decreases along that order (a true front).
fn staircase_hv(front: &[[f64; 2]], r: [f64; 2]) -> f64 {
    let mut pts = front.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let mut prev = r[0];
    let mut total = 0.0;
    for p in pts {
        total += (p[0] - prev) * (p[1] - r[1]);
        prev = p[0];
    }
    total
}

const DST_REF: [f64; 2] = [0.0, -25.0];

#[test]
fn dst_hypervolume_closed_form_and_pymoo() {
    // Time budgets 25 − steps: 24,22,20,18,17,16,12,11,8,6; treasure gains
    // 0.7,7.5,3.3,2.5,1.1,1.0,3.5,0.7,2.1,1.3:
    // 16.8+165+66+45+18.7+16+42+7.7+16.8+7.8 = 401.8.
    let by_hand = 16.8 + 165.0 + 66.0 + 45.0 + 18.7 + 16.0 + 42.0 + 7.7 + 16.8 + 7.8;
    let hv = hypervolume(&CONVEX_FRONT, &DST_REF).unwrap();
    assert!(rel_close(hv, by_hand, 1e-12), "{hv} vs {by_hand}");
    assert!(rel_close(hv, staircase_hv(&CONVEX_FRONT, DST_REF), 1e-12));
    // pymoo 0.6.2: HV(ref_point=-ref)(-front) = 401.79999999999995.
    assert!(rel_close(hv, 401.8, 1e-12));

    // Discounted front (γ = 0.99): pymoo 0.6.2 gives 360.4009463758157.
    let disc = dst_front(DstMap::Convex, 0.99);
    let hv = hypervolume(&disc, &DST_REF).unwrap();
    assert!(rel_close(hv, staircase_hv(&disc, DST_REF), 1e-12));
    assert!(rel_close(hv, 360.4009463758157, 1e-12), "{hv}");
}

/// `f(w) = max_i (w·tᵢ + (1−w)·yᵢ)` on the DST front (w = treasure weight).
fn dst_utility(w: f64) -> f64 {
    CONVEX_FRONT
        .iter()
        .map(|p| w * p[0] + (1.0 - w) * p[1])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// `∫₀¹ f(w) dw` exactly: f is the upper envelope of lines, linear between
/// consecutive pairwise intersections, so the trapezoid rule on those
/// breakpoints is exact.
fn dst_utility_integral() -> f64 {
    let mut xs = vec![0.0, 1.0];
    for a in &CONVEX_FRONT {
        for b in &CONVEX_FRONT {
            // a_y + w (a_t − a_y) = b_y + w (b_t − b_y)
            let slope = (a[0] - a[1]) - (b[0] - b[1]);
            if slope != 0.0 {
                let w = (b[1] - a[1]) / slope;
                if w > 0.0 && w < 1.0 {
                    xs.push(w);
                }
            }
        }
    }
    xs.sort_by(f64::total_cmp);
    xs.windows(2)
        .map(|s| (s[1] - s[0]) * (dst_utility(s[0]) + dst_utility(s[1])) / 2.0)
        .sum()
}

#[test]
fn dst_expected_utility_by_hand_and_as_an_integral() {
    // Weights (0,1), (½,½), (1,0): best −1 (first treasure); best (t+y)/2 is
    // (15.1−8)/2 = (16.1−9)/2 = 3.55; best t = 23.7 ⇒ EU = 26.25/3 = 8.75.
    let w = das_dennis(2, 2).unwrap();
    assert!(rel_close(
        expected_utility(&CONVEX_FRONT, &w).unwrap(),
        8.75,
        1e-12
    ));
    // The mean over the lattice k/p (p+1 points) is, up to O(p⁻²) kink
    // terms, (p·∫f + (f(0)+f(1))/2)/(p+1).
    let p = 20_000;
    let eu = expected_utility(&CONVEX_FRONT, &das_dennis(2, p).unwrap()).unwrap();
    let integral = dst_utility_integral();
    let predicted =
        (p as f64 * integral + (dst_utility(0.0) + dst_utility(1.0)) / 2.0) / (p as f64 + 1.0);
    eprintln!(
        "DST: ∫ max_v w·v dw = {integral:.9}, EU over {} lattice weights = {eu:.9}",
        p + 1
    );
    assert!((eu - predicted).abs() < 1e-6, "{eu} vs {predicted}");
}

#[test]
fn fruit_tree_hypervolume_matches_pymoo_and_scales_with_gamma() {
    let front = fruit_front(6, 1.0).unwrap();
    assert_eq!(front.len(), 64);
    // pymoo 0.6.2: HV(ref_point=np.zeros(6))(-F) = 12575.873296841832.
    const PYMOO: f64 = 12575.873296841832;
    let hv = hypervolume(&front, &[0.0; 6]).unwrap();
    assert!(rel_close(hv, PYMOO, 1e-10), "{hv}");
    // Discounting every fruit by γ⁵ scales the 6-d volume by γ³⁰
    // (pymoo for γ = 0.95: 2699.2698999371214).
    let disc = fruit_front(6, 0.95).unwrap();
    let hv_disc = hypervolume(&disc, &[0.0; 6]).unwrap();
    assert!(rel_close(hv_disc, PYMOO * 0.95f64.powi(30), 1e-10));
    assert!(rel_close(hv_disc, 2699.2698999371214, 1e-10));
    // The seeded Monte-Carlo estimate's 95% interval covers the exact value.
    let mc = hypervolume_monte_carlo(&front, &[0.0; 6], 200_000, 3).unwrap();
    let d3po_train::eval::HvMethod::MonteCarlo { ci95, .. } = mc.method else {
        panic!("expected a Monte-Carlo result, got {:?}", mc.method);
    };
    assert!(ci95[0] <= hv && hv <= ci95[1], "{ci95:?} vs {hv}");
}

#[test]
fn fruit_tree_expected_utility_on_the_axes_is_the_mean_of_column_maxima() {
    let front = fruit_front(6, 1.0).unwrap();
    let axes: Vec<Vec<f64>> = (0..6)
        .map(|j| (0..6).map(|k| f64::from(u8::from(j == k))).collect())
        .collect();
    let col_max: f64 = (0..6)
        .map(|j| front.iter().map(|f| f[j]).fold(f64::NEG_INFINITY, f64::max))
        .sum::<f64>()
        / 6.0;
    assert!(rel_close(
        expected_utility(&front, &axes).unwrap(),
        col_max,
        1e-12
    ));
}

/// Optimal scripted DST policy: for preference ω, head for the treasure that
/// maximises ω·(its γ-discounted return), going right along the surface and
/// then straight down (the columns above the treasures are open water).
struct DstScripted {
    /// (row, column) of each treasure of `CONVEX_FRONT`.
    cells: [(usize, usize); 10],
    /// Discounted value of each treasure under the protocol's γ.
    values: Vec<[f64; 2]>,
}

impl DstScripted {
    fn new(gamma: f64) -> Self {
        let cells = [
            (1, 0),
            (2, 1),
            (3, 2),
            (4, 3),
            (4, 4),
            (4, 5),
            (7, 6),
            (7, 7),
            (9, 8),
            (10, 9),
        ];
        // Reached in row + column steps: treasure·γ^(n−1), −Σ_{k<n} γ^k.
        let values = CONVEX_FRONT
            .iter()
            .zip(&cells)
            .map(|(p, &(r, c))| {
                let n = (r + c) as i32;
                assert_eq!(-p[1], f64::from(n));
                [
                    p[0] * gamma.powi(n - 1),
                    -(0..n).map(|k| gamma.powi(k)).sum::<f64>(),
                ]
            })
            .collect();
        DstScripted { cells, values }
    }

    fn target(&self, pref: &[f64]) -> usize {
        let u = |i: usize| pref[0] * self.values[i][0] + pref[1] * self.values[i][1];
        (0..10).max_by(|&a, &b| u(a).total_cmp(&u(b))).unwrap_or(0)
    }
}

impl PreferencePolicy for DstScripted {
    fn act(&mut self, obs: &[f64], pref: &[f64], action: &mut [f64]) -> anyhow::Result<()> {
        let (_, col) = self.cells[self.target(pref)];
        // Actions: 0 up, 1 down, 2 left, 3 right.
        action[0] = if (obs[1] as usize) < col { 3.0 } else { 1.0 };
        Ok(())
    }
}

fn make_dst() -> anyhow::Result<Box<dyn MoEnv>> {
    Ok(make("deep-sea-treasure-v0", EnvOptions::new())?)
}

/// Checks a DST report against the scripted policy's known targets.
fn check_dst_report(report: &d3po_train::eval::policy_eval::EvalReport, policy: &DstScripted) {
    let mut expected_front: Vec<[f64; 2]> = Vec::new();
    let mut conditioned = 0.0;
    for (pref, ret) in report.preferences.iter().zip(&report.returns) {
        let want = policy.values[policy.target(pref)];
        // Rewards are float32 in the reference, hence the tolerance.
        assert!(
            rel_close(ret[0], want[0], 1e-6) && rel_close(ret[1], want[1], 1e-9),
            "{ret:?} vs {want:?} for {pref:?}"
        );
        if !expected_front.contains(&want) {
            expected_front.push(want);
        }
        conditioned += pref[0] * want[0] + pref[1] * want[1];
    }
    conditioned /= report.preferences.len() as f64;
    let mut got: Vec<[f64; 2]> = report.front.iter().map(|p| [p[0], p[1]]).collect();
    got.sort_by(|a, b| a[0].total_cmp(&b[0]));
    expected_front.sort_by(|a, b| a[0].total_cmp(&b[0]));
    assert_eq!(
        got.len(),
        expected_front.len(),
        "{got:?} vs {expected_front:?}"
    );
    for (g, e) in got.iter().zip(&expected_front) {
        assert!(rel_close(g[0], e[0], 1e-6) && rel_close(g[1], e[1], 1e-9));
    }
    let hv = staircase_hv(&expected_front, DST_REF);
    assert!(
        rel_close(report.metrics.hv.value, hv, 1e-6),
        "{} vs {hv}",
        report.metrics.hv.value
    );
    assert_eq!(report.metrics.cardinality, expected_front.len());
    assert!(rel_close(report.eu_conditioned, conditioned, 1e-6));
    assert_eq!(report.episodes_cut_by_step_cap, 0);
}

#[test]
fn paper_protocol_on_dst_gives_the_discounted_front() {
    let protocol = Protocol::paper(11);
    let mut policy = DstScripted::new(0.99);
    let report = evaluate_protocol(make_dst, &mut policy, &protocol).unwrap();
    assert_eq!(report.protocol.name, ProtocolName::Paper);
    assert_eq!(report.gamma, 0.99, "the env's App. I γ");
    assert_eq!(
        report.preference_set,
        Some(PreferenceSet::Energy {
            count: 100,
            seed: 42
        })
    );
    assert_eq!(report.preferences.len(), 100);
    assert_eq!(report.episodes_per_preference, 5);
    assert_eq!(report.metrics.ref_point, DST_REF.to_vec());
    check_dst_report(&report, &policy);
    // Linear preferences reach only points on the convex hull of a front;
    // the discounted front of the convex map is convex, and the 100 energy
    // weights are dense enough to make each of the 10 treasures someone's best.
    assert_eq!(report.front.len(), 10, "{:?}", report.front);
    // The protocol and γ are in the JSON report.
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["protocol"]["name"], "paper");
    assert_eq!(json["gamma"], 0.99);
    assert_eq!(json["metrics"]["hv"]["method"]["kind"], "exact");
}

#[test]
fn authors_protocol_on_dst_gives_the_undiscounted_front() {
    let protocol = Protocol::authors(5);
    let mut policy = DstScripted::new(1.0);
    let report = evaluate_protocol(make_dst, &mut policy, &protocol).unwrap();
    assert_eq!(report.protocol.name, ProtocolName::Authors);
    assert_eq!(report.gamma, 1.0);
    assert_eq!(
        report.preference_set,
        Some(PreferenceSet::Dirichlet {
            count: 1024,
            seed: 5
        })
    );
    assert_eq!(report.episodes_per_preference, 1);
    assert_eq!(report.removed_by_crowding_cut, 0);
    check_dst_report(&report, &policy);
    // Undiscounted returns are points of the true front itself.
    for p in &report.front {
        assert!(
            CONVEX_FRONT
                .iter()
                .any(|q| rel_close(p[0], q[0], 1e-6) && p[1] == q[1]),
            "{p:?}"
        );
    }
    assert_eq!(
        serde_json::to_value(&report).unwrap()["protocol"]["name"],
        "authors"
    );
}

#[test]
fn crowding_cut_keeps_the_extremes() {
    let mut protocol = Protocol::authors(5);
    protocol.max_front_points = Some(2);
    let mut policy = DstScripted::new(1.0);
    let full = evaluate_protocol(make_dst, &mut policy, &Protocol::authors(5)).unwrap();
    let cut = evaluate_protocol(make_dst, &mut policy, &protocol).unwrap();
    assert_eq!(cut.front.len(), 2);
    assert_eq!(cut.removed_by_crowding_cut, full.front.len() - 2);
    let first = |f: &[Vec<f64>]| f.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    let last = |f: &[Vec<f64>]| f.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(first(&cut.front), first(&full.front));
    assert_eq!(last(&cut.front), last(&full.front));
}

/// Fruit tree: walk to the leaf maximising ω·fruit (left/right = the bits of
/// the leaf index, most significant first).
struct FruitScripted {
    fruits: Vec<[f64; 6]>,
}

impl FruitScripted {
    fn target(&self, pref: &[f64]) -> usize {
        let u = |i: usize| {
            self.fruits[i]
                .iter()
                .zip(pref)
                .map(|(a, b)| a * b)
                .sum::<f64>()
        };
        (0..self.fruits.len())
            .max_by(|&a, &b| u(a).total_cmp(&u(b)))
            .unwrap_or(0)
    }
}

impl PreferencePolicy for FruitScripted {
    fn act(&mut self, obs: &[f64], pref: &[f64], action: &mut [f64]) -> anyhow::Result<()> {
        let row = obs[0] as usize;
        action[0] = ((self.target(pref) >> (5 - row)) & 1) as f64;
        Ok(())
    }
}

#[test]
fn fruit_tree_scripted_policy_finds_its_leaves() {
    let fruits = fruit_front(6, 1.0).unwrap();
    let mut policy = FruitScripted {
        fruits: fruits.clone(),
    };
    let prefs = PreferenceSet::Dirichlet {
        count: 300,
        seed: 9,
    }
    .generate(6)
    .unwrap();
    let protocol = Protocol::authors(0);
    let make_tree =
        || -> anyhow::Result<Box<dyn MoEnv>> { Ok(make("fruit-tree-v0", EnvOptions::new())?) };
    let report = evaluate(make_tree, &mut policy, &prefs, 1, &protocol).unwrap();
    let mut leaves: Vec<usize> = prefs.iter().map(|w| policy.target(w)).collect();
    for (ret, &leaf) in report.returns.iter().zip(&leaves) {
        for (a, b) in ret.iter().zip(&fruits[leaf]) {
            assert!(rel_close(*a, *b, 1e-6), "{ret:?} vs leaf {leaf}");
        }
    }
    leaves.sort_unstable();
    leaves.dedup();
    assert_eq!(report.front.len(), leaves.len());
    let chosen: Vec<[f64; 6]> = leaves.iter().map(|&l| fruits[l]).collect();
    let hv = hypervolume(&chosen, &[0.0; 6]).unwrap();
    assert!(rel_close(report.metrics.hv.value, hv, 1e-6));
    eprintln!(
        "fruit tree: {} of 64 leaves reached by 300 Dirichlet weights",
        leaves.len()
    );
}
