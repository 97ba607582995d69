"""The result store under faults: a full disk, an unwritable folder, a write cut by SIGKILL."""

import os
import subprocess
import sys
import uuid
from pathlib import Path

import pytest

from remeshbench.results import RunWriter, load_run, task_key
from remeshbench.errors import InvalidInputError, ResultStoreError


def _record(i):
    return {"task_key": task_key("m", "1", {}, "sha", 10, i, 0), "mesh": f"mesh{i}",
            "method": "m", "status": "ok", "Q_avg": 0.5 + i / 100, "info": {"i": i}}


@pytest.fixture
def small_disk(tmp_path):
    """A 1 MB tmpfs (needs root and mount; skipped elsewhere)."""
    mount = tmp_path / "disk"
    mount.mkdir()
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mount)],
                         capture_output=True)
    if res.returncode != 0:
        pytest.skip("cannot mount a small tmpfs here")
    yield mount
    subprocess.run(["umount", str(mount)], capture_output=True)


def test_too_little_free_space_fails_before_any_task(small_disk):
    with pytest.raises(ResultStoreError, match="MB free"):
        RunWriter(small_disk / "run")


def test_disk_filling_up_mid_run_keeps_earlier_records_whole(small_disk):
    writer = RunWriter(small_disk / "run", min_free_mb=0)
    big = {"i": "x" * 100_000}
    written = 0
    with pytest.raises(ResultStoreError, match="intact"):
        for i in range(100):
            writer.append({**_record(i), "info": big})
            written += 1
    run = load_run(small_disk / "run")
    assert len(run.records) == written and written > 0
    assert (small_disk / "run" / "records.csv").read_bytes().endswith(b"\n")


def test_unwritable_output_folder_is_a_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(ResultStoreError, match="not writable"):
        RunWriter(blocker / "run")


def test_existing_run_is_not_overwritten_without_resume(tmp_path):
    writer = RunWriter(tmp_path / "run")
    writer.append(_record(0))
    with pytest.raises(InvalidInputError, match="--resume"):
        RunWriter(tmp_path / "run")
    again = RunWriter(tmp_path / "run", resume=True)
    assert again.done == {_record(0)["task_key"]}


def test_write_cut_by_sigkill_leaves_a_loadable_file(tmp_path):
    """A child appends records forever and is SIGKILLed mid-way; the file loads, every row is
    whole, and a resumed writer appends after the last whole row."""
    run_dir = tmp_path / "run"
    code = ("import sys\n"
            "from remeshbench.results import RunWriter\n"
            "w = RunWriter(sys.argv[1])\n"
            "i = 0\n"
            "while True:\n"
            "    w.append({'task_key': str(i), 'mesh': 'm', 'status': 'ok', 'info': {'x': 'y' * 5000}})\n"
            "    i += 1\n")
    from remeshbench.bench.isolation import child_environment

    proc = subprocess.Popen([sys.executable, "-c", code, str(run_dir)], env=child_environment())
    import time

    deadline = time.time() + 60
    while time.time() < deadline:
        if (run_dir / "records.csv").exists() and (run_dir / "records.csv").stat().st_size > 200_000:
            break
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    # simulate the worst case too: a record cut in the middle
    with open(run_dir / "records.csv", "ab") as fh:
        fh.write(b"999,quality,half a rec")
    run = load_run(run_dir)
    keys = list(run.records["task_key"])
    assert keys == [str(i) for i in range(len(keys))] and len(keys) > 5
    writer = RunWriter(run_dir, resume=True)
    writer.append({"task_key": "next", "mesh": "m", "status": "ok"})
    assert list(load_run(run_dir).records["task_key"])[-1] == "next"


def test_multiline_error_stays_on_one_line(tmp_path):
    writer = RunWriter(tmp_path / "run")
    writer.append({**_record(0), "error": "Traceback\nline two\r\nline three"})
    lines = (tmp_path / "run" / "records.csv").read_text().splitlines()
    assert len(lines) == 2
    assert load_run(tmp_path / "run").records["error"][0] == "Traceback | line two | line three"
