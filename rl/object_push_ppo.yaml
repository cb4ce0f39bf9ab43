# PPO family on m2r/ObjectPush-v0: shared by ppo, rad_ppo, m2curl_ppo (pick with --algo) and the
# state baseline (--obs-mode state). Paper / Tactile Gym 2 settings (docs/rl.md).
env: m2r/ObjectPush-v0
obs_mode: visuotactile
image_size: 128
frame_stack: 1
n_envs: 10
steps: 500000
eval_freq: 10000
eval_episodes: 10
seed: 0
features_dim: 512
architecture: nature
net_arch: [256, 256]
learning_rate: 0.0003
n_steps: 2048
batch_size: 64
n_epochs: 10
gamma: 0.95
gae_lambda: 0.9
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
target_kl: 0.1
aug_padding: 4           # RAD/M2CURL random shift of the visual images (pixels)
tactile_aug_padding: null # of the tactile images; null: image size / 64 (2 px at 128)
# M2CURL (m2curl_ppo only): the paper's β and τ for PPO, λ = 1
beta: 1.0
temperature: 0.05
momentum: 0.99
lambda_vv: 1.0
lambda_tt: 1.0
lambda_vt: 1.0
lambda_tv: 1.0
proj_dim: 128
hidden_dim: 2048
