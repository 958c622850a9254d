//! A toy summarisation task whose truth is known, standing in for TL;DR (Section 5.2): a prompt
//! lists topic words, a response is a bag of words, and a hidden gold reward scores it
//! ([`gold_reward`]). Pairs of responses to one prompt are labelled by sampling from the gold
//! preference probability `p = σ(βᵢ (r_a − r_b))`, so the preference strength of every pair is
//! known and τ can be compared with it; a confidence score 1–4 is derived from `|p − ½|` as in
//! the TL;DR comparisons.
//!
//! Two conditions:
//! - **one rationality** (the default): every pair is labelled with the same β. The data are
//!   then exactly Bradley–Terry with one scale, and DPO is correctly specified;
//! - **mixed labellers** ([`SyntheticConfig::labellers`]): each pair is labelled by one
//!   annotator drawn from a mixture, each with its own βᵢ (e.g. near-deterministic and
//!   near-random), recorded per pair. One scale no longer fits every pair: the mismatch that
//!   adaptive preference scaling targets.
//!
//! The gold reward judges sampled text too, so it must not be fooled by garbage: every word that
//! is not a response word ([`TOPICS`], [`FILLER`], a final `.`) and a response that never ended
//! (no EOS within the length budget) are penalised ([`gold_reward`]).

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

/// One kind of annotator in a mixture: its share of the pairs and its rationality.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Labeller {
    /// Weight of this annotator in the mixture (normalised over the mixture), > 0.
    pub share: f64,
    /// Its rationality βᵢ in `p = σ(βᵢ (r_a − r_b))`, ≥ 0 (0: coin flips).
    pub beta: f64,
}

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
    /// Gold rationality β of `p = σ(β (r_a − r_b))` when `labellers` is empty. Default 1
    /// (confidence levels 1–4 all common).
    pub beta: f64,
    /// A mixture of annotators, one drawn per pair (its βᵢ is recorded in the pair's
    /// `beta_true`). Default empty: every pair uses `beta`.
    pub labellers: Vec<Labeller>,
}

impl Default for SyntheticConfig {
    fn default() -> Self {
        SyntheticConfig { seed: 0, pairs: 4000, prompt_words: 5, beta: 1.0, labellers: vec![] }
    }
}

impl SyntheticConfig {
    /// The mis-specified condition: half the pairs from a near-deterministic annotator
    /// (β = 10) and half from a near-random one (β = 0.1).
    pub fn mixed_labellers() -> Self {
        SyntheticConfig {
            labellers: vec![Labeller { share: 0.5, beta: 10.0 }, Labeller { share: 0.5, beta: 0.1 }],
            ..SyntheticConfig::default()
        }
    }

    /// Checks the mixture.
    ///
    /// # Errors
    /// The first bad value, named: a share that is not finite and > 0, a β that is not finite
    /// and ≥ 0.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.beta.is_finite() && self.beta >= 0.0) {
            return Err(format!("data.synthetic.beta = {}: expected a finite number ≥ 0", self.beta));
        }
        for (i, l) in self.labellers.iter().enumerate() {
            if !(l.share.is_finite() && l.share > 0.0) {
                return Err(format!(
                    "data.synthetic.labellers[{i}].share = {}: expected a finite number > 0",
                    l.share
                ));
            }
            if !(l.beta.is_finite() && l.beta >= 0.0) {
                return Err(format!(
                    "data.synthetic.labellers[{i}].beta = {}: expected a finite number ≥ 0",
                    l.beta
                ));
            }
        }
        Ok(())
    }

    /// Draws one pair's rationality: `beta`, or a labeller of the mixture by share.
    fn draw_beta(&self, rng: &mut Rng) -> f64 {
        if self.labellers.is_empty() {
            return self.beta;
        }
        let total: f64 = self.labellers.iter().map(|l| l.share).sum();
        let mut u = rng.uniform() * total;
        for l in &self.labellers {
            if u < l.share {
                return l.beta;
            }
            u -= l.share;
        }
        self.labellers.last().expect("non-empty").beta
    }
}

/// Penalty per word of a response that is not a response word (eq. of [`gold_reward`]).
pub const INVALID_WORD_PENALTY: f64 = 1.0;
/// Penalty of a response that did not end (no EOS within the length budget).
pub const NO_EOS_PENALTY: f64 = 2.0;
/// Penalty per repeated word: every occurrence of a word after its first (eq. of
/// [`gold_reward`]).
pub const REPEAT_PENALTY: f64 = 0.5;
/// Cost of each distinct filler word (concision; eq. of [`gold_reward`]).
pub const FILLER_COST: f64 = 0.1;

/// Whether `word` (the `i`-th of `n` whitespace-separated words of a response) is a response
/// word: a topic or a filler, the last one optionally followed by one `.`.
fn is_valid_word(word: &str, i: usize, n: usize) -> bool {
    let w = if i + 1 == n { word.strip_suffix('.').unwrap_or(word) } else { word };
    TOPICS.contains(&w) || FILLER.contains(&w) || (i + 1 == n && word == ".")
}

/// The valid words of `response` and all its words `(valid, total)` (see [`gold_reward`]).
pub fn word_validity(response: &str) -> (usize, usize) {
    let words: Vec<&str> = response.split_whitespace().collect();
    let n = words.len();
    (words.iter().enumerate().filter(|(i, w)| is_valid_word(w, *i, n)).count(), n)
}

/// The words of `response` as the judge reads them: split on whitespace, a final `.` of a word
/// removed, a lone `.` dropped.
fn judged_words(response: &str) -> Vec<&str> {
    response.split_whitespace().map(|w| w.trim_end_matches('.')).filter(|w| !w.is_empty()).collect()
}

/// Occurrences of a word after its first in `response` (any word, valid or not; a final `.`
/// does not make a word new): the padding [`gold_reward`] charges [`REPEAT_PENALTY`] for.
pub fn repeats(response: &str) -> usize {
    let words = judged_words(response);
    let mut seen: Vec<&str> = Vec::with_capacity(words.len());
    let mut n = 0;
    for w in words {
        if seen.contains(&w) {
            n += 1;
        } else {
            seen.push(w);
        }
    }
    n
}

/// The gold reward of `response` to `prompt`, `ended` telling whether it ended with EOS:
///
/// `r = 2 c/k − 0.5 o − 0.2 |c + o − k| − 0.1 f − 0.5 rep − 1 · invalid − 2 · [not ended]`
///
/// where k is the number of the prompt's topics, c the distinct prompt topics the response
/// mentions, o the distinct topic words not in the prompt, f the distinct fillers, rep the
/// occurrences of a word after its first ([`repeats`]), and invalid the words that are not
/// response words (a topic or a filler, the last one optionally followed by `.`; anything else,
/// such as a non-word, a stray `.` or the prompt's `summarize:`). Every count but rep and
/// invalid is over distinct words, so a response cannot gain by repeating itself: padding by
/// repetition costs 0.5 a word, a non-word 1, a missing EOS 2, a filler 0.1, an off-topic topic
/// at least 0.3; an on-topic topic gains at least 2/k − 0.2. The best response is the prompt's
/// k topics, once each and nothing else, which scores 2 (the maximum). An earlier judge counted
/// length over every word, which padding by repetition could raise.
pub fn gold_reward(prompt: &str, response: &str, ended: bool) -> f64 {
    let topics: Vec<&str> = prompt.split_whitespace().filter(|w| *w != PROMPT_PREFIX).collect();
    let (valid, total) = word_validity(response);
    let mut distinct = judged_words(response);
    distinct.sort_unstable();
    distinct.dedup();
    let k = topics.len().max(1) as f64;
    let count = |keep: &dyn Fn(&str) -> bool| distinct.iter().filter(|w| keep(w)).count() as f64;
    let covered = count(&|w| topics.contains(&w));
    let off = count(&|w| TOPICS.contains(&w) && !topics.contains(&w));
    let fillers = count(&|w| FILLER.contains(&w));
    let invalid = (total - valid) as f64;
    2.0 * covered / k
        - 0.5 * off
        - 0.2 * (covered + off - k).abs()
        - FILLER_COST * fillers
        - REPEAT_PENALTY * repeats(response) as f64
        - INVALID_WORD_PENALTY * invalid
        - if ended { 0.0 } else { NO_EOS_PENALTY }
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

/// The data set of `config`: the same config always gives the same records. With one
/// rationality the draws are those of the data sets committed before the mixture existed (the
/// mixture's draw is only made when there is one).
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
            let beta = config.draw_beta(&mut rng);
            let p_a = sigmoid(beta * (gold_reward(&prompt, &a, true) - gold_reward(&prompt, &b, true)));
            let a_wins = rng.uniform() < p_a;
            let (chosen, rejected, p) = if a_wins { (a, b, p_a) } else { (b, a, 1.0 - p_a) };
            PreferenceRecord {
                prompt,
                chosen,
                rejected,
                confidence: Some(confidence(p)),
                confidence_scale: None,
                p_true: Some(p),
                beta_true: Some(beta),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gold_reward_rewards_coverage_and_punishes_off_topic_and_length() {
        let p = "summarize: apple river stone";
        let g = |r| gold_reward(p, r, true);
        assert!((g("apple river stone.") - 2.0).abs() < 1e-12);
        assert!((g("apple.") - (2.0 / 3.0 - 0.4)).abs() < 1e-12);
        assert!((g("apple river tiger.") - (4.0 / 3.0 - 0.5)).abs() < 1e-12);
        assert!(g("apple river stone.") > g("apple river stone and so very then."));
    }

    /// The judge cannot be fooled by topic words inside garbage, nor by a response that never
    /// ends: each non-word, stray `.` or prompt word costs 1, a missing EOS costs 2.
    #[test]
    fn gold_reward_punishes_non_words_broken_structure_and_a_missing_eos() {
        let p = "summarize: apple river stone";
        // 3 of 3 topics, no off-topic word, 3 distinct topics (|3 − 3| = 0), 3 invalid:
        // "ocea", "andl." (a mid-response period) and "summarize:".
        let garbage = "apple river ocea stone andl. summarize:";
        assert_eq!(word_validity(garbage), (3, 6));
        let want = 2.0 - 3.0 * INVALID_WORD_PENALTY;
        assert!((gold_reward(p, garbage, true) - want).abs() < 1e-12, "{}", gold_reward(p, garbage, true));
        assert!((gold_reward(p, garbage, false) - (want - NO_EOS_PENALTY)).abs() < 1e-12);
        // The clean short answer beats the garbage that mentions every topic.
        assert!(gold_reward(p, "apple river.", true) > gold_reward(p, garbage, true));
        // A final period, alone or attached, is structure; a repeated one is not.
        assert_eq!(word_validity("apple river ."), (3, 3));
        assert_eq!(word_validity("apple. river."), (1, 2));
        assert_eq!(word_validity(""), (0, 0));
    }

    /// The padding an earlier judge allowed: with five topics, `ocean button thunder button ocean.` scored
    /// 1.2 against 0.8 for `ocean button thunder.` (length counted every word). Now each repeat
    /// costs 0.5 and length counts distinct words.
    #[test]
    fn gold_reward_is_not_raised_by_repeating_words() {
        let p = "summarize: ocean button thunder apple river";
        let plain = gold_reward(p, "ocean button thunder.", true);
        let padded = gold_reward(p, "ocean button thunder button ocean.", true);
        assert!((plain - (1.2 - 0.2 * 2.0)).abs() < 1e-12, "{plain}");
        assert!((padded - (plain - 2.0 * REPEAT_PENALTY)).abs() < 1e-12, "{padded}");
        assert_eq!(repeats("ocean button thunder button ocean."), 2);
        assert_eq!(repeats("ocean. ocean ."), 1);
        assert_eq!(repeats(""), 0);
    }

    /// Over many responses of the data's distribution and every place of insertion: inserting a
    /// copy of one of the response's own words, inserting a non-word, or dropping EOS always
    /// lowers the score, by at least the repeat penalty.
    #[test]
    fn padding_by_repetition_non_words_or_a_missing_eos_never_raises_the_gold_reward() {
        let mut rng = Rng::new(34);
        let mut checked = 0;
        for _ in 0..300 {
            let mut pool = TOPICS.to_vec();
            shuffle(&mut pool, &mut rng);
            let topics = &pool[..5];
            let prompt = format!("{PROMPT_PREFIX} {}", topics.join(" "));
            let r = response(topics, &mut rng);
            let base = gold_reward(&prompt, &r, true);
            assert!(gold_reward(&prompt, &r, false) < base);
            let words: Vec<&str> = r.trim_end_matches('.').split_whitespace().collect();
            for at in 0..=words.len() {
                let mut inserts: Vec<&str> = words.clone();
                inserts.push("zzq");
                inserts.push("summarize:");
                for w in inserts {
                    let mut v = words.clone();
                    v.insert(at, w);
                    let padded = format!("{}.", v.join(" "));
                    let g = gold_reward(&prompt, &padded, true);
                    assert!(g < base - 0.49, "{prompt:?}: {r:?} {base} → {padded:?} {g}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000, "{checked}");
    }

    /// The task's best response, the prompt's topics once each, scores the maximum 2 and beats
    /// every response of the data's distribution and every padded variant of itself.
    #[test]
    fn the_best_response_scores_highest() {
        let mut rng = Rng::new(7);
        for _ in 0..200 {
            let mut pool = TOPICS.to_vec();
            shuffle(&mut pool, &mut rng);
            let topics = &pool[..5];
            let prompt = format!("{PROMPT_PREFIX} {}", topics.join(" "));
            let best = format!("{}.", topics.join(" "));
            assert!((gold_reward(&prompt, &best, true) - 2.0).abs() < 1e-12);
            for _ in 0..20 {
                let r = response(topics, &mut rng);
                let mut sorted_r: Vec<&str> = r.trim_end_matches('.').split_whitespace().collect();
                sorted_r.sort_unstable();
                let mut sorted_t = topics.to_vec();
                sorted_t.sort_unstable();
                if sorted_r != sorted_t {
                    assert!(gold_reward(&prompt, &r, true) < 2.0, "{prompt:?} {r:?}");
                }
            }
            for extra in ["the", topics[0], "tiger", "."] {
                let padded = format!("{} {extra}.", topics.join(" "));
                assert!(gold_reward(&prompt, &padded, true) < 2.0, "{padded:?}");
            }
        }
    }

    /// Each pair's annotator is drawn from the mixture by share and recorded; its labels follow
    /// its own rationality (the near-random one agrees with the gold ordering about half the time).
    #[test]
    fn mixed_labellers_are_drawn_by_share_and_recorded_per_pair() {
        let c = SyntheticConfig { pairs: 2000, ..SyntheticConfig::mixed_labellers() };
        c.validate().unwrap();
        let data = generate(&c);
        let experts: Vec<_> = data.iter().filter(|r| r.beta_true == Some(10.0)).collect();
        let random: Vec<_> = data.iter().filter(|r| r.beta_true == Some(0.1)).collect();
        assert_eq!(experts.len() + random.len(), data.len());
        let share = experts.len() as f64 / data.len() as f64;
        assert!((share - 0.5).abs() < 0.05, "{share}");
        let agree = |v: &[&PreferenceRecord]| {
            let strict: Vec<_> = v
                .iter()
                .filter(|r| {
                    (gold_reward(&r.prompt, &r.chosen, true) - gold_reward(&r.prompt, &r.rejected, true))
                        .abs()
                        > 0.3
                })
                .collect();
            strict
                .iter()
                .filter(|r| {
                    gold_reward(&r.prompt, &r.chosen, true) > gold_reward(&r.prompt, &r.rejected, true)
                })
                .count() as f64
                / strict.len() as f64
        };
        assert!(agree(&experts) > 0.95, "{}", agree(&experts));
        assert!((agree(&random) - 0.5).abs() < 0.1, "{}", agree(&random));
        let bad = SyntheticConfig { labellers: vec![Labeller { share: 0.0, beta: 1.0 }], ..c.clone() };
        assert!(bad.validate().unwrap_err().contains("labellers[0].share = 0"));
        let bad = SyntheticConfig { labellers: vec![Labeller { share: 1.0, beta: -1.0 }], ..c };
        assert!(bad.validate().unwrap_err().contains("labellers[0].beta = -1"));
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
            assert_eq!(r.beta_true, Some(1.0));
        }
        assert!(counts.iter().all(|&n| n > 25), "every confidence level occurs: {counts:?}");
        // Labels follow the gold probability: chosen is gold-better in about E[p] of the pairs.
        let better = a
            .iter()
            .filter(|r| gold_reward(&r.prompt, &r.chosen, true) > gold_reward(&r.prompt, &r.rejected, true))
            .count();
        let mean_p = a.iter().map(|r| r.p_true.unwrap()).sum::<f64>() / a.len() as f64;
        assert!(better as f64 / a.len() as f64 > 0.6 && mean_p > 0.6, "{better} {mean_p}");
    }
}
