#!/usr/bin/env bash
# (Stopped at 10:55 after its first run, which went on; lane U3 ran the rest in a new order.)
# Lane U1 (core 0, ninth session), in order of value so that the session's end cuts the least: the joint ablation's
# seed-0 runs from 10k to 15k (resumed from their 10k checkpoints and replay buffers; 15k is where the four-term
# method led RAD-SAC), plain pixel SAC seed 0 to 20k from scratch (its committed 15k run's config), then the
# ablation runs on to 20k.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs; C=/work/main/docs/results/rl/edge_follow
A=$R/m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64
ext $A-intra-only__s0 $L/u1_intra.log 15000
ext $A-inter-only__s0 $L/u1_inter.log 15000
ft $R/m2r-EdgeFollow-v0__sac__scratch__visuotactile__batch-64__s0 $L/u1_sac.log \
  --config $C/m2r-EdgeFollow-v0__sac__scratch__visuotactile__batch-64__s0/config.yaml --steps 20000
ext $A-intra-only__s0 $L/u1_intra.log 20000
ext $A-inter-only__s0 $L/u1_inter.log 20000
log "lane U1 done"
