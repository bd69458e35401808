"""spirob-olr: optimize-learn-refine behaviour synthesis for a spiral soft robot."""

__version__ = "0.1.0"
