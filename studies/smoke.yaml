# The smallest whole study: expert rollouts of EdgeFollow -> an M2CURL encoder pretrained on them ->
# SAC on that encoder (frozen) and M2CURL-SAC trained jointly, 2 seeds each, at a few hundred env steps
# -> the report. About a minute on 2 cores; the tests run it (tests/test_study.py).
#   m2r study run studies/smoke.yaml --workers 2 && m2r study report studies/smoke.yaml
name: smoke
threads: 1                       # torch threads per job

datasets:
  edge:                          # m2r collect options
    config: edge_follow_expert
    episodes: 3
    max_episode_steps: 30
    expert_noise: 0.3
    workers: 1

encoders:
  edge:                          # m2r pretrain options, and the dataset it learns from
    config: default
    dataset: edge
    max_steps: 10
    batch_size: 32
    val_batch_size: 16
    features_dim: 32
    proj_dim: 32
    hidden_dim: 64
    norm_frames: 64
    val_every: 10
    ckpt_every: 5

runs:
  edge:                          # a grid of m2r finetune runs: one per algo and seed
    config: edge_follow_sac
    algo: [m2curl_sac, sac]
    seed: [0, 1]
    steps: 200
    eval_freq: 100
    eval_episodes: 1
    env_kwargs: {max_episode_steps: 30}
    learning_starts: 100
    buffer_size: 1000
    batch_size: 32
    train_freq: 4
    net_arch: [32, 32]
    features_dim: 32
    proj_dim: 32
    hidden_dim: 64
    overrides:
      - match: {algo: sac}       # SAC on the pretrained encoder, frozen
        mode: frozen
        encoder: edge

report:
  milestones: [100, 200]
  precision: 2
