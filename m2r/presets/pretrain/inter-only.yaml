# Ablation: inter-modal terms only (L_VT + L_TV); otherwise the paper's settings (default.yaml).
#   m2r pretrain --config inter-only --data data/edge.h5 --out data/pretrain/edge-inter
modalities: [visual, tactile]
lambda_vv: 0.0
lambda_tt: 0.0
