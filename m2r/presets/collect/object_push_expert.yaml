# Expert rollouts of m2r/ObjectPush-v0 for pretraining: visuotactile, 64x64.
#   m2r collect --config object_push_expert                  # -> data/object_push_expert/
#   m2r collect --config object_push_expert --resume         # after an interruption
env: m2r/ObjectPush-v0
policy: expert
expert_noise: 0.1      # Gaussian action noise of the scripted expert: more varied contacts
episodes: 100
obs_mode: visuotactile
image_size: 64
seed: 0
workers: 2             # one shard file per worker; match your free cores
out: data/object_push_expert
