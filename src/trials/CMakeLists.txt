# clearbag_trials: closed-loop trials, sweeps, sim-verified data sets.
