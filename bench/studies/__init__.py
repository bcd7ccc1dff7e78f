"""Studies: analyses that fly many scenarios (delay and gain margins, ablation, failure
outcomes, the worst-case search, sweeps and Monte Carlo).
"""
