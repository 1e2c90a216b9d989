"""The Makefile targets a reader starts with: help, lab and the per-notebook times."""

import os
import re
import shutil
import subprocess

import pytest

from repro.paths import ROOT

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
VENV = ROOT / ".venv"


def make(*args, env=None, cwd=ROOT, timeout=300):
    """``make`` in the checkout, without rebuilding or reinstalling .venv."""
    base = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}
    return subprocess.run(["make", "--no-print-directory", "-o", f"{VENV}/.installed-package",
                           "-o", f"{VENV}/.installed-from-lock", f"VENV={VENV}", *args],
                          cwd=cwd, env={**base, **(env or {})}, capture_output=True, text=True,
                          timeout=timeout)


def test_help_prints_every_description_whole():
    text = (ROOT / "Makefile").read_text("utf-8")
    out = make("help").stdout
    targets = re.findall(r"^## ([a-z-]+):", text, re.M)
    assert targets and all(f"make {t} " in out for t in targets)
    for line in re.findall(r"^## (.*)$", text, re.M):  # first lines and continuations alike
        desc = line.split(": ", 1)[1] if re.match(r"[a-z-]+: ", line) else line
        assert desc in out, desc


@pytest.fixture
def fake_jupyter(tmp_path):
    """A bin/ whose jupyter prints where the notebooks' outputs would go."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "jupyter").write_text(
        '#!/bin/sh\necho "jupyter $1 REPRO_OUTPUT_DIR=[$REPRO_OUTPUT_DIR]"\n')
    (bin_dir / "jupyter").chmod(0o755)
    return bin_dir


def test_lab_sends_outputs_to_a_scratch_directory_by_default(fake_jupyter, tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "REPRO_OUTPUT_DIR"}
    run = subprocess.run(["make", "--no-print-directory", "-o", f"{VENV}/.installed-package",
                          "-o", f"{VENV}/.installed-from-lock", f"VENV={VENV}",
                          f"BIN={fake_jupyter}", "LAB_OUTPUT=" + str(tmp_path / "lab"), "lab"],
                         cwd=ROOT, env=env, capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert f"go to {tmp_path / 'lab'}/ (REPRO_OUTPUT_DIR)" in run.stdout
    assert f"jupyter lab REPRO_OUTPUT_DIR=[{tmp_path / 'lab'}]" in run.stdout
    assert (tmp_path / "lab").is_dir()
    chosen = make(f"BIN={fake_jupyter}", "lab", env={"REPRO_OUTPUT_DIR": str(tmp_path / "x")})
    assert f"REPRO_OUTPUT_DIR=[{tmp_path / 'x'}]" in chosen.stdout
    repo = make(f"BIN={fake_jupyter}", "lab", env={"REPRO_OUTPUT_DIR": ""})
    assert "REPRO_OUTPUT_DIR=[]" in repo.stdout and "rewrite figures/" in repo.stdout


@pytest.mark.skipif(not (VENV / "bin" / "jupyter").exists(), reason="needs .venv")
def test_notebooks_prints_the_time_of_each_notebook(tmp_path):
    nb = tmp_path / "99_tiny.py"
    nb.write_text("# ---\n# jupyter:\n#   jupytext:\n#     formats: ipynb,py:percent\n"
                  "#   kernelspec:\n#     display_name: Python 3\n#     language: python\n"
                  "#     name: python3\n# ---\n\n# %%\n1 + 1\n")
    run = make(f"NOTEBOOKS={nb}", "notebooks", env={"REPRO_OUTPUT_DIR": str(tmp_path / "o")})
    assert run.returncode == 0, run.stdout + run.stderr
    assert re.search(rf"^   {re.escape(str(nb))}: \d+ s$", run.stdout, re.M), run.stdout
    assert (tmp_path / "99_tiny.ipynb").is_file()


def test_recipes_write_bytecode_caches_even_where_the_environment_forbids_them():
    """PYTHONDONTWRITEBYTECODE set outside make does not reach a recipe's commands (each test
    process would compile the package again); the rest of the environment does."""
    probe = "probe: ; @echo \"[$${PYTHONDONTWRITEBYTECODE-unset}] [$${REPRO_PROBE-unset}]\""
    out = make("--eval", probe, "probe",
               env={"PYTHONDONTWRITEBYTECODE": "1", "REPRO_PROBE": "kept"}).stdout
    assert out.strip() == "[unset] [kept]"
