"""One module per sub-command; see tessera.cli for the contract."""
