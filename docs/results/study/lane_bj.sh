#!/usr/bin/env bash
# Lane BJ N (twenty-fourth session, one per core, after lanes BI; N = 0 or 1): the paper's modality ablation in the
# joint method, which the study had only on frozen encoders: M2CURL-SAC (joint) on EdgeFollow from one modality,
# --obs-mode visual (its loss is then the vision-vision term alone) or tactile (touch-touch alone), with the flags of
# the four-term row (batch 64, evaluated every 5k) to 15k. The two lanes share the job list (mkdir claims); a job
# that would start at or after its LATEST_START (HHMM) is skipped.
LANE=bj$1; source /work/main/docs/results/study/lane_ab_common.sh
R=$D/rl/edge_follow
# joint_one OBS_MODE SEED LATEST_START
joint_one() {
  local r=$R/m2r-EdgeFollow-v0__m2curl_sac__joint__$1__batch-64__s$2
  if [ "$(date +%H%M)" -ge "$3" ]; then log "no time for m2curl_sac $1 s$2"; return 0; fi
  ft $r $L/${LANE}_ft.log --config rl/edge_follow_sac.yaml --algo m2curl_sac --obs-mode $1 --steps 15000 \
    --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed $2 --threads 1
}
claim_each $L/bj_claims joint_one "visual 0 1000" "tactile 0 1000" "visual 1 1040" "tactile 1 1040" "visual 2 1040" "tactile 2 1040"
log "lane BJ$1 done"
