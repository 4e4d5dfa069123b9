"""Gait: planning and generation, from a gait document and a Profile to a Trajectory.

In: a gait file (or its mapping), the ``Profile`` it is for and ``--set`` overrides. ``plan``
resolves them into a ``Plan`` (``Segment``s in SI units, each with its ``Motion``); ``motion`` is
s(t), eq. 31; ``generate`` turns the Plan into a ``Trajectory`` of joint angles, one gait kind
(``gaitc.kinds``) per segment and a smooth blend between segments; ``compiler`` is the front half
of the pipeline in one call (load -> resolve -> generate). Out: the ``Trajectory`` that every later
stage (check, targets, stream, plots, simulation) receives.
"""
