# The search behind the SAC and PPO presets (docs/rl-tuning.md): plain SAC and PPO on EdgeFollow's state, seed 0,
# from SB3's defaults (256-256 MLPs, learning rate 3e-4; PPO: 10 epochs, GAE 0.95, no entropy bonus; SAC: a 1M
# buffer, one gradient step per env step, the temperature tuned), changing γ, normalisation, rollout size, reward
# scale and shaping one at a time; 10-episode evaluations. A few minutes per run on a core.
#   m2r study run studies/rl_tuning.yaml && m2r study report studies/rl_tuning.yaml   # -> rl_tuning/report/
name: rl_tuning
description: the SAC and PPO settings search on EdgeFollow's state (docs/rl-tuning.md)
out: rl_tuning                   # the study folder, beside this file: runs/ and report/ are committed
threads: 1

runs:
  P1: &ppo                       # PPO, γ 0.99, observations and rewards normalised, 8 envs × 64 steps, batch 128
    env: m2r/EdgeFollow-v0
    obs_mode: state
    algo: ppo
    seed: 0
    net_arch: [256, 256]
    gamma: 0.99
    normalize_obs: true
    normalize_reward: true
    shape_reward: false
    n_envs: 8
    n_steps: 64
    batch_size: 128
    steps: 150000
    eval_freq: 25000
    eval_episodes: 10
    variant: P1
  P4: {<<: *ppo, gamma: 0.95, variant: P4}                                   # P1 with γ 0.95
  P5: {<<: *ppo, gamma: 0.8, steps: 80000, eval_freq: 20000, variant: P5}    # P1 with γ 0.8
  P7: &p7 {<<: *ppo, gamma: 0.95, shape_reward: true, steps: 100000, eval_freq: 20000, variant: P7}   # P4, shaped
  P8: {<<: *p7, n_steps: 256, batch_size: 256, steps: 80000, variant: P8}    # P7 with 8 × 256-step rollouts
  sac: &sac                      # SAC, γ 0.95, batch 256, 10k random steps first, the raw reward
    env: m2r/EdgeFollow-v0
    obs_mode: state
    algo: sac
    seed: 0
    net_arch: [256, 256]
    gamma: 0.95
    normalize_obs: false
    normalize_reward: false
    shape_reward: false
    reward_scale: 1.0
    batch_size: 256
    learning_starts: 10000
    steps: 20000
    eval_freq: 10000
    eval_episodes: 10
    variant: S0
  S1: {<<: *sac, reward_scale: 100.0, learning_starts: 5000, eval_freq: 5000, variant: S1}   # rewards × 100
  S3: {<<: *sac, reward_scale: 100.0, gamma: 0.8, learning_starts: 2000, steps: 10000, eval_freq: 5000,
       variant: S3}                                                          # S1 with γ 0.8, 2k random steps
  S5: {<<: *sac, reward_scale: 10.0, learning_starts: 2000, shape_reward: true, normalize_obs: true,
       eval_freq: 5000, variant: S5}                                         # shaped × 10, observations normalised

report:                          # scores at each budget (one seed: no interval), and the learning curves
  - name: ppo
    kind: summary
    grids: [P1, P4, P5, P7, P8]
    milestones: [20000, 25000, 50000, 75000, 80000, 100000, 150000]
    precision: 2
  - name: sac
    kind: summary
    grids: [sac, S1, S3, S5]
    milestones: [5000, 10000, 15000, 20000]
    precision: 2
  # the chosen settings on every task, 3 seeds (the runs of the task studies; docs/rl-tuning.md's confirmation)
  - name: confirmed
    kind: summary
    grids: []
    studies: [edge_follow.yaml, object_push.yaml, surface_follow_vert.yaml]
    milestones: [5000, 10000, 20000, 30000, 35000, 40000, 60000, 100000, 240000]
    precision: 2
    methods:
      - SAC-state
      - SAC (frozen)
      - SAC (frozen, 128px)
      - SAC (frozen) [+feature]
      - PPO-state
  # PPO-state with the PPO preset on every task, and with an entropy bonus on EdgeFollow, seed by seed (runs.md)
  - name: ppo_state
    kind: summary
    grids: []
    studies: [edge_follow.yaml, object_push.yaml, surface_follow_vert.yaml]
    milestones: [10000, 20000, 30000, 100000, 160000, 240000]
    precision: 2
    methods:
      - PPO-state
      - PPO-state (ent-coef-0.01)
  # every ObjectPush run from pixels and touch with the presets, seed by seed (runs.md)
  - name: object_push_pixels
    kind: summary
    grids: []
    studies: [object_push.yaml]
    milestones: [5000, 10000, 20000, 30000, 35000, 40000, 50000, 60000, 100000]
    precision: 2
    methods:
      - SAC (frozen) [+feature]
      - SAC (frozen, untrained encoder) [+feature]
      - SAC (frozen)
      - SAC (frozen, 128px)
      - SAC (frozen, 3-frame stack)
      - SAC (frozen, 60-episode 2k-step encoder)
      - RAD-PPO
      - PPO
      - M2CURL-PPO (joint)
  # SAC on the frozen encoder with a 3-step feature stack on ObjectPush, and the levers tried on it (runs.md)
  - name: feature_stack
    kind: summary
    grids: []
    studies: [object_push.yaml]
    milestones: [10000, 20000, 30000, 40000, 50000, 60000, 70000, 80000, 90000, 100000]
    precision: 2
    methods:
      - SAC (frozen, 3-feature stack)
      - SAC (frozen, 3-feature stack, 100k buffer)
      - SAC (frozen, 3-feature stack, linear lr)
      - SAC (frozen, 3-feature stack, target entropy -4)
      - SAC (frozen, 3-feature stack, 3-step returns)
  # ObjectPush: SAC on the frozen encoder pretrained on 3 stacked frames, to 100k, beside the 3-step feature stack
  # of the default encoder, each with a constant and a linearly falling learning rate, that rate reaching 0 at 50k,
  # the encoder pretrained with the auxiliary state loss (with γ 0.99 and with 3-step returns; and its state
  # readout, with plain and per-goal shaping, on wider data, and on a policy's states: object_push_policy_states.yaml;
  # both at 128 px), and 2 updates per env step or batches of 512 to 30k (runs.md)
  - name: frame_stack
    kind: summary
    grids: []
    studies: [object_push.yaml, object_push_policy_states.yaml]
    milestones: [10000, 20000, 30000, 40000, 50000, 60000, 70000, 80000, 90000, 100000]
    precision: 2
    methods:
      - SAC (frozen, 3-feature stack)
      - SAC (frozen, 3-feature stack, linear lr)
      - SAC (frozen, 3-frame stack, 100k)
      - SAC (frozen, 3-frame stack, linear lr)
      - SAC (frozen, 3-frame stack, linear lr to 50k)
      - SAC (frozen, 3-frame stack, state loss, linear lr)
      - SAC (frozen, 3-frame stack, state loss, gamma 0.99, linear lr)
      - SAC (frozen, 3-frame stack, state loss, 3-step returns, linear lr)
      - SAC (frozen, 3-frame stack, state readout, linear lr)
      - SAC (frozen, 3-frame stack, state readout, per-goal shaping, linear lr)
      - SAC (frozen, 3-frame stack, state readout, wider data, linear lr)
      - SAC (frozen, 3-frame stack, state readout, policy states, linear lr)
      - SAC (frozen, 128 px, 3-frame stack, state loss, linear lr)
      - SAC (frozen, 128 px, 3-frame stack, state readout, linear lr)
      - SAC (frozen, 3-frame stack, 2 updates per step)
      - SAC (frozen, 3-frame stack, batch 512)
  # ObjectPush: the encoder trained by the critic's gradient (RAD-SAC fine-tuning the 3-frame encoder) and jointly
  # with the contrastive term (M2CURL-SAC), beside SAC on frozen encoders over the same first 20k steps (runs.md)
  - name: encoder_gradient
    kind: summary
    grids: []
    studies: [object_push.yaml]
    milestones: [5000, 10000, 15000, 20000]
    precision: 2
    methods:
      - SAC (frozen)
      - SAC (frozen, 3-frame stack)
      - RAD-SAC (finetune, 3-frame stack, batch 64)
      - M2CURL-SAC (joint, 3-frame stack, batch 64)
      - SAC (3-frame stack, batch 64)
