"""The README's generated sections (notebooks, gallery, reproduction table) are current, and
every list of papers and items comes from the registry."""

from pathlib import Path

import pytest

from repro import readme, registry
from repro.paths import ROOT


def test_generated_sections_are_current():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert readme.render_readme(text) == text, (
        "README.md is stale: run `python -m repro claims --readme` (make claims)")


def test_every_paper_and_gallery_item_comes_from_the_registry():
    nb = readme.notebooks_section()
    for p in registry.papers():
        assert f"notebooks/{p.notebook}.ipynb" in nb and p.short in nb
    gal = readme.gallery_section()
    for it in registry.items():
        if it.figure:
            assert f"figures/{it.figure}.png" in gal and it.caption in gal


@pytest.mark.parametrize("broken", ["no markers", "<!-- claims:start -->\nx\n",
                                    "<!-- claims:end -->\n<!-- claims:start -->\n",
                                    "<!-- claims:start -->\n<!-- claims:start -->\n"
                                    "<!-- claims:end -->\n"])
def test_broken_markers_are_one_error_naming_the_file(broken):
    with pytest.raises(readme.ReadmeError, match="README.md"):
        readme.replace_section(broken, "claims", "body\n")


def test_readme_commands_write_sweeps_and_locks_where_git_ignores_them():
    """Following the README's commands leaves ``git status`` clean: every ``--out`` it names,
    and the lock and temporary files beside it, are ignored."""
    import re
    import shutil
    import subprocess

    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    outs = set(re.findall(r"--out (\S+\.csv)", text))
    assert outs, "the README shows no sweep with --out"
    for out in outs:
        path = Path(out)
        for p in (path, path.with_name(f".{path.name}.lock"),
                  path.with_name(f".{path.name}.tmp123")):
            r = subprocess.run(["git", "check-ignore", "-q", str(p)], cwd=ROOT)
            assert r.returncode == 0, f"{p} (from the README's --out {out}) is not ignored"


def test_readme_says_how_to_run_on_a_cluster():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## Running on a cluster", 1)[1].split("\n## ", 1)[0]
    for needle in ("dask scheduler", "dask worker", "REPRO_SCHEDULER", "REPRO_SCALE", ".venv",
                   "same path", "tests/runner/test_cluster_cli.py"):
        assert needle in section, needle
