//! Byte-level tokenisation of (prompt, response) pairs for a causal language model, with the
//! loss mask that keeps only the response: the sequence is `BOS prompt response EOS`, the model
//! predicts token t+1 from tokens ≤ t, and only targets inside `response EOS` count towards the
//! sequence log-probability `log π(y | x) = Σ_{t ∈ y} log π(y_t | x, y_<t)`.

/// Byte tokens 0–255 and three specials.
pub const BOS: u32 = 256;
/// End of a response.
pub const EOS: u32 = 257;
/// Padding (never a target).
pub const PAD: u32 = 258;
/// Vocabulary size.
pub const VOCAB: usize = 259;

/// One encoded sequence: model inputs, next-token targets and which targets count.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Encoded {
    /// `BOS prompt response` (the last token, EOS, is only a target).
    pub inputs: Vec<u32>,
    /// `inputs` shifted by one: `prompt response EOS`.
    pub targets: Vec<u32>,
    /// `true` where the target belongs to `response EOS`.
    pub mask: Vec<bool>,
}

/// A sequence longer than the model's context even after dropping the whole prompt.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the response is {response} bytes; with EOS it exceeds the context of {max_len} tokens")]
pub struct TooLong {
    /// Response bytes.
    pub response: usize,
    /// The context.
    pub max_len: usize,
}

/// Encodes `prompt` and `response` into at most `max_len` inputs. A prompt too long is cut from
/// the left (its end, next to the response, is kept), as TRL's `keep_end` truncation.
pub fn encode(prompt: &str, response: &str, max_len: usize) -> Result<Encoded, TooLong> {
    let (p, r) = (prompt.as_bytes(), response.as_bytes());
    // Inputs: BOS + prompt + response; targets: prompt + response + EOS (same length).
    if r.len() + 1 > max_len {
        return Err(TooLong { response: r.len(), max_len });
    }
    let keep = p.len().min(max_len - 1 - r.len());
    let p = &p[p.len() - keep..];
    let mut seq: Vec<u32> = Vec::with_capacity(p.len() + r.len() + 2);
    seq.push(BOS);
    seq.extend(p.iter().chain(r).map(|&b| u32::from(b)));
    seq.push(EOS);
    let inputs = seq[..seq.len() - 1].to_vec();
    let targets = seq[1..].to_vec();
    let mask = (0..targets.len()).map(|i| i >= p.len()).collect();
    Ok(Encoded { inputs, targets, mask })
}

/// A padded batch, row-major `[rows, len]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Batch {
    /// Rows.
    pub rows: usize,
    /// Columns (the longest sequence).
    pub len: usize,
    /// Inputs, PAD-filled.
    pub inputs: Vec<u32>,
    /// Targets, PAD-filled.
    pub targets: Vec<u32>,
    /// Loss mask, `false` on padding.
    pub mask: Vec<bool>,
}

/// Pads `seqs` (owned or borrowed) to a common length.
pub fn batch<E: std::borrow::Borrow<Encoded>>(seqs: &[E]) -> Batch {
    let len = seqs.iter().map(|s| s.borrow().inputs.len()).max().unwrap_or(0);
    let mut b = Batch { rows: seqs.len(), len, inputs: vec![], targets: vec![], mask: vec![] };
    for s in seqs {
        let s = s.borrow();
        let pad = len - s.inputs.len();
        b.inputs.extend(s.inputs.iter().copied().chain(std::iter::repeat_n(PAD, pad)));
        b.targets.extend(s.targets.iter().copied().chain(std::iter::repeat_n(PAD, pad)));
        b.mask.extend(s.mask.iter().copied().chain(std::iter::repeat_n(false, pad)));
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_response_and_eos_targets_count() {
        let e = encode("ab", "xyz", 64).unwrap();
        assert_eq!(e.inputs, vec![BOS, 97, 98, 120, 121, 122]);
        assert_eq!(e.targets, vec![97, 98, 120, 121, 122, EOS]);
        assert_eq!(e.mask, vec![false, false, true, true, true, true]);
    }

    #[test]
    fn long_prompts_lose_their_start_and_long_responses_are_errors() {
        let e = encode("abcdef", "xy", 5).unwrap();
        assert_eq!(e.inputs, vec![BOS, 101, 102, 120, 121], "the prompt's end is kept");
        assert_eq!(e.mask.iter().filter(|&&m| m).count(), 3);
        assert_eq!(encode("a", "xyzw", 4), Err(TooLong { response: 4, max_len: 4 }));
        assert!(encode("", "xyz", 4).is_ok());
    }

    #[test]
    fn batches_pad_with_pad_tokens_outside_the_mask() {
        let b = batch(&[encode("a", "x", 16).unwrap(), encode("abc", "xy", 16).unwrap()]);
        assert_eq!((b.rows, b.len), (2, 6));
        assert_eq!(&b.inputs[..6], &[BOS, 97, 120, PAD, PAD, PAD]);
        assert_eq!(&b.mask[..6], &[false, true, true, false, false, false]);
    }
}
