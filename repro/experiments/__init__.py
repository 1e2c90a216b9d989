"""One module per paper: typed configs with the paper's parameters and trial(config, seed).

:data:`EXPERIMENTS` is the registry of what ``python -m repro run NAME`` offers: the module
(or package) of each paper's experiments and the names of its trials. Each registered module
exposes ``default_config()`` and ``TRIALS`` (name -> ``trial(config, seed)``), and optionally
``TRIAL_CONFIGS`` (name -> config factory) for trials that take another config type. Helper
modules (``krose.scene``, ``martin.sensor``, ...) are not registered. The trial names are
listed here so that ``--help`` need not import every experiment; a test checks they match
each module's ``TRIALS``.
"""

from __future__ import annotations

import importlib
import typing

EXPERIMENTS: dict[str, tuple[str, tuple[str, ...]]] = {
    "martin": ("repro.experiments.martin", ("state_changes", "localization")),
    "krose": ("repro.experiments.krose", ("risk", "markov", "change")),
    "porta": ("repro.experiments.porta", ("trial",)),
    "kluge": ("repro.experiments.kluge", ("tc1", "following", "guide", "scale")),
    "humanoid": ("repro.experiments.humanoid", ("pnp", "open_loop", "closed_loop")),
}


def load(name: str):
    """The module of experiment ``name`` (a key of :data:`EXPERIMENTS`)."""
    if name not in EXPERIMENTS:
        raise ValueError(f"no experiment {name!r}; available: {', '.join(EXPERIMENTS)}")
    return importlib.import_module(EXPERIMENTS[name][0])


def _trial_and_factory(name: str, trial: str | None):
    mod = load(name)
    names = EXPERIMENTS[name][1]
    trial = names[0] if trial is None else trial
    if trial not in mod.TRIALS:
        raise ValueError(f"experiment {name!r} has no trial {trial!r}; choose from: "
                         f"{', '.join(names)}")
    return mod.TRIALS[trial], getattr(mod, "TRIAL_CONFIGS", {}).get(trial, mod.default_config)


def trial_and_config(name: str, trial: str | None = None):
    """``(trial function, default config)`` of trial ``trial`` (default: the first listed)."""
    fn, factory = _trial_and_factory(name, trial)
    return fn, factory()


def config_type(name: str, trial: str | None = None) -> type:
    """The class of trial ``trial``'s default config, read off its factory where the factory
    says it (a class, or a function annotated with its return type) and built otherwise: the
    localization trial's default estimates its sensor tables from renders, seconds of work
    that a question about the config's fields need not do."""
    factory = _trial_and_factory(name, trial)[1]
    if isinstance(factory, type):
        return factory
    try:
        returns = typing.get_type_hints(factory).get("return")
    except NameError:  # an annotation that does not resolve: build the config
        returns = None
    return returns if isinstance(returns, type) else type(factory())
