"""A DIGIT-like optical tactile sensor: depth intrusion into a gel, seen from inside the sensor.

The sensor renders in a pybullet client of its own that holds only the gel and the task's stimulus
bodies, expressed in the sensor's frame (the gel and camera never move there). Each frame the
stimulus poses are copied from the physics client relative to the TCP; the camera behind the gel
renders depth, and the tactile image is how far anything has come closer than the gel's surface in
the reference render made at start-up with nothing near. Nothing in contact therefore gives an
image that is exactly zero, whatever the renderer.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pybullet as p

from m2r.envs.geometry import quat_from_rot, rot_from_quat

GEL_HALF = 0.0135  # half side of the rendered gel pad (m): slightly wider than the camera's view
GEL_RADIUS = 0.06  # curvature radius of the dome-shaped gel surface (m)
CAMERA_DISTANCE = 0.02  # camera behind the gel's apex (m)
VIEW_HALF = 0.011  # half width seen at the apex plane (m)
NEAR, FAR = 0.005, 0.05
NOISE_FLOOR = 1e-5  # intrusions below this (m) are rendering noise
# The sensor's canonical frame (z = pressing direction) in TCP coordinates, per mounting.
CANONICAL_IN_TCP = {
    "down": np.eye(3),
    "side": np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]),  # rot_y(+90°): z -> TCP x
}

StimulusFactory = Callable[[int], int]


def gel_mesh(half: float = GEL_HALF, radius: float = GEL_RADIUS, n: int = 9) -> tuple[list, list]:
    """Vertices and triangle indices of the gel's dome surface (apex at the origin, sagging to -z)."""
    xs = np.linspace(-half, half, n)
    verts = [[x, y, -(x * x + y * y) / (2.0 * radius)] for y in xs for x in xs]
    idx = []
    for r in range(n - 1):
        for c in range(n - 1):
            a, b, d, e = r * n + c, r * n + c + 1, (r + 1) * n + c, (r + 1) * n + c + 1
            idx += [a, b, e, a, e, d, a, e, b, a, d, e]  # both windings: visible from either side
    return verts, idx


class TactileSensor:
    """Renders tactile images for an arm's TCP given the stimulus bodies of the physics client."""

    def __init__(self, image_size: int, mount: str, max_depth: float = 0.004) -> None:
        self.size = int(image_size)
        self.max_depth = float(max_depth)
        self.canon_in_tcp = CANONICAL_IN_TCP[mount]
        self.client = p.connect(p.DIRECT)
        verts, idx = gel_mesh()
        vis = p.createVisualShape(p.GEOM_MESH, vertices=verts, indices=idx, physicsClientId=self.client)
        self.gel = p.createMultiBody(baseVisualShapeIndex=vis, physicsClientId=self.client)
        fov = float(np.degrees(2.0 * np.arctan(VIEW_HALF / CAMERA_DISTANCE)))
        self._view = p.computeViewMatrix([0, 0, -CAMERA_DISTANCE], [0, 0, 1.0], [0, 1, 0])
        self._proj = p.computeProjectionMatrixFOV(fov, 1.0, NEAR, FAR)
        self._pairs: list[tuple[int, int, int]] = []  # (physics client, physics body, sensor body)
        self.reference = self._depth()
        # Frames render the stimuli alone: where they are nearer than the gel's reference depth, they
        # intrude. Moving the gel out of view keeps its pixels out of every later render.
        p.resetBasePositionAndOrientation(self.gel, [0, 0, -1.0], [0, 0, 0, 1], physicsClientId=self.client)
        self.rendered_frames = 0

    def add_stimulus(self, physics_client: int, physics_body: int, factory: StimulusFactory) -> None:
        """Mirror a body of the physics client; ``factory(client)`` builds it there.

        The mirrored body needs a collision shape as well as its visual: its bounding box tells
        whether a frame must be rendered at all (the sensor's client never steps physics).
        """
        body = factory(self.client)
        p.resetBasePositionAndOrientation(body, [0, 0, 10.0], [0, 0, 0, 1], physicsClientId=self.client)
        self._pairs.append((physics_client, physics_body, body))

    def remove_all_stimuli(self) -> None:
        """Forget every mirrored body (before the physics client is rebuilt)."""
        for _, _, body in self._pairs:
            p.removeBody(body, physicsClientId=self.client)
        self._pairs = []

    def _depth(self) -> np.ndarray:
        _, _, _, depth, _ = p.getCameraImage(
            self.size,
            self.size,
            self._view,
            self._proj,
            renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self.client,
        )
        d = np.asarray(depth, dtype=np.float64).reshape(self.size, self.size)
        return FAR * NEAR / (FAR - (FAR - NEAR) * d)  # linear depth along the optical axis (m)

    def sync(self, tcp_pos: np.ndarray, tcp_quat: np.ndarray) -> None:
        """Place the mirrored stimuli at their pose relative to the sensor's canonical frame."""
        canon = rot_from_quat(tcp_quat) @ self.canon_in_tcp  # canonical axes in world
        for client, src, dst in self._pairs:
            pos, quat = p.getBasePositionAndOrientation(src, physicsClientId=client)
            rel_pos = canon.T @ (np.asarray(pos) - tcp_pos)
            rel_rot = canon.T @ rot_from_quat(quat)
            p.resetBasePositionAndOrientation(
                dst, rel_pos.tolist(), quat_from_rot(rel_rot).tolist(), physicsClientId=self.client
            )

    def _may_touch(self) -> bool:
        """Whether any mirrored stimulus' bounding box reaches the gel region (else: no render)."""
        for _, _, body in self._pairs:
            lo, hi = p.getAABB(body, physicsClientId=self.client)
            if (
                lo[2] < NOISE_FLOOR
                and hi[2] > -CAMERA_DISTANCE
                and lo[0] < GEL_HALF
                and hi[0] > -GEL_HALF
                and lo[1] < GEL_HALF
                and hi[1] > -GEL_HALF
            ):
                return True
        return False

    def intrusion(self, tcp_pos: np.ndarray, tcp_quat: np.ndarray) -> np.ndarray:
        """Depth (m) by which stimuli have come closer to the camera than the gel surface."""
        self.sync(tcp_pos, tcp_quat)
        if not self._may_touch():
            return np.zeros_like(self.reference)
        self.rendered_frames += 1
        diff = self.reference - self._depth()
        diff[diff < NOISE_FLOOR] = 0.0
        return diff

    def image(self, tcp_pos: np.ndarray, tcp_quat: np.ndarray) -> np.ndarray:
        """The tactile image: (H, W, 1) uint8, 255 at ``max_depth`` of intrusion or more."""
        scaled = np.clip(self.intrusion(tcp_pos, tcp_quat) / self.max_depth, 0.0, 1.0) * 255.0
        return np.rint(scaled).astype(np.uint8)[:, :, None]

    def close(self) -> None:
        if self.client is not None and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = None
