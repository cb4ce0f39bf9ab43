"""What a run trains, as the report groups and names it: :class:`Method` and its label."""

from __future__ import annotations

from dataclasses import dataclass

from m2r.choices import FEATURE_SUFFIX, OBS_MODES
from m2r.rl.algorithms import ALGORITHMS
from m2r.run_folder import lambda_text

ALGOS = tuple(sorted(ALGORITHMS, key=lambda name: ALGORITHMS[name].sort_key()))  # the paper's order
MODES = ("joint", "scratch", "finetune", "frozen")  # the report's order (every mode of m2r.rl.algorithms.MODES)


@dataclass(frozen=True)
class Method:
    """What a run trains: algorithm, encoder mode, observations and (M2CURL only) the λ weights.

    ``lambdas`` is ``None`` for the paper's uniform weights (all 1) and for algorithms without the
    contrastive loss, so that seeds of the same method compare equal. ``variant`` is the run's
    ``--variant`` text (e.g. how its encoder was pretrained), ``None`` when not set.
    """

    algo: str
    mode: str
    obs_mode: str
    lambdas: tuple[float, float, float, float] | None = None
    variant: str | None = None

    @property
    def family(self) -> str:
        """``"sac"`` or ``"ppo"``: the RL algorithm underneath."""
        return ALGORITHMS[self.algo].family

    @property
    def is_m2curl(self) -> bool:
        return ALGORITHMS[self.algo].contrastive

    @property
    def label(self) -> str:
        return method_label(self)

    def sort_key(self) -> tuple:
        """The paper's column order: SAC family then PPO; M2CURL, RAD, plain; visuotactile ... state."""
        return (
            *ALGORITHMS[self.algo].sort_key(),
            OBS_MODES.index(self.obs_mode),
            MODES.index(self.mode),
            self.lambdas is not None,
            self.lambdas or (),
            self.variant or "",
        )


def method_label(method: Method) -> str:
    """A readable, unique name: ``M2CURL-SAC (joint)``, ``SAC``, ``RAD-PPO``, ``SAC-state``,
    ``SAC [visual]``, ``SAC (frozen)``, ``M2CURL-SAC (joint, intra-only)``, ``M2CURL-SAC (joint, λ=(1,0.5,1,1))``,
    ``SAC (frozen, random-data encoder)`` (a ``--variant``; the λ text is left out when the variant holds it).

    The mode is always shown for M2CURL and only when not ``scratch`` for the others; the observations
    only when not ``visuotactile`` (``-state`` suffix, ``[visual]``, ``[tactile]``; ``[+feature]``,
    ``[tactile+feature]`` for the modes with Tactile Gym 2's extended feature).
    """
    name = ALGORITHMS[method.algo].display
    if method.obs_mode == "state":
        name += "-state"
    details = []
    if method.is_m2curl or method.mode != "scratch":
        details.append(method.mode)
    if method.is_m2curl and method.lambdas is not None:
        terms = lambda_text(method.lambdas)
        if not (method.variant and terms in method.variant):  # "--variant 'batch 64, intra-only'" says it already
            details.append(terms)
    if method.variant:
        details.append(method.variant)
    if details:
        name += f" ({', '.join(details)})"
    images = method.obs_mode.removesuffix(FEATURE_SUFFIX)
    feature = "+feature" if method.obs_mode.endswith(FEATURE_SUFFIX) else ""
    if images in ("visual", "tactile") or feature:
        name += f" [{'' if images == 'visuotactile' else images}{feature}]"
    return name
