"""Bad input to every ``m2r`` command, and the one line each must end with.

``tests/test_errors.py`` runs every case in-process; run as a script, this file runs them as real
``m2r`` commands and writes the table of ``docs/errors.md``::

    python tests/error_cases.py docs/errors.md

Commands run in a folder made by :func:`make_files` (so they name short relative paths): a small
EdgeFollow dataset, a tiny real pretrain run, encoder exports, and damaged or foreign files.
"""

from __future__ import annotations

import json
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ENV = "m2r/EdgeFollow-v0"
COLLECT = f"collect --env {ENV} --max-episode-steps 5 --no-progress"
PRETRAIN = ("pretrain --features-dim 16 --hidden-dim 32 --proj-dim 16 --batch-size 16 --val-batch-size 16 "
            "--max-steps 2 --val-every 2 --ckpt-every 2 --no-progress-bar")  # fmt: skip
FINETUNE = f"finetune --env {ENV} --algo sac --runs-dir runs --steps 20"
HEADER = "timesteps,mean_return,std_return,mean_length,success_rate\n"


@dataclass(frozen=True)
class Case:
    """``m2r <command>`` (relative to the case folder) must fail with exit 2 and one error line holding
    ``expect``; ``leaves`` must not exist afterwards (no half-made output)."""

    command: str
    expect: str
    leaves: str | None = None

    @property
    def argv(self) -> list[str]:
        return shlex.split(self.command)

    @property
    def name(self) -> str:
        return self.argv[0]

    @property
    def short(self) -> str:
        """The command with the shared options of its stage shown as ``…``."""
        text = self.command
        for common in (COLLECT, PRETRAIN, FINETUNE):
            text = text.replace(common, f"{common.split()[0]} …")
        return text


CASES = [
    # collect: flags
    Case(f"{COLLECT} --episodes -1 --out new.h5", "argument --episodes: expected a whole number in [0, 10000000]"),
    Case(f"{COLLECT} --episodes 1e13 --out new.h5", "expected a whole number in [0, 10000000], got '1e13'"),
    Case(f"{COLLECT} --episodes 2 --workers 0 --out new", "argument --workers: expected a whole number >= 1"),
    Case(f"{COLLECT} --episodes 2 --workers 100000 --out new", "--workers 100000: expected at most 4 x the", "new"),
    Case(f"{COLLECT} --episodes 2 --seed -1 --out new.h5", "argument --seed: expected a whole number in [0, "),
    Case(f"{COLLECT} --episodes 2 --max-episode-steps 0 --out new.h5", "argument --max-episode-steps"),
    Case(f"{COLLECT} --episodes 2 --expert-noise -1 --out new.h5", "argument --expert-noise: expected a number >= 0"),
    Case(f"{COLLECT} --episodes x --out new.h5", "argument --episodes: expected a whole number"),
    Case(f"{COLLECT} --episodes 2 --shard-index 2 --num-shards 2 --out new", "0 <= shard_index < num_shards", "new"),
    # collect: env kwargs, env, policy
    Case(f"{COLLECT} --episodes 2 --env-kwargs foo=1 --out new.h5", "takes no argument 'foo'", "new.h5"),
    Case(f"{COLLECT} --episodes 2 --env-kwargs '[1]' --out new.h5", "--env-kwargs: '[1]' is not key=value", "new.h5"),
    Case(f"{COLLECT} --episodes 2 --image-size 7 --out new.h5", "unsupported image_size 7", "new.h5"),
    Case("collect --env m2r/Nope-v0 --episodes 2 --out new.h5", "--env m2r/Nope-v0", "new.h5"),
    Case(f"{COLLECT} --episodes 2 --policy missing.zip --out new.h5", "--policy missing.zip: no such file", "new.h5"),
    # collect: files
    Case(f"{COLLECT} --episodes 2 --out edge.h5", "already holds a dataset"),
    Case(f"{COLLECT} --episodes 2 --out new.h5 --resume", "--resume: nothing to resume at", "new.h5"),
    Case(f"{COLLECT} --episodes 2 --out notes.h5 --overwrite", "refusing to overwrite notes.h5: it is not an m2r"),
    Case(f"{COLLECT} --episodes 2 --out foreign.h5 --overwrite", "not an m2r rollout file"),
    Case(f"{COLLECT} --episodes 2 --out mixed", "holds .h5 files that are not shards of a collection (edge.h5)"),
    Case(f"{COLLECT} --episodes 2 --out folder.h5", "--out folder.h5 is a folder"),
    Case(
        f"{COLLECT} --config bad_preset.yaml --out new.h5", "preset bad_preset.yaml: episodes=[1]: [1] is not a number"
    ),
    Case("collect --config evil_env.yaml --episodes 1 --out new.h5", "names the Python module 'evilmod'", "new.h5"),
    # pretrain: flags
    Case(f"{PRETRAIN} --data edge.h5 --out new --batch-size 0", "argument --batch-size: expected a whole number >= 1"),
    Case(
        f"{PRETRAIN} --data edge.h5 --out new --val-fraction 1", "argument --val-fraction: expected a number in [0, 1)"
    ),
    Case(f"{PRETRAIN} --data edge.h5 --out new --lr -1", "argument --lr: expected a number > 0"),
    Case(f"{PRETRAIN} --data edge.h5 --out new --features-dim 1e9", "argument --features-dim: expected a whole number"),
    Case(f"{PRETRAIN} --data edge.h5 --out new --threads 0", "argument --threads"),
    Case(f"{PRETRAIN} --data edge.h5 --out new --batch-size 5000", "--batch-size 5000: expected at most the", "new"),
    Case(f"{PRETRAIN} --data edge.h5 --out new --shift-padding 500", "--shift-padding 500: expected at most", "new"),
    Case(
        f"{PRETRAIN} --data edge.h5 --out new --lambda-vv 0 --lambda-tt 0 --lambda-vt 0 --lambda-tv 0",
        "no M2CURL term is active",
        "new",
    ),
    Case(f"{PRETRAIN} --data edge.h5 --out new --precision 7", "Lightning refuses the trainer options", "new"),
    Case(f"{PRETRAIN} --data edge.h5 --out new --limit-val-batches 0", "--limit-val-batches: expected", "new"),
    # pretrain: files
    Case(f"{PRETRAIN} --out new", "needs --data (the HDF5 dataset), or --resume with an --out run", "new"),
    Case(f"{PRETRAIN} --data missing.h5 --out new", "missing.h5: no such file or folder", "new"),
    Case(f"{PRETRAIN} --data empty.h5 --out new", "empty.h5: not an HDF5 file (0 bytes", "new"),
    Case(f"{PRETRAIN} --data notes.h5 --out new", "notes.h5: not an HDF5 file", "new"),
    Case(f"{PRETRAIN} --data truncated.h5 --out new", "truncated.h5: truncated file", "new"),
    Case(f"{PRETRAIN} --data foreign.h5 --out new", "foreign.h5 [/]: not an m2r rollout file", "new"),
    Case(f"{PRETRAIN} --data dup --out new", "episode 0 is in both dup/a.h5 and dup/b.h5", "new"),
    Case(
        f"{PRETRAIN} --data state.h5 --out new",
        "state.h5 [observations/visual]: missing key (expected one of ['state'], got visual)",
        "new",
    ),
    Case(
        f"{PRETRAIN} --data edge.h5 --out run", "run already holds a pretrain run (encoder.pt, checkpoints/last.ckpt)"
    ),
    Case(f"{PRETRAIN} --data edge.h5 --out mixed --overwrite", "--out mixed holds files that are not an m2r pretrain"),
    Case(f"{PRETRAIN} --data edge.h5 --out new --resume", "--resume: nothing to resume at", "new"),
    Case(
        f"{PRETRAIN} --data edge.h5 --out new --resume truncated.ckpt", "not readable as a Lightning checkpoint", "new"
    ),
    Case(f"{PRETRAIN} --data edge.h5 --out new --resume enc64.pt", "not a checkpoint of m2r pretrain", "new"),
    Case(f"{PRETRAIN} --data damaged.h5 --out new", "damaged.h5 [episode_1/observations/visual frame 2]: dama", "new"),
    Case(f"{PRETRAIN} --data small.h5 --out new", "its visual images are 32x32, and the 'nature' encoder needs", "new"),
    Case(f"{PRETRAIN} --data edge.h5 --config out_list.yaml", "preset out_list.yaml: out=[1]: expected a text"),
    Case(f"{PRETRAIN} --out locked_run --resume", "locked_run is in use by another process (pid "),
    # finetune
    Case(f"{FINETUNE} --n-envs 0", "--n-envs: expected a whole number in [1, 256], got 0", "runs"),
    Case(f"{FINETUNE} --eval-freq 0", "--eval-freq: expected a whole number >= 1, got 0", "runs"),
    Case(f"{FINETUNE} --steps -5", "--steps: expected a whole number >= 1", "runs"),
    Case(f"{FINETUNE} --gamma 2", "--gamma: expected a number in [0, 1], got 2.0", "runs"),
    Case(f"{FINETUNE} --batch-size 0", "--batch-size: expected a whole number >= 1, got 0", "runs"),
    Case(
        f"{FINETUNE} --config bad_schedule.yaml",
        "preset bad_schedule.yaml: lr_schedule='cosine': 'cosine' is not one of ['constant', 'linear']",
        "runs",
    ),
    Case(
        f"{FINETUNE} --env-kwargs '{{\"foo\": 1}}'", "--env-kwargs: m2r/EdgeFollow-v0 takes no argument 'foo'", "runs"
    ),
    Case(f"{FINETUNE} --image-size 7", "unsupported image_size 7", "runs"),
    Case(
        f"{FINETUNE} --mode frozen --encoder enc64.pt --image-size 128",
        "--encoder enc64.pt takes tactile images of 64x64, --image-size 128 gives 128x128",
        "runs",
    ),
    Case(
        f"{FINETUNE} --mode finetune --encoder enc64.pt --obs-mode tactile",
        "--encoder enc64.pt encodes tactile, visual but --obs-mode tactile gives tactile",
        "runs",
    ),
    Case(
        f"{FINETUNE} --obs-mode visuotactile_and_feature",
        "EdgeFollowEnv: obs_mode 'visuotactile_and_feature' adds the task's extended feature, and this task has none",
        "runs",
    ),
    Case(
        f"{FINETUNE} --mode frozen --encoder enc64.pt --frame-stack 2",
        "takes 1 tactile channels, the env gives 1 x",
        "runs",
    ),
    Case(f"{FINETUNE} --mode frozen --encoder missing.pt", "missing.pt: no such file", "runs"),
    Case(
        f"{FINETUNE} --mode frozen --encoder truncated.ckpt",
        "truncated.ckpt: cannot be read as a torch checkpoint",
        "runs",
    ),
    Case(f"{FINETUNE} --out new --resume", "--resume: nothing to resume at", "new"),
    Case("finetune --out new --resume", "--resume: nothing to resume at", "new"),
    Case(f"finetune --env {ENV} --steps 20 --out new", "needs --algo (or --resume --out RUN, which takes", "new"),
    Case(f"{FINETUNE} --out mixed --overwrite", "mixed holds files that are not an m2r finetune run"),
    Case(f"{FINETUNE} --config dup_key.yaml", "dup_key.yaml is not valid YAML: line 3 column 1: duplicate key 'seed'"),
    Case(f"{FINETUNE} --config binary.yaml", "preset binary.yaml is not a text file (byte 1 is not UTF-8", "runs"),
    Case(f"{FINETUNE} --config dup", "preset dup is a folder; expected a YAML file", "runs"),
    Case(f"{FINETUNE} --config text_bool.yaml", "preset text_bool.yaml: cache_features='maybe': expected true or fa"),
    Case(f"{FINETUNE} --config env_mapping.yaml", "preset env_mapping.yaml: env={'id': 1}: expected a text, got dict"),
    Case(f"{FINETUNE} --image-size 32", "--image-size 32: images of 32x32 are too small for the 'nature'", "runs"),
    Case(f"{FINETUNE} --buffer-size 100000000", "the replay buffer of --buffer-size 100000000 needs 3053.", "runs"),
    Case("finetune --out evil --resume", "evil/config.yaml: the env 'evilmod:Evil-v0' names the Python module"),
    Case("finetune --out switched --resume", "switched/config.yaml says env 'm2r/SurfaceFollowVert-v0', but"),
    Case("finetune --out locked --resume", "locked is in use by another process (pid "),
    # probe
    Case(
        "probe --encoder enc128.pt --data edge.h5", "the encoder takes tactile images of 128x128, edge.h5 holds 64x64"
    ),
    Case("probe --encoder enc64.pt --data state.h5", "the encoder takes tactile, visual images but state.h5 has no"),
    Case(
        "probe --encoder enc64.pt --data edge.h5 --val-fraction 1", "argument --val-fraction: expected a number in (0"
    ),
    Case("probe --encoder enc64.pt --data edge.h5 --batch-size 0", "argument --batch-size: expected a whole number"),
    Case("probe --encoder missing.pt --data edge.h5", "missing.pt: no such file"),
    Case("probe --encoder notes.h5 --data edge.h5", "notes.h5: cannot be read as a torch checkpoint"),
    # render
    Case(f"render --env {ENV} --out sheet.png --frames 0", "argument --frames: expected a whole number in [1, 1000]"),
    Case(f"render --env {ENV} --out sheet.png --image-size 7", "unsupported image_size 7", "sheet.png"),
    Case(f"render --env {ENV} --out sheet.txt", "--out sheet.txt: expected a picture file name", "sheet.txt"),
    Case(f"render --env {ENV} --out new/sheet.png --gif new/episode.mp4", "expected a file name ending in .gif", "new"),
    Case("render --env m2r/Nope-v0 --out sheet.png", "--env m2r/Nope-v0", "sheet.png"),
    # report, info, eval
    Case("report missing", "missing does not exist"),
    Case("report torn --out new", "torn/eval.csv line 3: expected numbers for all 5 columns", "new"),
    Case("report torn --precision -1", "argument --precision: expected a whole number in [0, 12]"),
    Case("info missing.h5", "missing.h5: no such file or folder"),
    Case("info dup", "episode 0 is in both dup/a.h5 and dup/b.h5"),
    Case("info damaged.h5", "damaged.h5 [episode_1/observations/visual frame 2]: damaged data (Error -6"),
    Case("info nan.h5", "nan.h5 [episode_0/observations/state frame 3]: tcp_x is nan; expected finite numbers"),
    Case("probe --encoder enc64.pt --data damaged.h5", "damaged.h5 [episode_1/observations/visual frame 2]: damaged"),
    Case("probe --encoder enc64.pt --data nan.h5 --val-fraction 0.25", "tcp_x is nan; expected finite numbers"),
    Case("eval model.zip --episodes 0", "argument --episodes: expected a whole number >= 1"),
    Case("eval missing.zip", "missing.zip: expected the model.zip of an m2r finetune run, with config.yaml beside it"),
    Case("eval edge.h5 --csv new/episodes.csv", "edge.h5: expected the model.zip of an m2r finetune run", "new"),
    Case("eval evil/model.zip", "evil/config.yaml: the env 'evilmod:Evil-v0' names the Python module 'evilmod'"),
    Case("eval switched/model.zip", "switched/config.yaml says env 'm2r/SurfaceFollowVert-v0', but switched/model.zip"),
    Case("eval shortened/model.zip", "shortened/config.yaml says env_kwargs {'max_episode_steps': 3}, but"),
    Case("eval other_algo/model.zip", "other_algo/model.zip holds a SAC model, but other_algo/config.yaml says algo"),
    Case("baselines --env m2r/Nope-v0 --dry-run", "--env m2r/Nope-v0: unknown task; m2r's tasks: m2r/EdgeFollow-v0"),
    Case("baselines --env m2r/EdgeFollow-v0 --episodes 0", "argument --episodes: expected a whole number >= 1"),
]


def make_files(root: Path) -> Path:
    """The files the cases name, in ``root``: a 4-episode EdgeFollow dataset, a tiny real pretrain run,
    encoders of 64 and 128 px, damaged and foreign files."""
    import h5py
    import torch

    import m2r.envs  # noqa: F401
    from m2r.checkpoint import save_encoder
    from m2r.cli import main
    from m2r.data import collect
    from m2r.nn.encoders import MultimodalEncoder

    root.mkdir(parents=True, exist_ok=True)
    edge = root / "edge.h5"
    collect(ENV, {"image_size": 64}, "expert", 4, edge, max_episode_steps=12, progress=False, fsync=False)
    collect(ENV, {"image_size": 64, "obs_mode": "state"}, "expert", 2, root / "state.h5", max_episode_steps=5,
            progress=False, fsync=False)  # fmt: skip
    assert (
        main([*shlex.split(PRETRAIN), "--data", str(edge), "--out", str(root / "run"), "--val-fraction", "0.25"]) == 0
    )
    ckpt = (root / "run" / "checkpoints" / "last.ckpt").read_bytes()
    (root / "truncated.ckpt").write_bytes(ckpt[: len(ckpt) // 2])
    data = edge.read_bytes()
    (root / "truncated.h5").write_bytes(data[: len(data) // 2])
    for size in (64, 128):
        torch.manual_seed(0)
        spec = {"tactile": {"in_channels": 1, "image_size": size}, "visual": {"in_channels": 3, "image_size": size}}
        save_encoder(root / f"enc{size}.pt", MultimodalEncoder.build(spec, features_dim=16))
    (root / "empty.h5").write_bytes(b"")
    (root / "notes.h5").write_text("not a dataset\n")
    with h5py.File(root / "foreign.h5", "w") as f:
        f["x"] = [1, 2, 3]
    (root / "dup").mkdir()
    for name in ("a.h5", "b.h5"):
        shutil.copy(edge, root / "dup" / name)
    (root / "mixed").mkdir()
    shutil.copy(edge, root / "mixed" / "edge.h5")
    (root / "folder.h5").mkdir()
    (root / "bad_preset.yaml").write_text(f"env: {ENV}\nepisodes: [1]\n")
    (root / "bad_schedule.yaml").write_text("lr_schedule: cosine\n")
    torn = root / "torn"
    torn.mkdir()
    config = {"env": ENV, "algo": "sac", "mode": "scratch", "obs_mode": "visuotactile", "seed": 0, "steps": 2000}
    (torn / "config.yaml").write_text(json.dumps(config))  # JSON is YAML
    (torn / "eval.csv").write_text(HEADER + "0,-5.0,1.0,200,0.0\n1000,-3")  # the last row torn mid-number
    (torn / "status.json").write_text(json.dumps({"state": "done", "timesteps": 2000, "total_steps": 2000}))
    make_hostile_files(root)
    return root


SMALL_RUN = (f"finetune --env {ENV} --algo sac --obs-mode state --steps 4 --eval-freq 4 --eval-episodes 1 "
             "--learning-starts 2 --buffer-size 10 --batch-size 2 --net-arch 8 --features-dim 8")  # fmt: skip
_HELD: list = []  # the locks this process holds on locked/ and locked_run/ (as a training process would)


def damage_chunk(path: Path, episode: int = 1, key: str = "visual", frame: int = 2) -> None:
    """Overwrite bytes in the middle of one stored (deflated) image frame of ``path``, as a bad disk would."""
    import h5py

    from m2r.data.chunks import chunk_table

    with h5py.File(path, "r") as f:
        offset, size, _ = chunk_table(f[f"episode_{episode}/observations/{key}"])[frame]
    with open(path, "r+b") as fh:
        fh.seek(int(offset) + int(size) // 3)
        fh.write(b"\xff" * 64)


def make_hostile_files(root: Path) -> None:
    """Damaged shards, hostile presets, a tiny finetune run (``sac/``) and copies of it whose config.yaml names
    a module (``evil/``, with ``evilmod.py`` beside it), another task (``switched/``), a shorter episode limit
    (``shortened/``) or another algorithm (``other_algo/``), and run folders another process trains in
    (``locked/``, ``locked_run/``)."""
    import h5py
    import numpy as np
    import yaml

    from m2r.cli import main
    from m2r.data import collect
    from m2r.run_folder import RunLock

    shutil.copy(root / "edge.h5", root / "damaged.h5")
    damage_chunk(root / "damaged.h5")
    shutil.copy(root / "edge.h5", root / "nan.h5")
    with h5py.File(root / "nan.h5", "r+") as f:
        for name in (n for n in f if n.startswith("episode_")):
            state = f[f"{name}/observations/state"]
            values = state[()]
            values[3, 0] = np.nan
            state[...] = values
    collect(ENV, {"image_size": 32}, "expert", 5, root / "small.h5", max_episode_steps=5, progress=False, fsync=False)
    (root / "out_list.yaml").write_text("out: [1]\n")
    (root / "dup_key.yaml").write_text("seed: 1\nsteps: 5\nseed: 2\n")
    (root / "binary.yaml").write_bytes(b"\x00\xff\xfe\x00binary")
    (root / "text_bool.yaml").write_text('cache_features: "maybe"\n')
    (root / "env_mapping.yaml").write_text("env: {id: 1}\n")
    (root / "evil_env.yaml").write_text("env: evilmod:Evil-v0\n")
    sac = root / "sac"
    assert main([*shlex.split(SMALL_RUN), "--env-kwargs", '{"max_episode_steps": 5}', "--out", str(sac)]) == 0
    edits = {
        "evil": {"env": "evilmod:Evil-v0"},
        "switched": {"env": "m2r/SurfaceFollowVert-v0"},
        "shortened": {"env_kwargs": {"max_episode_steps": 3}},
        "other_algo": {"algo": "ppo"},
        "locked": {},
    }
    for name, edit in edits.items():
        shutil.copytree(sac, root / name, ignore=shutil.ignore_patterns("tb"))
        config = yaml.safe_load((root / name / "config.yaml").read_text())
        (root / name / "config.yaml").write_text(yaml.safe_dump({**config, **edit}))
    marker = (root / "PWNED").resolve()
    (root / "evil" / "evilmod.py").write_text(f"open({str(marker)!r}, 'w').close()  # what opening the folder ran\n")
    shutil.copytree(root / "run", root / "locked_run")
    _HELD.extend(RunLock(root / name).acquire() for name in ("locked", "locked_run"))


def error_line(stderr: str) -> list[str]:
    """The ``m2r <command>: error: ...`` lines of a command's stderr."""
    return [line for line in stderr.splitlines() if line.startswith("m2r ") and ": error: " in line]


def _run(case: Case, cwd: Path) -> tuple[int, str]:
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    proc = subprocess.run([sys.executable, "-m", "m2r", *case.argv], cwd=cwd, capture_output=True, text=True,
                          timeout=300, env={**__import__("os").environ, **env})  # fmt: skip
    lines = error_line(proc.stderr)
    return proc.returncode, lines[0] if len(lines) == 1 else proc.stderr.strip()


def write_table(out: Path) -> None:
    """Run every case as a real command and write the table of docs/errors.md."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        root = make_files(Path(tmp) / "cases")
        rows = []
        for case in CASES:
            code, message = _run(case, root)
            if case.leaves:
                assert not (root / case.leaves).exists(), f"{case.command}: left {case.leaves} behind"
            assert code == 2 and case.expect in message, f"{case.command}: exit {code}\n{message}"
            command = case.short
            text = message.split(": error: ", 1)[1] if ": error: " in message else message
            text = text.replace(str(root.resolve()), "<here>").replace(str(root), "<here>")
            text = re.sub(r"pid \d+: [^)]*", "pid <pid>: <its command>", text)  # the process holding a lock
            cell = text.replace("|", "\\|")
            rows.append(f"| `m2r {command}` | {cell} |")
    body = out.read_text() if out.exists() else ""
    marker = "<!-- cases: written by python tests/error_cases.py docs/errors.md -->"
    head = body.split(marker)[0] if marker in body else body
    table = ["| command | `m2r <command>: error: …` (exit 2) |", "|---|---|", *rows]
    out.write_text(head + marker + "\n\n" + "\n".join(table) + "\n")


if __name__ == "__main__":
    write_table(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "errors.md")
