//! A toy summarisation task whose truth is known, standing in for TL;DR (Section 5.2): a prompt
//! lists topic words, a response is a bag of words, and a hidden gold reward scores it
//! ([`gold_reward`]). Pairs of responses to one prompt are labelled by sampling from the gold
//! preference probability `p = σ(β (r_a − r_b))`, so the preference strength of every pair is
//! known and τ can be compared with it; a confidence score 1–4 is derived from `|p − ½|` as in
//! the TL;DR comparisons.

use serde::{Deserialize, Serialize};

use super::data::PreferenceRecord;
use crate::loss::math::sigmoid;
use crate::rng::Rng;

/// Content words: topics of prompts and of responses.
pub const TOPICS: [&str; 24] = [
    "apple", "river", "stone", "cloud", "tiger", "bread", "piano", "ocean", "candle", "forest", "mirror",
    "garden", "rocket", "violin", "desert", "lemon", "castle", "winter", "pencil", "island", "coffee",
    "thunder", "button", "meadow",
];
/// Words that carry no content.
pub const FILLER: [&str; 6] = ["the", "and", "very", "so", "then", "also"];
/// The prompt's lead-in.
pub const PROMPT_PREFIX: &str = "summarize:";

/// How the synthetic data set is made.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SyntheticConfig {
    /// Seed of the whole data set. Default 0.
    pub seed: u64,
    /// Pairs. Default 4000.
    pub pairs: usize,
    /// Topic words per prompt. Default 5.
    pub prompt_words: usize,
    /// Gold rationality β of `p = σ(β (r_a − r_b))`. Default 1 (confidence levels 1–4 all common).
    pub beta: f64,
}

impl Default for SyntheticConfig {
    fn default() -> Self {
        SyntheticConfig { seed: 0, pairs: 4000, prompt_words: 5, beta: 1.0 }
    }
}

/// The gold reward of `response` to `prompt`: `2 · coverage − 0.5 · off-topic − 0.2 · |len − k|`
/// where coverage is the share of the prompt's k topics the response mentions, off-topic counts
/// the response's topic words not in the prompt, and len counts its words.
pub fn gold_reward(prompt: &str, response: &str) -> f64 {
    let topics: Vec<&str> = prompt.split_whitespace().filter(|w| *w != PROMPT_PREFIX).collect();
    let words: Vec<&str> =
        response.split_whitespace().map(|w| w.trim_end_matches('.')).filter(|w| !w.is_empty()).collect();
    let k = topics.len().max(1) as f64;
    let mut covered: Vec<&str> = words.iter().copied().filter(|w| topics.contains(w)).collect();
    covered.sort_unstable();
    covered.dedup();
    let off = words.iter().filter(|w| TOPICS.contains(w) && !topics.contains(w)).count() as f64;
    2.0 * covered.len() as f64 / k - 0.5 * off - 0.2 * (words.len() as f64 - k).abs()
}

/// Confidence 1–4 of a pair with gold preference probability `p`: `|p − ½|` in
/// `[0, .1)`, `[.1, .2)`, `[.2, .35)`, `[.35, .5]`.
pub fn confidence(p: f64) -> u8 {
    match (p - 0.5).abs() {
        m if m < 0.1 => 1,
        m if m < 0.2 => 2,
        m if m < 0.35 => 3,
        _ => 4,
    }
}

fn shuffle<T>(v: &mut [T], rng: &mut Rng) {
    for i in (1..v.len()).rev() {
        v.swap(i, rng.below(i + 1));
    }
}

/// A response of random quality q ~ U(0, 1): each prompt topic is mentioned with probability q,
/// up to 3 off-topic words with probability 1 − q each, and 0–2 fillers, in random order.
fn response(topics: &[&'static str], rng: &mut Rng) -> String {
    let q = rng.uniform();
    let mut words: Vec<&str> = topics.iter().copied().filter(|_| rng.uniform() < q).collect();
    for _ in 0..3 {
        if rng.uniform() > q {
            let w = TOPICS[rng.below(TOPICS.len())];
            if !topics.contains(&w) {
                words.push(w);
            }
        }
    }
    for _ in 0..rng.below(3) {
        words.push(FILLER[rng.below(FILLER.len())]);
    }
    shuffle(&mut words, rng);
    let mut s = words.join(" ");
    s.push('.');
    s
}

/// The data set of `config`: the same config always gives the same records.
pub fn generate(config: &SyntheticConfig) -> Vec<PreferenceRecord> {
    let mut rng = Rng::new(config.seed ^ 0x7E57_DA7A);
    let k = config.prompt_words.clamp(1, TOPICS.len());
    (0..config.pairs)
        .map(|_| {
            let mut pool: Vec<&'static str> = TOPICS.to_vec();
            shuffle(&mut pool, &mut rng);
            let topics = &pool[..k];
            let prompt = format!("{PROMPT_PREFIX} {}", topics.join(" "));
            let (a, b) = (response(topics, &mut rng), response(topics, &mut rng));
            let p_a = sigmoid(config.beta * (gold_reward(&prompt, &a) - gold_reward(&prompt, &b)));
            let a_wins = rng.uniform() < p_a;
            let (chosen, rejected, p) = if a_wins { (a, b, p_a) } else { (b, a, 1.0 - p_a) };
            PreferenceRecord { prompt, chosen, rejected, confidence: Some(confidence(p)), p_true: Some(p) }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gold_reward_rewards_coverage_and_punishes_off_topic_and_length() {
        let p = "summarize: apple river stone";
        assert!((gold_reward(p, "apple river stone.") - 2.0).abs() < 1e-12);
        assert!((gold_reward(p, "apple.") - (2.0 / 3.0 - 0.4)).abs() < 1e-12);
        assert!((gold_reward(p, "apple river tiger.") - (4.0 / 3.0 - 0.5)).abs() < 1e-12);
        assert!(gold_reward(p, "apple river stone.") > gold_reward(p, "apple river stone and so very then."));
    }

    #[test]
    fn confidence_bins_follow_the_preference_probability() {
        assert_eq!([0.5, 0.65, 0.3, 0.99].map(confidence), [1, 2, 3, 4]);
    }

    #[test]
    fn the_same_seed_gives_the_same_data_and_strengths_vary() {
        let c = SyntheticConfig { pairs: 500, ..SyntheticConfig::default() };
        let a = generate(&c);
        assert_eq!(a, generate(&c));
        assert_ne!(a, generate(&SyntheticConfig { seed: 1, ..c.clone() }));
        let mut counts = [0usize; 4];
        for r in &a {
            counts[r.confidence.unwrap() as usize - 1] += 1;
            assert_eq!(r.confidence, Some(confidence(r.p_true.unwrap())));
        }
        assert!(counts.iter().all(|&n| n > 25), "every confidence level occurs: {counts:?}");
        // Labels follow the gold probability: chosen is gold-better in about E[p] of the pairs.
        let better = a
            .iter()
            .filter(|r| gold_reward(&r.prompt, &r.chosen) > gold_reward(&r.prompt, &r.rejected))
            .count();
        let mean_p = a.iter().map(|r| r.p_true.unwrap()).sum::<f64>() / a.len() as f64;
        assert!(better as f64 / a.len() as f64 > 0.6 && mean_p > 0.6, "{better} {mean_p}");
    }
}
