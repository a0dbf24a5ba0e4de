"""The `mira bench` measurements: each runs real services or models and returns a report."""
