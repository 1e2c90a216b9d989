"""``repro --version`` and ``repro figures``, also in a pipe whose reader stops early."""

import subprocess
import sys

from repro import __version__
from repro.cli import main
from repro.paths import ROOT


def test_version(capsys):
    try:
        main(["--version"])
    except SystemExit as exc:
        assert exc.code == 0
    assert capsys.readouterr().out.strip() == f"repro {__version__}"


def test_figures_lists_every_png(capsys):
    assert main(["figures"]) == 0
    out = capsys.readouterr().out.splitlines()
    pngs = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "figures").glob("*.png"))
    assert out[:-1] == pngs and out[-1].startswith(f"{len(pngs)} figures")


def test_figures_piped_into_head_prints_one_line_and_no_traceback():
    run = subprocess.run(["bash", "-c", f"set -o pipefail; {sys.executable} -m repro figures "
                          "| head -1"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0 and run.stderr == ""
    assert run.stdout.startswith("figures/") and run.stdout.count("\n") == 1


def test_figures_into_a_closed_pipe_exits_quietly():
    p = subprocess.Popen([sys.executable, "-m", "repro", "figures"], cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()  # the reader is gone before the first line is written
    err = p.stderr.read().decode()
    p.stderr.close()
    assert p.wait(timeout=120) == 0 and "Traceback" not in err and err == ""
