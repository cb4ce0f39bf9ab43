"""Torch side: frame-level random access over the episodes of a dataset, for pretraining.

Files are opened lazily in each process that reads (DataLoader workers, fork or spawn), never in
``__init__``, and handles are dropped when pickled, so a dataset can be sent to workers as is.
"""

from __future__ import annotations

import bisect
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import torch
from torch.utils.data import Dataset

from m2r.data.chunks import damaged, frame_reader, map_file
from m2r.data.format import fail, is_image
from m2r.data.reader import DatasetInfo, EpisodeRef, Spec, open_h5


class FrameDataset(Dataset):
    """Every observation frame (``N + 1`` per episode) of the given episodes as a dict of tensors.

    - image keys: uint8 ``(H, W, C)``; with ``frame_stack=k`` the ``k`` most recent frames of the
      same episode concatenated on the channel axis, oldest first, zeros before the start of an
      episode (what SB3's ``VecFrameStack`` gives RL after a reset): ``(H, W, k * C)``.
      Augmentation is left to the (batched) caller.
    - ``state`` and other low-dimensional keys: the current frame, in the stored dtype
      (``state`` is float32 ``(D,)``).

    ``episodes`` (e.g. one side of :func:`~m2r.data.split_episodes`) defaults to every complete
    episode. Low-dimensional keys are always read into RAM here (they are tiny); ``cache=True``
    reads the images too (forked DataLoader workers share those pages, spawned ones get a copy).
    Otherwise image frames are sliced per frame from a read-only memory map of the file and inflated
    if compressed (each chunk located once through HDF5, see :mod:`.chunks`); HDF5's chunk cache is
    off, so a process holds only the OS's (shared, reclaimable) file pages.
    """

    def __init__(
        self,
        spec: Spec,
        keys: Sequence[str] | None = ("visual", "tactile", "state"),
        episodes: Sequence[EpisodeRef] | None = None,
        frame_stack: int = 1,
        cache: bool = False,
    ):
        if frame_stack < 1:
            raise ValueError(f"frame_stack must be >= 1, got {frame_stack}")
        self.info = DatasetInfo.open(spec)
        space = self.info.observation_space
        self.keys = tuple(space.spaces) if keys is None else tuple(keys)
        for k in self.keys:
            if k not in space.spaces:
                raise fail(
                    self.info.paths[0],
                    f"observations/{k}",
                    "missing key",
                    f"one of {sorted(space.spaces)}",
                    k,
                )
        self.image_keys = frozenset(k for k in self.keys if is_image(space[k].shape, space[k].dtype))
        self.episodes = list(self.info.episodes if episodes is None else episodes)
        known = {s.path.resolve() for s in self.info.shards}
        for e in self.episodes:
            if e.path.resolve() not in known:
                raise fail(
                    e.path,
                    e.name,
                    "episode is not part of this dataset",
                    f"one of {sorted(map(str, known))}",
                    e.path,
                )
        self.frame_stack = frame_stack
        counts = np.array([e.num_frames for e in self.episodes], dtype=np.int64)
        self._starts: list[int] = np.concatenate([[0], np.cumsum(counts)]).tolist()  # first sample of each episode
        self._drop_handles()
        # low-dimensional keys (state, ...) are tiny: always in RAM; images only with cache=True
        self._cache = self._load_cache([k for k in self.keys if cache or k not in self.image_keys])

    # --- bookkeeping --------------------------------------------------------------------------
    def __len__(self) -> int:
        return self._starts[-1]

    def locate(self, i: int) -> tuple[int, int]:
        """``(position in self.episodes, frame index within that episode)`` of sample ``i``."""
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"frame {i} out of range for {n} frames")
        i %= n
        e = bisect.bisect_right(self._starts, i) - 1
        return e, i - self._starts[e]

    def episode_index(self, i: int) -> tuple[EpisodeRef, int]:
        """``(episode, frame index within it)`` of sample ``i``."""
        e, t = self.locate(i)
        return self.episodes[e], t

    @property
    def cache_nbytes(self) -> int:
        """Bytes held in RAM (all keys with ``cache=True``, else the low-dimensional ones)."""
        return sum(a.nbytes for a in self._cache.values())

    _HANDLES = ("_files", "_maps", "_readers", "_pid")

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k not in self._HANDLES}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._drop_handles()

    def low_dim(self, key: str) -> np.ndarray:
        """Every frame of a low-dimensional key (``state``, ...), in sample order: a read-only view of the RAM copy."""
        if key not in self.keys or key in self.image_keys:
            raise KeyError(f"{key!r} is not a low-dimensional key of this dataset; it reads {sorted(self.keys)}")
        view = self._cache[key].view()
        view.flags.writeable = False
        return view

    # --- reading ------------------------------------------------------------------------------
    def _drop_handles(self, pid: int | None = None) -> None:
        """Forget open files, maps and frame readers; they belong to process ``pid`` from now on."""
        self._files: dict[Path, h5py.File] = {}
        self._maps: dict[Path, np.ndarray] = {}
        self._readers: dict[tuple[int, str], Callable[[int], np.ndarray]] = {}
        self._pid = pid

    def _dataset(self, e: int, key: str) -> h5py.Dataset:
        ref = self.episodes[e]
        f = self._files.get(ref.path)
        if f is None:
            # No chunk cache: it is 1 MiB per open dataset, and the frame readers keep every
            # episode's datasets open: a cache would quietly hold the decompressed dataset per worker.
            f = self._files[ref.path] = open_h5(ref.path, rdcc_nbytes=0)
        return f[f"{ref.name}/observations/{key}"]

    def _load_cache(self, keys: Sequence[str]) -> dict[str, np.ndarray]:
        space = self.info.observation_space
        total = len(self)
        cache = {k: np.empty((total, *space[k].shape), dtype=space[k].dtype) for k in keys}
        for e in range(len(self.episodes)):
            lo, hi = self._starts[e], self._starts[e + 1]
            for k in keys:
                ds = self._dataset(e, k)
                try:
                    ds.read_direct(cache[k], dest_sel=np.s_[lo:hi])
                except OSError as err:  # a filter that fails on damaged bytes
                    raise damaged(self.episodes[e].path, ds.name, None, err) from None
        self._drop_handles()  # close: workers open their own
        return cache

    def _frame(self, e: int, key: str, t: int) -> np.ndarray:
        """Frame ``t`` of episode ``e``: possibly a read-only view (of the cache, the file map or a decoded chunk).

        Only for this process's handles (``__getitem__`` checks); low-dimensional keys are always cached.
        """
        if key in self._cache:
            return self._cache[key][self._starts[e] + t]
        read = self._readers.get((e, key))
        if read is None:
            ds = self._dataset(e, key)
            path = self.episodes[e].path
            file_map = self._maps.get(path)
            if file_map is None:
                file_map = self._maps[path] = map_file(path)
            read = self._readers[(e, key)] = frame_reader(ds, file_map)
        return read(t)

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        if self._pid != os.getpid():  # first use in this process (or handles inherited across fork)
            self._drop_handles(os.getpid())
        e, t = self.locate(int(i))
        k = self.frame_stack
        out: dict[str, torch.Tensor] = {}
        for key in self.keys:
            if key in self.image_keys and k > 1:
                # the k most recent frames, zeros before the episode's start (as VecFrameStack in RL)
                now = self._frame(e, key, t)
                past = [self._frame(e, key, s) if s >= 0 else np.zeros_like(now) for s in range(t - k + 1, t)]
                frames = np.stack([*past, now])
                h, w, c = frames.shape[1:]
                arr = np.ascontiguousarray(frames.transpose(1, 2, 0, 3)).reshape(h, w, k * c)
            else:
                arr = np.array(self._frame(e, key, t))  # a copy: never a view of the cache
            out[key] = torch.from_numpy(arr)
        return out
