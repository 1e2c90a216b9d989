"""The runner under hostile input: a results file that could not be read back, numbers in a
file out of range, ``out`` paths that cannot be results files, trials that exit or interrupt.

Every case ends in one line naming the file (or a recorded trial failure), within a time
bound, with no temporary file left and an existing file unchanged."""

import csv
import errno
import hashlib
import io
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from repro.runner import (
    ResultsFileError,
    ResultsStore,
    SweepError,
    SweepKey,
    TrialResultError,
    outfile,
    read_results,
    run_trials,
    store,
    trial_seeds,
)
from repro.runner.keys import MAX_TRIALS, trial_seed
from repro.runner.store import END, MAGIC, MAX_CELL, MAX_NAME

CALLS = []


@pytest.fixture(autouse=True)
def _bounded(no_hang):
    """Every test here fails instead of hanging (a FIFO that blocks, a count without end)."""
    with no_hang(60):
        yield


@pytest.fixture(autouse=True)
def _serial(monkeypatch):
    monkeypatch.delenv("REPRO_SCHEDULER", raising=False)
    CALLS.clear()


def value_trial(config, seed):
    CALLS.append(seed)
    return {"v": config.get("v", 1.5), "s": config.get("s", "ok")}


def _sweep(out, n=2, **config):
    return run_trials(value_trial, config, n, workers=1, out=out, progress=False)


def one_line(call, exc=ResultsFileError, match=None):
    with pytest.raises(exc, match=match) as info:
        call()
    msg = str(info.value)
    assert msg.strip() and "\n" not in msg and len(msg) < 1000, msg
    return msg


def no_temp_left(directory):
    assert not [p.name for p in directory.iterdir() if ".tmp" in p.name]


# ------------------------------------------------------------------ refused at write time
@pytest.mark.parametrize("config, match", [
    ({"s": "x" * (MAX_CELL + 1)}, "longer than a results file cell holds"),
    ({"s": "é" * (MAX_CELL - 2)}, "longer than a results file cell holds"),
    ({"v": 10 ** 5000}, "more than a results file cell holds"),
])
def test_what_could_not_be_read_back_is_refused_when_the_trial_returns(tmp_path, config, match):
    out = tmp_path / "r.csv"
    _sweep(out)
    before = out.read_bytes()
    one_line(lambda: _sweep(out, 3, **config), TrialResultError, match)
    assert out.read_bytes() == before
    no_temp_left(tmp_path)


def test_a_long_column_name_is_refused_when_stored():
    st_ = ResultsStore()
    with pytest.raises(ValueError, match="column name of 1001 characters"):
        st_.put(SweepKey("m.t", "0" * 16, 0), 0, trial_seed(0, 0), [{"c" * (MAX_NAME + 1): 1}])


def test_the_longest_storable_string_reads_back_even_under_a_lower_csv_limit(tmp_path):
    out = tmp_path / "r.csv"
    text = "q\"," * ((MAX_CELL - 3) // 3)
    _sweep(out, 1, s=text)
    old = csv.field_size_limit(1000)
    try:
        assert read_results(out)["s"].tolist() == [text]
    finally:
        csv.field_size_limit(old)


# ------------------------------------------------------------------ numbers in the file
def _rewrite(path, row=None, footer=None, header=None):
    """Edit a results file and seal it again (fresh row checksums and SHA-256), so only the
    range checks can refuse it."""
    text = path.read_text()
    body = text[:text.rindex(END)]
    first, rest = body.split("\n", 1)
    lines = list(csv.reader(io.StringIO(rest)))
    cols, data = lines[0], lines[1:]
    if row is not None:
        data = [row(dict(zip(cols, r, strict=True))) for r in data]
        data = [[r[c] for c in cols[:-1]] for r in data]
        data = [r + [store._crc(r)] for r in data]
    if header is not None:
        first = MAGIC + json.dumps(header(json.loads(first[len(MAGIC):])))
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows([cols, *data])
    new = first + "\n" + buf.getvalue()
    end = {"rows": len(data), "sha256": hashlib.sha256(new.encode()).hexdigest()}
    end = footer(end) if footer is not None else end
    path.write_text(new + END + (end if isinstance(end, str) else json.dumps(end)) + "\n")


def _cell(name, value):
    def edit(r):
        r[name] = value
        return r
    return edit


@pytest.mark.parametrize("kind, edit, match", [
    ("rows 1e400", dict(footer=lambda e: {**e, "rows": 1e400}), "malformed '#end' line"),
    ("rows huge", dict(footer=lambda e: {**e, "rows": 10 ** 30}), "malformed '#end' line"),
    ("rows negative", dict(footer=lambda e: {**e, "rows": -1}), "malformed '#end' line"),
    ("rows a string", dict(footer=lambda e: {**e, "rows": "2"}), "malformed '#end' line"),
    ("rows a bool", dict(footer=lambda e: {**e, "rows": True}), "malformed '#end' line"),
    ("rows off by one", dict(footer=lambda e: {**e, "rows": e["rows"] + 1}), "end line says"),
    ("extra key", dict(footer=lambda e: {**e, "x": 1}), "malformed '#end' line"),
    ("sha not hex", dict(footer=lambda e: {**e, "sha256": "z" * 64}), "malformed '#end' line"),
    ("footer a list", dict(footer=lambda e: "[1, 2]"), "malformed '#end' line"),
    ("footer deep", dict(footer=lambda e: "[" * 100000), "malformed '#end' line"),
    ("header list", dict(header=lambda h: [h]), "malformed header"),
    ("header huge", dict(header=lambda h: {"columns": h["columns"] * 5000}), "malformed header"),
    ("header name int", dict(header=lambda h: {"columns": [{"name": 1, "type": "int"}]}),
     "malformed header"),
    ("huge trial index", dict(row=_cell("trial", str(10 ** 12))), "out of range"),
    ("index at the limit", dict(row=_cell("trial", str(MAX_TRIALS))), "out of range"),
    ("huge trial_rows", dict(row=_cell("trial_rows", str(10 ** 12))), "out of range"),
    ("huge root seed", dict(row=_cell("root_seed", str(2 ** 70))), "out of range"),
    ("seed beyond 32 bits", dict(row=_cell("seed", str(2 ** 33))), "out of range"),
    ("negative index", dict(row=_cell("trial", "-1")), "out of range"),
    ("int of 10000 digits", dict(row=_cell("trial", "9" * 10000)), "not an int"),
    ("trial_row beyond trial_rows", dict(row=_cell("trial_row", "5")), "out of range"),
])
def test_numbers_in_the_file_are_checked_before_they_are_used(tmp_path, kind, edit, match):
    out = tmp_path / "r.csv"
    _sweep(out, 2)
    _rewrite(out, **edit)
    before = out.read_bytes()
    msg = one_line(lambda: _sweep(out, 2), match=match)
    assert msg.startswith(str(out))
    assert out.read_bytes() == before and CALLS == trial_seeds(2)  # not overwritten, not run


def test_the_reader_never_reads_beyond_the_stated_size(tmp_path, monkeypatch):
    out = tmp_path / "r.csv"
    _sweep(out, 2)
    monkeypatch.setattr(store, "MAX_BYTES", out.stat().st_size - 1)
    one_line(lambda: ResultsStore.read(out), match="larger than")


# ------------------------------------------------------------------ --out faults
def _fifo(p):
    os.mkfifo(p)


@pytest.mark.parametrize("kind, make, match", [
    ("a directory", lambda p: p.mkdir(), "is a directory"),
    ("a FIFO", _fifo, "is a FIFO"),
    ("a device", lambda p: p.symlink_to("/dev/null"), "which is a device"),
    ("a symlink to a FIFO", lambda p: (_fifo(p.parent / "f"), p.symlink_to(p.parent / "f")),
     "which is a FIFO"),
    ("a symlink to a directory", lambda p: p.symlink_to(p.parent), "which is a directory"),
    ("a dangling symlink", lambda p: p.symlink_to(p.parent / "gone.csv"), "does not exist"),
    ("a directory where the lock goes", lambda p: (p.parent / f".{p.name}.lock").mkdir(),
     "there is a directory"),
    ("a FIFO where the lock goes", lambda p: _fifo(p.parent / f".{p.name}.lock"),
     "there is a FIFO"),
])
def test_an_out_that_is_not_a_regular_file_is_one_line_before_any_trial(tmp_path, kind, make,
                                                                       match):
    out = tmp_path / "r.csv"
    make(out)
    msg = one_line(lambda: _sweep(out), match=match)
    assert msg.startswith(str(out)) and CALLS == []
    no_temp_left(tmp_path)


def test_a_parent_that_is_a_file_is_one_line(tmp_path):
    (tmp_path / "f.txt").write_text("x")
    out = tmp_path / "f.txt" / "sub" / "r.csv"
    one_line(lambda: _sweep(out), match="f.txt is a file, not a directory")
    assert CALLS == []


@pytest.mark.parametrize("length, match", [(300, "name too long: its name"),
                                           (250, "name too long: its lock file")])
def test_a_name_too_long_is_one_line(tmp_path, length, match):
    out = tmp_path / ("a" * (length - 4) + ".csv")
    one_line(lambda: _sweep(out), match=match)
    assert CALLS == []


def _read_only_dir(tmp_path):
    if os.geteuid() != 0:
        d = tmp_path / "ro"
        d.mkdir()
        d.chmod(0o555)
        return d
    try:  # root writes anywhere, but not into /sys (EACCES or EROFS)
        os.close(os.open("/sys/repro-probe.csv", os.O_CREAT | os.O_WRONLY, 0o644))
    except OSError:
        return Path("/sys")
    os.unlink("/sys/repro-probe.csv")
    pytest.skip("no read-only directory available to this user")


def test_a_read_only_directory_is_one_line_before_any_trial(tmp_path):
    d = _read_only_dir(tmp_path)
    msg = one_line(lambda: _sweep(d / "r.csv"), match="cannot create its lock file")
    assert str(d / "r.csv") in msg and CALLS == []


@pytest.mark.parametrize("fault", [errno.ENOSPC, errno.EDQUOT, errno.EIO])
def test_a_failed_write_is_one_line_naming_the_file_and_leaves_no_temporary(tmp_path,
                                                                          monkeypatch, fault):
    out = tmp_path / "r.csv"
    _sweep(out, 1)
    before = out.read_bytes()

    def full(fd, data):
        os.write(fd, data[:10])
        raise OSError(fault, os.strerror(fault))

    monkeypatch.setattr(outfile, "_write_all", full)
    msg = one_line(lambda: _sweep(out, 3), match=f"{out}: cannot write the results file")
    assert os.strerror(fault).split()[0].lower() in msg.lower() or "space" in msg
    assert out.read_bytes() == before
    no_temp_left(tmp_path)


def test_an_interrupt_while_writing_leaves_no_temporary_and_the_old_file(tmp_path, monkeypatch):
    out = tmp_path / "r.csv"
    _sweep(out, 1)
    before = out.read_bytes()

    def interrupted(fd, data):
        os.write(fd, data[:10])
        raise KeyboardInterrupt

    monkeypatch.setattr(outfile, "_write_all", interrupted)
    with pytest.raises(KeyboardInterrupt, match="interrupted: 1 rows kept in"):
        _sweep(out, 3)
    assert out.read_bytes() == before
    no_temp_left(tmp_path)


def test_a_real_file_size_limit_is_one_line_and_leaves_no_temporary(tmp_path):
    """A real fault, not a monkeypatch: RLIMIT_FSIZE makes the write fail with EFBIG."""
    out = tmp_path / "r.csv"
    code = f"""
import resource, sys
from repro.runner import run_trials, ResultsFileError
def big(config, seed):
    return {{"s": "x" * 50000}}
resource.setrlimit(resource.RLIMIT_FSIZE, (20000, 20000))
try:
    run_trials(big, None, 2, workers=1, out={str(out)!r}, progress=False)
except ResultsFileError as exc:
    print(exc)
    sys.exit(2)
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env={**os.environ, "REPRO_SCHEDULER": ""}, timeout=120)
    assert r.returncode == 2, r.stderr
    assert r.stdout.strip().startswith(f"{out}: cannot write the results file (file too large")
    assert "Traceback" not in r.stderr
    no_temp_left(tmp_path)


def test_a_symlink_to_a_results_file_is_followed_and_kept(tmp_path):
    real = tmp_path / "real.csv"
    _sweep(real, 1)
    link = tmp_path / "link.csv"
    link.symlink_to(real)
    _sweep(link, 3)
    assert link.is_symlink() and len(read_results(real)) == 3 and len(CALLS) == 3


# ------------------------------------------------------------------ trials that exit
def exiting_trial(config, seed):
    if seed == config["bad"]:
        if config["how"] == "exit":
            sys.exit(3)
        if config["how"] == "exit0":
            sys.exit()
        raise KeyboardInterrupt("the trial's own interrupt")
    return {"v": seed % 7}


@pytest.mark.parametrize("how, message", [
    ("exit", "SystemExit: the trial called sys.exit(3)"),
    ("exit0", "SystemExit: the trial called sys.exit(None)"),
    ("interrupt", "KeyboardInterrupt: the trial's own interrupt"),
])
@pytest.mark.parametrize("workers", [1, 2])
def test_a_trial_that_exits_or_interrupts_itself_is_a_trial_failure(tmp_path, how, message,
                                                                    workers):
    seeds = trial_seeds(4)
    out = tmp_path / "x.csv"
    with pytest.raises(SweepError) as info:
        run_trials(exiting_trial, {"bad": seeds[2], "how": how}, 4, workers=workers, out=out,
                   progress=False)
    f, = info.value.failures
    assert f.trial == 2 and message in str(info.value)
    assert ".results" not in str(info.value) and "\n" not in str(info.value)
    assert sorted(read_results(out)["trial"]) == [0, 1, 3]


def interrupting_parent(config, seed):
    if seed == config["bad"]:
        os.kill(os.getppid() if config["child"] else os.getpid(), signal.SIGINT)
        import time

        time.sleep(10)
    return {"v": seed % 7}


@pytest.mark.parametrize("workers", [1, 2])
def test_ctrl_c_in_the_parent_stops_the_sweep_with_one_line(tmp_path, workers, sigint_raises):
    seeds = trial_seeds(6)
    out = tmp_path / "x.csv"
    cfg = {"bad": seeds[3], "child": workers > 1}
    with pytest.raises(KeyboardInterrupt) as info:
        run_trials(interrupting_parent, cfg, 6, workers=workers, out=out, progress=False)
    msg = str(info.value)
    assert msg.startswith("interrupted: ") and msg.endswith(
        f"rows kept in {out}; rerun the same command to resume")
    kept = int(msg.split()[1])
    assert kept == (len(read_results(out)) if out.exists() else 0)
    assert kept == 3 or workers > 1  # serial: the three trials before it


def test_seed_counts_beyond_the_bound_are_one_line():
    one_line(lambda: trial_seeds(MAX_TRIALS + 1), ValueError, "at most 1000000")
    one_line(lambda: trial_seeds(3, 2 ** 64), ValueError, "below 2\\*\\*64")
