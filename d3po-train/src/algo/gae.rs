//! Per-objective generalised advantage estimation (Schulman et al. 2016),
//! one independent GAE recursion per objective on the unweighted rewards.

/// Inputs, all `[T × N × d]` time-major (`t`, then env, then objective)
/// except the flags (`[T × N]`).
pub struct GaeInput<'a> {
    pub rewards: &'a [f32],
    pub values: &'a [f32],
    /// V(s_{t+1}) as the bootstrap target: the next state's value, or the
    /// value of the final observation when the episode was truncated, or 0
    /// when it terminated.
    pub next_values: &'a [f32],
    /// The episode ended after step t (terminated or truncated): the
    /// recursion does not carry across it.
    pub episode_end: &'a [bool],
    pub steps: usize,
    pub envs: usize,
    pub dim: usize,
}

/// Writes the advantages `A` and the returns `G = A + V` (both `[T × N × d]`).
pub fn gae(input: &GaeInput<'_>, gamma: f64, lambda: f64, adv: &mut [f32], ret: &mut [f32]) {
    let (n, d) = (input.envs, input.dim);
    let mut carry = vec![0.0f64; n * d];
    for t in (0..input.steps).rev() {
        for e in 0..n {
            let cont = if input.episode_end[t * n + e] {
                0.0
            } else {
                1.0
            };
            for i in 0..d {
                let k = (t * n + e) * d + i;
                let delta = input.rewards[k] as f64 + gamma * input.next_values[k] as f64
                    - input.values[k] as f64;
                let a = delta + gamma * lambda * cont * carry[e * d + i];
                carry[e * d + i] = a;
                adv[k] = a as f32;
                ret[k] = (a + input.values[k] as f64) as f32;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambda_one_gives_discounted_returns_and_episodes_do_not_leak() {
        // One env, 2 objectives, 4 steps; the episode ends (terminal) after t = 1.
        let rewards = [1.0, 0.0, 2.0, 1.0, 3.0, 0.0, 4.0, 2.0];
        let values = [0.0f32; 8];
        let next_values = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0, 20.0]; // bootstrap at the cut
        let ends = [false, true, false, false];
        let input = GaeInput {
            rewards: &rewards,
            values: &values,
            next_values: &next_values,
            episode_end: &ends,
            steps: 4,
            envs: 1,
            dim: 2,
        };
        let (mut adv, mut ret) = ([0.0f32; 8], [0.0f32; 8]);
        gae(&input, 0.5, 1.0, &mut adv, &mut ret);
        // Episode 1: G0 = 1 + 0.5·2 = 2, G1 = 2 (obj 0); obj 1: 0 + 0.5·1, 1.
        // Episode 2 (truncated by the rollout end, bootstrapped): G3 = 4 + 0.5·10 = 9,
        // G2 = 3 + 0.5·9 = 7.5; obj 1: G3 = 2 + 10 = 12, G2 = 0 + 6 = 6.
        assert_eq!(ret, [2.0, 0.5, 2.0, 1.0, 7.5, 6.0, 9.0, 12.0]);
        assert_eq!(adv, ret, "V = 0");
    }

    #[test]
    fn lambda_zero_is_the_one_step_td_error() {
        let rewards = [1.0f32, 2.0];
        let values = [0.5f32, 0.25];
        let next_values = [0.25f32, 3.0];
        let input = GaeInput {
            rewards: &rewards,
            values: &values,
            next_values: &next_values,
            episode_end: &[false, false],
            steps: 2,
            envs: 1,
            dim: 1,
        };
        let (mut adv, mut ret) = ([0.0f32; 2], [0.0f32; 2]);
        gae(&input, 0.9, 0.0, &mut adv, &mut ret);
        assert!((adv[0] - (1.0 + 0.9 * 0.25 - 0.5)).abs() < 1e-6);
        assert!((adv[1] - (2.0 + 0.9 * 3.0 - 0.25)).abs() < 1e-6);
    }
}
