"""mimic: the command line, configuration and the pipeline wiring kb, planner, perception and robot."""

__version__ = "0.1.0"
