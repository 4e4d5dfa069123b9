"""Bounds on the values a user gives, in SI units, read by the gait schema and by the command-line
options alike, so that a value is held to one rule wherever it comes from (a file, ``--set`` or an
option). Each entry is keyword arguments of ``Reader.quantity`` / ``Quantity``."""

from __future__ import annotations

import math

RATE = {"positive": True, "maximum": 10_000.0}  # sample rate, Hz
DURATION = {"positive": True}  # s; the sample-count bound (plan.MAX_SAMPLES) limits it with the rate
FRICTION = {"minimum": 0.0, "maximum": 5.0}  # Coulomb mu of the floor
SLOPE = {"minimum": -math.radians(60), "maximum": math.radians(60)}  # floor incline, rad
BLEND = {"minimum": 0.0, "maximum": 3600.0}  # s
WINDOW = {"minimum": 0.0, "maximum": 1.0}  # torque averaging window, s (and shorter than the gait)
