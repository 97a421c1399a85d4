//! Generalised advantage estimation (Schulman et al., 2016).

/// Advantages and returns of one episode.
///
/// `values` holds V(s_0..s_T): one more entry than `rewards`, the last being the value of the
/// state after the final step. When the episode ended in a terminal state (`terminal`: a collision
/// or leaving the road) that value is ignored; when it was cut by the time limit it bootstraps.
/// Returns `(advantages, returns)` with `returns = advantages + values[..T]`.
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
    let mut adv = vec![0f32; n];
    let mut next = 0f32;
    for t in (0..n).rev() {
        let v_next = if t == n - 1 && terminal {
            0.0
        } else {
            values[t + 1]
        };
        let delta = rewards[t] + gamma * v_next - values[t];
        next = delta + gamma * lambda * next;
        adv[t] = next;
    }
    let ret = adv.iter().zip(values).map(|(a, v)| a + v).collect();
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
