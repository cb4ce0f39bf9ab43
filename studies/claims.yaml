# The claims of docs/study.md, one summary report per group of claims, over the run grids of the task studies
# (no runs of its own). Each report: the expert-normalised score at each budget as the mean over seeds with a 95 %
# bootstrap interval and the number of seeds (10-episode evaluations), the fixed 50-episode evaluation of each
# final policy where the run has one, the wall clock, the paper's Table I on m2r's scale, a figure of the curves
# with 95 % bootstrap bands, and comparisons.md: mean and IQM over the tasks where both methods have scores, with
# stratified bootstrap intervals, and the probability of improvement (rliable), at a budget or on the final
# 50-episode evaluation (no budget).
# PPO runs evaluate at 10k, 20k, ... 90k and then at 100,352 (500,224 for 500k runs): the last rollout ends past
# the budget, so the budgets that read a PPO run's last evaluation are 30208, 100352 and 500224.
#   m2r study report studies/claims.yaml           # -> studies/claims/report/<name>/ (summary.md, .csv, .png,
#                                                  #    runs.md, .csv: each run by itself, comparisons.md)
name: claims
description: the paper's claims and m2r's own, each with the generated rows it rests on
out: claims

report:
  - name: sac                    # M2CURL-SAC against RAD-SAC and SAC; pretrain-then-freeze / fine-tune against joint
    kind: summary
    studies: [edge_follow.yaml, surface_follow_vert.yaml]
    milestones: [5000, 10000, 15000, 20000]
    precision: 2
    methods:
      - M2CURL-SAC (joint, batch 64)
      - RAD-SAC (batch 64)
      - SAC (batch 64)
      - SAC (finetune, batch 64)
      - SAC (frozen, batch 64)
      - SAC (frozen)
      - SAC-state
    compare:
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "RAD-SAC (batch 64)"
        budget: 10000
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "SAC (batch 64)"
        budget: 10000
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "RAD-SAC (batch 64)"
        budget: 15000
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "SAC (batch 64)"
        budget: 15000
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "RAD-SAC (batch 64)"
        budget: 20000
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "SAC (batch 64)"
        budget: 20000
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "RAD-SAC (batch 64)"
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "SAC (batch 64)"
      - method: "SAC (finetune, batch 64)"
        other: "M2CURL-SAC (joint, batch 64)"
        budget: 10000
      - method: "SAC (finetune, batch 64)"
        other: "M2CURL-SAC (joint, batch 64)"
        budget: 20000
      - method: "SAC (finetune, batch 64)"
        other: "M2CURL-SAC (joint, batch 64)"
      - method: "SAC (frozen, batch 64)"
        other: "M2CURL-SAC (joint, batch 64)"
        budget: 10000
      - method: "SAC (frozen, batch 64)"
        other: "M2CURL-SAC (joint, batch 64)"
        budget: 20000

  - name: ablation               # the paper's ablation on joint M2CURL-SAC (EdgeFollow): the terms, one modality
    kind: summary
    studies: [edge_follow.yaml]
    milestones: [5000, 10000, 15000, 20000]
    precision: 2
    methods:
      - M2CURL-SAC (joint, batch 64)
      - M2CURL-SAC (joint, batch 64, inter-only)
      - M2CURL-SAC (joint, batch 64, intra-only)
      - RAD-SAC (batch 64)
      - SAC (batch 64)
      - M2CURL-SAC (joint, batch 64) [tactile]
      - M2CURL-SAC (joint, batch 64) [visual]
    compare:
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "M2CURL-SAC (joint, batch 64, inter-only)"
        budget: 15000
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "M2CURL-SAC (joint, batch 64, intra-only)"
        budget: 15000
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "M2CURL-SAC (joint, batch 64, inter-only)"
        budget: 20000
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "M2CURL-SAC (joint, batch 64, intra-only)"
        budget: 20000
      - method: "M2CURL-SAC (joint, batch 64, inter-only)"
        other: "RAD-SAC (batch 64)"
        budget: 15000
      - method: "M2CURL-SAC (joint, batch 64, intra-only)"
        other: "RAD-SAC (batch 64)"
        budget: 15000
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "M2CURL-SAC (joint, batch 64) [tactile]"
        budget: 15000
      - method: "M2CURL-SAC (joint, batch 64)"
        other: "M2CURL-SAC (joint, batch 64) [visual]"
        budget: 15000

  - name: encoders               # SAC on frozen encoders (EdgeFollow): the pretraining data, steps, terms, modality
    kind: summary
    studies: [edge_follow.yaml]
    milestones: [5000, 10000, 20000]
    precision: 2
    methods:
      - SAC (frozen)
      - SAC (frozen, untrained encoder)
      - SAC (frozen, random-data encoder)
      - SAC (frozen, expert+random-data encoder)
      - SAC (frozen, 2k-step encoder)
      - SAC (frozen, 60-episode 2k-step encoder)
      - SAC (frozen, intra-only encoder)
      - SAC (frozen, inter-only encoder)
      - SAC (frozen) [tactile]
      - SAC (frozen) [visual]
    compare:
      - method: "SAC (frozen)"
        other: "SAC (frozen, untrained encoder)"
        budget: 20000
      - method: "SAC (frozen, random-data encoder)"
        other: "SAC (frozen)"
        budget: 20000
      - method: "SAC (frozen, expert+random-data encoder)"
        other: "SAC (frozen)"
        budget: 20000
      - method: "SAC (frozen)"
        other: "SAC (frozen, 2k-step encoder)"
        budget: 20000
      - method: "SAC (frozen, 60-episode 2k-step encoder)"
        other: "SAC (frozen)"
        budget: 20000
      - method: "SAC (frozen)"
        other: "SAC (frozen, intra-only encoder)"
        budget: 20000
      - method: "SAC (frozen)"
        other: "SAC (frozen, inter-only encoder)"
        budget: 20000
      - method: "SAC (frozen) [tactile]"
        other: "SAC (frozen)"
        budget: 20000

  - name: ppo                    # M2CURL-PPO against RAD-PPO and PPO with the KL cap 0.02, three tasks; ObjectPush to 500k
    kind: summary
    studies: [edge_follow.yaml, object_push.yaml, surface_follow_vert.yaml]
    milestones: [10000, 20000, 50000, 100352, 500224]
    precision: 2
    methods:
      - M2CURL-PPO (joint, 100k-target-kl-0.02-rollout-kl)
      - RAD-PPO (100k-target-kl-0.02-rollout-kl)
      - PPO (100k-target-kl-0.02)
      - M2CURL-PPO (joint, 500k-target-kl-0.02-rollout-kl)
      - RAD-PPO (500k-target-kl-0.02-rollout-kl)
      - PPO (500k-target-kl-0.02)
      - PPO-state (100k-target-kl-0.02)
      - PPO-state
    compare:
      - method: "M2CURL-PPO (joint, 100k-target-kl-0.02-rollout-kl)"
        other: "RAD-PPO (100k-target-kl-0.02-rollout-kl)"
        budget: 10000
      - method: "M2CURL-PPO (joint, 100k-target-kl-0.02-rollout-kl)"
        other: "PPO (100k-target-kl-0.02)"
        budget: 10000
      - method: "M2CURL-PPO (joint, 500k-target-kl-0.02-rollout-kl)"
        other: "RAD-PPO (500k-target-kl-0.02-rollout-kl)"
      - method: "M2CURL-PPO (joint, 500k-target-kl-0.02-rollout-kl)"
        other: "PPO (500k-target-kl-0.02)"

  - name: ppo_stability          # the pixel PPO methods to 100k: constant and linear learning rate, KL caps 0.1 and 0.02
    kind: summary
    studies: [edge_follow.yaml, surface_follow_vert.yaml]
    milestones: [10000, 50000, 100352]
    precision: 2
    methods:
      - M2CURL-PPO (joint, 100k)
      - M2CURL-PPO (joint, 100k-linear-lr)
      - M2CURL-PPO (joint, 100k-target-kl-0.1)
      - M2CURL-PPO (joint, 100k-target-kl-0.02-rollout-kl)
      - RAD-PPO (100k)
      - RAD-PPO (100k-linear-lr)
      - RAD-PPO (100k-target-kl-0.1)
      - RAD-PPO (100k-target-kl-0.02-rollout-kl)
      - PPO (100k)
      - PPO (100k-linear-lr)
      - PPO (100k-target-kl-0.1)
      - PPO (100k-target-kl-0.02)
    compare:
      - method: "PPO (100k-target-kl-0.02)"
        other: "PPO (100k)"
        budget: 100352
      - method: "PPO (100k-linear-lr)"
        other: "PPO (100k)"
        budget: 100352
      - method: "M2CURL-PPO (joint, 100k-target-kl-0.02-rollout-kl)"
        other: "M2CURL-PPO (joint, 100k)"
        budget: 100352
      - method: "RAD-PPO (100k-target-kl-0.02-rollout-kl)"
        other: "RAD-PPO (100k)"
        budget: 100352

  - name: ppo_pretrained         # PPO on the pretrained encoder, frozen or fine-tuned, against the joint method (EdgeFollow, 30k)
    kind: summary
    studies: [edge_follow.yaml]
    milestones: [10000, 20000, 30208]
    precision: 2
    methods:
      - M2CURL-PPO (joint)
      - RAD-PPO
      - PPO
      - PPO (finetune)
      - PPO (frozen)
    compare:
      - method: "PPO (finetune)"
        other: "M2CURL-PPO (joint)"
        budget: 30208
      - method: "PPO (frozen)"
        other: "M2CURL-PPO (joint)"
        budget: 30208

  - name: object_push            # ObjectPush: from the images, with the extended feature, on touch and the feature, from state
    kind: summary
    studies: [object_push.yaml]
    milestones: [20000, 40000, 60000, 100352]
    precision: 2
    methods:
      - SAC (frozen)
      - SAC (frozen, 128px)
      - SAC (frozen) [+feature]
      - SAC (frozen, untrained encoder) [+feature]
      - SAC-state
      - M2CURL-PPO (joint, 100k-target-kl-0.02-rollout-kl)
      - RAD-PPO (100k-target-kl-0.02-rollout-kl)
      - PPO (100k-target-kl-0.02)
      - M2CURL-PPO (joint, 100k-target-kl-0.02-rollout-kl) [+feature]
      - RAD-PPO (100k-target-kl-0.02-rollout-kl) [+feature]
      - PPO (100k-target-kl-0.02) [+feature]
      - M2CURL-PPO (joint, 100k-target-kl-0.02-rollout-kl) [tactile+feature]
      - RAD-PPO (100k-target-kl-0.02-rollout-kl) [tactile+feature]
      - PPO (100k-target-kl-0.02) [tactile+feature]
      - PPO-state (100k-target-kl-0.02)
    compare:
      - method: "SAC (frozen) [+feature]"
        other: "SAC (frozen)"
        budget: 20000
      - method: "SAC (frozen) [+feature]"
        other: "SAC (frozen)"
        budget: 40000
      - method: "RAD-PPO (100k-target-kl-0.02-rollout-kl) [+feature]"
        other: "RAD-PPO (100k-target-kl-0.02-rollout-kl)"
      - method: "RAD-PPO (100k-target-kl-0.02-rollout-kl) [+feature]"
        other: "M2CURL-PPO (joint, 100k-target-kl-0.02-rollout-kl) [+feature]"
      - method: "PPO (100k-target-kl-0.02) [tactile+feature]"
        other: "PPO (100k-target-kl-0.02)"
  - name: object_push_pixels     # ObjectPush from the images alone: SAC on the frozen encoder, one frame or a 3-step feature stack
    kind: summary
    studies: [object_push.yaml]
    milestones: [10000, 20000, 50000, 100000]
    precision: 2
    methods:
      - SAC (frozen)
      - SAC (frozen, 3-feature stack)
      - SAC (frozen, 3-feature stack, 100k buffer)
      - SAC (frozen, 3-feature stack, linear lr)
      - SAC (frozen, 3-feature stack, target entropy -4)
      - SAC (frozen) [+feature]
      - SAC-state
