"""Bayesian estimators: discrete (topological Markov) filters and particle filters."""
