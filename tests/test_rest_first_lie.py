"""The spatial rest's first lie: a body put down in a pose that cannot stand tips the way gravity
turns it (contact.rest_spatial from straight above)."""

import numpy as np
import pytest

from gaitc.dynamics.contact import Points, rest_spatial


def _arch(bulge: float) -> tuple[Points, np.ndarray]:
    """A rigid arch of tube points in the body's x-z plane standing on its ends (the middle 0.3 m up),
    bowed sideways by ``bulge`` m at its crown; equal masses, so the CoG is the points' mean."""
    s = np.linspace(-1.0, 1.0, 41)
    rows = []
    for dy in (-0.02, 0.02):
        for dz in (-0.02, 0.02):
            rows.append(np.stack([0.5 * s, bulge * (1 - s * s) + dy, 0.3 * (1 - s * s) + dz], axis=1))
    pts = np.concatenate(rows)[None]  # (1, P, 3)
    P = pts.shape[1]
    points = Points(pts[..., 0], pts[..., 1], pts[..., 2], np.zeros(P, dtype=int), np.full(P, 1.0 / P))
    return points, pts.mean(axis=1)


@pytest.mark.parametrize("bulge", [0.05, -0.05, 0.08, -0.04])
def test_an_arch_on_its_ends_falls_to_the_side_its_cog_leans_to(bulge):
    # standing on its two ends its support is a line; the CoG's foot lies off it on the bulge's
    # side, so gravity's moment about that line turns the arch over onto that side, where it lies
    # with its plane on the floor: the floor's normal (body frame) points away from the bulge
    points, cog = _arch(bulge)
    up = rest_spatial(points, cog).up[0]
    assert np.sign(up[1]) == -np.sign(bulge)
    assert abs(up[1]) > 0.95  # lying on its side, not balanced on its ends
    assert abs(up[2]) < 0.3


def test_an_arch_whose_cog_stays_over_its_feet_stands():
    # bowed by 1 cm its CoG's foot (0.6 cm off the line) stays on the feet's 4 cm width: it stands
    points, cog = _arch(0.01)
    rest = rest_spatial(points, cog)
    assert np.allclose(rest.up[0], [0.0, 0.0, 1.0], atol=1e-9)
    assert rest.height[0] == pytest.approx(cog[0, 2] + 0.02)
