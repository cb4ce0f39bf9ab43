# The headline of the README: the paper's comparison on the three tasks, from the run grids of the task
# studies. For each task, the pixel (visuotactile 64 px) SAC family at the paper's batch of 64 (M2CURL-SAC
# trained jointly, RAD-SAC, SAC), SAC on the pretrained M2CURL encoder frozen or fine-tuned, the pixel PPO
# family to 100k or 500k with the 0.02 KL cap, and the state baselines; the expert-normalised score at each
# budget as the mean over seeds with a 95 % bootstrap interval, the fixed 50-episode evaluation of each
# final policy, the wall clock on 2 CPU cores and the paper's Table I on m2r's scale (docs/study.md).
#   m2r study report studies/paper.yaml            # -> studies/paper/report/ (summary.md, .csv, .png)
name: paper
description: the paper's comparison on EdgeFollow, ObjectPush and SurfaceFollowVert, summarised
out: paper

report:
  kind: summary
  studies: [edge_follow.yaml, object_push.yaml, surface_follow_vert.yaml]
  milestones: [10000, 20000, 100000, 500000]
  precision: 2
  methods:
    - M2CURL-SAC (joint, batch 64)
    - RAD-SAC (batch 64)
    - SAC (batch 64)
    - SAC (finetune, batch 64)
    - SAC (frozen)
    - SAC-state
    - M2CURL-PPO (joint, 100k-target-kl-0.02-rollout-kl)
    - RAD-PPO (100k-target-kl-0.02-rollout-kl)
    - PPO (100k-target-kl-0.02)
    - M2CURL-PPO (joint, 500k-target-kl-0.02-rollout-kl)
    - RAD-PPO (500k-target-kl-0.02-rollout-kl)
    - PPO (500k-target-kl-0.02)
    - PPO-state (100k-target-kl-0.02)
    - PPO-state
  compare:                       # mean and IQM over tasks, and P(method > other), at a budget or on the final
    - method: M2CURL-SAC (joint, batch 64)            # 50-episode evaluation (no budget)
      other: RAD-SAC (batch 64)
      budget: 10000
    - method: M2CURL-SAC (joint, batch 64)
      other: SAC (batch 64)
      budget: 10000
    - method: SAC (finetune, batch 64)
      other: M2CURL-SAC (joint, batch 64)
      budget: 10000
    - method: M2CURL-PPO (joint, 100k-target-kl-0.02-rollout-kl)
      other: RAD-PPO (100k-target-kl-0.02-rollout-kl)
    - method: M2CURL-PPO (joint, 100k-target-kl-0.02-rollout-kl)
      other: PPO (100k-target-kl-0.02)
