# The pretraining results of docs/pretrain.md: M2CURL encoders (NatureCNN and the CURL encoder) pretrained on
# expert rollouts of each task, their ablations, pretraining seeds, tactile shifts and data sizes. This file
# holds the m2r collect, m2r pretrain and m2r probe jobs of every table; it has no RL runs.
#
# Each table is a probe grid: the encoders' linear probes against random-init encoders probed on the same held-out
# split, reported by `m2r study report studies/pretrain.yaml` under pretrain/report/<name>/. The probes' results
# (probe.json, with the encoder's pretraining metrics, and config.yaml) are committed under pretrain/probes/;
# the datasets and encoders are not. To run one table and what it needs:
#   m2r study run studies/pretrain.yaml --only fresh fresh_random && m2r study report studies/pretrain.yaml
#
# Every encoder but those of the fresh datasets shifts both modalities by up to ±4 px (tactile_shift_padding: 4),
# the shift both had before the tactile images got their own default (image size / 64: ±1 px at 64 px).
#   m2r study status studies/pretrain.yaml
name: pretrain
description: M2CURL pretraining on expert rollouts of each task, probed against random-init encoders (docs/pretrain.md)
out: pretrain                    # the study folder, beside this file: probes/ and report/ are committed
threads: 1

datasets:                        # m2r collect: each task's expert preset (action noise 0.1, visuotactile 64 px)
  edge_follow: {config: edge_follow_expert, episodes: 100, workers: 1}
  object_push: {config: object_push_expert, episodes: 100, workers: 1}
  surface_follow_vert: {config: surface_follow_vert_expert, episodes: 100, workers: 1}
  edge_follow_50ep: {config: edge_follow_expert, episodes: 50, workers: 1}
  object_push_50ep: {config: object_push_expert, episodes: 50, workers: 1}
  surface_follow_vert_50ep: {config: surface_follow_vert_expert, episodes: 50, workers: 1}
  edge_follow_fresh: {config: edge_follow_expert, episodes: 100, workers: 1, seed: 1}
  object_push_fresh: {config: object_push_expert, episodes: 100, workers: 1, seed: 1}
  surface_follow_vert_fresh: {config: surface_follow_vert_expert, episodes: 100, workers: 1, seed: 1}
  # new episodes for the fresh tables (collection seed 1) above; 400 EdgeFollow episodes below
  edge_follow_400ep: {config: edge_follow_expert, episodes: 400}

encoders:                        # m2r pretrain, 500 steps unless named
  edge_follow.m2curl: &m2curl     # M2CURL, all four terms (pretrain/default.yaml)
    config: default
    dataset: edge_follow
    tactile_shift_padding: 4
    max_steps: 500
    val_every: 100
    ckpt_every: 250
  edge_follow.intra: {<<: *m2curl, dataset: edge_follow, config: intra-only}
  edge_follow.inter: {<<: *m2curl, dataset: edge_follow, config: inter-only}
  edge_follow.m2curl-1000: {<<: *m2curl, dataset: edge_follow, max_steps: 1000}   # <task>.m2curl trained to 1000 steps
  edge_follow.m2curl-2000: {<<: *m2curl, max_steps: 2000}   # and to 2000
  edge_follow.pad2: {<<: *m2curl, max_steps: 1000, shift_padding: 2, tactile_shift_padding: 2}   # ±2 px
  object_push.m2curl: {<<: *m2curl, dataset: object_push}
  object_push.intra: {<<: *m2curl, dataset: object_push, config: intra-only}
  object_push.inter: {<<: *m2curl, dataset: object_push, config: inter-only}
  object_push.m2curl-1000: {<<: *m2curl, dataset: object_push, max_steps: 1000}
  surface_follow_vert.m2curl: {<<: *m2curl, dataset: surface_follow_vert}
  surface_follow_vert.intra: {<<: *m2curl, dataset: surface_follow_vert, config: intra-only}
  surface_follow_vert.inter: {<<: *m2curl, dataset: surface_follow_vert, config: inter-only}
  surface_follow_vert.m2curl-1000: {<<: *m2curl, dataset: surface_follow_vert, max_steps: 1000}
  # 50 episodes per task (their tables' probe columns are from the probe before its fix, docs/pretrain.md)
  edge_follow_50ep.m2curl: {<<: *m2curl, dataset: edge_follow_50ep, ckpt_every: 1000}
  edge_follow_50ep.intra: {<<: *m2curl, dataset: edge_follow_50ep, ckpt_every: 1000, config: intra-only}
  edge_follow_50ep.inter: {<<: *m2curl, dataset: edge_follow_50ep, ckpt_every: 1000, config: inter-only}
  object_push_50ep.m2curl: {<<: *m2curl, dataset: object_push_50ep, ckpt_every: 1000}
  object_push_50ep.intra: {<<: *m2curl, dataset: object_push_50ep, ckpt_every: 1000, config: intra-only}
  object_push_50ep.inter: {<<: *m2curl, dataset: object_push_50ep, ckpt_every: 1000, config: inter-only}
  surface_follow_vert_50ep.m2curl: {<<: *m2curl, dataset: surface_follow_vert_50ep, ckpt_every: 1000}
  surface_follow_vert_50ep.intra: {<<: *m2curl, dataset: surface_follow_vert_50ep, ckpt_every: 1000, config: intra-only}
  surface_follow_vert_50ep.inter: {<<: *m2curl, dataset: surface_follow_vert_50ep, ckpt_every: 1000, config: inter-only}
  # pretraining seeds (seed 0: <task>.m2curl)
  edge_follow.seed1: {<<: *m2curl, dataset: edge_follow, seed: 1}
  edge_follow.seed2: {<<: *m2curl, dataset: edge_follow, seed: 2}
  edge_follow.seed3: {<<: *m2curl, dataset: edge_follow, seed: 3}
  edge_follow.seed4: {<<: *m2curl, dataset: edge_follow, seed: 4}
  object_push.seed1: {<<: *m2curl, dataset: object_push, seed: 1}
  object_push.seed2: {<<: *m2curl, dataset: object_push, seed: 2}
  surface_follow_vert.seed1: {<<: *m2curl, dataset: surface_follow_vert, seed: 1}
  surface_follow_vert.seed2: {<<: *m2curl, dataset: surface_follow_vert, seed: 2}
  # the same seeds with a ±1 px tactile shift
  edge_follow.tactile1-seed0: {<<: *m2curl, dataset: edge_follow, seed: 0, tactile_shift_padding: 1}
  edge_follow.tactile1-seed1: {<<: *m2curl, dataset: edge_follow, seed: 1, tactile_shift_padding: 1}
  edge_follow.tactile1-seed2: {<<: *m2curl, dataset: edge_follow, seed: 2, tactile_shift_padding: 1}
  edge_follow.tactile1-seed3: {<<: *m2curl, dataset: edge_follow, seed: 3, tactile_shift_padding: 1}
  edge_follow.tactile1-seed4: {<<: *m2curl, dataset: edge_follow, seed: 4, tactile_shift_padding: 1}
  object_push.tactile1-seed0: {<<: *m2curl, dataset: object_push, seed: 0, tactile_shift_padding: 1}
  object_push.tactile1-seed1: {<<: *m2curl, dataset: object_push, seed: 1, tactile_shift_padding: 1}
  object_push.tactile1-seed2: {<<: *m2curl, dataset: object_push, seed: 2, tactile_shift_padding: 1}
  surface_follow_vert.tactile1-seed0: {<<: *m2curl, dataset: surface_follow_vert, seed: 0, tactile_shift_padding: 1}
  surface_follow_vert.tactile1-seed1: {<<: *m2curl, dataset: surface_follow_vert, seed: 1, tactile_shift_padding: 1}
  surface_follow_vert.tactile1-seed2: {<<: *m2curl, dataset: surface_follow_vert, seed: 2, tactile_shift_padding: 1}
  # the fresh datasets with today's default tactile shift (±1 px), and with ±4 px
  edge_follow_fresh.seed0: {<<: *m2curl, dataset: edge_follow_fresh, seed: 0, tactile_shift_padding: null}
  edge_follow_fresh.seed1: {<<: *m2curl, dataset: edge_follow_fresh, seed: 1, tactile_shift_padding: null}
  edge_follow_fresh.seed2: {<<: *m2curl, dataset: edge_follow_fresh, seed: 2, tactile_shift_padding: null}
  edge_follow_fresh.seed3: {<<: *m2curl, dataset: edge_follow_fresh, seed: 3, tactile_shift_padding: null}
  edge_follow_fresh.seed4: {<<: *m2curl, dataset: edge_follow_fresh, seed: 4, tactile_shift_padding: null}
  object_push_fresh.seed0: {<<: *m2curl, dataset: object_push_fresh, seed: 0, tactile_shift_padding: null}
  object_push_fresh.seed1: {<<: *m2curl, dataset: object_push_fresh, seed: 1, tactile_shift_padding: null}
  object_push_fresh.seed2: {<<: *m2curl, dataset: object_push_fresh, seed: 2, tactile_shift_padding: null}
  surface_follow_vert_fresh.seed0: {<<: *m2curl, dataset: surface_follow_vert_fresh, seed: 0, tactile_shift_padding: null}
  surface_follow_vert_fresh.seed1: {<<: *m2curl, dataset: surface_follow_vert_fresh, seed: 1, tactile_shift_padding: null}
  surface_follow_vert_fresh.seed2: {<<: *m2curl, dataset: surface_follow_vert_fresh, seed: 2, tactile_shift_padding: null}
  edge_follow_fresh.tactile4-seed0: {<<: *m2curl, dataset: edge_follow_fresh, seed: 0}
  edge_follow_fresh.tactile4-seed1: {<<: *m2curl, dataset: edge_follow_fresh, seed: 1}
  edge_follow_fresh.tactile4-seed2: {<<: *m2curl, dataset: edge_follow_fresh, seed: 2}
  edge_follow_fresh.tactile4-seed3: {<<: *m2curl, dataset: edge_follow_fresh, seed: 3}
  edge_follow_fresh.tactile4-seed4: {<<: *m2curl, dataset: edge_follow_fresh, seed: 4}
  object_push_fresh.tactile4-seed0: {<<: *m2curl, dataset: object_push_fresh, seed: 0}
  object_push_fresh.tactile4-seed1: {<<: *m2curl, dataset: object_push_fresh, seed: 1}
  object_push_fresh.tactile4-seed2: {<<: *m2curl, dataset: object_push_fresh, seed: 2}
  surface_follow_vert_fresh.tactile4-seed0: {<<: *m2curl, dataset: surface_follow_vert_fresh, seed: 0}
  surface_follow_vert_fresh.tactile4-seed1: {<<: *m2curl, dataset: surface_follow_vert_fresh, seed: 1}
  surface_follow_vert_fresh.tactile4-seed2: {<<: *m2curl, dataset: surface_follow_vert_fresh, seed: 2}
  # the CURL / DrQ encoder (pretrain/curl-encoder.yaml), and its pretraining seeds
  edge_follow.curl: {<<: *m2curl, dataset: edge_follow, config: curl-encoder}
  object_push.curl: {<<: *m2curl, dataset: object_push, config: curl-encoder}
  surface_follow_vert.curl: {<<: *m2curl, dataset: surface_follow_vert, config: curl-encoder}
  edge_follow.curl-seed1: {<<: *m2curl, dataset: edge_follow, config: curl-encoder, seed: 1}
  edge_follow.curl-seed2: {<<: *m2curl, dataset: edge_follow, config: curl-encoder, seed: 2}
  edge_follow.curl-seed3: {<<: *m2curl, dataset: edge_follow, config: curl-encoder, seed: 3}
  edge_follow.curl-seed4: {<<: *m2curl, dataset: edge_follow, config: curl-encoder, seed: 4}
  object_push.curl-seed1: {<<: *m2curl, dataset: object_push, config: curl-encoder, seed: 1}
  object_push.curl-seed2: {<<: *m2curl, dataset: object_push, config: curl-encoder, seed: 2}
  surface_follow_vert.curl-seed1: {<<: *m2curl, dataset: surface_follow_vert, config: curl-encoder, seed: 1}
  surface_follow_vert.curl-seed2: {<<: *m2curl, dataset: surface_follow_vert, config: curl-encoder, seed: 2}
  # 400 EdgeFollow episodes: NatureCNN 2000 steps, the CURL encoder 1000 steps (seeds 0 and 1)
  edge_follow_400ep.m2curl: {<<: *m2curl, dataset: edge_follow_400ep, max_steps: 2000, val_every: 250}
  edge_follow_400ep.curl-seed0: {<<: *m2curl, dataset: edge_follow_400ep, config: curl-encoder, seed: 0,
                                  max_steps: 1000, val_every: 250, ckpt_every: 1000}
  edge_follow_400ep.curl-seed1: {<<: *m2curl, dataset: edge_follow_400ep, config: curl-encoder, seed: 1,
                                  max_steps: 1000, val_every: 250, ckpt_every: 1000}


# m2r probe: each encoder's linear probe (ridge, features -> privileged state) on the held-out episodes of its own
# pretraining split; the *_random grids probe five random-init encoders (init seeds 0-4) of the same architecture on
# each split: the baseline each table compares with. A report finds the baselines of its rows' splits in the grids
# it names; a probe two grids name (the seed-0 encoders and their baselines) runs once.
probes:
  # the default recipe (±1 px tactile shift) on new datasets (collection seed 1): one split per pretraining seed
  fresh:
    encoder: &fresh
      - edge_follow_fresh.seed0
      - edge_follow_fresh.seed1
      - edge_follow_fresh.seed2
      - edge_follow_fresh.seed3
      - edge_follow_fresh.seed4
      - object_push_fresh.seed0
      - object_push_fresh.seed1
      - object_push_fresh.seed2
      - surface_follow_vert_fresh.seed0
      - surface_follow_vert_fresh.seed1
      - surface_follow_vert_fresh.seed2
  fresh_random: {encoder: *fresh, random_init: true, init_seed: [0, 1, 2, 3, 4]}
  # the same encoders with a ±4 px tactile shift (the splits and baselines of fresh)
  fresh_tactile4:
    encoder:
      - edge_follow_fresh.tactile4-seed0
      - edge_follow_fresh.tactile4-seed1
      - edge_follow_fresh.tactile4-seed2
      - edge_follow_fresh.tactile4-seed3
      - edge_follow_fresh.tactile4-seed4
      - object_push_fresh.tactile4-seed0
      - object_push_fresh.tactile4-seed1
      - object_push_fresh.tactile4-seed2
      - surface_follow_vert_fresh.tactile4-seed0
      - surface_follow_vert_fresh.tactile4-seed1
      - surface_follow_vert_fresh.tactile4-seed2
  # the loss terms on the 100-episode datasets (seed 0: one split per task)
  ablations:
    encoder:
      - edge_follow.m2curl
      - edge_follow.intra
      - edge_follow.inter
      - object_push.m2curl
      - object_push.intra
      - object_push.inter
      - surface_follow_vert.m2curl
      - surface_follow_vert.intra
      - surface_follow_vert.inter
  ablations_random: {encoder: [edge_follow.m2curl, object_push.m2curl, surface_follow_vert.m2curl], random_init: true, init_seed: [0, 1, 2, 3, 4]}
  # longer pretraining and a ±2 px shift (seed 0: the splits and baselines of ablations)
  ablations_longer:
    encoder:
      - edge_follow.m2curl-1000
      - object_push.m2curl-1000
      - surface_follow_vert.m2curl-1000
      - edge_follow.m2curl-2000
      - edge_follow.pad2
  # pretraining seeds on the 100-episode datasets, ±4 px tactile shift
  nature_seeds:
    encoder: &nature_seeds
      - edge_follow.m2curl
      - edge_follow.seed1
      - edge_follow.seed2
      - edge_follow.seed3
      - edge_follow.seed4
      - object_push.m2curl
      - object_push.seed1
      - object_push.seed2
      - surface_follow_vert.m2curl
      - surface_follow_vert.seed1
      - surface_follow_vert.seed2
  nature_seeds_random: {encoder: *nature_seeds, random_init: true, init_seed: [0, 1, 2, 3, 4]}
  # the same seeds with a ±1 px tactile shift (the splits and baselines of nature_seeds)
  tactile_crop1:
    encoder:
      - edge_follow.tactile1-seed0
      - edge_follow.tactile1-seed1
      - edge_follow.tactile1-seed2
      - edge_follow.tactile1-seed3
      - edge_follow.tactile1-seed4
      - object_push.tactile1-seed0
      - object_push.tactile1-seed1
      - object_push.tactile1-seed2
      - surface_follow_vert.tactile1-seed0
      - surface_follow_vert.tactile1-seed1
      - surface_follow_vert.tactile1-seed2
  # the loss terms on the 50-episode datasets
  ablations_50ep:
    encoder:
      - edge_follow_50ep.m2curl
      - edge_follow_50ep.intra
      - edge_follow_50ep.inter
      - object_push_50ep.m2curl
      - object_push_50ep.intra
      - object_push_50ep.inter
      - surface_follow_vert_50ep.m2curl
      - surface_follow_vert_50ep.intra
      - surface_follow_vert_50ep.inter
  ablations_50ep_random: {encoder: [edge_follow_50ep.m2curl, object_push_50ep.m2curl, surface_follow_vert_50ep.m2curl], random_init: true, init_seed: [0, 1, 2, 3, 4]}
  # the CURL / DrQ encoder (seed 0), and its other pretraining seeds (a 500-step CURL encoder takes about 20 min on
  # one core, five times a NatureCNN's)
  curl:
    encoder: &curl [edge_follow.curl, object_push.curl, surface_follow_vert.curl]
  curl_random: {encoder: *curl, random_init: true, init_seed: [0, 1, 2, 3, 4]}
  curl_seeds:
    encoder: &curl_seeds
      - edge_follow.curl-seed1
      - edge_follow.curl-seed2
      - edge_follow.curl-seed3
      - edge_follow.curl-seed4
      - object_push.curl-seed1
      - object_push.curl-seed2
      - surface_follow_vert.curl-seed1
      - surface_follow_vert.curl-seed2
  curl_seeds_random: {encoder: *curl_seeds, random_init: true, init_seed: [0, 1, 2, 3, 4]}
  # 400 EdgeFollow episodes: NatureCNN (2000 steps) and the CURL encoder (1000 steps, seeds 0 and 1)
  edge400:
    encoder: &edge400
      - edge_follow_400ep.m2curl
      - edge_follow_400ep.curl-seed0
      - edge_follow_400ep.curl-seed1
  edge400_random: {encoder: *edge400, random_init: true, init_seed: [0, 1, 2, 3, 4]}

# m2r study report studies/pretrain.yaml: one table per experiment, report/<name>/ (probes.md, probes.csv, probes.png),
# from the probes run so far (a report none of whose encoders is probed yet is left out, with a note)
report:
  - {name: fresh, kind: probes, grids: [fresh, fresh_random]}
  - {name: fresh_tactile4, kind: probes, grids: [fresh_tactile4, fresh_random]}
  - {name: ablations, kind: probes, grids: [ablations, ablations_longer, ablations_random]}
  - {name: nature_seeds, kind: probes, grids: [nature_seeds, nature_seeds_random]}
  - {name: tactile_crop1, kind: probes, grids: [tactile_crop1, nature_seeds_random]}
  # both tactile shifts on both dataset sets, one summary row per grid and task (docs/pretrain.md's tactile crop)
  - {name: tactile_crop, kind: probes, grids: [nature_seeds, tactile_crop1, fresh_tactile4, fresh, nature_seeds_random,
                                                fresh_random]}
  - {name: ablations_50ep, kind: probes, grids: [ablations_50ep, ablations_50ep_random]}
  - {name: curl, kind: probes, grids: [curl, curl_seeds, curl_random, curl_seeds_random]}
  - {name: edge400, kind: probes, grids: [edge400, edge400_random]}
