"""Crash safety: a collector killed with SIGKILL at any moment loses no finished episode.

Real subprocesses, real SIGKILL: once at each phase of a commit (fault injection through
``M2R_JOURNAL_CRASH``, see :mod:`m2r.data.journal`), and at random moments of a real
``m2r collect --workers 2`` run, several times over, each followed by ``--resume``.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from data_helpers import TOY, assert_same_episode, episodes_by_index, m2r_cmd, replay_random, run_m2r, subprocess_env

from m2r.data import CollectError, ShardWriter, collect, read_info, recover
from m2r.data.journal import PAGE, Journal, JournalError, journal_path

RUNNER = (
    "import sys, data_toy_env; from m2r.data import collect; "
    "collect('data_toy_env:ToyDict-v0', {}, policy='random', episodes=int(sys.argv[2]), out=sys.argv[1], "
    "seed=5, resume=True, progress=False)"
)


def run_runner(path, episodes: int, crash: str | None = None) -> int:
    extra = {"M2R_JOURNAL_CRASH": crash} if crash else {}
    proc = subprocess.run(
        [sys.executable, "-c", RUNNER, str(path), str(episodes)],
        env=subprocess_env(**extra),
        capture_output=True,
        text=True,
        timeout=120,
    )
    if proc.returncode not in (0, -signal.SIGKILL):
        raise AssertionError(proc.stderr)
    return proc.returncode


def plain_h5py_episodes(path) -> dict[int, np.ndarray]:
    """What a user with nothing but h5py reads: every complete episode's visual frames."""
    out = {}
    with h5py.File(path, "r") as f:
        for name in f:
            g = f[name]
            if g.attrs.get("complete", False):
                out[int(g.attrs["index"])] = g["observations/visual"][()]
    return out


def assert_intact(spec, seed: int) -> set[int]:
    """Every complete episode in ``spec`` equals a fresh replay of it; returns their indices."""
    eps = episodes_by_index(spec)
    for index, stored in eps.items():
        assert_same_episode(stored, replay_random(index, seed))
    return set(eps)


# --- the journal on its own ------------------------------------------------------------------


def test_journaled_file_behaves_like_a_file_and_keeps_the_committed_bytes(tmp_path):
    rng = np.random.default_rng(0)
    p = tmp_path / "f.bin"
    p.write_bytes(rng.integers(0, 256, 3 * PAGE + 123, dtype=np.uint8).tobytes())
    with Journal(p, fsync=False) as j:
        for round_ in range(6):
            committed = p.read_bytes()
            model = bytearray(committed)
            jf = j.begin()
            for _ in range(60):
                if rng.random() < 0.6:
                    off = int(rng.integers(0, len(model) + PAGE))
                    data = rng.integers(0, 256, int(rng.integers(1, 2 * PAGE)), dtype=np.uint8).tobytes()
                    jf.seek(off)
                    jf.write(data)
                    if off > len(model):
                        model += bytes(off - len(model))
                    model[off : off + len(data)] = data
                else:
                    off = int(rng.integers(0, len(model) + 10))
                    n = int(rng.integers(0, 3 * PAGE))
                    buf = bytearray(n)
                    jf.seek(off)
                    got = jf.readinto(buf)
                    assert bytes(buf[:got]) == bytes(model[off : off + n])
                # until commit, the committed bytes are untouched on disk
                assert p.read_bytes()[: len(committed)] == committed
            if round_ % 2:
                size = int(rng.integers(len(committed) // 2, len(model)))
                jf.truncate(size)
                del model[size:]
            jf.seek(0, 2)
            assert jf.tell() == len(model)
            if round_ == 4:
                jf.abort()
                model = bytearray(committed)
            else:
                jf.commit()
            jf.close()
            assert p.read_bytes() == bytes(model)
    assert not journal_path(p).exists()


def test_one_writer_per_shard_and_readers_leave_a_live_writer_alone(tmp_path):
    out = tmp_path / "d.h5"
    collect(TOY, {}, policy="random", episodes=2, out=out, progress=False)
    before = out.read_bytes()
    with ShardWriter(out) as w:
        assert w.complete == {0, 1}
        with pytest.raises(JournalError, match="being written by another process"):
            ShardWriter(out)
        with pytest.raises(CollectError, match="being written by another process"):
            collect(TOY, {}, policy="random", episodes=3, out=out, resume=True, progress=False)
        jf = w._journal.begin()  # a transaction in flight, as in a live collector
        jf.seek(0)
        jf.write(b"\0" * 64)
        assert recover(out) is False  # a reader must not roll back a live writer
        assert len(read_info(out).episodes) == 2
        jf.abort()
        jf.close()
    assert out.read_bytes() == before and not journal_path(out).exists()


# --- SIGKILL at each phase of a commit --------------------------------------------------------


@pytest.mark.parametrize("crash", ["append:150", "journal:3", "tear:1", "tear:4", "apply:2", "clear:4"])
def test_sigkill_inside_a_commit_loses_no_finished_episode(tmp_path, crash):
    out = tmp_path / "d.h5"
    assert run_runner(out, 8, crash) == -signal.SIGKILL
    assert journal_path(out).exists()  # the killed writer could not clean up
    if crash.split(":")[0] in ("append", "journal"):
        # nothing committed was touched: plain h5py reads the file as it was, no repair needed
        plain = plain_h5py_episodes(out)
        assert plain and all(v.dtype == np.uint8 for v in plain.values())
    survivors = assert_intact(out, seed=5)  # m2r readers repair first
    assert survivors == set(range(len(survivors))) and len(survivors) < 8
    assert not journal_path(out).exists()
    assert set(plain_h5py_episodes(out)) == survivors  # after the repair, plain h5py agrees
    assert run_runner(out, 8) == 0  # resume
    assert assert_intact(out, seed=5) == set(range(8))


def test_ctrl_c_finishes_the_current_episodes_and_says_how_to_resume(tmp_path):
    out = tmp_path / "ds"
    args = ["collect", "--env", TOY, "--policy", "random", "--episodes", 40, "--workers", 2, "--seed", 5,
            "--out", out, "--env-kwargs", "step_sleep=0.02"]  # fmt: skip
    # SIGINT back to its default in the child: a test run started in the background by a non-interactive
    # shell (`cmd &`) ignores SIGINT, and an ignored signal stays ignored across exec
    proc = subprocess.Popen(m2r_cmd(*args), env=subprocess_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))  # fmt: skip
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (
        out.exists() and sum(p.stat().st_size for p in out.glob("*.h5")) > 20000
    ):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "stopping after the current episodes" in stderr
    assert "interrupted after" in stdout and "--resume" in stdout
    assert not list(out.glob("*.journal"))  # the workers closed their shards
    assert 0 < len(assert_intact(out, seed=5)) < 40


# --- SIGKILL at random moments of a real multi-worker run, then --resume ---------------------


def test_random_sigkills_then_resume_completes_the_count(tmp_path):
    out = tmp_path / "ds"
    n = 30
    args = [
        "collect",
        "--env",
        TOY,
        "--policy",
        "random",
        "--episodes",
        n,
        "--workers",
        2,
        "--seed",
        5,
        "--out",
        out,
        "--env-kwargs",
        "step_sleep=0.02",
        "--no-progress",
    ]
    seed = int(time.time())
    rng = np.random.default_rng(seed)
    seen: set[int] = set()
    for round_ in range(3):
        size0 = sum(p.stat().st_size for p in out.glob("*.h5")) if out.exists() else 0
        cmd = m2r_cmd(*args, *(["--resume"] if round_ else []))
        proc = subprocess.Popen(
            cmd, env=subprocess_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True
        )
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:  # wait until episodes are being written
            if out.exists() and sum(p.stat().st_size for p in out.glob("*.h5")) > size0 + 5000:
                break
            time.sleep(0.05)
        delay = float(rng.uniform(0.0, 1.0))
        time.sleep(delay)
        if round_ == 1:
            os.killpg(proc.pid, signal.SIGKILL)  # the whole process group, as a scheduler would
        else:
            proc.send_signal(signal.SIGKILL)  # the parent only: its workers must die with it
        _, err = proc.communicate(timeout=30)
        where = f"round {round_}, kill {delay:.2f}s after writing began (rng seed {seed})"
        assert proc.returncode == -signal.SIGKILL, f"{where}: finished before the kill\n{err.decode()}"
        time.sleep(0.3)
        now = assert_intact(out, seed=5)
        assert seen <= now, f"{where}: lost episodes {seen - now}"
        seen = now
    assert len(seen) < n
    done = run_m2r(*args, "--resume")
    assert "already there" in done.stdout
    final = assert_intact(out, seed=5)
    assert final == set(range(n))
    assert len(read_info(out).episodes) == n  # no duplicates across the two shards
