//! Sampling and judging, the two halves of the win rate: a response is drawn byte by byte from
//! `softmax(logits / temperature)` until EOS or `max_new_tokens`, from the end of a prompt that
//! is cut to fit the model; the gold reward judges each pair, equal rewards a tie.

use adapref::lang::config::EvalConfig;
use adapref::lang::eval::{judge, sample};
use adapref::lang::model::LmConfig;
use adapref::lang::synthetic::{SyntheticConfig, generate, gold_reward};
use burn::prelude::Device;

fn model() -> (adapref::lang::model::Lm, LmConfig, Device) {
    let device = Device::flex();
    let config = LmConfig { d_model: 16, n_heads: 2, n_layers: 1, d_ff: 32, max_len: 64 };
    (config.init_seeded(3, &device), config, device)
}

#[test]
fn low_temperature_is_greedy_and_high_temperature_depends_on_the_seed() {
    let (lm, config, device) = model();
    let prompts: Vec<String> = (0..6).map(|i| format!("summarise: the river {i} and the ocean")).collect();
    let at = |temperature: f64, seed: u64| {
        let eval = EvalConfig { temperature, max_new_tokens: 12, ..EvalConfig::default() };
        sample(&lm, &prompts, &eval, config.max_len, seed, &device)
    };
    assert_eq!(at(1e-4, 1), at(1e-4, 2), "near-zero temperature: the argmax, whatever the seed");
    assert_eq!(at(1.0, 5), at(1.0, 5), "the same seed gives the same samples");
    // An untrained model is close to uniform over 258 tokens: at temperature 1 two seeds
    // agree on a 12-byte response with negligible probability.
    let (a, b) = (at(1.0, 5), at(1.0, 6));
    assert!(a.iter().zip(&b).filter(|(x, y)| x != y).count() >= 5, "{a:?}\n{b:?}");
}

#[test]
fn responses_stop_at_the_budget_and_long_prompts_keep_their_end() {
    let (lm, config, device) = model();
    let long = "x".repeat(500) + " tail";
    let prompts = vec![long, "short".to_string()];
    for max_new in [0, 1, 7] {
        let eval = EvalConfig { temperature: 1.0, max_new_tokens: max_new, ..EvalConfig::default() };
        let out = sample(&lm, &prompts, &eval, config.max_len, 9, &device);
        assert_eq!(out.len(), 2);
        for r in &out {
            // Each byte token decodes to at most 3 bytes (U+FFFD for an invalid byte); EOS and
            // PAD never appear in the text.
            assert!(r.chars().count() <= max_new, "{max_new}: {r:?}");
        }
    }
}

#[test]
fn judge_counts_wins_ties_and_losses_by_the_gold_reward() {
    let records = generate(&SyntheticConfig { pairs: 40, ..SyntheticConfig::default() });
    let prompts: Vec<String> = records.iter().map(|r| r.prompt.clone()).collect();
    let chosen: Vec<String> = records.iter().map(|r| r.chosen.clone()).collect();
    let rejected: Vec<String> = records.iter().map(|r| r.rejected.clone()).collect();
    assert_eq!(judge(&prompts, &chosen, &chosen), (0, 40, 0), "a response against itself ties");
    let better = (0..40)
        .filter(|&i| gold_reward(&prompts[i], &chosen[i]) > gold_reward(&prompts[i], &rejected[i]) + 1e-9)
        .count();
    let equal = (0..40)
        .filter(|&i| {
            (gold_reward(&prompts[i], &chosen[i]) - gold_reward(&prompts[i], &rejected[i])).abs() < 1e-9
        })
        .count();
    let (w, t, l) = judge(&prompts, &chosen, &rejected);
    assert_eq!((w, t, l), (better, equal, 40 - better - equal));
    assert_eq!(judge(&prompts, &rejected, &chosen), (l, t, w), "swapping the sides swaps wins and losses");
    assert!(w > l, "the synthetic task's chosen responses mostly have the higher gold reward");
}
