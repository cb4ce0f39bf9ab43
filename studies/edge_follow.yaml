# EdgeFollow (m2r/EdgeFollow-v0) from pixels and from state, visuotactile 64 px: the PPO family (M2CURL-PPO,
# RAD-PPO, PPO, PPO on a frozen or fine-tuned pretrained encoder, PPO-state) to 30k and 100k env steps, the
# 100k runs four ways (constant and linear learning rate, KL caps 0.1 and 0.02); the SAC family at the paper's
# batch of 64 (M2CURL-SAC, RAD-SAC, SAC, SAC fine-tuning or frozen on the pretrained encoder), the paper's
# ablation on joint M2CURL-SAC (intra-only, inter-only, one modality), SAC on frozen encoders pretrained ten
# ways, and SAC-state. 3 seeds each. docs/study.md and docs/rl-tuning.md read their tables from the report.
# Runs holding eval_50_episodes.csv also had their last policy played on 50 fresh episodes (`m2r eval
# RUN/model.zip --episodes 50 --seed 12345 --csv RUN/eval_50_episodes.csv`), a step m2r study does not run.
#   m2r study status studies/edge_follow.yaml      # each job's state (the runs are committed, the data and
#                                                  # encoders they were made with are not)
#   m2r study report studies/edge_follow.yaml      # -> studies/edge_follow/report/
name: edge_follow
description: M2CURL, RAD and plain SAC/PPO on EdgeFollow from pixels, pretrain-then-freeze/fine-tune, ablations
out: edge_follow                 # the study folder, beside this file: runs/ and report/ are committed
threads: 1

datasets:                        # m2r collect: 12 episodes each, unless named
  expert:                        # the scripted expert
    env: m2r/EdgeFollow-v0
    policy: expert
    episodes: 12
    workers: 1
    image_size: 64
    seed: 0
  random:                        # a random policy, as many episodes
    env: m2r/EdgeFollow-v0
    policy: random
    episodes: 12
    workers: 1
    image_size: 64
    seed: 0
  noisy_expert60:                # 60 episodes of the expert with action noise 0.3
    env: m2r/EdgeFollow-v0
    policy: expert
    expert_noise: 0.3
    episodes: 60
    workers: 1
    image_size: 64
    seed: 100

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
  untrained:                     # its random initialisation: 1 step at a learning rate of 1e-12
    config: default
    dataset: expert
    max_steps: 1
    lr: 1.0e-12
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0
  intra_only:                    # L_VV and L_TT only
    config: default
    dataset: expert
    max_steps: 200
    lambda_vt: 0
    lambda_tv: 0
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0
  inter_only:                    # L_VT and L_TV only
    config: default
    dataset: expert
    max_steps: 200
    lambda_vv: 0
    lambda_tt: 0
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0
  visual_only:                   # the camera image alone (CURL)
    config: default
    dataset: expert
    max_steps: 200
    modalities: [visual]
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0
  tactile_only:                  # the tactile image alone (CURL)
    config: default
    dataset: expert
    max_steps: 200
    modalities: [tactile]
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0
  random_data:                   # the default recipe on the random-policy episodes
    config: default
    dataset: random
    max_steps: 200
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0
  expert_random:                 # the default recipe on the expert and random-policy episodes together
    config: default
    dataset: [expert, random]
    max_steps: 200
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0
  expert_2k:                     # 2k steps on the 12 expert episodes
    config: default
    dataset: expert
    max_steps: 2000
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 500
    ckpt_every: 500
    seed: 0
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

runs:
  # -- the SAC family (rl/edge_follow_sac.yaml) --------------------------------------------------------------
  sac_frozen:                    # SAC on each frozen encoder, at the preset's batch of 256
    config: edge_follow_sac
    algo: sac
    mode: frozen
    encoder: [default, untrained, intra_only, inter_only, visual_only, tactile_only, random_data, expert_random,
              expert_2k, noisy_expert60_2k]
    seed: [0, 1, 2]
    steps: 20000
    eval_freq: 5000
    threads: null                # unset, as these runs recorded it (a study's job runs OMP_NUM_THREADS=1)
    overrides:
      - {match: {encoder: [intra_only, inter_only], seed: [1, 2]}, threads: 1}
      - {match: {encoder: untrained}, variant: untrained encoder}
      - {match: {encoder: intra_only}, variant: intra-only encoder}
      - {match: {encoder: inter_only}, variant: inter-only encoder}
      - {match: {encoder: visual_only}, obs_mode: visual}
      - {match: {encoder: tactile_only}, obs_mode: tactile}
      - {match: {encoder: random_data}, variant: random-data encoder}
      - {match: {encoder: expert_random}, variant: expert+random-data encoder}
      - {match: {encoder: expert_2k}, variant: 2k-step encoder}
      - {match: {encoder: noisy_expert60_2k}, variant: 60-episode 2k-step encoder}
  sac_pixels:                    # the encoder trained with the policy, at the paper's batch of 64
    config: edge_follow_sac
    algo: [m2curl_sac, rad_sac, sac]
    seed: [0, 1, 2]
    steps: 20000
    eval_freq: 5000
    batch_size: 64
    variant: batch 64
  sac_pretrained:                # SAC fine-tuning the default encoder, and on it frozen, batch 64
    config: edge_follow_sac
    algo: sac
    mode: [finetune, frozen]
    encoder: default
    seed: [0, 1, 2]
    steps: 20000
    eval_freq: 5000
    batch_size: 64
    variant: batch 64
  m2curl_sac_inter_only:         # the paper's ablation on joint M2CURL-SAC: L_VT and L_TV only
    config: edge_follow_sac
    algo: m2curl_sac
    seed: [0, 1, 2]
    steps: 20000
    eval_freq: 5000
    batch_size: 64
    lambda_vv: 0
    lambda_tt: 0
    variant: batch 64, inter-only
  m2curl_sac_intra_only:         # L_VV and L_TT only
    config: edge_follow_sac
    algo: m2curl_sac
    seed: [0, 1, 2]
    steps: 20000
    eval_freq: 5000
    batch_size: 64
    lambda_vt: 0
    lambda_tv: 0
    variant: batch 64, intra-only
  m2curl_sac_one_modality:       # joint M2CURL-SAC on the camera image or the tactile image alone
    config: edge_follow_sac
    algo: m2curl_sac
    obs_mode: [visual, tactile]
    seed: [0, 1, 2]
    steps: 15000
    eval_freq: 5000
    batch_size: 64
    variant: batch 64
  sac_state:                     # SAC-state
    config: edge_follow_sac
    algo: sac
    obs_mode: state
    seed: [0, 1, 2]
    steps: 20000
    eval_freq: 5000
    threads: null

  # -- the PPO family (rl/edge_follow_ppo.yaml), one process per run -----------------------------------------
  ppo_pixels:                    # the encoder trained with the policy, 30k
    config: edge_follow_ppo
    algo: [m2curl_ppo, rad_ppo, ppo]
    seed: [0, 1, 2]
    steps: 30000
    subproc: false
    threads: null
  ppo_pretrained:                # PPO on the default encoder, frozen or fine-tuned, 30k
    config: edge_follow_ppo
    algo: ppo
    mode: [frozen, finetune]
    encoder: default
    seed: [0, 1, 2]
    steps: 30000
    subproc: false
    threads: null
  ppo_100k:                      # the same to 100k at the preset's constant learning rate
    config: edge_follow_ppo
    algo: [m2curl_ppo, rad_ppo, ppo]
    seed: [0, 1, 2]
    steps: 100000
    subproc: false
    variant: 100k
  ppo_100k_linear_lr:            # a learning rate falling linearly to 0 at 100k
    config: edge_follow_ppo
    algo: [m2curl_ppo, rad_ppo, ppo]
    seed: [0, 1, 2]
    steps: 100000
    subproc: false
    lr_schedule: linear
    variant: 100k-linear-lr
  ppo_100k_target_kl_0.1:        # the official code's KL cap
    config: edge_follow_ppo
    algo: [m2curl_ppo, rad_ppo, ppo]
    seed: [0, 1, 2]
    steps: 100000
    subproc: false
    target_kl: 0.1
    variant: 100k-target-kl-0.1
  ppo_100k_target_kl_0.02:       # a tighter cap. RAD-PPO's and M2CURL-PPO's runs here were made by an m2r whose
    config: edge_follow_ppo      # cap read the KL of shifted against unshifted images; m2r's cap reads the
                                 # policy's change on the rollout's own images (the rollout-kl grid), so these
                                 # two methods' jobs now run as that grid's do
    algo: [m2curl_ppo, rad_ppo, ppo]
    seed: [0, 1, 2]
    steps: 100000
    subproc: false
    target_kl: 0.02
    variant: 100k-target-kl-0.02
  ppo_100k_target_kl_0.02_rollout_kl:   # the 0.02 cap on the policy's change on the rollout's own images
    config: edge_follow_ppo
    algo: [m2curl_ppo, rad_ppo]
    seed: [0, 1, 2]
    steps: 100000
    subproc: false
    target_kl: 0.02
    variant: 100k-target-kl-0.02-rollout-kl
  ppo_state:                     # PPO-state, evaluated every 20k; seed 0 to 400k
    config: edge_follow_ppo
    algo: ppo
    obs_mode: state
    seed: [0, 1, 2]
    steps: 240000
    eval_freq: 20000
    threads: null
    overrides:
      - {match: {seed: 0}, steps: 400000}
  ppo_state_ent_coef:            # PPO-state with an entropy bonus (the preset has 0)
    config: edge_follow_ppo
    algo: ppo
    obs_mode: state
    seed: [0, 1, 2]
    steps: 240000
    eval_freq: 20000
    ent_coef: 0.01
    subproc: false
    variant: ent-coef-0.01
    threads: null

report:
  milestones: [5000, 10000, 20000, 40000, 100000, 240000, 500000]
