"""Bad input ends as one line ``m2r <command>: error: ...`` with exit code 2, and leaves nothing behind.

The cases (every command, flags at 0, negative, huge and of the wrong type; missing, empty, truncated,
foreign and mismatched files) are in ``error_cases.py``, which also writes docs/errors.md.
"""

from __future__ import annotations

import errno
import os
import subprocess
from pathlib import Path

import pytest
from error_cases import CASES, ENV, Case, error_line, make_files

from m2r.cli import main


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_files(tmp_path_factory.mktemp("cases"))


def run_main(argv: list[str], capsys: pytest.CaptureFixture) -> tuple[int, str]:
    """``m2r <argv>`` in this process: (exit code, stderr)."""
    try:
        code = main(argv)
    except SystemExit as exit_:  # argparse's own errors
        code = exit_.code
    return code, capsys.readouterr().err


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.short.replace("…", "..."))
def test_bad_input_is_one_line_and_leaves_nothing(case: Case, files: Path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(files)
    code, err = run_main(case.argv, capsys)
    lines = error_line(err)
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"m2r {case.name}: error: "), lines[0]
    assert case.expect in lines[0], lines[0]
    if case.leaves:
        assert not (files / case.leaves).exists(), f"{case.leaves} left behind"


def test_debug_shows_the_traceback(files: Path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(files)
    argv = ["info", "missing.h5"]
    assert "Traceback" not in run_main(argv, capsys)[1]
    code, err = run_main(["--debug", *argv], capsys)
    assert code == 2 and "Traceback (most recent call last)" in err and error_line(err)
    monkeypatch.setenv("M2R_DEBUG", "1")
    code, err = run_main(argv, capsys)
    assert code == 2 and "Traceback (most recent call last)" in err
    assert error_line(err)[0] == "m2r info: error: missing.h5: no such file or folder"


def _tiny_filesystem(path: Path, size: str) -> bool:
    """A real tmpfs of ``size`` at ``path`` (root only); False where it cannot be mounted."""
    path.mkdir()
    if os.geteuid() != 0:
        return False
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)], capture_output=True)
    return proc.returncode == 0


def test_a_full_disk_during_collection_is_one_line_and_keeps_what_was_written(tmp_path, monkeypatch, capsys) -> None:
    disk = tmp_path / "disk"
    if not _tiny_filesystem(disk, "600k"):  # no root: the shard's writes fail as a full disk would
        import m2r.data.journal as journal

        real, written = journal._pwrite_all, [0]

        def pwrite_all(fd: int, data, offset: int) -> None:
            written[0] += len(data)
            if written[0] > 600_000:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            real(fd, data, offset)

        monkeypatch.setattr(journal, "_pwrite_all", pwrite_all)
    try:
        out = disk / "edge.h5"
        argv = ["collect", "--env", ENV, "--episodes", "20", "--max-episode-steps", "10", "--compression", "none",
                "--out", str(out), "--no-progress"]  # fmt: skip
        code, err = run_main(argv, capsys)
        assert code == 2 and "Traceback" not in err, err
        (line,) = error_line(err)
        assert line.startswith(f"m2r collect: error: No space left on device: {out}"), line
        assert "rerun with --resume" in line
        from m2r.data import read_info

        kept = len(read_info(out).episodes)  # what fitted is a valid dataset
        assert 0 < kept < 20
    finally:
        subprocess.run(["umount", str(disk)], capture_output=True)
