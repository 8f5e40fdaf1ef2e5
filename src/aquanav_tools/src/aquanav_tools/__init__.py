"""AquaNav Python tools: simulation runner, run monitor, bag plots."""
