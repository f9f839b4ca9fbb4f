"""Fitting the model's parameters to targets (docs/fitting.md): a spec file
(`spec`), one point's simulations and scores by the validation statistics
(`evaluate`), the optuna study with its re-evaluation (`study`), the
outputs (`report`) and the whole fit (`run`); the command is
myofiber.cli.fit, the figures myofiber.figures.fit."""
