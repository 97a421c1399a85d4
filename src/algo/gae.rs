//! Generalised advantage estimation (Schulman et al., 2016).

/// Advantages and returns of one episode.
///
/// `values` holds V(s_0..s_T): one more entry than `rewards`, the last being the value of what
/// follows the final step: the state after it for an episode cut by the horizon, the absorbing
/// state's value for a terminated one under absorbing states. With `terminal` (an episode that
/// ended in a terminal state without absorbing states) that value is ignored: nothing follows.
/// The returns are the lambda-returns `G_t = r_t + gamma ((1 - lambda) V_{t+1} + lambda
/// G_{t+1})`, computed as such (so a one-step terminated episode's return is its reward exactly),
/// and the advantages `G_t - V_t`. Returns `(advantages, returns)`.
pub fn gae(
    rewards: &[f32],
    values: &[f32],
    terminal: bool,
    gamma: f32,
    lambda: f32,
) -> (Vec<f32>, Vec<f32>) {
    let n = rewards.len();
    assert_eq!(
        values.len(),
        n + 1,
        "gae needs one value per state including the last"
    );
    let mut ret = vec![0f32; n];
    let after = if terminal { 0.0 } else { values[n] };
    let (mut next_v, mut next_g) = (after, after);
    for t in (0..n).rev() {
        let g = rewards[t] + gamma * ((1.0 - lambda) * next_v + lambda * next_g);
        ret[t] = g;
        (next_v, next_g) = (values[t], g);
    }
    let adv = ret.iter().zip(values).map(|(g, v)| g - v).collect();
    (adv, ret)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_example() {
        // gamma 0.9, lambda 0.5; r = [1, 0, 2], V = [0.5, 1.0, 0.2, 3.0]
        let (adv, ret) = gae(&[1.0, 0.0, 2.0], &[0.5, 1.0, 0.2, 3.0], false, 0.9, 0.5);
        // deltas: 1 + 0.9*1.0 - 0.5 = 1.4; 0 + 0.9*0.2 - 1.0 = -0.82; 2 + 0.9*3.0 - 0.2 = 4.5
        // A2 = 4.5; A1 = -0.82 + 0.45*4.5 = 1.205; A0 = 1.4 + 0.45*1.205 = 1.94225
        let want = [1.94225, 1.205, 4.5];
        for (a, w) in adv.iter().zip(want) {
            assert!((a - w).abs() < 1e-5, "{adv:?}");
        }
        assert!((ret[0] - (1.94225 + 0.5)).abs() < 1e-5);
        // terminal: the last state's value no longer bootstraps
        let (adv_t, _) = gae(&[1.0, 0.0, 2.0], &[0.5, 1.0, 0.2, 3.0], true, 0.9, 0.5);
        assert!((adv_t[2] - 1.8).abs() < 1e-6);
        assert!((adv_t[1] - (-0.82 + 0.45 * 1.8)).abs() < 1e-6);
    }

    /// A one-step terminated episode returns its reward, to the last bit, whatever the values;
    /// truncated, it adds gamma times the bootstrap value.
    #[test]
    fn a_one_step_terminal_episode_returns_its_reward_exactly() {
        for v0 in [0.0f32, 0.1, 0.3, 0.77, 99.0, -5.0] {
            let (adv, ret) = gae(&[1.0], &[v0, 100.0], true, 0.99, 0.95);
            assert_eq!(ret, vec![1.0], "V(s0) = {v0}");
            assert_eq!(adv, vec![1.0 - v0]);
            let (_, cut) = gae(&[1.0], &[v0, 100.0], false, 0.99, 0.95);
            assert!((cut[0] - 100.0).abs() < 1e-4, "{cut:?}");
        }
    }

    #[test]
    fn lambda_one_gives_discounted_returns() {
        let r = [1.0, 1.0, 1.0];
        let (_, ret) = gae(&r, &[0.3, -0.2, 0.7, 0.0], true, 0.5, 1.0);
        assert!(
            (ret[0] - 1.75).abs() < 1e-6
                && (ret[1] - 1.5).abs() < 1e-6
                && (ret[2] - 1.0).abs() < 1e-6
        );
    }
}
