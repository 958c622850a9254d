//! The rollout buffer's return computation: generalised advantage estimation (Schulman et
//! al. 2016), as Stable-Baselines3's `RolloutBuffer.compute_returns_and_advantage`.
//!
//! With `done_t` = the episode ended after step t and `V_{T}` the value of the observation
//! after the last step:
//! `δ_t = r_t + γ V_{t+1} (1 - done_t) - V_t`,  `A_t = δ_t + γ λ (1 - done_t) A_{t+1}`,
//! `R_t = A_t + V_t`. A time-limit truncation is not a terminal state: the collector adds
//! `γ V(s_terminal)` to that step's reward ([`bootstrap_truncation`]) and marks it done, so the
//! value of the next episode's first state does not leak into it.

/// Advantages and returns of one rollout of a single environment.
///
/// `rewards`, `values`, `dones` have one entry per step; `last_value` is `V` of the
/// observation after the final step (ignored when that step is done).
pub fn gae(
    rewards: &[f64],
    values: &[f64],
    dones: &[bool],
    last_value: f64,
    gamma: f64,
    lambda: f64,
) -> (Vec<f64>, Vec<f64>) {
    let n = rewards.len();
    assert!(values.len() == n && dones.len() == n, "rewards, values and dones differ in length");
    let mut adv = vec![0.0; n];
    let mut next_adv = 0.0;
    let mut next_value = last_value;
    for t in (0..n).rev() {
        let live = if dones[t] { 0.0 } else { 1.0 };
        let delta = rewards[t] + gamma * next_value * live - values[t];
        next_adv = delta + gamma * lambda * live * next_adv;
        adv[t] = next_adv;
        next_value = values[t];
    }
    let returns = adv.iter().zip(values).map(|(a, v)| a + v).collect();
    (adv, returns)
}

/// The reward to store for a step that hit the time limit: `r + γ V(s_terminal)`.
pub fn bootstrap_truncation(reward: f64, gamma: f64, terminal_value: f64) -> f64 {
    reward + gamma * terminal_value
}

/// One epoch's minibatch order: the Fisher–Yates shuffle of `order` in place (the previous
/// epoch's order is the start), `order[i] ↔ order[below(i + 1)]` for `i = n − 1 … 1`. SB3 draws
/// a fresh `np.random.permutation` per epoch; only the distribution matters, and
/// `benches/sb3/ppo_update_check.py` replays adapref's own orders inside SB3.
pub fn shuffle_minibatches(order: &mut [usize], rng: &mut crate::rng::Rng) {
    for i in (1..order.len()).rev() {
        order.swap(i, rng.below(i + 1));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Constant value v, reward only at the last step of a terminated episode of length n:
    /// `A_t = (γλ)^{n-1-t} (r - v) + Σ_{k=0}^{n-2-t} (γλ)^k (γ v - v)`… checked against the
    /// closed form of each δ: δ_t = γv - v for t < n-1, δ_{n-1} = r - v.
    #[test]
    fn gae_matches_closed_form_for_constant_value_and_final_reward() {
        let (n, v, r, g, l) = (6, 0.7, 5.0, 0.99, 0.95);
        let mut rewards = vec![0.0; n];
        rewards[n - 1] = r;
        let mut dones = vec![false; n];
        dones[n - 1] = true;
        let (adv, ret) = gae(&rewards, &vec![v; n], &dones, 123.0, g, l);
        for t in 0..n {
            let mut want = 0.0;
            for k in t..n {
                let delta = if k == n - 1 { r - v } else { g * v - v };
                want += (g * l).powi((k - t) as i32) * delta;
            }
            assert!((adv[t] - want).abs() < 1e-12, "t = {t}: {} vs {want}", adv[t]);
            assert!((ret[t] - (want + v)).abs() < 1e-12);
        }
    }

    #[test]
    fn done_steps_cut_the_bootstrap_and_truncation_adds_the_terminal_value() {
        // Two episodes: the first truncated after 2 steps (bootstrapped), the second running on.
        let (g, l) = (0.9, 1.0);
        let values = [1.0, 2.0, 3.0, 4.0];
        let terminal_value = 10.0;
        let rewards = [0.0, bootstrap_truncation(1.0, g, terminal_value), 0.0, 1.0];
        let dones = [false, true, false, false];
        let (adv, ret) = gae(&rewards, &values, &dones, 5.0, g, l);
        // Step 1 sees only its own bootstrapped reward: A = 1 + 0.9·10 - 2.
        assert!((adv[1] - (1.0 + 9.0 - 2.0)).abs() < 1e-12);
        // Step 3 bootstraps from last_value.
        assert!((adv[3] - (1.0 + 0.9 * 5.0 - 4.0)).abs() < 1e-12);
        // With λ = 1 the return is the discounted sum to the cut: R_0 = 0 + 0.9 · R_1.
        assert!((ret[0] - 0.9 * ret[1]).abs() < 1e-12);
        assert!((ret[1] - 10.0).abs() < 1e-12);
    }
}
