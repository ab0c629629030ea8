//! The small Pareto filter the environments need for their known fronts
//! (the evaluation toolkit has its own, general one; the envs keep theirs so
//! that a front is defined by this module alone).

/// `a` weakly dominates `b` under maximisation: at least as good everywhere.
fn weakly_dominates<const D: usize>(a: &[f64; D], b: &[f64; D]) -> bool {
    a.iter().zip(b).all(|(x, y)| x >= y)
}

/// The non-dominated points (maximisation), in input order, each distinct
/// point once. Quadratic; meant for fronts of at most a few thousand points.
pub(crate) fn non_dominated<const D: usize>(points: &[[f64; D]]) -> Vec<[f64; D]> {
    let mut keep = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let beaten = points.iter().enumerate().any(|(j, q)| {
            // A strictly better point, or an equal one seen earlier.
            j != i && weakly_dominates(q, p) && (q != p || j < i)
        });
        if !beaten {
            keep.push(*p);
        }
    }
    keep
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drops_dominated_and_duplicate_points() {
        let pts = [[1.0, 0.0], [0.0, 1.0], [0.5, 0.5], [0.4, 0.4], [1.0, 0.0]];
        assert_eq!(
            non_dominated(&pts),
            vec![[1.0, 0.0], [0.0, 1.0], [0.5, 0.5]]
        );
    }
}
