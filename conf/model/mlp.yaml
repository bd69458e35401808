# Warm-start MLP xi (6) -> p (24) (the paper gives no architecture: our choice).
defaults:
  - /schema/model@_here_  # the keys and types (spirob_olr.schema)
  - _self_

hidden_sizes: [128, 128]
activation: silu
learning_rate: 0.003
weight_decay: 0.0001
max_epochs: 400
early_stopping_patience: 50  # keep the best validation epoch's weights (the loss rose 36 % from epoch ~10 to 400 without it)
batch_size: 32
val_fraction: 0.15
seed: 0
mirror_augment: true   # add mirror images of the training pairs (exact symmetry)
successes_only: true   # train on verified expert successes only (false: every expert, the paper's D)
start: nearest_mirror  # refine_eval's warm start (docs/decisions.md, 2026-12-16): nearest | mlp | nearest_mirror | neutral
start_candidates: 8    # the 8 nearest (expert or mirror image) form CMA-ES's first batch, nearest first (docs/decisions.md, 2026-12-16); mlp / neutral propose 1 whatever this is
