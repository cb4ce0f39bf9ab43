"""The machinery shared by m2r's tasks: world, arm, sensor, camera, TCP velocity control, spaces.

A task subclass sets its constants (mounting, workframe, TCP limits, camera, state names) and fills
in the hooks ``_build_task``, ``_randomize``, ``_start_pose``, ``_action_to_twist``,
``_state``, ``_reward_and_termination``.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
import pybullet as p
from gymnasium import spaces

from m2r.choices import BASIC_OBS_MODES, FEATURE_SUFFIX, OBS_MODES
from m2r.envs.arm import Arm
from m2r.envs.geometry import Frame, quat_from_rot, rot_from_quat
from m2r.envs.scene import CameraSpec, VisualCamera, build_world
from m2r.envs.tactile import TactileSensor

REWARD_MODES = ("dense", "sparse")
MIN_IMAGE_SIZE, MAX_IMAGE_SIZE = 32, 512
CONTROL_HZ = 10
PHYSICS_HZ = 240
SUBSTEPS = PHYSICS_HZ // CONTROL_HZ  # 24 physics steps per agent step
MAX_LIN_SPEED = 0.01  # m/s at |action| = 1
MAX_ANG_SPEED = math.radians(5.0)  # rad/s at |action| = 1
HOLD_GAIN = 5.0  # 1/s: proportional correction that keeps uncommanded axes at their start value
HELD_AXIS = "held by the controller: an axis the task does not drive"  # reasons for unscored_state
FEATURE_KEY = "extended_feature"  # Tactile Gym 2's name for the pose vector of the *_and_feature modes


def _wrap(angle: np.ndarray | float) -> np.ndarray | float:
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def modalities(obs_mode: str) -> tuple[str, ...]:
    """Observation keys of a mode."""
    if obs_mode.endswith(FEATURE_SUFFIX):
        return (*modalities(obs_mode.removesuffix(FEATURE_SUFFIX)), FEATURE_KEY)
    return {
        "visuotactile": ("tactile", "visual"),
        "visual": ("visual",),
        "tactile": ("tactile",),
        "state": ("state",),
    }[obs_mode]


class TactileEnv(gym.Env):
    """Base class of the visuotactile pybullet tasks (see the module docstring)."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": CONTROL_HZ}

    mount: ClassVar[str] = "down"
    tip_collision: ClassVar[bool] = False
    workframe: ClassVar[Frame]
    # (6, 2) lower/upper limits of the TCP in the workframe: x, y, z (m), roll, pitch, yaw (rad).
    tcp_limits: ClassVar[np.ndarray]
    # Which of the 6 workframe axes the task drives (actions or automatic motion); others are held.
    driven_axes: ClassVar[tuple[bool, ...]]
    camera_spec: ClassVar[CameraSpec]
    state_names: ClassVar[tuple[str, ...]]
    # The state fields of Tactile Gym 2's ``extended_feature`` (the ``*_and_feature`` modes); empty
    # where Tactile Gym 2's is, and then those modes are refused.
    feature_names: ClassVar[tuple[str, ...]] = ()
    # State fields a linear probe reports but leaves out of its mean R², with the reason: ones the
    # task holds fixed (only solver jitter, 1e-6..1e-4 in SI units, moves them) and angles that
    # wrap at ±π (a linear read-out cannot follow the jump; their sin/cos fields are scored).
    unscored_state: ClassVar[dict[str, str]] = {}

    def __init__(
        self,
        obs_mode: str = "visuotactile",
        image_size: int = 64,
        reward_mode: str = "dense",
        render_mode: str | None = None,
        render_size: int = 256,
        tactile_max_depth: float = 0.004,
    ) -> None:
        if obs_mode not in OBS_MODES:
            raise ValueError(f"{type(self).__name__}: unknown obs_mode {obs_mode!r}; expected one of {OBS_MODES}")
        if reward_mode not in REWARD_MODES:
            raise ValueError(
                f"{type(self).__name__}: unknown reward_mode {reward_mode!r}; expected one of {REWARD_MODES}"
            )
        if (
            isinstance(image_size, bool)
            or not isinstance(image_size, (int, np.integer))
            or not MIN_IMAGE_SIZE <= image_size <= MAX_IMAGE_SIZE
        ):
            raise ValueError(
                f"{type(self).__name__}: unsupported image_size {image_size!r}; expected an int from "
                f"{MIN_IMAGE_SIZE} to {MAX_IMAGE_SIZE} (64 and 128 are the tested sizes)"
            )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            modes = self.metadata["render_modes"]
            raise ValueError(f"unsupported render_mode {render_mode!r}; expected one of {modes}")
        if obs_mode not in self.obs_modes():
            raise ValueError(
                f"{type(self).__name__}: obs_mode {obs_mode!r} adds the task's extended feature, and this task has "
                f"none (Tactile Gym 2's is empty); expected one of {self.obs_modes()}"
            )
        self.obs_mode, self.image_size, self.reward_mode = obs_mode, int(image_size), reward_mode
        self.render_mode, self.render_size = render_mode, int(render_size)
        self.keys = modalities(obs_mode)

        self.client = p.connect(p.DIRECT)
        self.camera = VisualCamera(self.client, self.camera_spec, self.image_size)
        # The sensor always exists: info["state"] needs no image, but render() and tactile modes do.
        self.sensor = TactileSensor(self.image_size, self.mount, max_depth=tactile_max_depth)
        self._build_scene()

        n = self.image_size
        space: dict[str, spaces.Space] = {}
        if "tactile" in self.keys:
            space["tactile"] = spaces.Box(0, 255, (n, n, 1), np.uint8)
        if "visual" in self.keys:
            space["visual"] = spaces.Box(0, 255, (n, n, 3), np.uint8)
        if "state" in self.keys:
            space["state"] = spaces.Box(-np.inf, np.inf, (len(self.state_names),), np.float32)
        if FEATURE_KEY in self.keys:
            space[FEATURE_KEY] = spaces.Box(-np.inf, np.inf, (len(self.feature_names),), np.float32)
        self._feature_index = [self.state_names.index(name) for name in self.feature_names]
        self.observation_space = spaces.Dict(space)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self._hold = np.zeros(6)
        self._steps = 0
        self._last_tactile: np.ndarray | None = None

    @classmethod
    def obs_modes(cls) -> tuple[str, ...]:
        """The observation modes this task offers (the ``*_and_feature`` ones only with an extended feature)."""
        return OBS_MODES if cls.feature_names else BASIC_OBS_MODES

    def _build_scene(self) -> None:
        """World, arm and task bodies, from an empty simulation.

        Every reset rebuilds the scene: pybullet keeps solver warm-start caches (joint motors,
        contacts) across steps, so only a fresh simulation makes an episode depend on its seed
        alone, not on the episodes before it. It costs a few milliseconds.
        """
        self.sensor.remove_all_stimuli()
        p.resetSimulation(physicsClientId=self.client)
        self.table = build_world(self.client)
        self.arm = Arm(self.client, self.mount, tip_collision=self.tip_collision)
        self._build_task()

    def _place_goal_marker(self) -> None:
        """Move the task's goal marker body (``self.goal_marker``) to ``self.goal`` (workframe)."""
        point = self.workframe.point_to_world(self.goal).tolist()
        p.resetBasePositionAndOrientation(self.goal_marker, point, [0, 0, 0, 1], physicsClientId=self.client)

    # --- hooks for tasks ------------------------------------------------------------------------
    def _build_task(self) -> None:
        """Create the task's bodies (at construction and each reset, after the world and the arm)."""
        raise NotImplementedError

    def _randomize(self) -> None:
        """Draw this episode's parameters from ``self.np_random`` and place the bodies."""
        raise NotImplementedError

    def _start_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Initial TCP position and rpy in the workframe."""
        raise NotImplementedError

    def _action_to_twist(self, action: np.ndarray) -> np.ndarray:
        """Workframe twist (vx, vy, vz, wx, wy, wz) for the driven axes."""
        raise NotImplementedError

    def _state(self) -> np.ndarray:
        """The privileged state, ordered as ``state_names``."""
        raise NotImplementedError

    def _reward_and_termination(self) -> tuple[float, bool, dict[str, Any]]:
        """(reward, terminated, extra info) after a step."""
        raise NotImplementedError

    def _after_physics(self) -> None:
        """Task bookkeeping after the physics steps (e.g. advancing goals)."""

    # --- TCP in the workframe ---------------------------------------------------------------------
    def tcp_workframe(self) -> tuple[np.ndarray, np.ndarray]:
        """TCP position and rotation matrix in the workframe."""
        pos, quat = self.arm.tcp_pose()
        return self.workframe.point_from_world(pos), self.workframe.rot_from_world(rot_from_quat(quat))

    def tcp_workframe_pose6(self) -> np.ndarray:
        """TCP (x, y, z, roll, pitch, yaw) in the workframe."""
        pos, rot = self.tcp_workframe()
        rpy = np.array(p.getEulerFromQuaternion(quat_from_rot(rot).tolist()))
        return np.concatenate([pos, rpy])

    def tcp_workframe_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        lin, ang = self.arm.tcp_velocity()
        return self.workframe.vec_from_world(lin), self.workframe.vec_from_world(ang)

    # --- gymnasium API ----------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._build_scene()
        self._randomize()
        pos, rpy = self._start_pose()
        self.arm.reset_to(*self.workframe.pose_to_world(pos, rpy))
        self._hold = np.concatenate([np.asarray(pos, dtype=np.float64), np.asarray(rpy, dtype=np.float64)])
        self._steps = 0
        state = self._state().astype(np.float32)
        return self._observe(state), self._info(state, {})

    def step(self, action):
        action = np.asarray(action, dtype=np.float32)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {action.shape}")
        if not np.all(np.isfinite(action)):
            raise ValueError(f"action must be finite, got {action}")
        twist = self._action_to_twist(np.clip(action, -1.0, 1.0).astype(np.float64))
        twist = self._hold_and_limit(twist)
        self.arm.command_twist(self.workframe.vec_to_world(twist[:3]), self.workframe.vec_to_world(twist[3:]))
        for _ in range(SUBSTEPS):
            p.stepSimulation(physicsClientId=self.client)
        self._steps += 1
        self._after_physics()
        reward, terminated, extra = self._reward_and_termination()
        state = self._state().astype(np.float32)
        return self._observe(state), float(reward), bool(terminated), False, self._info(state, extra)

    def _hold_and_limit(self, twist: np.ndarray) -> np.ndarray:
        """Hold undriven axes at their start values; zero motion that leaves the TCP limits."""
        pose = self.tcp_workframe_pose6()
        err = self._hold - pose
        err[3:] = _wrap(err[3:])
        driven = np.asarray(self.driven_axes)
        twist = np.where(driven, twist, HOLD_GAIN * err)
        lo, hi = self.tcp_limits[:, 0], self.tcp_limits[:, 1]
        outward = ((pose >= hi) & (twist > 0)) | ((pose <= lo) & (twist < 0))
        return np.where(outward & driven, 0.0, twist)

    def _observe(self, state: np.ndarray) -> dict[str, np.ndarray]:
        """The observation dict; ``state`` is this step's privileged state (float32), computed once."""
        obs: dict[str, np.ndarray] = {}
        self._last_tactile = None
        for key in self.observation_space.spaces:
            if key == "tactile":
                obs[key] = self.tactile_image()
            elif key == "visual":
                obs[key] = self.camera.image()
            elif key == FEATURE_KEY:
                obs[key] = state[self._feature_index]
            else:
                obs[key] = state.copy()  # not the array info["state"] holds
        return obs

    def tactile_image(self) -> np.ndarray:
        """The current tactile image, (H, W, 1) uint8."""
        if self._last_tactile is None:
            self._last_tactile = self.sensor.image(*self.arm.tcp_pose())
        return self._last_tactile

    def _info(self, state: np.ndarray, extra: dict[str, Any]) -> dict[str, Any]:
        return {"state": state, **extra}

    def render(self) -> np.ndarray | None:
        """Visual view (``render_size``) beside the tactile image scaled to the same height, RGB uint8."""
        if self.render_mode != "rgb_array":
            return None
        view = self.camera.image(self.render_size)
        tac = self.tactile_image()[:, :, 0]
        reps = max(1, self.render_size // tac.shape[0])
        tac = np.repeat(np.repeat(tac, reps, axis=0), reps, axis=1)
        tac_rgb = np.zeros((self.render_size, tac.shape[1], 3), np.uint8)
        tac_rgb[: tac.shape[0]] = tac[:, :, None]
        return np.concatenate([view, tac_rgb], axis=1)

    def close(self) -> None:
        if getattr(self, "sensor", None) is not None:
            self.sensor.close()
            self.sensor = None
        if getattr(self, "client", None) is not None and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = None
