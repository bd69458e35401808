"""Learn step of optimize-learn-refine: the neural warm start p_hat = f_theta(xi), Eq. (nn_predict).

Modules: ``config`` (WarmStartConfig, START_KINDS; no torch), ``data`` (normalization, Lightning data module),
``model`` (the Lightning MLP), ``train`` (train_warmstart), ``nearest`` (nearest-expert start), ``compare``.
The package itself imports none of them, so reading the config (the schema does) does not load torch.
"""
