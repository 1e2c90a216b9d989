"""One module per paper: typed configs with the paper's parameters and trial(config, seed)."""
