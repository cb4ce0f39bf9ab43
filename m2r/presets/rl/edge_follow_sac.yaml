# SAC family (sac, rad_sac, m2curl_sac; SAC-state with --obs-mode state) on m2r/EdgeFollow-v0.
# SAC family on m2r/EdgeFollow-v0: shared by sac, rad_sac, m2curl_sac (pick with --algo) and the
# state baseline (--obs-mode state). The settings of docs/rl-tuning.md, the paper's values in comments beside
# them; elsewhere Paper / Tactile Gym 2 settings, and where the official configs
# gave a method and its baseline different values, the one below is used for both (docs/rl.md).
env: m2r/EdgeFollow-v0
obs_mode: visuotactile
image_size: 64             # the paper: 128 (docs/rl-tuning.md: 64 px is what 2 cores afford)
frame_stack: 1
n_envs: 1
steps: 100000             # the paper: 500000
eval_freq: 10000
eval_episodes: 10
seed: 0
features_dim: 512
architecture: nature
net_arch: [256, 256]
learning_rate: 0.0003
batch_size: 256            # the paper: 64
buffer_size: 100000
learning_starts: 2000      # the paper: 10000
gamma: 0.95
tau: 0.005
train_freq: 1
gradient_steps: 1
ent_coef: auto
# How training sees the reward and the state (docs/rl-tuning.md); evaluation keeps the task's own reward.
shape_reward: true         # potential-based shaping (r_t - r_{t-1}) / (1 - gamma); the paper: none
reward_scale: 10.0         # the paper: 1
normalize_obs: true        # VecNormalize of the state / cached features; the paper: none
normalize_reward: false
shift_padding: 4           # RAD/M2CURL random shift of the visual images (pixels)
tactile_shift_padding: null # of the tactile images; null: image size / 64 (2 px at 128)
# M2CURL (m2curl_sac only): the paper's SAC settings are M2CURLSettings' defaults (β 0.1, temperature 0.1,
# momentum 0.99, λ = 1, heads 128 / 2048), so only what differs from them would be set here
critic_encoder_copy_interval: 1000
