"""Evaluations of the running system from the outside, as a client sees it (`mira eval dialogue`)."""
