"""repro: reproductions of five robot-localization and tracking papers."""

__version__ = "0.1.0"
