"""Sweeps: many closed-loop runs over a grid of scenario values, here or on a cluster.

Layer 8: imports the scenario layer and below, nothing above.
"""
