"""The torch side: FrameDataset frames, frame stacking, RAM cache, splits, DataLoader workers."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import torch
from data_helpers import TOY
from torch.utils.data import DataLoader

from m2r.data import DatasetError, FrameDataset, collect, load_episode, read_info, split_episodes
from m2r.data.format import COMPRESSIONS


@pytest.fixture(scope="module")
def two_shards(tmp_path_factory):
    out = tmp_path_factory.mktemp("frames") / "ds"
    for i in range(2):  # two machines' slices: two shard files in one folder
        collect(TOY, {}, "random", 8, out, seed=3, shard_index=i, num_shards=2, progress=False)
    return out


def test_every_frame_of_every_episode_in_order(two_shards):
    ds = FrameDataset(two_shards)
    info = read_info(two_shards)
    assert len(info.paths) == 2
    assert len(ds) == sum(e.length + 1 for e in info.episodes) == info.num_frames
    episodes = {(e.path, e.index): load_episode(e)["observations"] for e in info.episodes}
    seen = set()
    for i in range(len(ds)):
        ref, t = ds.episode_index(i)
        sample = ds[i]
        assert set(sample) == {"visual", "tactile", "state"}
        assert sample["visual"].dtype == torch.uint8 and sample["visual"].shape == (16, 16, 3)
        assert sample["tactile"].dtype == torch.uint8 and sample["tactile"].shape == (16, 16, 1)
        assert sample["state"].dtype == torch.float32 and sample["state"].shape == (4,)
        for k, v in sample.items():
            np.testing.assert_array_equal(v.numpy(), episodes[(ref.path, ref.index)][k][t])
        seen.add((ref.path, ref.index, t))
    assert len(seen) == len(ds)
    np.testing.assert_array_equal(ds[-1]["state"].numpy(), ds[len(ds) - 1]["state"].numpy())
    with pytest.raises(IndexError):
        ds[len(ds)]


@pytest.mark.parametrize("compression", COMPRESSIONS)
def test_every_compression_reads_back_the_stored_frames(tmp_path, compression):
    out = tmp_path / "ds.h5"
    collect(TOY, {}, "random", 2, out, seed=1, compression=compression, progress=False)
    ds = FrameDataset(out)
    for i in range(len(ds)):
        ref, t = ds.episode_index(i)
        stored = load_episode(ref)["observations"]  # read by h5py through HDF5's filters
        for k, v in ds[i].items():
            np.testing.assert_array_equal(v.numpy(), stored[k][t])
    mapped = {name: read.__name__ == "read_mapped" for name, read in ds._readers.items()}
    assert all(mapped.values()) == (compression != "lzf"), mapped  # lzf goes through h5py


def test_frame_stack_concatenates_oldest_first_with_zeros_before_the_start(two_shards):
    k = 3
    ds = FrameDataset(two_shards, keys=("visual", "tactile", "state"), frame_stack=k)
    plain = FrameDataset(two_shards)
    ref = ds.episodes[0]
    assert ref.length >= 3, "fixture episode too short for this test"
    frames = load_episode(ref)["observations"]
    for t in (0, 1, 2, ref.length):
        sample = ds[t]  # the first episode's frames come first
        assert sample["visual"].shape == (16, 16, 3 * k)
        assert sample["tactile"].shape == (16, 16, k)
        want = [frames["visual"][s] if s >= 0 else np.zeros_like(frames["visual"][0]) for s in range(t - k + 1, t + 1)]
        np.testing.assert_array_equal(sample["visual"].numpy(), np.concatenate(want, axis=-1))
        np.testing.assert_array_equal(sample["state"].numpy(), frames["state"][t])  # never stacked
        np.testing.assert_array_equal(sample["visual"][..., -3:].numpy(), plain[t]["visual"].numpy())
    # the first frame of the second episode does not reach back into the first one
    first_of_second = ref.length + 1
    first = plain[first_of_second]["visual"].numpy()
    np.testing.assert_array_equal(
        ds[first_of_second]["visual"].numpy(), np.concatenate([np.zeros_like(first)] * (k - 1) + [first], -1)
    )


def test_rl_frame_stacks_start_with_zeros_too():
    """SB3's VecFrameStack, which m2r finetune uses, zero-fills after a reset: what FrameDataset gives
    pretraining, so that a stacked encoder sees the same input in both."""
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv, VecFrameStack

    import m2r.envs  # noqa: F401

    venv = VecFrameStack(
        DummyVecEnv([lambda: gym.make("m2r/EdgeFollow-v0", obs_mode="tactile", image_size=32)]), 3, "last"
    )
    obs = venv.reset()["tactile"][0]
    venv.close()
    assert obs.shape == (32, 32, 3) and not obs[..., :2].any() and obs[..., 2].any()


@pytest.mark.parametrize("frame_stack", [1, 2])
def test_ram_cache_serves_the_same_samples(two_shards, frame_stack):
    disk = FrameDataset(two_shards, frame_stack=frame_stack)
    ram = FrameDataset(two_shards, frame_stack=frame_stack, cache=True)
    assert ram.cache_nbytes > disk.cache_nbytes == 4 * 4 * len(disk)  # only the float32 (4,) state
    for i in range(len(disk)):
        a, b = disk[i], ram[i]
        for k in a:
            assert torch.equal(a[k], b[k]), (i, k)
    ram[0]["visual"].zero_()  # samples are copies: the cache is not touched
    assert torch.equal(ram[0]["visual"], disk[0]["visual"])


def test_split_datasets_cover_the_frames_without_sharing_an_episode(two_shards):
    train, val = split_episodes(two_shards, val_fraction=0.25, seed=0)
    tr = FrameDataset(two_shards, episodes=train)
    va = FrameDataset(two_shards, episodes=val)
    assert len(tr) + len(va) == len(FrameDataset(two_shards))
    tr_eps = {(tr.episode_index(i)[0].path, tr.episode_index(i)[0].index) for i in range(len(tr))}
    va_eps = {(va.episode_index(i)[0].path, va.episode_index(i)[0].index) for i in range(len(va))}
    assert tr_eps and va_eps and not tr_eps & va_eps


def _batches(loader: DataLoader) -> list[dict[str, torch.Tensor]]:
    return list(loader)


@pytest.mark.parametrize("context", ["fork", "spawn"])
def test_dataloader_workers_return_the_same_samples(two_shards, context):
    ds = FrameDataset(two_shards, frame_stack=2)
    ref = _batches(DataLoader(ds, batch_size=16, shuffle=True, generator=torch.Generator().manual_seed(0)))
    got = _batches(
        DataLoader(
            ds,
            batch_size=16,
            shuffle=True,
            generator=torch.Generator().manual_seed(0),
            num_workers=2,
            multiprocessing_context=context,
        )
    )
    assert len(ref) == len(got) > 1
    for a, b in zip(ref, got):
        assert a.keys() == b.keys()
        for k in a:
            assert a[k].dtype == b[k].dtype and torch.equal(a[k], b[k])
    assert ref[0]["visual"].dtype == torch.uint8 and ref[0]["visual"].shape == (16, 16, 16, 6)


def test_picklable_before_and_after_reading(two_shards):
    ds = FrameDataset(two_shards)
    first = pickle.loads(pickle.dumps(ds))[3]
    ds[3]  # opens files in this process
    again = pickle.loads(pickle.dumps(ds))
    for k, v in ds[3].items():
        assert torch.equal(v, first[k]) and torch.equal(v, again[3][k])


def test_clear_errors(two_shards, tmp_path):
    with pytest.raises(DatasetError, match=r"shard-000-w00\.h5 \[observations/force\]: missing key"):
        FrameDataset(two_shards, keys=("visual", "force"))
    visual_only = tmp_path / "v.h5"
    collect(TOY, {"obs_mode": "visual"}, "random", 1, visual_only, progress=False)
    with pytest.raises(DatasetError, match=r"v\.h5 \[observations/tactile\]: missing key"):
        FrameDataset(visual_only)
    assert set(FrameDataset(visual_only, keys=None)[0]) == {"visual", "state"}
    stranger = read_info(visual_only).episodes
    with pytest.raises(DatasetError, match="not part of this dataset"):
        FrameDataset(two_shards, episodes=stranger)
    with pytest.raises(ValueError, match="frame_stack"):
        FrameDataset(two_shards, frame_stack=0)
