//! The synthetic preference teacher of the robotic-control study (Section 5.1, App. C.1):
//! segments of a rollout, a shuffled 50/50 train/test split, and every pair of a minibatch
//! labelled by the true reward (the larger sum wins; a tie goes to the first index).

use crate::rng::Rng;

/// A segment: `len` consecutive steps of one episode, starting at `start`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Segment {
    /// First step index in the rollout.
    pub start: usize,
    /// Steps.
    pub len: usize,
}

/// Cuts a rollout into segments of `len` steps that never cross an episode boundary
/// (`dones[t]`: the episode ended after step t); a shorter tail of an episode is dropped.
pub fn segments(dones: &[bool], len: usize) -> Vec<Segment> {
    assert!(len > 0, "segment length must be positive");
    let mut out = vec![];
    let mut start = 0;
    for (t, &done) in dones.iter().enumerate() {
        if t + 1 - start == len {
            out.push(Segment { start, len });
            start = t + 1;
        }
        if done {
            start = t + 1;
        }
    }
    out
}

/// Shuffles `items` and splits them into a train and a test half (train gets the extra one).
pub fn split_half<T: Copy>(items: &[T], rng: &mut Rng) -> (Vec<T>, Vec<T>) {
    let mut v = items.to_vec();
    for i in (1..v.len()).rev() {
        v.swap(i, rng.below(i + 1));
    }
    let test = v.split_off(v.len().div_ceil(2));
    (v, test)
}

/// Every pair `(i, j)`, `i < j`, of a minibatch of `n` items with true returns `returns`,
/// ordered `(winner, loser)`: the larger return wins, a tie goes to `i`.
pub fn label_pairs(returns: &[f64]) -> Vec<(usize, usize)> {
    let n = returns.len();
    let mut out = Vec::with_capacity(n * n.saturating_sub(1) / 2);
    for i in 0..n {
        for j in i + 1..n {
            out.push(if returns[j] > returns[i] { (j, i) } else { (i, j) });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_pairs_are_labelled_by_the_true_reward_with_ties_to_the_first() {
        let pairs = label_pairs(&[1.0, 3.0, 3.0, -2.0]);
        assert_eq!(pairs.len(), 6);
        assert_eq!(pairs, vec![(1, 0), (2, 0), (0, 3), (1, 2), (1, 3), (2, 3)]);
        assert_eq!(label_pairs(&[0.5; 64]).len(), 2016);
    }

    #[test]
    fn segments_never_cross_an_episode_boundary() {
        // Episodes end after steps 4 and 6.
        let dones = [false, false, false, false, true, false, true, false, false, false];
        let s = segments(&dones, 2);
        assert_eq!(
            s,
            vec![
                Segment { start: 0, len: 2 },
                Segment { start: 2, len: 2 },
                Segment { start: 5, len: 2 },
                Segment { start: 7, len: 2 }
            ]
        );
        assert_eq!(segments(&dones, 1).len(), 10);
        for seg in segments(&dones, 3) {
            assert!(!dones[seg.start..seg.start + seg.len - 1].iter().any(|&d| d), "{seg:?}");
        }
    }

    #[test]
    fn train_and_test_halves_are_disjoint_and_cover_everything() {
        let items: Vec<usize> = (0..101).collect();
        let (train, test) = split_half(&items, &mut Rng::new(3));
        assert_eq!((train.len(), test.len()), (51, 50));
        let mut all: Vec<usize> = train.iter().chain(&test).copied().collect();
        all.sort();
        assert_eq!(all, items);
    }
}
