# ObjectPush (m2r/ObjectPush-v0): SAC on frozen pretrained encoders from pixels (64 px and 128 px, 3 stacked
# frames to 30k, and to 100k with a constant and a falling learning rate, with 2 updates per step and batch 512
# to 30k, on the encoder pretrained with the auxiliary state loss (also with γ 0.99 and with 3-step returns) and on
# the one that appends its state readout (with plain and per-goal shaping) to 100k, both also at 128 px, a
# 60-episode encoder, with Tactile Gym 2's extended feature beside the images and its untrained control,
# a 3-step feature stack and the levers tried on it), RAD-SAC fine-tuning the 3-frame encoder, joint M2CURL-SAC and
# plain SAC from pixels on 3 frames to 20k, 15k and 10k, SAC-state; the PPO family from pixels to 30k, and with the KL cap 0.02 to 100k and
# 500k, on the images, the images and the extended feature, and touch and the feature; PPO-state. Linear probes of
# the encoders, one frame and a 3-step feature stack against random encoders (velocities), and the 3-frame encoder
# pretrained without and with the auxiliary state loss at three weights, and at 128 px (poses).
# docs/study.md and docs/rl-tuning.md read their tables from the report.
# Runs holding eval_50_episodes.csv also had their last policy played on 50 fresh episodes (`m2r eval
# RUN/model.zip --episodes 50 --seed 12345 --csv RUN/eval_50_episodes.csv`), which a grid with
# final_episodes: 50 does itself.
#   m2r study status studies/object_push.yaml      # each job's state (the runs are committed, the data and
#                                                  # encoders they were made with are not)
#   m2r study report studies/object_push.yaml      # -> studies/object_push/report/
name: object_push
description: SAC on frozen encoders and the PPO family on ObjectPush, from pixels, with the extended feature, from state
out: object_push                 # the study folder, beside this file: runs/ and report/ are committed
threads: 1

datasets:                        # m2r collect
  expert:                        # 12 episodes of the scripted expert
    env: m2r/ObjectPush-v0
    policy: expert
    episodes: 12
    workers: 1
    image_size: 64
    seed: 0
  expert_128px:                  # the same at 128 px (the paper's image size)
    env: m2r/ObjectPush-v0
    policy: expert
    episodes: 12
    workers: 1
    image_size: 128
    seed: 0
  noisy_expert60:                # 60 episodes of the expert with action noise 0.3
    env: m2r/ObjectPush-v0
    policy: expert
    expert_noise: 0.3
    episodes: 60
    workers: 1
    image_size: 64
    seed: 100
  noisy_expert60_128px: {env: m2r/ObjectPush-v0, policy: expert, expert_noise: 0.3, episodes: 60, workers: 1,
                         image_size: 128, seed: 100}   # the same at 128 px

encoders:                        # m2r pretrain: 64 features per modality, 256-wide heads, batch 64
  default:                       # the default recipe: 200 steps on the 12 expert episodes
    config: default
    dataset: expert
    max_steps: 200
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0
  default_128px:                 # the same recipe at 128 px
    config: default
    dataset: expert_128px
    max_steps: 200
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0
  frame_stack3:                  # the default recipe on 3 stacked frames
    config: default
    dataset: expert
    frame_stack: 3
    max_steps: 200
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0
  frame_stack3_state: &frame_stack3_state   # the same with the auxiliary state loss (m2r pretrain --state-weight 1):
    config: default                         # a linear head reads the privileged state off the features
    dataset: expert
    frame_stack: 3
    state_weight: 1.0
    max_steps: 200
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0
  frame_stack3_state10: {<<: *frame_stack3_state, state_weight: 10.0}   # at weight 10
  frame_stack3_state100: {<<: *frame_stack3_state, state_weight: 100.0}   # at weight 100
  frame_stack3_state10_1k: {<<: *frame_stack3_state, state_weight: 10.0, max_steps: 1000, val_every: 500,
                            ckpt_every: 500}   # at weight 10 for 1k steps
  frame_stack3_state10_readout: {<<: *frame_stack3_state, state_weight: 10.0, state_readout: true}   # at weight
                                 # 10, the head kept: the encoder appends its estimate of the state to the features
  frame_stack3_state10_readout_wide: {<<: *frame_stack3_state, dataset: [expert, noisy_expert60], state_weight: 10.0,
                                      state_readout: true, max_steps: 1000, val_every: 500, ckpt_every: 500}
                                 # the same on the 12 expert and 60 noisy-expert episodes, 1k steps
  frame_stack3_state10_128px: {<<: *frame_stack3_state, dataset: expert_128px, state_weight: 10.0}   # the state
                                 # loss at weight 10 on the 128 px expert episodes
  frame_stack3_state10_readout_128px: {<<: *frame_stack3_state, dataset: expert_128px, state_weight: 10.0,
                                       state_readout: true}   # the same, the state head kept (the readout)
  noisy_expert60_2k:             # 2k steps on the 60 noisy-expert episodes
    config: default
    dataset: noisy_expert60
    max_steps: 2000
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 500
    ckpt_every: 500
    seed: 0
  untrained:                     # the default encoder's random initialisation: 1 step at a learning rate of 1e-12
    config: default
    dataset: expert
    max_steps: 1
    lr: 1.0e-12
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 1
    ckpt_every: 1
    seed: 0

runs:
  # -- the SAC family (rl/object_push_sac.yaml) --------------------------------------------------------------
  sac_frozen:                    # SAC on the frozen default encoder; seed 1 to 100k
    config: object_push_sac
    algo: sac
    mode: frozen
    encoder: default
    seed: [0, 1]
    steps: 40000
    eval_freq: 5000
    threads: null                # unset, as these runs recorded it (a study's job runs OMP_NUM_THREADS=1)
    overrides:
      - {match: {seed: 1}, steps: 100000, threads: 1}
  sac_frozen_128px:              # at 128 px, on the 128 px encoder
    config: object_push_sac
    algo: sac
    mode: frozen
    encoder: default_128px
    image_size: 128
    seed: [0, 1]
    steps: 40000
    eval_freq: 5000
    variant: 128px
  sac_frozen_frame_stack3:       # on 3 stacked frames, on the 3-frame encoder
    config: object_push_sac
    algo: sac
    mode: frozen
    encoder: frame_stack3
    frame_stack: 3
    seed: 0
    steps: 30000
    eval_freq: 5000
    variant: 3-frame stack
  sac_frozen_frame_stack3_100k: &frame_stack3_100k   # the same to 100k; the job plays its last policy on 50 fresh
    config: object_push_sac                          # episodes itself
    algo: sac
    mode: frozen
    encoder: frame_stack3
    frame_stack: 3
    seed: 0
    steps: 100000
    eval_freq: 10000
    final_episodes: 50
    threads: 1
    variant: 3-frame stack, 100k
  sac_frozen_frame_stack3_lr_linear:   # the same, the learning rate falling linearly to 0 at 100k
    {<<: *frame_stack3_100k, lr_schedule: linear, seed: [0, 1, 2], variant: "3-frame stack, linear lr"}
  sac_frozen_frame_stack3_lr_linear_50k:   # the same to 50k, the learning rate reaching 0 there
    {<<: *frame_stack3_100k, lr_schedule: linear, seed: [0, 1], steps: 50000,
     variant: "3-frame stack, linear lr to 50k"}
  sac_frozen_frame_stack3_state_lr_linear:   # the same to 100k on the 3-frame encoder pretrained with the state
    {<<: *frame_stack3_100k, encoder: frame_stack3_state10, lr_schedule: linear, seed: [0, 1, 2],   # loss at weight 10
     variant: "3-frame stack, state loss, linear lr"}
  sac_frozen_frame_stack3_state_gamma99:   # the state-loss encoder, γ 0.99 (the paper's; the preset: 0.95) with the
    {<<: *frame_stack3_100k, encoder: frame_stack3_state10, lr_schedule: linear, gamma: 0.99, reward_scale: 2.0,
     seed: 0, variant: "3-frame stack, state loss, gamma 0.99, linear lr"}   # reward scale 2 (the preset: 10), so
                                 # the shaped reward (r_t - r_t-1) / (1 - γ) keeps its size
  sac_frozen_frame_stack3_state_nstep3:   # the state-loss encoder, 3-step returns (DrQ-v2's n)
    {<<: *frame_stack3_100k, encoder: frame_stack3_state10, lr_schedule: linear, n_steps: 3, seed: 0,
     variant: "3-frame stack, state loss, 3-step returns, linear lr"}
  sac_frozen_frame_stack3_readout_lr_linear:   # the same on the encoder that appends the state head's estimate
    {<<: *frame_stack3_100k, encoder: frame_stack3_state10_readout, lr_schedule: linear, seed: [0, 1, 2],
     variant: "3-frame stack, state readout, linear lr"}
  sac_frozen_frame_stack3_readout_per_goal:   # the same, shaping each step's progress towards the goal current
    {<<: *frame_stack3_100k, encoder: frame_stack3_state10_readout, lr_schedule: linear, shape_per_goal: true,
     seed: [0, 1, 2], variant: "3-frame stack, state readout, per-goal shaping, linear lr"}   # before it
  sac_frozen_frame_stack3_readout_wide_lr_linear:   # the same on the readout encoder of the wider data
    {<<: *frame_stack3_100k, encoder: frame_stack3_state10_readout_wide, lr_schedule: linear, seed: 0,
     variant: "3-frame stack, state readout, wider data, linear lr"}
  sac_frozen_frame_stack3_state_128px:   # the state-loss encoder at 128 px (the goal marker is a few pixels at 64)
    {<<: *frame_stack3_100k, encoder: frame_stack3_state10_128px, image_size: 128, lr_schedule: linear, seed: 0,
     variant: "128 px, 3-frame stack, state loss, linear lr"}
  sac_frozen_frame_stack3_readout_128px:   # the readout encoder at 128 px
    {<<: *frame_stack3_100k, encoder: frame_stack3_state10_readout_128px, image_size: 128, lr_schedule: linear,
     seed: 0, variant: "128 px, 3-frame stack, state readout, linear lr"}
  sac_frozen_frame_stack3_utd2:  # the 3-frame encoder, 2 gradient steps per env step (the preset: 1), to 30k
    {<<: *frame_stack3_100k, gradient_steps: 2, steps: 30000, variant: "3-frame stack, 2 updates per step"}
  sac_frozen_frame_stack3_batch512:  # the same with batches of 512 (the preset: 256) and one update per step
    {<<: *frame_stack3_100k, batch_size: 512, steps: 30000, variant: "3-frame stack, batch 512"}
  sac_frozen_noisy_expert60:     # on the 60-episode encoder
    config: object_push_sac
    algo: sac
    mode: frozen
    encoder: noisy_expert60_2k
    seed: 0
    steps: 20000
    eval_freq: 5000
    threads: null
    variant: 60-episode 2k-step encoder
  sac_frozen_feature_stack3_buffer100k:   # the same, the replay buffer holding every step of the run
    config: object_push_sac
    algo: sac
    mode: frozen
    encoder: default
    feature_stack: 3
    buffer_size: 100000
    seed: 0
    steps: 100000
    eval_freq: 10000
    variant: 3-feature stack, 100k buffer
  sac_frozen_feature_stack3:     # the images alone, the policy seeing the frozen features of the last 3 steps
    config: object_push_sac
    algo: sac
    mode: frozen
    encoder: default
    feature_stack: 3
    seed: [0, 1]                 # seed 2: seed: [0, 1, 2], then m2r study run studies/object_push.yaml --only
                                 #   sac_frozen_feature_stack3
    steps: 100000
    eval_freq: 10000
    variant: 3-feature stack
  sac_frozen_feature_stack3_lr_linear:   # the same, the learning rate falling linearly to 0 at 100k; the job plays
    config: object_push_sac              # its last policy on 50 fresh episodes itself (final_episodes)
    mode: frozen
    algo: sac
    encoder: default
    feature_stack: 3
    lr_schedule: linear
    seed: [0, 1]
    steps: 100000
    eval_freq: 10000
    final_episodes: 50
    variant: 3-feature stack, linear lr
  sac_frozen_feature_stack3_nstep3:   # the same, 3-step returns (the critic's target sums 3 rewards, DrQ-v2's n)
    config: object_push_sac
    mode: frozen
    algo: sac
    encoder: default
    feature_stack: 3
    n_steps: 3
    seed: [0, 1]
    steps: 100000
    eval_freq: 10000
    final_episodes: 50
    threads: 1
    variant: 3-feature stack, 3-step returns
  sac_frozen_feature_stack3_target_entropy:   # the same, SAC's target entropy -4 (its default: -2)
    config: object_push_sac
    mode: frozen
    algo: sac
    encoder: default
    feature_stack: 3
    target_entropy: -4.0
    seed: 0
    steps: 100000
    eval_freq: 10000
    final_episodes: 50
    variant: 3-feature stack, target entropy -4
  rad_sac_finetune_frame_stack3:  # the critic's gradient reaching the 3-frame encoder, with the random shift
    config: object_push_sac        # (DrQ's recipe on a pretrained encoder), batch 64
    algo: rad_sac
    mode: finetune
    encoder: frame_stack3
    frame_stack: 3
    batch_size: 64
    seed: 0
    steps: 20000
    eval_freq: 5000
    final_episodes: 50
    threads: 1
    variant: 3-frame stack, batch 64
  m2curl_sac_frame_stack3:       # joint M2CURL-SAC on 3 stacked frames (the official ObjectPush config), batch 64
    config: object_push_sac
    algo: m2curl_sac
    frame_stack: 3
    batch_size: 64
    seed: 0
    steps: 15000
    eval_freq: 5000
    final_episodes: 50
    threads: 1
    variant: 3-frame stack, batch 64
  sac_pixels_frame_stack3:       # plain SAC from pixels on 3 stacked frames, the encoder trained by the critic
    config: object_push_sac      # from scratch, no augmentation (the paper's SAC), on joint M2CURL-SAC's settings
    algo: sac
    mode: scratch
    frame_stack: 3
    batch_size: 64
    seed: 0
    steps: 10000
    eval_freq: 5000
    final_episodes: 50
    threads: 1
    variant: 3-frame stack, batch 64
  sac_frozen_feature:            # the images and the extended feature (TCP and goal pose)
    config: object_push_sac
    algo: sac
    mode: frozen
    encoder: default
    obs_mode: visuotactile_and_feature
    seed: [0, 1, 2]
    steps: 60000
    eval_freq: 5000
  sac_frozen_feature_untrained:  # the same on the untrained encoder
    config: object_push_sac
    algo: sac
    mode: frozen
    encoder: untrained
    obs_mode: visuotactile_and_feature
    seed: 0
    steps: 40000
    eval_freq: 5000
    variant: untrained encoder
  sac_state:                     # SAC-state
    config: object_push_sac
    algo: sac
    obs_mode: state
    seed: [0, 1, 2]
    steps: 20000
    eval_freq: 5000
    threads: null

  # -- the PPO family (rl/object_push_ppo.yaml), one process per run -----------------------------------------
  ppo_pixels:                    # the encoder trained with the policy, 30k
    config: object_push_ppo
    algo: [m2curl_ppo, ppo]
    seed: [0, 1]
    steps: 30000
    eval_freq: 5000
    subproc: false
    threads: null
  rad_ppo_pixels:
    config: object_push_ppo
    algo: rad_ppo
    seed: 0
    steps: 30000
    eval_freq: 5000
    subproc: false
    threads: null
  ppo_100k_target_kl_0.02:       # the KL cap 0.02 to 100k on each observation; RAD-PPO and M2CURL-PPO with the
    config: object_push_ppo      # cap on the policy's change on the rollout's own images (rollout-kl)
    algo: [m2curl_ppo, rad_ppo, ppo]
    obs_mode: [visuotactile, visuotactile_and_feature, tactile_and_feature]
    seed: [0, 1, 2]
    steps: 100000
    subproc: false
    target_kl: 0.02
    variant: 100k-target-kl-0.02-rollout-kl
    overrides:
      - {match: {algo: ppo}, variant: 100k-target-kl-0.02}
  ppo_100k_target_kl_0.02_shifted_kl:   # RAD-PPO and M2CURL-PPO made by an m2r whose cap read the KL of shifted
    config: object_push_ppo             # against unshifted images; m2r's cap reads the rollout's own images, so
                                        # these jobs now run as the rollout-kl grid's do
    algo: [m2curl_ppo, rad_ppo]
    seed: 0
    steps: 100000
    subproc: false
    target_kl: 0.02
    variant: 100k-target-kl-0.02
  ppo_500k_target_kl_0.02:       # the same cap to 500k from the images
    config: object_push_ppo
    algo: [m2curl_ppo, rad_ppo, ppo]
    seed: [0, 1, 2]
    steps: 500000
    subproc: false
    target_kl: 0.02
    variant: 500k-target-kl-0.02-rollout-kl
    overrides:
      - {match: {algo: ppo}, variant: 500k-target-kl-0.02}
  ppo_state:                     # PPO-state to 100k
    config: object_push_ppo
    algo: ppo
    obs_mode: state
    seed: [0, 1, 2]
    steps: 100000
    subproc: false
    threads: null
  ppo_state_target_kl_0.02:      # PPO-state with the cap
    config: object_push_ppo
    algo: ppo
    obs_mode: state
    seed: [0, 1, 2]
    steps: 100000
    subproc: false
    target_kl: 0.02
    variant: 100k-target-kl-0.02

# what the default encoder's features hold of the poses and velocities on the noisy expert's episodes (20 % held
# out), one frame and the 3-step feature stack the policy of the stack grids sees, against random encoders
# (velocities*); the same of the 3-frame encoder pretrained without and with the state loss (poses*)
probes:
  velocities:
    encoder: default
    dataset: noisy_expert60
    val_fraction: 0.2
  velocities_random: {encoder: default, dataset: noisy_expert60, val_fraction: 0.2, random_init: true,
                      init_seed: [0, 1, 2]}
  velocities_stack3: {encoder: default, dataset: noisy_expert60, val_fraction: 0.2, feature_stack: 3}
  velocities_stack3_random: {encoder: default, dataset: noisy_expert60, val_fraction: 0.2, feature_stack: 3,
                             random_init: true, init_seed: [0, 1, 2]}
  poses_frame_stack3: {encoder: frame_stack3, dataset: noisy_expert60, val_fraction: 0.2}
  poses_frame_stack3_state: {encoder: frame_stack3_state, dataset: noisy_expert60, val_fraction: 0.2}
  poses_frame_stack3_state10: {encoder: frame_stack3_state10, dataset: noisy_expert60, val_fraction: 0.2}
  poses_frame_stack3_state100: {encoder: frame_stack3_state100, dataset: noisy_expert60, val_fraction: 0.2}
  poses_frame_stack3_state10_1k: {encoder: frame_stack3_state10_1k, dataset: noisy_expert60, val_fraction: 0.2}
  poses_frame_stack3_state10_128px: {encoder: frame_stack3_state10_128px, dataset: noisy_expert60_128px,
                                     val_fraction: 0.2}   # at 128 px, on the noisy-expert episodes at 128 px

report:
  - milestones: [5000, 10000, 20000, 40000, 100000, 240000, 500000]   # every run grid: report/
  - {name: velocities, kind: probes, grids: [velocities, velocities_random, velocities_stack3,
                                            velocities_stack3_random]}
  - {name: poses, kind: probes, grids: [poses_frame_stack3, poses_frame_stack3_state, poses_frame_stack3_state10,
                                       poses_frame_stack3_state100, poses_frame_stack3_state10_1k,
                                       poses_frame_stack3_state10_128px]}
