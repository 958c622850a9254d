//! Online RLHF for robotic control (Section 5.1, Appendix C.1): a synthetic teacher labels
//! pairs of rollout segments by the true reward, a reward model learns from them with the
//! Bradley–Terry or adaptive loss, and PPO learns from the model's predicted rewards.
//! In progress (issue 5): the teacher, the reward model and its stage metrics, and the
//! [`LearnedReward`] source that plugs into [`crate::ppo::train`].

mod reward_model;
pub mod teacher;

pub use reward_model::{LearnedReward, Method, RewardModel, RewardModelConfig, StageMetrics, ece};
