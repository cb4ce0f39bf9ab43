# Ablation: intra-modal terms only (L_VV + L_TT); otherwise the paper's settings (default.yaml).
#   m2r pretrain --config intra-only --data data/edge.h5 --out data/pretrain/edge-intra
modalities: [visual, tactile]
lambda_vt: 0.0
lambda_tv: 0.0
