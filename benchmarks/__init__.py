"""fractalpore benchmarks: speed and accuracy against peer tools (results in benchmarks/results/)."""
