"""Scene pieces built from primitives (no asset files) and the static visual camera."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

TABLE_TOP = (0.75, 0.5, 0.025)  # half extents of the table top; its upper face is z = 0
TABLE_CENTER = (0.5, 0.0, -0.025)
WOOD = (0.72, 0.56, 0.40, 1.0)


def box_body(
    client: int,
    half_extents,
    pos=(0.0, 0.0, 0.0),
    quat=(0.0, 0.0, 0.0, 1.0),
    rgba=(0.8, 0.8, 0.8, 1.0),
    mass: float = 0.0,
    collision: bool = True,
) -> int:
    """A box multibody; ``collision=False`` gives a visual-only body."""
    vis = p.createVisualShape(p.GEOM_BOX, halfExtents=list(half_extents), rgbaColor=list(rgba), physicsClientId=client)
    col = -1
    if collision:
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half_extents), physicsClientId=client)
    return p.createMultiBody(
        baseMass=mass,
        baseCollisionShapeIndex=col,
        baseVisualShapeIndex=vis,
        basePosition=list(pos),
        baseOrientation=list(quat),
        physicsClientId=client,
    )


def marker_body(client: int, pos, rgba=(0.1, 0.8, 0.1, 1.0), radius: float = 0.01) -> int:
    """A visual-only sphere (goal indicator)."""
    vis = p.createVisualShape(p.GEOM_SPHERE, radius=radius, rgbaColor=list(rgba), physicsClientId=client)
    return p.createMultiBody(baseVisualShapeIndex=vis, basePosition=list(pos), physicsClientId=client)


def mesh_body(client: int, vertices, indices, pos=(0, 0, 0), rgba=(0.3, 0.4, 0.9, 1.0), collision: bool = True) -> int:
    """A static triangle-mesh body (the vertical surface), with a concave collision shape."""
    vis = p.createVisualShape(
        p.GEOM_MESH, vertices=vertices, indices=indices, rgbaColor=list(rgba), physicsClientId=client
    )
    col = (
        p.createCollisionShape(p.GEOM_MESH, vertices=vertices, indices=indices, physicsClientId=client)
        if collision
        else -1
    )
    return p.createMultiBody(
        baseCollisionShapeIndex=col, baseVisualShapeIndex=vis, basePosition=list(pos), physicsClientId=client
    )


def build_world(client: int) -> int:
    """Gravity, the 240 Hz physics step and the table; returns the table's body id.

    There is no floor: the table fills the cameras' views, and a floor behind it cost a third of
    each visual render (TinyRenderer's cost grows with the pixels drawn, overdraw included).
    """
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    p.setTimeStep(1.0 / 240.0, physicsClientId=client)
    p.setPhysicsEngineParameter(numSolverIterations=150, enableConeFriction=1, physicsClientId=client)
    return box_body(client, TABLE_TOP, TABLE_CENTER, rgba=WOOD)


@dataclass(frozen=True)
class CameraSpec:
    """A static camera looking at ``target`` from ``distance`` at ``yaw``/``pitch`` (degrees)."""

    target: tuple[float, float, float]
    distance: float
    yaw: float
    pitch: float
    fov: float = 50.0


class VisualCamera:
    """Renders RGB images of the physics client with pybullet's CPU TinyRenderer."""

    def __init__(self, client: int, spec: CameraSpec, size: int) -> None:
        self.client, self.size = client, int(size)
        self._view = p.computeViewMatrixFromYawPitchRoll(list(spec.target), spec.distance, spec.yaw, spec.pitch, 0.0, 2)
        self._proj = p.computeProjectionMatrixFOV(spec.fov, 1.0, 0.05, 4.0)

    def image(self, size: int | None = None) -> np.ndarray:
        """(H, W, 3) uint8."""
        n = self.size if size is None else int(size)
        _, _, rgba, _, _ = p.getCameraImage(
            n,
            n,
            self._view,
            self._proj,
            renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK,
            shadow=0,
            lightDirection=[0.4, -0.6, 1.0],
            physicsClientId=self.client,
        )
        return np.asarray(rgba, dtype=np.uint8).reshape(n, n, 4)[:, :, :3].copy()
