"""Active localization: entropy-based action selection."""
