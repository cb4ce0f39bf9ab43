"""The three pybullet tasks: spaces, determinism, tactile physics, experts, kinematics."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pybullet as p
import pytest
from gymnasium.utils.env_checker import check_env

import m2r.envs
from m2r.envs import FEATURE_KEY, TASKS, expert_policy
from m2r.envs.geometry import quat_angle, quat_from_rot

TASK_IDS = list(TASKS)


def make(env_id: str, **kwargs) -> gym.Env:
    return gym.make(env_id, **{"image_size": 64, **kwargs})


MODES_OFFERED = [(env_id, mode) for env_id in TASK_IDS for mode in m2r.envs.env_class(env_id).obs_modes()]


@pytest.mark.parametrize(("env_id", "obs_mode"), MODES_OFFERED)
def test_check_env_and_spaces(env_id: str, obs_mode: str) -> None:
    env = make(env_id, obs_mode=obs_mode)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=3)
    assert set(obs) == set(m2r.envs.modalities(obs_mode))
    assert env.observation_space.contains(obs)
    for key, value in obs.items():
        space = env.observation_space[key]
        assert value.dtype == space.dtype and value.shape == space.shape, key
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    names = env.unwrapped.state_names
    assert info["state"].dtype == np.float32 and info["state"].shape == (len(names),)
    obs, reward, _, _, info = env.step(env.action_space.sample())
    assert isinstance(reward, float) and info["state"].dtype == np.float32
    if obs_mode == "state":
        np.testing.assert_array_equal(obs["state"], info["state"])
    if FEATURE_KEY in obs:  # Tactile Gym 2's extended feature: the named state fields, in order
        fields = [names.index(n) for n in env.unwrapped.feature_names]
        np.testing.assert_array_equal(obs[FEATURE_KEY], info["state"][fields])
    env.close()


def test_feature_modes_follow_tactile_gym_2() -> None:
    """ObjectPush: TCP pose + goal pose (12); SurfaceFollowVert: TCP + goal position (6); EdgeFollow: none."""
    assert len(m2r.envs.env_class("m2r/ObjectPush-v0").feature_names) == 12
    surface = ("tcp_x", "tcp_y", "tcp_z", "goal_x", "goal_y", "goal_z")
    assert m2r.envs.env_class("m2r/SurfaceFollowVert-v0").feature_names == surface
    assert "visuotactile_and_feature" not in m2r.envs.env_class("m2r/EdgeFollow-v0").obs_modes()
    with pytest.raises(ValueError, match=r"EdgeFollowEnv: obs_mode 'visuotactile_and_feature' .* has none"):
        make("m2r/EdgeFollow-v0", obs_mode="visuotactile_and_feature")
    env = make("m2r/ObjectPush-v0", obs_mode="tactile_and_feature")
    obs, _ = env.reset(seed=0)
    env.close()
    assert sorted(obs) == [FEATURE_KEY, "tactile"]
    assert obs[FEATURE_KEY][6] == pytest.approx(0.065)  # the first goal: half a cube plus one spacing ahead


def test_edge_state_names_include_heading() -> None:
    env = make("m2r/EdgeFollow-v0", obs_mode="state")
    names = env.unwrapped.state_names
    assert "edge_heading" in names
    _, info = env.reset(seed=0)
    assert info["state"][names.index("edge_heading")] == pytest.approx(env.unwrapped.heading)


@pytest.mark.parametrize("env_id", TASK_IDS)
def test_same_seed_same_episode(env_id: str) -> None:
    def rollout(env: gym.Env, seed: int) -> list[np.ndarray]:
        obs, info = env.reset(seed=seed)
        policy = expert_policy(env, noise=0.3, seed=seed)
        frames = [np.concatenate([o.ravel().astype(np.float64) for o in obs.values()])]
        for _ in range(15):
            obs, reward, *_, info = env.step(policy(obs, info))
            frames.append(np.concatenate([*(o.ravel().astype(np.float64) for o in obs.values()), [reward]]))
        return frames

    a, b = make(env_id), make(env_id)
    first = rollout(a, 11)
    for other in (rollout(b, 11), rollout(a, 11)):  # a fresh env, and the same env again
        for x, y in zip(first, other):
            np.testing.assert_array_equal(x, y)
    assert not np.array_equal(rollout(b, 12)[0], first[0])


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"obs_mode": "rgbd"}, "unknown obs_mode 'rgbd'"),
        ({"image_size": 50.5}, "unsupported image_size"),
        ({"image_size": 8}, "unsupported image_size 8"),
        ({"reward_mode": "shaped"}, "unknown reward_mode"),
    ],
)
def test_bad_constructor_arguments(kwargs, match) -> None:
    with pytest.raises(ValueError, match=match):
        gym.make("m2r/EdgeFollow-v0", **kwargs)


def test_bad_action_shape() -> None:
    env = make("m2r/EdgeFollow-v0", obs_mode="state")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must have shape \(2,\)"):
        env.step(np.zeros(3, np.float32))


# --- tactile physics -------------------------------------------------------------------------------


def _press(env, heading: float, depth: float) -> np.ndarray:
    task = env.unwrapped
    task.place_edge(heading, depth)
    task.arm.reset_to(*task.workframe.pose_to_world((0.0, 0.0, depth), (0.0, 0.0, 0.0)))
    task._last_tactile = None
    return task.tactile_image()[:, :, 0].astype(np.float64)


def principal_axis(image: np.ndarray) -> float:
    """Angle (rad, mod pi) of the intensity-weighted major axis, in (column, row) coordinates.

    Only the disc inscribed in the square image counts, so the image's corners do not bias the axis.
    """
    n = image.shape[0]
    yy, xx = np.mgrid[:n, :n] - (n - 1) / 2
    image = np.where(xx**2 + yy**2 < (0.5 * n) ** 2, image, 0)
    rows, cols = np.nonzero(image)
    w = image[rows, cols]
    u, v = cols - np.average(cols, weights=w), rows - np.average(rows, weights=w)
    cuu, cvv, cuv = np.average(u * u, weights=w), np.average(v * v, weights=w), np.average(u * v, weights=w)
    return 0.5 * math.atan2(2 * cuv, cuu - cvv)


@pytest.mark.parametrize("size", [64, 128])
def test_tactile_principal_axis_follows_edge_heading(size: int) -> None:
    env = make("m2r/EdgeFollow-v0", obs_mode="tactile", image_size=size)
    env.reset(seed=0)
    for heading in np.radians([-150, -100, -45, 0, 30, 75, 120, 170]):
        image = _press(env, heading, 0.002)
        assert (image > 0).mean() > 0.1
        # Image columns run along -x and rows along -y of the sensor, so the edge's image angle is
        # its heading modulo pi.
        err = (principal_axis(image) - heading + math.pi / 2) % math.pi - math.pi / 2
        assert abs(math.degrees(err)) < 3.0, (math.degrees(heading), math.degrees(err))


def test_tactile_deeper_press_more_and_brighter_pixels() -> None:
    env = make("m2r/EdgeFollow-v0", obs_mode="tactile")
    env.reset(seed=0)
    images = [_press(env, 0.4, depth) for depth in (0.0008, 0.0015, 0.0025)]
    counts = [(im > 0).sum() for im in images]
    peaks = [im.max() for im in images]
    assert counts[0] < counts[1] < counts[2]
    assert peaks[0] < peaks[1] < peaks[2]
    assert images[2].sum() > 2 * images[1].sum() > 0


@pytest.mark.parametrize("env_id", TASK_IDS)
def test_no_contact_gives_exactly_zero(env_id: str) -> None:
    env = make(env_id, obs_mode="tactile")
    env.reset(seed=0)
    task = env.unwrapped
    pos, rpy = task._start_pose()
    # Back the sensor off its stimulus by 1 cm along the pressing direction.
    axis = 2 if task.mount == "down" else 0
    pos = np.array(pos)
    pos[axis] -= 0.01
    task.arm.reset_to(*task.workframe.pose_to_world(pos, rpy))
    task._last_tactile = None
    assert task.tactile_image().max() == 0
    # ... and in contact at the start pose (push: the gel touches the cube after a few steps)
    obs, _ = env.reset(seed=0)
    for _ in range(5):
        obs, *_ = env.step(np.zeros(2, np.float32))
    assert obs["tactile"].max() > 0


@pytest.mark.parametrize("env_id", TASK_IDS)
def test_unscored_state_is_jitter_or_a_wrapped_angle(env_id: str) -> None:
    """The fields a probe leaves out of its mean (``unscored_state``) hardly move under the expert
    (held axes: solver jitter and contact rocking, < 2e-3 m, rad, m/s or rad/s) or wrap at ±π with
    sin/cos fields beside them."""
    env = make(env_id, obs_mode="state")
    unscored = m2r.envs.unscored_state(env_id)
    assert unscored == env.unwrapped.unscored_state and unscored
    names = list(env.unwrapped.state_names)
    assert set(unscored) <= set(names)
    states = []
    for seed in (0, 1):
        obs, info = env.reset(seed=seed)
        policy = expert_policy(env, noise=0.1, seed=seed)
        for _ in range(40):
            obs, *_, info = env.step(policy(obs, info))
            states.append(info["state"].astype(np.float64))
    std = dict(zip(names, np.std(states, axis=0)))
    for name, why in unscored.items():
        if name.startswith(("tcp_", "cube_")) and "held" in why:
            assert std[name] < 2e-3, (name, std[name])
        else:
            assert "wraps" in why and {f"{name}_sin", f"{name}_cos"} <= set(names), name
    assert max(std["tcp_x"], std["tcp_y"]) > 5e-3  # the sensor did move: 0.01-0.02 m here
    env.close()


# --- experts ---------------------------------------------------------------------------------------
# --- experts ---------------------------------------------------------------------------------------


def _episode_return(env, policy_fn, seed: int) -> tuple[float, dict]:
    obs, info = env.reset(seed=seed)
    env.action_space.seed(seed)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy_fn(obs, info))
        total += reward
        done = terminated or truncated
    return total, info


@pytest.mark.parametrize("env_id", TASK_IDS)
def test_expert_beats_random(env_id: str) -> None:
    env = make(env_id, obs_mode="state")
    seeds = (0, 1, 2)
    expert = [_episode_return(env, expert_policy(env, noise=0.1, seed=s), s)[0] for s in seeds]
    random = [_episode_return(env, lambda o, i: env.action_space.sample(), s)[0] for s in seeds]
    # random returns spread widely (ObjectPush: -96 to -197 over these seeds): every expert episode must beat
    # the best random one by a margin
    assert min(expert) > max(random) + 5.0, (expert, random)


def test_push_expert_moves_cube_along_path() -> None:
    env = make("m2r/ObjectPush-v0", obs_mode="state")
    for seed in (0, 1):
        _, info = _episode_return(env, expert_policy(env, noise=0.05, seed=seed), seed)
        task = env.unwrapped
        cube, _ = task.cube_workframe()
        assert info["is_success"], "every goal of the path reached"
        assert cube[0] > task.goals[-1][0] - 0.03
        assert abs(cube[1] - task.goals[-1][1]) < 0.03


def test_push_reward_previous_goal_is_the_reward_against_the_goal_current_before_the_step() -> None:
    """info["reward_previous_goal"] equals the reward but on a step that reaches a goal, where it is the dense
    reward against the goal just reached (the reward itself is measured against the next goal)."""
    env = make("m2r/ObjectPush-v0", obs_mode="state")
    task = env.unwrapped
    policy = expert_policy(env, seed=0)
    obs, info = env.reset(seed=0)
    switches = 0
    for _ in range(400):
        index = task.goal_index
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        if task.goal_index == index:
            assert info["reward_previous_goal"] == reward
        else:
            switches += 1
            cube, cube_rot = task.cube_workframe()
            _, tcp_rot = task.tcp_workframe()
            dist = np.linalg.norm(cube - task.goals[index])
            orient = quat_angle(quat_from_rot(cube_rot), task.goal_quat(index))
            align = 1.0 - np.clip(tcp_rot[:, 0] @ cube_rot[:, 0], -1.0, 1.0)
            assert info["reward_previous_goal"] == pytest.approx(-(dist + orient + align), abs=1e-9)
            assert info["reward_previous_goal"] != reward and dist < 0.025  # within the tolerance of the goal reached
        if terminated or truncated:
            break
    assert info["is_success"] and switches == 9  # ten goals: nine switches, the tenth ends the episode


def test_expert_policy_rejects_foreign_env() -> None:
    with pytest.raises(TypeError, match="no scripted expert"):
        expert_policy(gym.make("CartPole-v1"))


# --- kinematics ------------------------------------------------------------------------------------


def _ur5_dh_flange(q: np.ndarray) -> np.ndarray:
    a = [0, -0.425, -0.39225, 0, 0, 0]
    d = [0.089159, 0, 0, 0.10915, 0.09465, 0.0823]
    alpha = [math.pi / 2, 0, 0, math.pi / 2, -math.pi / 2, 0]
    t = np.eye(4)
    for i in range(6):
        ct, st, ca, sa = math.cos(q[i]), math.sin(q[i]), math.cos(alpha[i]), math.sin(alpha[i])
        t = t @ np.array([[ct, -st * ca, st * sa, a[i] * ct], [st, ct * ca, -ct * sa, a[i] * st], [0, sa, ca, d[i]],
                          [0, 0, 0, 1]])  # fmt: skip
    return t[:3, 3]


def test_arm_has_ur5_dh_kinematics() -> None:
    from m2r.envs.arm import Arm

    client = p.connect(p.DIRECT)
    try:
        arm = Arm(client, "down")
        flange = arm._joint_index("flange_joint")
        rng = np.random.default_rng(0)
        for _ in range(5):
            q = rng.uniform(-2.5, 2.5, 6)
            arm.set_joints(q)
            pos = p.getLinkState(arm.body, flange, computeForwardKinematics=True, physicsClientId=client)[4]
            # Our base frame is the DH base turned by pi about z (as Tactile Gym mounts the UR5).
            np.testing.assert_allclose(pos, _ur5_dh_flange(q + np.array([math.pi, 0, 0, 0, 0, 0])), atol=1e-6)
    finally:
        p.disconnect(client)


def test_tcp_velocity_control_tracks_commands() -> None:
    env = make("m2r/EdgeFollow-v0", obs_mode="state")
    env.reset(seed=0)
    task = env.unwrapped
    start, _ = task.tcp_workframe()
    for _ in range(20):  # 2 s at full speed along workframe +x
        env.step(np.array([1.0, 0.0], np.float32))
    end, rot = task.tcp_workframe()
    np.testing.assert_allclose(end[:2] - start[:2], [0.02, 0.0], atol=5e-4)
    assert abs(end[2] - start[2]) < 2e-4  # held press depth
    np.testing.assert_allclose(rot, np.eye(3), atol=1e-2)


def test_import_m2r_registers_the_tasks_without_loading_pybullet() -> None:
    import subprocess
    import sys

    code = (
        "import sys, m2r, gymnasium\n"
        "assert 'pybullet' not in sys.modules and 'torch' not in sys.modules\n"
        "env = gymnasium.make('m2r/EdgeFollow-v0', obs_mode='state')\n"
        "print(env.reset(seed=0)[0]['state'].shape)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "(14,)"


def test_the_arm_urdf_names_each_colour_alike_in_every_process() -> None:
    """One material name per colour, the same in every process: names drawn from Python's salted hash once gave two
    colours one name in some processes, and a camera image of the arm then differed from process to process."""
    import os
    import re
    import subprocess
    import sys

    from m2r.envs.arm import arm_urdf

    code = "from m2r.envs.arm import arm_urdf; print(arm_urdf('down', False) + arm_urdf('side', True))"
    texts = set()
    for seed in ("1", "2"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        texts.add(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True).stdout)
    assert len(texts) == 1
    pairs = set(re.findall(r'<material name="([^"]+)"><color rgba="([^"]+)"/>', arm_urdf("down", False)))
    assert len({name for name, _ in pairs}) == len({rgba for _, rgba in pairs}) == len(pairs) > 1
