"""Simulation: plants, the closed-loop runner, uncertainty and linearisation.

A :class:`~bench.sim.plant.Plant` (:mod:`bench.sim.plants`), the runner that flies it with a
controller at one step (:mod:`~bench.sim.runner` and its compiled loops), the uncertainty
and failures on the loop, and the linearisation of a JSBSim model at a trim.  Imports the
configuration below it, never the I/O, analysis, figures or commands above it.
"""
