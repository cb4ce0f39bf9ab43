# m2r pretrain: the paper's M2CURL settings (method section; "Implementation Details").
#   m2r pretrain --config default --data data/edge.h5 --out data/pretrain/edge
# Any option here can be overridden on the command line (--lambda-vt 0, --max-steps 2000, ...).

# data
modalities: [visual, tactile]
frame_stack: 1
val_fraction: 0.1          # held-out episodes: validation loss, retrieval accuracy, and m2r probe
batch_size: 128
val_batch_size: 64         # fixed-size held-out batches: retrieval chance = 1/64
num_workers: 0
cache: false

# encoders (Tactile Gym 2 / M2CURL setup: NatureCNN per modality); the heads: see the loss below
architecture: nature
features_dim: 512
normalize: dataset         # per-channel mean/std of the training frames, stored with the encoder
norm_frames: 2048
channels_last: true

# loss: L_MM = λ_VV L_VV + λ_TT L_TT + λ_VT L_VT + λ_TV L_TV, with M2CURLSettings' defaults, the paper's:
# λ = 1 (lambda_vv ... lambda_tv), temperature 0.1 (its SAC value; PPO uses 0.05), momentum 0.99 (α of the EMA
# θ_m ← α θ_m + (1 − α) θ, CURL / MoCo practice), projection heads of 128 outputs (proj_dim) and 2048 hidden
# units (hidden_dim); set one here to change it
shift_padding: null        # random crop = shifts of up to this many pixels; null: image size / 16
tactile_shift_padding: null # the tactile images' shift; null: image size / 64 (docs/pretrain.md)

# optimisation
lr: 0.001
weight_decay: 0.0
lr_schedule: constant
warmup_steps: 0
seed: 0

# trainer (lightning.Trainer)
max_steps: 10000
accelerator: auto
devices: auto
strategy: auto
precision: 32-true
num_nodes: 1
accumulate_grad_batches: 1
log_every_n_steps: 50
val_every: 500
limit_val_batches: 1.0
ckpt_every: 1000
progress_bar: true
