# PPO family (ppo, rad_ppo, m2curl_ppo; PPO-state with --obs-mode state) on m2r/SurfaceFollowVert-v0.
# PPO family on m2r/SurfaceFollowVert-v0: shared by ppo, rad_ppo, m2curl_ppo (pick with --algo) and the
# state baseline (--obs-mode state). The settings of docs/rl-tuning.md, the paper's values in comments
# beside them (docs/rl.md); PPO needs more env steps than SAC here (rl-tuning.md).
env: m2r/SurfaceFollowVert-v0
obs_mode: visuotactile
image_size: 64             # the paper: 128
frame_stack: 1
n_envs: 8                  # the paper: 10
steps: 300000             # the paper: 500000 (PPO-state on EdgeFollow, 3 seeds: 0.75 ± 0.39 at 240k)
eval_freq: 10000
eval_episodes: 10
seed: 0
features_dim: 512
architecture: nature
net_arch: [256, 256]
learning_rate: 0.0003
n_steps: 64                # the paper: 2048 (100k steps were five updates)
batch_size: 128            # the paper: 64
n_epochs: 10
gamma: 0.95
gae_lambda: 0.95           # the paper: 0.9
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
target_kl: null            # the paper: 0.1
# How training sees the reward and the state (docs/rl-tuning.md); evaluation keeps the task's own reward.
shape_reward: true         # potential-based shaping (r_t - r_{t-1}) / (1 - gamma); the paper: none
reward_scale: 1.0
normalize_obs: true        # VecNormalize of the state / cached features; the paper: none
normalize_reward: true     # the paper: none
shift_padding: 4           # RAD/M2CURL random shift of the visual images (pixels)
tactile_shift_padding: null # of the tactile images; null: image size / 64 (2 px at 128)
# M2CURL (m2curl_ppo only): the paper's β and temperature for PPO; the rest are M2CURLSettings' defaults
# (momentum 0.99, λ = 1, heads 128 / 2048)
beta: 1.0
temperature: 0.05
