"""The paper's experiments as code: each function returns its data and a matplotlib figure
(Agg backend). `amm.experiments.matrix` holds the AMM figures (Fig. 2, 4, 5, 9, 10, 12)."""
