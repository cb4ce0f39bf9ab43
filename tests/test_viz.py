"""m2r.viz: frame strips, PCA and projections, held-out features, pretrain curves, probe bars, policy rollouts."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import matplotlib
import numpy as np
import pytest
import torch

matplotlib.use("Agg")

from m2r import viz
from m2r.probe import ProbeResult
from m2r.scores import expert_score

PAD = 2


def episode(t: int = 5, visual: int = 8, tactile: int = 4) -> dict[str, np.ndarray]:
    """Frames whose pixels all hold the frame index: visual (t, 8, 8, 3), tactile (t, 4, 4, 1)."""
    idx = np.arange(t, dtype=np.uint8)[:, None, None, None]
    return {
        "visual": np.broadcast_to(idx, (t, visual, visual, 3)).copy(),
        "tactile": np.broadcast_to(idx * 10, (t, tactile, tactile, 1)).copy(),
        "state": np.zeros((t, 3), np.float32),
    }


# --- frames ---------------------------------------------------------------------------------------------
def test_to_rgb_turns_one_channel_grey_and_rejects_other_shapes() -> None:
    grey = np.arange(4, dtype=np.uint8).reshape(2, 2, 1)
    rgb = viz.to_rgb(grey)
    assert rgb.shape == (2, 2, 3) and (rgb == grey).all()
    colour = np.zeros((2, 2, 3), np.uint8)
    assert viz.to_rgb(colour) is colour
    with pytest.raises(ValueError, match="H, W, 1"):
        viz.to_rgb(np.zeros((2, 2, 6), np.uint8))


def test_frame_indices_span_first_to_last_and_never_repeat() -> None:
    assert viz.frame_indices(31, 4).tolist() == [0, 10, 20, 30]
    assert viz.frame_indices(3, 8).tolist() == [0, 1, 2]
    assert viz.frame_indices(1, 5).tolist() == [0]
    with pytest.raises(ValueError):
        viz.frame_indices(0, 3)


def test_frame_strip_lays_rows_per_modality_and_columns_per_picked_frame() -> None:
    ep = episode(t=5)
    image, picks = viz.frame_strip(ep, n=3)
    assert picks.tolist() == [0, 2, 4]
    side = 8  # the tactile 4 px frames are scaled to the visual 8 px
    assert image.shape == (2 * (side + PAD) + PAD, 3 * (side + PAD) + PAD, 3) and image.dtype == np.uint8
    for col, t in enumerate(picks):
        x = PAD + col * (side + PAD)
        visual = image[PAD : PAD + side, x : x + side]
        tactile = image[2 * PAD + side : 2 * PAD + 2 * side, x : x + side]
        assert (visual == t).all() and (tactile == 10 * t).all()
    assert (image[:PAD] == 255).all()  # the padding


def test_frame_strip_takes_a_list_of_observations_and_chosen_keys_and_size() -> None:
    ep = episode(t=4)
    steps = [{k: v[i] for k, v in ep.items()} for i in range(4)]
    image, picks = viz.frame_strip(steps, n=8, keys=["tactile"], size=6)
    assert picks.tolist() == [0, 1, 2, 3]
    assert image.shape == (6 + 2 * PAD, 4 * (6 + PAD) + PAD, 3)
    assert (image[PAD : PAD + 6, PAD : PAD + 6] == 0).all() and (image[PAD : PAD + 6, -PAD - 6 : -PAD] == 30).all()
    with pytest.raises(ValueError, match="none of the image keys"):
        viz.frame_strip({"state": ep["state"]})
    with pytest.raises(ValueError, match="different frame counts"):
        viz.frame_strip({"visual": ep["visual"], "tactile": ep["tactile"][:2]})


def test_plot_frame_strip_labels_columns_with_frame_indices_and_rows_with_keys() -> None:
    ax = viz.plot_frame_strip(episode(t=7), n=3, title="episode 0")
    assert [t.get_text() for t in ax.get_xticklabels()] == ["t=0", "t=3", "t=6"]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["visual", "tactile"]
    assert ax.get_title() == "episode 0"


# --- projections ----------------------------------------------------------------------------------------
def test_pca_finds_the_main_axes_with_deterministic_signs() -> None:
    rng = np.random.default_rng(0)
    latent = rng.normal(size=(500, 2)) * [5.0, 1.0]
    basis = np.linalg.qr(rng.normal(size=(6, 6)))[0][:2]  # two orthonormal directions in 6-D
    x = latent @ basis + 0.01 * rng.normal(size=(500, 6)) + 3.0
    proj = viz.pca(x, k=2)
    assert proj.coords.shape == (500, 2) and proj.components.shape == (2, 6)
    assert abs(abs(proj.components[0] @ basis[0]) - 1) < 1e-3 and abs(abs(proj.components[1] @ basis[1]) - 1) < 1e-3
    assert proj.explained_variance_ratio[0] > 0.9 and proj.explained_variance_ratio.sum() > 0.999
    np.testing.assert_allclose(proj.transform(x), proj.coords, atol=1e-9)
    np.testing.assert_allclose(proj.coords.var(axis=0), [25.0, 1.0], rtol=0.15)
    flipped = viz.pca(x[::-1], k=2)  # same data, other order: same components, same signs
    np.testing.assert_allclose(flipped.components, proj.components, atol=1e-9)
    for comp in proj.components:
        assert comp[np.abs(comp).argmax()] > 0
    with pytest.raises(ValueError):
        viz.pca(np.zeros((1, 3)))


def test_project_gives_two_columns_and_says_what_is_missing() -> None:
    x = np.random.default_rng(1).normal(size=(40, 5))
    assert "pca" in viz.projection_methods()
    np.testing.assert_allclose(viz.project(x, "pca"), viz.pca(x).coords)
    with pytest.raises(ValueError, match="unknown projection"):
        viz.project(x, "lda")
    for method, module in (("tsne", "sklearn"), ("umap", "umap")):
        if importlib.util.find_spec(module) is None:
            assert method not in viz.projection_methods()
            with pytest.raises(ImportError, match=module):
                viz.project(x, method)


@pytest.mark.skipif(importlib.util.find_spec("sklearn") is None, reason="scikit-learn is not installed")
def test_tsne_projection_when_scikit_learn_is_installed() -> None:
    x = np.random.default_rng(2).normal(size=(30, 4))
    assert viz.project(x, "tsne").shape == (30, 2)


# --- features -------------------------------------------------------------------------------------------
def _encoder(rollouts: Path):
    from m2r.data import read_info
    from m2r.nn import MultimodalEncoder

    space = read_info(rollouts).observation_space
    spec = {m: {"in_channels": space[m].shape[-1], "image_size": space[m].shape[0]} for m in ("visual", "tactile")}
    torch.manual_seed(0)
    return MultimodalEncoder.build(spec, features_dim=8).eval()


def test_random_init_like_keeps_the_config_and_draws_new_weights_from_its_seed(edge_rollouts: Path) -> None:
    encoder = _encoder(edge_rollouts)
    before = torch.random.get_rng_state()
    a, b = viz.random_init_like(encoder, seed=3), viz.random_init_like(encoder, seed=3)
    assert torch.equal(torch.random.get_rng_state(), before)  # the caller's torch RNG is left alone
    assert a.config() == encoder.config() and not a.training
    assert not any(p.requires_grad for p in a.parameters())
    sa, sb, se = a.state_dict(), b.state_dict(), encoder.state_dict()
    assert all(torch.equal(sa[k], sb[k]) for k in sa)
    assert not all(torch.equal(sa[k], se[k]) for k in sa)


def test_heldout_features_are_those_of_the_held_out_episodes(edge_rollouts: Path) -> None:
    from m2r.data import load_episode, read_info, split_episodes

    encoder = _encoder(edge_rollouts)
    split = {"val_fraction": 0.25, "seed": 1}
    _, held_out = split_episodes(read_info(edge_rollouts), **split)
    feats, states = viz.heldout_features(encoder, edge_rollouts, split=split)
    expected = np.concatenate([load_episode(e, ["state"])["observations"]["state"] for e in held_out])
    assert feats.shape == (len(expected), 2 * 8)
    np.testing.assert_array_equal(states, expected)
    ep = load_episode(held_out[0], ["visual", "tactile"])["observations"]
    with torch.no_grad():
        first = encoder({"visual": ep["visual"][:1], "tactile": ep["tactile"][:1]}).double().numpy()
    np.testing.assert_allclose(feats[:1], first, rtol=1e-5, atol=1e-6)
    few, few_states = viz.heldout_features(encoder, edge_rollouts, split=split, max_frames=10)
    assert few.shape == (10, 16)
    np.testing.assert_array_equal(few_states[[0, -1]], expected[[0, -1]])  # evenly spaced, ends included


# --- pretrain curves and probe bars ---------------------------------------------------------------------
def _metrics(run: Path, version: int, text: str) -> None:
    folder = run / "csv" / f"version_{version}"
    folder.mkdir(parents=True)
    (folder / "metrics.csv").write_text(text)


def test_metric_curves_merge_versions_and_keep_the_last_value_of_a_step(tmp_path: Path) -> None:
    _metrics(tmp_path, 0, "epoch,step,train/loss_vv,val/loss_vv\n0,0,,4.0\n0,1,3.5,\n0,2,3.0,3.2\n")
    _metrics(tmp_path, 1, "epoch,step,train/loss_vv,val/loss_vv\n0,2,,3.1\n0,3,2.5,\n")  # resumed at step 2
    curves = viz.metric_curves(tmp_path)
    steps, values = curves["val/loss_vv"]
    assert steps.tolist() == [0, 2] and values.tolist() == [4.0, 3.1]
    assert curves["train/loss_vv"][0].tolist() == [1, 2, 3]


def test_plot_pretrain_curves_of_a_real_run(tiny_quickstart: Path) -> None:
    fig = viz.plot_pretrain_curves(tiny_quickstart / "pretrain")
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == ["L_VV", "L_TT", "L_VT", "L_TV", "retrieval top-1 (val)"]
    assert all(ax.lines for ax in fig.axes)
    with pytest.raises(ValueError, match="no metrics"):
        viz.plot_pretrain_curves(tiny_quickstart / "dataset")


def test_plot_probe_draws_one_bar_per_field_and_encoder() -> None:
    fields = ["x", "y", "angle"]
    result = ProbeResult(fields, [0.9, -5.0, 0.1], 1.0, 10, 5, 8, unscored={"angle": "wraps"})
    other = ProbeResult(fields, [0.2, 0.1, float("nan")], 1.0, 10, 5, 8, unscored={"angle": "wraps"})
    ax = viz.plot_probe({"pretrained": result, "random": other})
    heights = [p.get_height() for p in ax.patches]
    assert len(heights) == 6 and heights[1] == -1.0  # clipped at -1
    assert [t.get_text() for t in ax.get_xticklabels()] == ["x", "y", "angle*"]
    assert "pretrained (mean -2.05)" in [t.get_text() for t in ax.get_legend().get_texts()]
    with pytest.raises(ValueError):
        viz.plot_probe({})


# --- rollouts -------------------------------------------------------------------------------------------
def test_rollout_run_plays_the_trained_policy_and_pictures_both_streams(tiny_quickstart: Path) -> None:
    run = next((tiny_quickstart / "runs").glob("*__sac__frozen__*"))
    full = viz.rollout_run(run, seed=5)
    assert full.done and full.length == 20  # the run's env kwargs: 20-step episodes
    assert len(full.frames) == full.length and full.actions.shape == (20, 2) and full.states.shape[0] == 20
    assert full.frames[0]["visual"].shape == (64, 64, 3) and full.frames[0]["tactile"].shape == (64, 64, 1)
    assert np.isclose(full.episode_return, full.info["episode"]["r"])
    assert full.env_id == "m2r/EdgeFollow-v0"
    assert full.score is not None and np.isclose(full.score, expert_score(full.env_id, full.episode_return))
    again = viz.rollout_run(run, seed=5, max_steps=6)
    assert not again.done and again.length == 6
    np.testing.assert_allclose(again.actions, full.actions[:6])  # deterministic and seeded
    np.testing.assert_array_equal(again.frames[3]["visual"], full.frames[3]["visual"])
    with pytest.raises(FileNotFoundError, match="finetune run folder"):
        viz.rollout_run(tiny_quickstart / "runs")
