//! Per-objective generalised advantage estimation (Schulman et al. 2016),
//! one independent GAE recursion per objective on the unweighted rewards.

use super::rows::Rows;

/// Inputs: per-objective rows `[T·N × d]`, time-major (sample `t·N + e`),
/// and one flag per sample.
pub struct GaeInput<'a> {
    pub rewards: &'a Rows,
    pub values: &'a Rows,
    /// V(s_{t+1}) as the bootstrap target: the next state's value, or the
    /// value of the final observation when the episode was truncated, or 0
    /// when it terminated.
    pub next_values: &'a Rows,
    /// The episode ended after step t (terminated or truncated): the
    /// recursion does not carry across it.
    pub episode_end: &'a [bool],
    pub envs: usize,
}

/// Writes the advantages `A` and the returns `G = A + V` (rows like the inputs).
pub fn gae(input: &GaeInput<'_>, gamma: f64, lambda: f64, adv: &mut Rows, ret: &mut Rows) {
    let (n, d) = (input.envs, input.values.width());
    let steps = input.values.len() / n.max(1);
    // A_{t+1} of each env, per objective: the recursion runs backwards in time.
    let mut carry = vec![vec![0.0f64; d]; n];
    for t in (0..steps).rev() {
        for (e, c) in carry.iter_mut().enumerate() {
            let k = t * n + e;
            let cont = if input.episode_end[k] { 0.0 } else { 1.0 };
            let (r, v, v_next) = (
                input.rewards.row(k),
                input.values.row(k),
                input.next_values.row(k),
            );
            let (a_out, g_out) = (adv.row_mut(k), ret.row_mut(k));
            for i in 0..d {
                let delta = r[i] as f64 + gamma * v_next[i] as f64 - v[i] as f64;
                let a = delta + gamma * lambda * cont * c[i];
                c[i] = a;
                a_out[i] = a as f32;
                g_out[i] = (a + v[i] as f64) as f32;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(v: &[f32], d: usize) -> Rows {
        Rows::from_flat(v.to_vec(), d)
    }

    #[test]
    fn lambda_one_gives_discounted_returns_and_episodes_do_not_leak() {
        // One env, 2 objectives, 4 steps; the episode ends (terminal) after t = 1.
        let rewards = rows(&[1.0, 0.0, 2.0, 1.0, 3.0, 0.0, 4.0, 2.0], 2);
        let values = rows(&[0.0; 8], 2);
        let next_values = rows(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0, 20.0], 2); // bootstrap at the cut
        let ends = [false, true, false, false];
        let input = GaeInput {
            rewards: &rewards,
            values: &values,
            next_values: &next_values,
            episode_end: &ends,
            envs: 1,
        };
        let (mut adv, mut ret) = (Rows::zeros(4, 2), Rows::zeros(4, 2));
        gae(&input, 0.5, 1.0, &mut adv, &mut ret);
        // Episode 1: G0 = 1 + 0.5·2 = 2, G1 = 2 (obj 0); obj 1: 0 + 0.5·1, 1.
        // Episode 2 (truncated by the rollout end, bootstrapped): G3 = 4 + 0.5·10 = 9,
        // G2 = 3 + 0.5·9 = 7.5; obj 1: G3 = 2 + 10 = 12, G2 = 0 + 6 = 6.
        assert_eq!(ret.as_slice(), [2.0, 0.5, 2.0, 1.0, 7.5, 6.0, 9.0, 12.0]);
        assert_eq!(adv, ret, "V = 0");
    }

    #[test]
    fn two_envs_keep_their_own_recursions() {
        // Env 0 earns 1 per step, env 1 earns 10; rows interleave t·N + e.
        let rewards = rows(&[1.0, 10.0, 1.0, 10.0], 1);
        let zeros = rows(&[0.0; 4], 1);
        let input = GaeInput {
            rewards: &rewards,
            values: &zeros,
            next_values: &zeros,
            episode_end: &[false; 4],
            envs: 2,
        };
        let (mut adv, mut ret) = (Rows::zeros(4, 1), Rows::zeros(4, 1));
        gae(&input, 0.5, 1.0, &mut adv, &mut ret);
        assert_eq!(ret.as_slice(), [1.5, 15.0, 1.0, 10.0]);
    }

    #[test]
    fn lambda_zero_is_the_one_step_td_error() {
        let rewards = rows(&[1.0, 2.0], 1);
        let values = rows(&[0.5, 0.25], 1);
        let next_values = rows(&[0.25, 3.0], 1);
        let input = GaeInput {
            rewards: &rewards,
            values: &values,
            next_values: &next_values,
            episode_end: &[false, false],
            envs: 1,
        };
        let (mut adv, mut ret) = (Rows::zeros(2, 1), Rows::zeros(2, 1));
        gae(&input, 0.9, 0.0, &mut adv, &mut ret);
        assert!((adv.row(0)[0] - (1.0 + 0.9 * 0.25 - 0.5)).abs() < 1e-6);
        assert!((adv.row(1)[0] - (2.0 + 0.9 * 3.0 - 0.25)).abs() < 1e-6);
    }
}
