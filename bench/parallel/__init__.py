"""Parallel execution: the local worker pool every multi-process command uses.
"""
