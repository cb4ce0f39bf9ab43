# SurfaceFollowVert (m2r/SurfaceFollowVert-v0) from pixels and from state, visuotactile 64 px: the SAC family at
# the paper's batch of 64 (M2CURL-SAC, RAD-SAC, SAC, SAC fine-tuning or frozen on the pretrained encoder) to
# 10k, SAC on the frozen encoder at the preset's batch of 256, SAC-state; the PPO family from pixels to 20k and
# 100k (constant learning rate and KL cap 0.02), PPO-state. 3 seeds each. docs/study.md and docs/rl-tuning.md
# read their tables from the report.
# Runs holding eval_50_episodes.csv also had their last policy played on 50 fresh episodes (`m2r eval
# RUN/model.zip --episodes 50 --seed 12345 --csv RUN/eval_50_episodes.csv`), a step m2r study does not run.
#   m2r study status studies/surface_follow_vert.yaml   # each job's state (the runs are committed, the data
#                                                       # and encoder they were made with are not)
#   m2r study report studies/surface_follow_vert.yaml   # -> studies/surface_follow_vert/report/
name: surface_follow_vert
description: M2CURL, RAD and plain SAC/PPO on SurfaceFollowVert from pixels, pretrain-then-freeze/fine-tune, from state
out: surface_follow_vert         # the study folder, beside this file: runs/ and report/ are committed
threads: 1

datasets:
  expert:                        # m2r collect: 12 episodes of the scripted expert
    env: m2r/SurfaceFollowVert-v0
    policy: expert
    episodes: 12
    workers: 1
    image_size: 64
    seed: 0

encoders:
  default:                       # m2r pretrain, the default recipe: 200 steps, 64 features per modality,
    config: default              # 256-wide heads, batch 64
    dataset: expert
    max_steps: 200
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0

runs:
  # -- the SAC family (rl/surface_follow_vert_sac.yaml) ------------------------------------------------------
  sac_frozen:                    # SAC on the frozen encoder, at the preset's batch of 256; seed 0 to 20k
    config: surface_follow_vert_sac
    algo: sac
    mode: frozen
    encoder: default
    seed: [0, 1, 2]
    steps: 10000
    eval_freq: 5000
    threads: null                # unset, as these runs recorded it (a study's job runs OMP_NUM_THREADS=1)
    overrides:
      - {match: {seed: 0}, steps: 20000}
  sac_pixels:                    # the encoder trained with the policy, at the paper's batch of 64
    config: surface_follow_vert_sac
    algo: [m2curl_sac, rad_sac, sac]
    seed: [0, 1, 2]
    steps: 10000
    eval_freq: 5000
    batch_size: 64
    variant: batch 64
  sac_pretrained:                # SAC fine-tuning the encoder, and on it frozen, batch 64
    config: surface_follow_vert_sac
    algo: sac
    mode: [finetune, frozen]
    encoder: default
    seed: [0, 1, 2]
    steps: 10000
    eval_freq: 5000
    batch_size: 64
    variant: batch 64
  sac_state:                     # SAC-state
    config: surface_follow_vert_sac
    algo: sac
    obs_mode: state
    seed: [0, 1, 2]
    steps: 20000
    eval_freq: 5000
    threads: null

  # -- the PPO family (rl/surface_follow_vert_ppo.yaml), one process per run ---------------------------------
  ppo_pixels:                    # the encoder trained with the policy, 20k
    config: surface_follow_vert_ppo
    algo: [m2curl_ppo, rad_ppo, ppo]
    seed: [0, 1, 2]
    steps: 20000
    eval_freq: 5000
    subproc: false
    threads: null
  ppo_100k:                      # to 100k at the preset's constant learning rate
    config: surface_follow_vert_ppo
    algo: [m2curl_ppo, rad_ppo, ppo]
    seed: [0, 1, 2]
    steps: 100000
    subproc: false
    variant: 100k
  ppo_100k_target_kl_0.02:       # the KL cap 0.02; RAD-PPO and M2CURL-PPO on the policy's change on the
    config: surface_follow_vert_ppo   # rollout's own images (rollout-kl)
    algo: [m2curl_ppo, rad_ppo, ppo]
    seed: [0, 1, 2]
    steps: 100000
    subproc: false
    target_kl: 0.02
    variant: 100k-target-kl-0.02-rollout-kl
    overrides:
      - {match: {algo: ppo}, variant: 100k-target-kl-0.02}
  ppo_state:                     # PPO-state, the preset's 300k
    config: surface_follow_vert_ppo
    algo: ppo
    obs_mode: state
    seed: [0, 1, 2]
    steps: 300000
    subproc: false
    threads: null

report:
  milestones: [5000, 10000, 20000, 40000, 100000, 240000, 500000]
