"""Where the companion reads its data and writes its outputs.

``make reproduce`` writes figures, results and the reproduction table into the repository;
``make test`` sets ``REPRO_OUTPUT_DIR`` to a temporary directory so that executing the
notebooks under nbval leaves the work tree clean. Every writer goes through these functions.

With ``REPRO_OUTPUT_DIR`` set, results are *read* from there first and then from the
repository's ``results/`` (a notebook may use another notebook's stored results).
"""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "data"
REFERENCE_DIR = DATA / "reference"
REPO_RESULTS = ROOT / "results"
REPO_FIGURES = ROOT / "figures"
REPO_CLAIMS = REFERENCE_DIR / "claims.csv"


def output_dir() -> Path | None:
    """``$REPRO_OUTPUT_DIR`` as a path, or None when outputs go into the repository."""
    raw = os.environ.get("REPRO_OUTPUT_DIR", "").strip()
    return Path(raw) if raw else None


def figures_dir() -> Path:
    """Where figures are written: ``$REPRO_OUTPUT_DIR/figures`` or ``figures/``."""
    out = output_dir()
    return REPO_FIGURES if out is None else out / "figures"


def results_dir() -> Path:
    """Where results are written: ``$REPRO_OUTPUT_DIR/results`` or ``results/``."""
    out = output_dir()
    return REPO_RESULTS if out is None else out / "results"


def results_search_path() -> list[Path]:
    """Directories searched, in order, when a result is read."""
    out = output_dir()
    return [REPO_RESULTS] if out is None else [out / "results", REPO_RESULTS]


def claims_file() -> Path:
    """The reproduction table written by notebooks: ``$REPRO_OUTPUT_DIR/claims.csv`` or
    ``data/reference/claims.csv``."""
    out = output_dir()
    return REPO_CLAIMS if out is None else out / "claims.csv"


class CheckoutRequiredError(RuntimeError):
    """A command needs the repository's data, figures or results and they are not there."""


def require_checkout(command: str, *parts: str) -> Path:
    """Check that the repository's files are next to the package and return ``ROOT``.

    The worlds, the reference values, the table, the figures and the results live in the
    repository, not in the installed package: installed without ``pip install -e .``,
    ``ROOT`` points into site-packages and holds none of them. Raise
    :class:`CheckoutRequiredError` with one line naming where it looked.

    Parameters
    ----------
    command : str
        What needs them (used in the message), e.g. ``"repro claims"``.
    *parts : str
        Directories under ``ROOT`` that must exist (default ``data/reference``).
    """
    parts = parts or ("data/reference",)
    missing = [p for p in parts if not (ROOT / p).is_dir()]
    if missing:
        raise CheckoutRequiredError(
            f"{command} needs a checkout of the repository: looked for "
            f"{', '.join(p.rstrip('/') + '/' for p in missing)} in {ROOT} and found none "
            "(clone the repository and install it with `pip install -e .`, or run `make venv`)")
    return ROOT
