"""Flying one scenario: build its plant, controller and command, fly them, write the run's
directory (log, summary, figures).
"""
