"""Appearance models: PCA features and nearest-neighbour / Parzen observation models."""
