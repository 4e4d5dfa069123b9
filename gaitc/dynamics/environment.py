"""The floor the robot runs on: Coulomb friction, incline and gravity."""

from __future__ import annotations

import math

import numpy as np

from gaitc._record import record
from gaitc.errors import InputError

#: mu when neither the gait file nor the command line gives one (the chapter's section 3.2 floor)
DEFAULT_FRICTION = 0.3


@record
class Environment:
    """A flat, possibly inclined floor.

    friction: Coulomb coefficient mu (eq. 30), >= 0, the same for static and sliding friction
    slope:    rad, incline of the floor; the floor rises along the robot's initial heading
              (head-first travel climbs), as on the chapter's 20 deg carpet slope
    g:        m/s^2, gravity

    Dynamics work in the **floor frame**: Z is the floor normal, X the uphill direction (the
    robot's initial heading), so gravity is ``g (-sin slope, 0, -cos slope)``.
    """

    friction: float
    slope: float = 0.0
    g: float = 9.81

    def __post_init__(self) -> None:
        for name, value in (("friction", self.friction), ("slope", self.slope), ("g", self.g)):
            if not isinstance(value, (int, float, np.floating, np.integer)) or not math.isfinite(value):
                raise InputError(f"environment {name} must be a finite number, not {value!r}")
        if self.friction < 0:
            raise InputError(f"environment friction must be >= 0, not {self.friction:g}")
        if not abs(self.slope) < math.pi / 2:
            raise InputError(f"environment slope must be within +-90 deg, not {math.degrees(self.slope):g} deg")
        if self.g <= 0:
            raise InputError(f"environment g must be > 0 m/s^2, not {self.g:g}")

    @property
    def gravity(self) -> np.ndarray:
        """(3,) m/s^2, gravity in the floor frame."""
        return self.g * np.array([-math.sin(self.slope), 0.0, -math.cos(self.slope)])

    @classmethod
    def from_meta(cls, meta: dict | None, *, friction: float | None = None, slope: float | None = None,
                  g: float | None = None) -> Environment:
        """The floor of a trajectory: ``meta["environment"]`` (the gait file's ``environment:``)
        overridden by any argument that is not None; mu defaults to ``DEFAULT_FRICTION``."""
        spec = dict((meta or {}).get("environment") or {})
        try:
            mu = float(friction if friction is not None else spec.get("friction", DEFAULT_FRICTION))
            incline = float(slope if slope is not None else spec.get("slope", 0.0))
            grav = float(g if g is not None else spec.get("g", 9.81))
        except (TypeError, ValueError) as exc:
            raise InputError(f"environment values must be numbers ({exc})") from None
        return cls(friction=mu, slope=incline, g=grav)
