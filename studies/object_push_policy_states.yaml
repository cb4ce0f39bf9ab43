# ObjectPush: what the frozen 3-frame state-readout encoder (frame_stack3_state10_readout of object_push.yaml)
# holds of the state on the frames SAC's policies on it see, against the scripted expert's frames it was
# pretrained on: linear probes fitted on one dataset and scored on every episode of another
# (`m2r probe --test-data`), of that encoder and of the same recipe pretrained on a policy's states beside the
# expert's; and SAC on the latter. The policies are the final ones of grid
# sac_frozen_frame_stack3_readout_lr_linear of studies/object_push.yaml, seeds 0 and 1; their model.zip is not
# committed, so that grid runs first (the study refuses to start without it, naming the command; from a fresh
# clone, move that grid's committed run folders away first, or the study finds them done):
#   m2r study run studies/object_push.yaml --only sac_frozen_frame_stack3_readout_lr_linear
#   m2r study run studies/object_push_policy_states.yaml
#   m2r study report studies/object_push_policy_states.yaml      # -> studies/object_push_policy_states/report/
# docs/rl-tuning.md reads its tables from the report.
name: object_push_policy_states
description: probes of the state-readout encoder on the states SAC's policies visit, and an encoder pretrained on them
out: object_push_policy_states   # the study folder, beside this file: runs/, probes/ and report/ are committed
threads: 1

datasets:                        # m2r collect; policy: {study: FILE, run: GRID, seed: N} plays that run's final policy
  expert:                        # the 12 scripted-expert episodes of object_push.yaml's encoders
    env: m2r/ObjectPush-v0
    policy: expert
    episodes: 12
    workers: 1
    image_size: 64
    seed: 0
  policy_s0: &policy_s0          # 20 episodes of the seed-0 policy (its deterministic actions)
    env: m2r/ObjectPush-v0
    policy: {study: object_push.yaml, run: sac_frozen_frame_stack3_readout_lr_linear, seed: 0}   # its final model.zip
    deterministic: true
    episodes: 20
    workers: 1
    image_size: 64
    seed: 600
  policy_s0_fresh: {<<: *policy_s0, episodes: 10, seed: 500}   # 10 more of it, on other episode seeds
  policy_s1_fresh:               # 10 of the seed-1 policy, on those seeds
    {<<: *policy_s0, episodes: 10, seed: 500,
     policy: {study: object_push.yaml, run: sac_frozen_frame_stack3_readout_lr_linear, seed: 1}}
  expert_128px: {env: m2r/ObjectPush-v0, policy: expert, episodes: 12, workers: 1, image_size: 128, seed: 0}
                                 # the expert's episodes at 128 px
  policy_128px_s0: &policy_128px_s0   # 20 episodes of the seed-0 policy on the 128 px state-loss encoder
    env: m2r/ObjectPush-v0
    policy: {study: object_push.yaml, run: sac_frozen_frame_stack3_state_128px, seed: 0}
    deterministic: true
    episodes: 20
    workers: 1
    image_size: 128
    seed: 600
  policy_128px_s0_fresh: {<<: *policy_128px_s0, episodes: 10, seed: 500}   # 10 more of it, on other seeds

encoders:                        # m2r pretrain
  readout: &readout              # object_push.yaml's frame_stack3_state10_readout: 3 frames, the state loss at
    config: default              # weight 10 and its readout, 200 steps on the 12 expert episodes
    dataset: expert
    frame_stack: 3
    state_weight: 10.0
    state_readout: true
    max_steps: 200
    batch_size: 64
    features_dim: 64
    hidden_dim: 256
    val_every: 200
    ckpt_every: 200
    seed: 0
  readout_policy_states: {<<: *readout, dataset: [expert, policy_s0]}   # the same on the expert's 12 episodes and
                                                                          # the seed-0 policy's 20
  state_128px: {<<: *readout, dataset: expert_128px, state_readout: false}   # object_push.yaml's
                                 # frame_stack3_state10_128px: the same at 128 px, without the readout

probes:                          # m2r probe: fitted on dataset's training episodes (the encoder's split)
  expert_held_out: {encoder: [readout, readout_policy_states], dataset: expert}   # scored on held-out expert ones
  from_expert: {encoder: [readout, readout_policy_states], dataset: expert,         # scored on the policies' states
                test_dataset: [policy_s0_fresh, policy_s1_fresh]}
  from_policy: {encoder: [readout, readout_policy_states], dataset: policy_s0,      # fitted on the seed-0 policy's
                test_dataset: [policy_s0_fresh, policy_s1_fresh]}                    # states instead
  at_128px_held_out: {encoder: state_128px, dataset: expert_128px}                  # at 128 px: held-out expert
  at_128px: {encoder: state_128px, dataset: [expert_128px, policy_128px_s0],         # fitted on the expert's and
             test_dataset: policy_128px_s0_fresh}                                    # on the policy's frames

runs:
  sac_frozen_readout_policy_states:   # SAC on the frozen readout_policy_states encoder, otherwise grid
    config: object_push_sac           # sac_frozen_frame_stack3_readout_lr_linear of object_push.yaml
    algo: sac
    mode: frozen
    encoder: readout_policy_states
    frame_stack: 3
    lr_schedule: linear
    seed: 0
    steps: 100000
    eval_freq: 10000
    final_episodes: 50
    threads: 1
    variant: "3-frame stack, state readout, policy states, linear lr"

report:
  - milestones: [10000, 20000, 40000, 100000]
  - {name: policy_states, kind: probes, grids: [expert_held_out, from_expert, from_policy]}
  - {name: policy_states_128px, kind: probes, grids: [at_128px_held_out, at_128px]}
