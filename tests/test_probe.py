"""Ridge probe and R² against known answers."""

import math

import numpy as np
import pytest

from m2r.probe import Ridge, fit_probe, mean_r2, r2_scores, stack_features


def _linear(n, seed, noise=0.0):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, 6))
    w = np.array([[1.0, 0.0], [-2.0, 0.5], [0.0, 0.0], [0.5, 1.0], [0.0, -1.0], [3.0, 0.0]])
    return x, x @ w + 4.0 + noise * rng.normal(size=(n, 2))


def test_r2_by_hand():
    y = np.array([[1.0, 5.0], [2.0, 5.0], [3.0, 5.0]])
    pred = np.array([[1.0, 5.0], [2.0, 5.0], [4.0, 5.0]])
    r2 = r2_scores(y, pred)
    assert r2[0] == pytest.approx(1 - 1 / 2)  # SS_res 1, SS_tot 2
    assert math.isnan(r2[1])  # a constant field has no R²
    assert mean_r2(r2) == pytest.approx(0.5)
    assert mean_r2(np.array([0.8, -3.0, np.nan])) == pytest.approx(-1.1)
    assert mean_r2(np.array([0.8, -3.0, np.nan]), clip=True) == pytest.approx(0.4)
    assert r2_scores(y[:, :1], np.full((3, 1), 2.0))[0] == pytest.approx(0.0)  # predicting the mean


def test_ridge_recovers_a_linear_map_and_shrinks_with_alpha():
    x, y = _linear(200, 0)
    fit = Ridge.fit(x, y, alpha=1e-6)
    assert np.allclose(fit.predict(x), y, atol=1e-4)
    assert np.abs(Ridge.fit(x, y, 1e6).coef).max() < 0.05 * np.abs(fit.coef).max()


def test_probe_scores_held_out_data_and_picks_a_small_alpha_for_clean_data():
    test = _linear(80, 3, 0.1)
    result = fit_probe(_linear(100, 1, 0.1), _linear(50, 2, 0.1), test, fields=["a", "b"])
    assert result.fields == ["a", "b"] and result.n_train == 150 and result.n_test == 80
    np.testing.assert_allclose(result.std, test[1].std(0))  # how much each field varies where it is scored
    assert result.as_dict()["std"] == dict(zip(["a", "b"], result.std))
    assert min(result.r2) > 0.98 and result.alpha <= 10.0
    noise = fit_probe(_linear(100, 1), _linear(50, 2), (np.random.default_rng(4).normal(size=(80, 6)),
                      np.random.default_rng(5).normal(size=(80, 2))))  # fmt: skip
    assert noise.mean_r2 < 0.1  # features unrelated to the target: no skill on held-out data


def test_a_field_nearly_constant_in_the_selection_episodes_does_not_pick_alpha():
    rng = np.random.default_rng(7)

    def split(n, spread):  # field a follows the features; field c is noise, nearly constant in `select`
        x, y = _linear(n, int(rng.integers(1 << 30)), 0.1)
        return x, np.column_stack([y[:, 0], spread * rng.normal(size=n)])

    result = fit_probe(split(100, 1.0), split(50, 1e-4), split(80, 1.0), fields=["a", "c"])
    assert result.alpha <= 10.0 and result.r2[0] > 0.98  # without the rule: α = 1000


def test_unscored_fields_are_reported_but_left_out_of_the_mean():
    rng = np.random.default_rng(6)

    def split(n):  # field a follows the features; field b is noise the features cannot predict
        x, y = _linear(n, int(rng.integers(1 << 30)), 0.1)
        return x, np.column_stack([y[:, 0], rng.normal(size=n)])

    train, select, test = split(100), split(50), split(80)
    result = fit_probe(train, select, test, fields=["a", "b"], unscored={"b": "noise", "not-a-field": "?"})
    assert result.unscored == {"b": "noise"}  # only the probe's own fields
    assert result.mean_r2 == pytest.approx(result.r2[0]) and result.mean_r2 > 0.98 and result.r2[1] < 0.1
    assert result.mean_r2_all == pytest.approx((result.r2[0] + result.r2[1]) / 2)
    every = fit_probe(train, select, test, fields=["a", "b"])  # the same fit: only the mean differs
    assert every.r2 == result.r2 and every.alpha == result.alpha and every.unscored == {}
    assert every.mean_r2 == pytest.approx(result.mean_r2_all)
    out = result.as_dict()
    assert out["unscored"] == {"b": "noise"} and out["mean_r2_all"] == result.mean_r2_all


def test_a_feature_nearly_constant_in_training_cannot_blow_up_held_out_predictions():
    (x, y), (xt, yt) = _linear(300, 7, 0.1), _linear(100, 8, 0.1)
    spike = np.zeros((300, 1))
    spike[0] = 1e-6  # a unit that fired once, faintly, in training ...
    x, xt = np.hstack([x, spike]), np.hstack([xt, np.full((100, 1), 1e-2)])  # ... and fires at test time
    fit = Ridge.fit(x, y, alpha=1.0)
    assert np.isinf(fit.std[-1]) and np.isfinite(fit.std[:-1]).all()  # left out, the others kept
    assert r2_scores(yt, fit.predict(xt)).min() > 0.98


def test_a_feature_stack_puts_each_frame_after_the_frames_before_it_in_its_episode():
    x = np.array([[1.0, -1.0], [2.0, -2.0], [3.0, -3.0], [10.0, -10.0], [20.0, -20.0]])
    t = np.array([0, 1, 2, 0, 1])  # two episodes: three frames, then two
    stacked = stack_features(x, t, 3)  # oldest first, zeros before an episode's first frame
    np.testing.assert_array_equal(stacked[:, ::2], [[0, 0, 1], [0, 1, 2], [1, 2, 3], [0, 0, 10], [0, 10, 20]])
    np.testing.assert_array_equal(stacked[:, 1::2], -stacked[:, ::2])
    np.testing.assert_array_equal(stack_features(x, t, 1), x)
