"""The HDF5 format: round trip, validation errors, shard resolution, splits, ``m2r info``."""

from __future__ import annotations

import json
import shutil

import h5py
import numpy as np
import pytest
from data_helpers import TOY, assert_same_episode, replay_random
from gymnasium import spaces

from m2r.data import (
    DatasetError,
    collect,
    load_episode,
    read_info,
    resolve_shards,
    split_episodes,
    summarize,
)
from m2r.data.format import FORMAT_VERSION, space_from_json, space_to_json


@pytest.fixture(scope="module")
def toy_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("ds") / "toy.h5"
    collect(TOY, {}, policy="random", episodes=6, out=out, seed=7, progress=False)
    return out


def test_round_trip_equals_what_the_env_produced(toy_file):
    info = read_info(toy_file)
    assert [e.index for e in info.episodes] == list(range(6))
    for ref in info.episodes:
        stored = load_episode(ref)
        fresh = replay_random(ref.index, seed=7)
        assert_same_episode(stored, fresh)
        assert stored["attrs"]["seed"] == fresh["seed"]
        assert stored["attrs"]["length"] == len(fresh["actions"]) == ref.length
        assert stored["attrs"]["complete"]
        assert stored["attrs"]["return"] == pytest.approx(float(np.sum(fresh["rewards"], dtype=np.float64)), rel=1e-5)
        assert stored["observations"]["visual"].dtype == np.uint8
        assert stored["observations"]["state"].dtype == np.float32
        assert stored["rewards"].dtype == np.float32
        assert stored["terminations"].dtype == bool


def test_layout_is_plain_h5py_readable(toy_file):
    with h5py.File(toy_file, "r") as f:
        assert f.attrs["format"] == "m2r-rollouts"
        assert f.attrs["format_version"] == FORMAT_VERSION
        assert f.attrs["env_id"] == TOY
        assert json.loads(f.attrs["state_names"]) == ["x", "y", "vx", "vy"]
        assert json.loads(f.attrs["collector"])["policy"] == "random"
        assert sorted(json.loads(f.attrs["env_observation_keys"])) == ["tactile", "visual"]
        g = f["episode_0"]
        n = int(g.attrs["length"])
        vis = g["observations/visual"]
        assert vis.shape == (n + 1, 16, 16, 3) and vis.chunks == (1, 16, 16, 3)
        assert vis.compression == "gzip"
        assert g["observations/state"].shape == (n + 1, 4)
        assert g["actions"].shape == (n, 2) and g["actions"].dtype == np.float32
        assert bool(g.attrs["complete"]) is True


def test_spaces_json_round_trip():
    d = spaces.Dict(
        {
            "img": spaces.Box(0, 255, (4, 4, 3), np.uint8),
            "vec": spaces.Box(np.array([-1.0, -np.inf], np.float32), np.array([1.0, np.inf], np.float32)),
            "k": spaces.Discrete(5, start=1),
            "md": spaces.MultiDiscrete([2, 3]),
            "mb": spaces.MultiBinary(4),
        }
    )
    back = space_from_json(json.loads(json.dumps(space_to_json(d))))
    assert back == d


def _copy(src, dst):
    shutil.copy(src, dst)
    return dst


def test_error_not_hdf5(tmp_path):
    bad = tmp_path / "junk.h5"
    bad.write_bytes(b"hello, not hdf5")
    with pytest.raises(DatasetError, match=r"junk\.h5.*not an HDF5 file"):
        read_info(bad)


def test_error_not_m2r(tmp_path):
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = np.zeros(3)
    with pytest.raises(DatasetError, match=r"other\.h5.*not an m2r rollout file"):
        resolve_shards(other)


def test_error_unknown_format_version(toy_file, tmp_path):
    p = _copy(toy_file, tmp_path / "future.h5")
    with h5py.File(p, "a") as f:
        f.attrs["format_version"] = 99
    with pytest.raises(DatasetError, match=r"future\.h5 \[format_version\]: unknown format version.*got 99"):
        read_info(p)


def test_error_missing_key(toy_file, tmp_path):
    p = _copy(toy_file, tmp_path / "missing.h5")
    with h5py.File(p, "a") as f:
        del f["episode_2/observations/tactile"]
    with pytest.raises(DatasetError, match=r"missing\.h5 \[episode_2/observations/tactile\]: missing dataset"):
        read_info(p)
    p2 = _copy(toy_file, tmp_path / "noattr.h5")
    with h5py.File(p2, "a") as f:
        del f.attrs["env_id"]
    with pytest.raises(DatasetError, match=r"noattr\.h5 \[env_id\]: missing root attr"):
        read_info(p2)


def test_error_wrong_dtype_and_shape(toy_file, tmp_path):
    p = _copy(toy_file, tmp_path / "dtype.h5")
    with h5py.File(p, "a") as f:
        data = f["episode_1/observations/visual"][()]
        del f["episode_1/observations/visual"]
        f["episode_1/observations/visual"] = data.astype(np.float32)
    with pytest.raises(DatasetError, match=r"dtype\.h5 \[episode_1/observations/visual\]: wrong dtype.*uint8.*float32"):
        read_info(p)
    p = _copy(toy_file, tmp_path / "shape.h5")
    with h5py.File(p, "a") as f:
        data = f["episode_3/actions"][()]
        del f["episode_3/actions"]
        f["episode_3/actions"] = data[:-1]
    with pytest.raises(DatasetError, match=r"shape\.h5 \[episode_3/actions\]: wrong shape"):
        read_info(p)


def test_error_truncated_file(toy_file, tmp_path):
    p = _copy(toy_file, tmp_path / "cut.h5")
    with open(p, "r+b") as f:
        f.truncate(p.stat().st_size // 2)
    with pytest.raises(DatasetError, match=r"cut\.h5: truncated file"):
        read_info(p)


def test_error_mixed_shards(toy_file, tmp_path):
    folder = tmp_path / "mixed"
    folder.mkdir()
    _copy(toy_file, folder / "a.h5")
    collect(TOY, {"image_size": 8}, policy="random", episodes=1, out=folder / "b.h5", progress=False)
    with pytest.raises(DatasetError, match=r"different datasets mixed: .*a\.h5 has env_kwargs.*b\.h5 has env_kwargs"):
        read_info(folder)
    with pytest.raises(DatasetError, match="different datasets mixed"):
        resolve_shards(folder)


def test_resolve_file_folder_glob_list(toy_file, tmp_path):
    folder = tmp_path / "shards"
    folder.mkdir()
    for name in ("s-2.h5", "s-10.h5", "s-1.h5"):
        _copy(toy_file, folder / name)
    (folder / "notes.txt").write_text("ignored")
    assert resolve_shards(toy_file) == [toy_file]
    assert [p.name for p in resolve_shards(folder)] == ["s-1.h5", "s-2.h5", "s-10.h5"]
    assert [p.name for p in resolve_shards(str(folder / "s-1*.h5"))] == ["s-1.h5", "s-10.h5"]
    assert len(resolve_shards([folder / "s-1.h5", folder / "s-2.h5", folder / "s-1.h5"])) == 2
    with pytest.raises(DatasetError, match="no such file"):
        resolve_shards(tmp_path / "nope.h5")
    with pytest.raises(DatasetError, match="glob matches no files"):
        resolve_shards(str(tmp_path / "zz*.h5"))
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(DatasetError, match=r"no \.h5 shards"):
        resolve_shards(empty)


def test_split_by_episode_is_deterministic_and_disjoint(toy_file, tmp_path):
    folder = tmp_path / "twenty"
    collect(TOY, {}, policy="random", episodes=20, out=folder, workers=1, seed=1, progress=False)
    train, val = split_episodes(folder, val_fraction=0.25, seed=0)
    assert len(val) == 5 and len(train) == 15
    assert not {e.index for e in train} & {e.index for e in val}
    assert split_episodes(folder, 0.25, seed=0) == (train, val)
    assert split_episodes(folder, 0.25, seed=1)[1] != val
    assert split_episodes(folder, 0.0)[1] == []
    # the same episodes spread over other files (two machines' slices) split the same way
    other = tmp_path / "sliced"
    for i in range(2):
        collect(TOY, {}, "random", 20, other, seed=1, shard_index=i, num_shards=2, progress=False)
    assert len(resolve_shards(other)) == 2
    tr2, va2 = split_episodes(other, 0.25, seed=0)
    assert sorted(e.index for e in va2) == sorted(e.index for e in val)
    assert sorted(e.index for e in tr2) == sorted(e.index for e in train)
    small_train, small_val = split_episodes(toy_file, 0.01)
    assert len(small_val) == 1 and len(small_train) == 5


def m2r_main(capsys, *args) -> tuple[int, str, str]:
    """The real ``m2r`` entry point, in this process."""
    from m2r.cli import main

    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_info_summary_and_cli(toy_file, capsys):
    s = summarize(toy_file)
    assert s["episodes"] == 6
    assert s["steps"] == sum(e.length for e in read_info(toy_file).episodes)
    assert s["frames"] == s["steps"] + 6
    assert s["observations"]["visual"]["shape"] == [16, 16, 3]
    assert s["observations"]["visual"]["compression"] == "gzip-1"
    assert s["observations"]["tactile"]["ratio"] > 1.0
    assert s["compression_ratio"] > 1.0
    assert s["incomplete"] == []
    code, out, _ = m2r_main(capsys, "info", toy_file)
    assert code == 0
    for needle in (
        "episodes   6 complete",
        "visual",
        "(16, 16, 3)",
        "uint8",
        "return",
        "on disk",
        "compression",
        "incomplete none",
        "state fields: x, y, vx, vy",
    ):
        assert needle in out, needle
    code, out, _ = m2r_main(capsys, "info", toy_file, "--json")
    assert json.loads(out)["episodes"] == 6
    code, _, err = m2r_main(capsys, "info", toy_file.parent / "nope.h5")
    assert code == 2 and "m2r info: error: " in err and "nope.h5: no such file" in err


def test_info_reports_incomplete_episodes(toy_file, tmp_path, capsys):
    p = _copy(toy_file, tmp_path / "inc.h5")
    with h5py.File(p, "a") as f:
        f["episode_4"].attrs["complete"] = False
    info = read_info(p)
    assert [e.index for e in info.episodes] == [0, 1, 2, 3, 5]
    assert summarize(p)["incomplete"] == [f"{p}:episode_4"]
    assert "incomplete 1 episode(s)" in m2r_main(capsys, "info", p)[1]
