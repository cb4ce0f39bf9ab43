# The paper's loss settings with the CURL / DrQ conv encoder instead of NatureCNN.
# The paper's loss settings (default.yaml) with m2r's alternative encoder: the CURL / DrQ conv stack
# (4 convs of 32 filters, Linear -> LayerNorm -> tanh) instead of NatureCNN. On the expert datasets
# of docs/pretrain.md its M2CURL features probe better than every random encoder on ObjectPush and
# SurfaceFollowVert (NatureCNN's: on SurfaceFollowVert only); EdgeFollow is a tie on both.
#   m2r pretrain --config curl-encoder --data data/edge.h5 --out data/pretrain/edge-curl
architecture: curl
features_dim: 512
modalities: [visual, tactile]
