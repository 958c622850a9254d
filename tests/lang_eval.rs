//! Sampling and judging, the two halves of the win rate: a response is drawn token by token from
//! `softmax(logits / temperature)` until EOS or `max_new_tokens`, from the end of a prompt that
//! is cut to fit the model; the gold reward judges each pair (non-words and a missing EOS
//! penalised), equal rewards a tie; the paired difference, the fluency shares and the KL
//! estimate on the samples are what they say.

use adapref::lang::EvalConfig;
use adapref::lang::LmConfig;
use adapref::lang::Tokenizer;
use adapref::lang::{NO_EOS_PENALTY, SyntheticConfig, generate, gold_reward};
use adapref::lang::{Sample, fluency, judge, kl_on_samples, sample};
use burn::prelude::Device;

fn tokenizer() -> Tokenizer {
    let records = generate(&SyntheticConfig { pairs: 200, ..SyntheticConfig::default() });
    Tokenizer::words(records.iter().flat_map(|r| [r.prompt.as_str(), r.chosen.as_str(), r.rejected.as_str()]))
}

fn model(tok: &Tokenizer, seed: u64) -> (adapref::lang::Lm, LmConfig, Device) {
    let device = Device::flex();
    let config = LmConfig { d_model: 16, n_heads: 2, n_layers: 1, d_ff: 32, max_len: 32, pretrained: None };
    (config.init_seeded(seed, tok.vocab_size(), &device), config, device)
}

/// A judged response made from text.
fn said(text: &str, ended: bool) -> Sample {
    Sample { prompt: vec![], tokens: vec![], ended, text: text.into() }
}

#[test]
fn low_temperature_is_greedy_and_high_temperature_depends_on_the_seed() {
    let tok = tokenizer();
    let (lm, config, device) = model(&tok, 3);
    let prompts: Vec<String> = (0..6).map(|i| format!("summarize: river {i} ocean")).collect();
    let at = |temperature: f64, seed: u64| {
        let eval = EvalConfig { temperature, max_new_tokens: 12, ..EvalConfig::default() };
        sample(&lm, &tok, &prompts, &eval, config.max_len, seed, &device)
    };
    assert_eq!(at(1e-4, 1), at(1e-4, 2), "near-zero temperature: the argmax, whatever the seed");
    assert_eq!(at(1.0, 5), at(1.0, 5), "the same seed gives the same samples");
    // An untrained model is close to uniform over the ~35 tokens: at temperature 1 two seeds
    // agree on a 12-token response with negligible probability.
    let (a, b) = (at(1.0, 5), at(1.0, 6));
    assert!(a.iter().zip(&b).filter(|(x, y)| x != y).count() >= 5, "{a:?}\n{b:?}");
    for s in &a {
        assert_eq!(tok.decode(&s.tokens), s.text);
        assert!(s.tokens.iter().all(|&t| !tok.is_special(t)), "specials end a response, never enter it");
    }
}

#[test]
fn responses_stop_at_the_budget_and_long_prompts_keep_their_end() {
    let tok = tokenizer();
    let (lm, config, device) = model(&tok, 3);
    let long = "summarize: ".to_string() + &"apple ".repeat(100) + "river";
    let prompts = vec![long, "summarize: stone".to_string()];
    for max_new in [1, 7] {
        let eval = EvalConfig { temperature: 1.0, max_new_tokens: max_new, ..EvalConfig::default() };
        let out = sample(&lm, &tok, &prompts, &eval, config.max_len, 9, &device);
        assert_eq!(out.len(), 2);
        for s in &out {
            assert!(s.tokens.len() <= max_new, "{max_new}: {s:?}");
            assert!(s.ended || s.tokens.len() == max_new, "an unended response used the whole budget");
        }
        // The long prompt was cut from the left to max_len − max_new − 1 tokens.
        assert_eq!(out[0].prompt.len(), config.max_len - max_new - 1);
        assert_eq!(out[0].prompt.last(), tok.encode("river").last());
        // Its sequence for the log-probability: BOS, the prompt, the response, EOS iff ended.
        let e = out[0].encoded(&tok);
        assert_eq!(e.response_len(), out[0].tokens.len() + usize::from(out[0].ended));
        assert_eq!(e.targets.last() == Some(&tok.eos()), out[0].ended);
    }
}

#[test]
fn judge_counts_wins_ties_and_losses_by_the_gold_reward() {
    let records = generate(&SyntheticConfig { pairs: 40, ..SyntheticConfig::default() });
    let prompts: Vec<String> = records.iter().map(|r| r.prompt.clone()).collect();
    let chosen: Vec<Sample> = records.iter().map(|r| said(&r.chosen, true)).collect();
    let rejected: Vec<Sample> = records.iter().map(|r| said(&r.rejected, true)).collect();
    let same = judge(&prompts, &chosen, &chosen);
    assert_eq!((same.wins, same.ties, same.losses, same.gold_diff), (0, 40, 0, 0.0), "against itself: ties");
    let g = |i: usize, s: &[Sample]| gold_reward(&prompts[i], &s[i].text, true);
    let better = (0..40).filter(|&i| g(i, &chosen) > g(i, &rejected) + 1e-9).count();
    let equal = (0..40).filter(|&i| (g(i, &chosen) - g(i, &rejected)).abs() < 1e-9).count();
    let j = judge(&prompts, &chosen, &rejected);
    assert_eq!((j.wins, j.ties, j.losses), (better, equal, 40 - better - equal));
    assert!((j.win_rate - (better as f64 + 0.5 * equal as f64) / 40.0).abs() < 1e-12);
    // The paired difference and its standard error, by hand.
    let d: Vec<f64> = (0..40).map(|i| g(i, &chosen) - g(i, &rejected)).collect();
    let mean = d.iter().sum::<f64>() / 40.0;
    let se = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 39.0 / 40.0).sqrt();
    assert!((j.gold_diff - mean).abs() < 1e-12 && (j.gold_diff_se - se).abs() < 1e-12);
    let swapped = judge(&prompts, &rejected, &chosen);
    assert_eq!(
        (swapped.wins, swapped.losses),
        (j.losses, j.wins),
        "swapping the sides swaps wins and losses"
    );
    assert!((swapped.gold_diff + j.gold_diff).abs() < 1e-12);
    assert!(j.wins > j.losses, "the synthetic task's chosen responses mostly have the higher gold reward");
    assert_eq!((j.valid_words, j.eos_rate), (1.0, 1.0), "the data's responses are valid and ended");
}

/// The exploit of the byte-level study: topic words inside garbage, never ended. It now loses to
/// a plain short answer, and the fluency shares (valid words, EOS, repeats) see it.
#[test]
fn the_judge_is_not_fooled_by_topic_words_in_garbage_or_a_missing_eos() {
    let prompts = vec!["summarize: apple river ocean stone tiger".to_string(); 2];
    let garbage = said("ocket apple ocea river apple also also ocean. andlsocaein. an.", false);
    let plain = said("apple river.", true);
    let j = judge(&prompts[..1], std::slice::from_ref(&garbage), std::slice::from_ref(&plain));
    assert_eq!((j.wins, j.losses), (0, 1), "{j:?}");
    // The same words ended lose only the EOS penalty.
    let ended = said(&garbage.text, true);
    let k = judge(&prompts[..1], std::slice::from_ref(&ended), std::slice::from_ref(&garbage));
    assert!((k.gold_diff - NO_EOS_PENALTY).abs() < 1e-12);
    // 10 words, of which "ocket", "ocea", "ocean.", "andlsocaein." are invalid (a period before
    // the end); "an." is not a word either.
    // It repeats "apple" and "also"; the plain answer repeats nothing.
    let f = fluency(&[garbage, plain]);
    assert!((f.valid_words - (5.0 + 2.0) / (10.0 + 2.0)).abs() < 1e-12, "{f:?}");
    assert_eq!((f.eos_rate, f.repeat_rate), (0.5, 0.5));
}

#[test]
fn the_kl_estimate_is_zero_against_itself_and_the_mean_log_ratio_otherwise() {
    let tok = tokenizer();
    let (pi, config, device) = model(&tok, 3);
    let (other, ..) = model(&tok, 4);
    let prompts: Vec<String> = (0..8).map(|i| format!("summarize: river {i} ocean")).collect();
    let eval = EvalConfig { temperature: 1.0, max_new_tokens: 6, ..EvalConfig::default() };
    let samples = sample(&pi, &tok, &prompts, &eval, config.max_len, 1, &device);
    let (kl, se) = kl_on_samples(&pi, &pi, &tok, &samples, &device);
    assert_eq!((kl, se), (0.0, 0.0));
    let (kl, _) = kl_on_samples(&pi, &other, &tok, &samples, &device);
    let seqs: Vec<_> = samples.iter().map(|s| s.encoded(&tok)).collect();
    let refs: Vec<_> = seqs.iter().collect();
    let lp = adapref::lang::host_logprobs(&pi, &refs, tok.pad(), 3, &device);
    let lq = adapref::lang::host_logprobs(&other, &refs, tok.pad(), 5, &device);
    let want = lp.iter().zip(&lq).map(|(a, b)| a - b).sum::<f64>() / 8.0;
    assert!((kl - want).abs() < 1e-4, "{kl} vs {want}");
    assert!(kl != 0.0);
}
