"""Self-collision: the box test against analytic and brute-force truth, then on whole bodies."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitc.check.collision import box_separation, check_collisions, nonadjacent_pairs, separations
from gaitc.dynamics.kinematics import link_frames
from gaitc.files.profile import load_profile
from gaitc.gait.compiler import compile_gait
from gaitc.types import Controller, Joint, Link, Profile
from tests.check_support import DEG, chain, rolling, servo


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def sep1(ca, ra, ha, cb, rb, hb) -> float:
    args = [np.asarray(x, dtype=float)[None] for x in (ca, ra, ha, cb, rb, hb)]
    return float(box_separation(*args)[0])


def test_pairs_skip_adjacent_links():
    assert nonadjacent_pairs(4).tolist() == [[0, 2], [0, 3], [1, 3]]
    assert nonadjacent_pairs(2).shape == (0, 2)


@pytest.mark.parametrize(("dx", "expected"), [(3.0, 1.0), (1.8, -0.2), (2.0, 0.0)])
def test_axis_aligned_cubes(dx, expected):
    h = [1.0, 1.0, 1.0]
    assert sep1([0, 0, 0], np.eye(3), h, [dx, 0, 0], np.eye(3), h) == pytest.approx(expected)


def test_rotated_cube_vertex_faces_a_face():
    # B turned 45 deg about z: its vertex points at A's face; the gap is d - h - h*sqrt(2)
    h = 0.5
    got = sep1([0, 0, 0], np.eye(3), [h] * 3, [3, 0, 0], rot_z(math.pi / 4), [h] * 3)
    assert got == pytest.approx(3 - h - h * math.sqrt(2))


def test_crossed_edges_need_a_cross_axis():
    # two long thin bars crossing at right angles, one above the other: only the edge-edge
    # axis (z) separates them by the gap between them
    a = [[0, 0, 0], np.eye(3), [1.0, 0.1, 0.1]]
    b = [[0, 0, 0.25], rot_z(math.pi / 2), [1.0, 0.1, 0.1]]
    assert sep1(*a, *b) == pytest.approx(0.05)


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _samples(c, r, h, n=7):
    """Points filling a box on an n^3 grid (corners and faces included)."""
    g = np.linspace(-1, 1, n)
    local = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3) * h
    return c + local @ r.T


def _inside(points, c, r, h):
    return np.all(np.abs((points - c) @ r) <= h + 1e-12, axis=1)


def test_random_boxes_agree_with_brute_force():
    rng = np.random.default_rng(7)
    m = 200
    ca, cb = rng.uniform(-0.6, 0.6, (m, 3)), rng.uniform(-0.6, 0.6, (m, 3))
    ra = np.stack([_random_rotation(rng) for _ in range(m)])
    rb = np.stack([_random_rotation(rng) for _ in range(m)])
    ha, hb = rng.uniform(0.05, 0.4, (m, 3)), rng.uniform(0.05, 0.4, (m, 3))
    sep = box_separation(ca, ra, ha, cb, rb, hb)
    overlaps = seps = claims = 0
    for k in range(m):
        pa, pb = _samples(ca[k], ra[k], ha[k]), _samples(cb[k], rb[k], hb[k])
        touching = _inside(pa, cb[k], rb[k], hb[k]).any() or _inside(pb, ca[k], ra[k], ha[k]).any()
        if touching:  # a sampled point of one box lies in the other: SAT must see overlap
            overlaps += 1
            assert sep[k] <= 1e-12
        else:
            # sampled pairs give an upper bound of the true distance; SAT a lower bound
            d = np.linalg.norm(pa[:, None] - pb[None], axis=2).min()
            assert sep[k] <= d + 1e-12
            seps += sep[k] > 0
        if sep[k] < -0.01:  # SAT claims an overlap: the boxes must share a point (finer grid if need be)
            claims += 1
            if not touching:
                fa, fb = _samples(ca[k], ra[k], ha[k], n=25), _samples(cb[k], rb[k], hb[k], n=25)
                assert _inside(fa, cb[k], rb[k], hb[k]).any() or _inside(fb, ca[k], ra[k], ha[k]).any()
    assert overlaps > 20 and seps > 20 and claims > 20  # every branch exercised


def test_u_shape_clearance_is_the_middle_link_minus_the_thickness():
    # three links bent 90 deg twice the same way: links 0 and 2 lie parallel, facing each other
    # across link 1, face to face: gap = length - height (boxes 7 cm long, 3 cm high)
    p = chain(["pitch", "pitch"], length=0.07, size=(0.07, 0.033, 0.03))
    f = link_frames(p, np.array([[90 * DEG, 90 * DEG]]))
    result = separations(p, f.R, f.p)
    assert result.pairs.tolist() == [[0, 2]]
    assert result.min_separation[0] == pytest.approx(0.07 - 0.03)
    assert result.first_hit.tolist() == [-1]
    findings, near = check_collisions(p, f.R, f.p, np.array([0.0]))
    assert [x.code for x in findings] == ["clearance"] and findings[0].severity == "info"
    assert near.links == (0, 2) and near.separation == pytest.approx(0.04)


def test_u_shape_too_tight_collides_with_the_overlap_as_penetration():
    p = chain(["pitch", "pitch"], length=0.02, size=(0.02, 0.033, 0.03))
    f = link_frames(p, np.array([[0.0, 0.0], [90 * DEG, 90 * DEG]]))
    findings, _ = check_collisions(p, f.R, f.p, np.array([0.0, 0.5]))
    assert len(findings) == 1
    hit = findings[0]
    assert hit.code == "collision" and hit.severity == "error"
    assert hit.links == (0, 2) and hit.link_names == ("l0", "l2") and hit.time == 0.5
    assert hit.value == pytest.approx(0.03 - 0.02)  # thickness minus the gap the middle link leaves


def test_straight_body_is_clear():
    p = chain(["pitch", "yaw"] * 4)
    f = link_frames(p, np.zeros((3, 8)))
    findings, near = check_collisions(p, f.R, f.p, np.arange(3.0))
    assert [x.code for x in findings] == ["clearance"]
    assert near.separation == pytest.approx(0.07)  # links two apart: one module length between


@pytest.fixture(scope="module")
def spatial():
    return load_profile("chen2007-spatial")


def test_curved_rolling_closes_the_loop_head_on_tail(spatial):
    # section 4.2: alpha = pi/3, K = 1, n = 4: 85 deg at every joint; the body bends into a
    # nearly closed square and the head meets the tail
    rate = 50.0
    q = rolling(spatial, math.pi / 3, 1.0, seconds=6.0, rate=rate, ramp=2.0)
    assert np.abs(q).max() == pytest.approx(2 * math.pi / 3 * math.sin(math.pi / 4), abs=1e-3)
    f = link_frames(spatial, q)
    t = np.arange(len(q)) / rate
    findings, _ = check_collisions(spatial, f.R, f.p, t)
    assert findings and all(x.code == "collision" for x in findings)
    first = findings[0]
    assert first.links == (0, 8) and first.link_names == ("head", spatial.links[8].name)
    assert 0.0 < first.time < 2.0  # during the ramp, before the full amplitude
    assert first.value > 0.01  # centimetres deep at full amplitude, not grazing


@pytest.mark.parametrize(("alpha", "waves"), [(math.pi / 18, 1.0), (math.pi / 6, 0.5)])
def test_flapping_and_linear_rolling_are_clear(spatial, alpha, waves):
    q = rolling(spatial, alpha, waves, seconds=4.0, rate=50.0)
    f = link_frames(spatial, q)
    findings, near = check_collisions(spatial, f.R, f.p, np.arange(len(q)) / 50.0)
    assert [x.code for x in findings] == ["clearance"]
    assert near.separation > 0.02


# --- The whole check against brute force: SAT over every pair at every step -------------------

def _sat_reference(ca, ra, ha, cb, rb, hb) -> float:
    """The separating-axis figure written out axis by axis: for each of the 15 unit axes n, the
    gap |n . d| minus both boxes' projected half widths; the largest gap is the separation."""
    axes = [ra[:, i] for i in range(3)] + [rb[:, j] for j in range(3)]
    for i in range(3):
        for j in range(3):
            n = np.cross(ra[:, i], rb[:, j])
            if np.linalg.norm(n) > 1e-6:
                axes.append(n / np.linalg.norm(n))
    d = cb - ca
    return max(abs(n @ d) - np.abs(n @ ra) @ ha - np.abs(n @ rb) @ hb for n in axes)


def test_box_separation_matches_the_axis_by_axis_figure():
    rng = np.random.default_rng(11)
    m = 300
    ca, cb = rng.uniform(-0.5, 0.5, (m, 3)), rng.uniform(-0.5, 0.5, (m, 3))
    ra = np.stack([_random_rotation(rng) for _ in range(m)])
    rb = np.stack([_random_rotation(rng) for _ in range(m)])
    rb[:50] = ra[:50]  # parallel boxes: edge axes degenerate
    ha, hb = rng.uniform(0.02, 0.3, (m, 3)), rng.uniform(0.02, 0.3, (m, 3))
    got = box_separation(ca, ra, ha, cb, rb, hb)
    want = [_sat_reference(ca[k], ra[k], ha[k], cb[k], rb[k], hb[k]) for k in range(m)]
    assert got == pytest.approx(want, abs=1e-12)
    assert (got < 0).sum() > 30 and (got > 0).sum() > 30


MARGIN = 1e-5  # m per m of body size (at least 1 m): the documented allowance on sphere gaps


def _brute(profile, f):
    """Reference figures (T, P) for every nonadjacent pair at every step, and first hits (P,):
    SAT depth where the boxes overlap, else the larger of the SAT bound and the sphere gap."""
    centres = 0.5 * (f.p[:, :-1] + f.p[:, 1:])
    T, N = centres.shape[:2]
    half = 0.5 * np.array([link.size for link in profile.links])
    radius = np.linalg.norm(half, axis=1)
    pairs = [(a, b) for a in range(N) for b in range(a + 2, N)]
    a, b = np.array(pairs).T
    ti = np.repeat(np.arange(T), len(a))
    ia, ib = np.tile(a, T), np.tile(b, T)
    sat = np.concatenate([
        box_separation(centres[ti[s], ia[s]], f.R[ti[s], ia[s]], half[ia[s]],
                       centres[ti[s], ib[s]], f.R[ti[s], ib[s]], half[ib[s]])
        for s in (slice(i, i + 50_000) for i in range(0, len(ti), 50_000))
    ]).reshape(T, -1)
    margin = MARGIN * max(1.0, np.abs(centres).max())
    sphere = np.linalg.norm(centres[:, b] - centres[:, a], axis=2) - radius[a] - radius[b] - margin
    figure = np.where(sat <= 0, sat, np.maximum(sat, sphere))
    hit = sat < -1e-6
    first = np.where(hit.any(axis=0), hit.argmax(axis=0), -1)
    return pairs, figure, first


def _agrees_with_brute_force(profile, f, time=None):
    """separations and check_collisions against _brute; returns the reference first hits."""
    pairs, figure, first = _brute(profile, f)
    got = separations(profile, f.R, f.p)
    assert got.pairs.tolist() == [list(x) for x in pairs]
    assert got.first_hit.tolist() == first.tolist()
    hit = first >= 0
    # colliding pairs: the exact depth and when it is deepest; every pair: a lower bound
    assert got.min_separation[hit].tolist() == figure[:, hit].min(axis=0).tolist()
    assert got.min_index[hit].tolist() == figure[:, hit].argmin(axis=0).tolist()
    assert np.all(got.min_separation <= figure.min(axis=0) + 1e-6)
    # the closest pair: the narrow-phase figure of the truly closest pair, at its time
    k = int(np.argmin(got.min_separation))
    assert got.min_separation[k] == pytest.approx(figure.min(), abs=1e-6)
    assert figure[got.min_index[k], k] <= figure.min() + 1e-6  # the pair and time of that figure
    if np.sum(figure <= figure.min() + 1e-6) == 1:  # no near tie: exactly the reference's
        assert (got.min_index[k], k) == np.unravel_index(np.argmin(figure), figure.shape)
    # the findings
    time = np.arange(len(f.p)) * 0.01 if time is None else time
    findings, near = check_collisions(profile, f.R, f.p, time)
    order = sorted(np.flatnonzero(hit), key=lambda k: (first[k], k))
    if order:
        assert [x.links for x in findings] == [pairs[k] for k in order]
        assert [x.time for x in findings] == [time[first[k]] for k in order]
        assert [x.value for x in findings] == [-figure[:, k].min() for k in order]
    else:
        assert [x.code for x in findings] == ["clearance"] and findings[0].links == pairs[k]
    assert near.links == pairs[k] and near.separation == got.min_separation[k]
    return first


def _body(n: int, rng: np.random.Generator | None = None, cubes: bool = False) -> Profile:
    """n links, pitch and yaw joints alternating; random link sizes when rng is given (nearly
    cubes: their bounding spheres are tight where corners meet)."""
    links = []
    for k in range(n):
        length = 0.07 if rng is None else float(rng.uniform(0.05, 0.12))
        if rng is None:
            size = (length, 0.033, 0.055)
        elif cubes:
            size = (length, 0.9 * length, 0.9 * length)
        else:
            size = (length * float(rng.uniform(0.8, 1.0)), float(rng.uniform(0.02, 0.05)),
                    float(rng.uniform(0.02, 0.06)))
        links.append(Link(f"l{k}", length, 0.1, size, (1e-5, 1e-5, 1e-5)))
    joints = tuple(Joint(f"j{k}", "pitch" if k % 2 == 0 else "yaw", servo()) for k in range(n - 1))
    return Profile("test-body", "hand-made", tuple(links), joints,
                   Controller("no-such-protocol", 9600, 30.0, channels=tuple(range(n - 1))))


def _random_case(seed: int, cubes: bool = False):
    """Random sizes, random smooth motions up to 1.4 rad per joint about a random curl of the
    pitch joints: bodies that curl and cross."""
    rng = np.random.default_rng(seed)
    n, T = int(rng.integers(5, 30)), int(rng.integers(1, 120))
    p = _body(n, rng, cubes)
    t = np.arange(T)[:, None] / 100.0
    amp, freq, phase = rng.uniform(0, 1.4, n - 1), rng.uniform(0.1, 2.0, n - 1), rng.uniform(0, 6.3, n - 1)
    curl = rng.uniform(0.2, 0.9) * (np.arange(n - 1) % 2 == 0)
    q = amp * np.sin(2 * np.pi * freq * t + phase) + curl
    return p, link_frames(p, q)


RANDOM = range(10)


@pytest.mark.parametrize("seed", RANDOM)
def test_random_bodies_agree_with_brute_force(seed):
    _agrees_with_brute_force(*_random_case(seed))


@pytest.mark.parametrize("seed", range(1000, 1008))
def test_random_bodies_of_cubes_agree_with_brute_force(seed):
    _agrees_with_brute_force(*_random_case(seed, cubes=True))


def test_random_bodies_cover_collisions_and_clearances():
    # the reference's own verdicts: the random cases exercise both outcomes
    hits = [(_brute(*_random_case(seed))[2] >= 0).any() for seed in RANDOM]
    assert any(hits) and not all(hits)


@pytest.mark.parametrize(("n", "bend", "collide"), [(12, 0.5, False), (24, 0.27, True), (40, 0.1, False),
                                                    (40, 0.2, True)])
def test_curling_bodies_agree_with_brute_force(n, bend, collide):
    # every pitch joint bends more and more: the body rolls into a ring, then a spiral whose
    # head and tail pass over each other (and collide when the turn is tight enough)
    p = chain(["pitch"] * (n - 1))
    q = np.linspace(0.0, bend, 90)[:, None] * np.ones(n - 1)
    first = _agrees_with_brute_force(p, link_frames(p, q))
    assert (first >= 0).any() == collide


def test_a_one_step_fold_is_not_missed():
    # straight for 60 steps but one, where the body folds in half onto itself: the far pairs
    # collide at that step only, in the middle of a block of time
    p = chain(["pitch"] * 31)
    q = np.zeros((60, 31))
    q[37, 15] = math.pi - 0.05
    first = _agrees_with_brute_force(p, link_frames(p, q))
    assert (first == 37).sum() > 10 and set(first.tolist()) == {-1, 37}


def test_long_waving_chain_agrees_with_brute_force():
    # 96 links: the pairs far along the chain are dropped by the broad phase, whose per-step
    # turning onto each block's middle step matters for so long a body
    n = 96
    p = _body(n)
    t = np.arange(45)[:, None] / 100.0
    q = 0.4 * np.sin(2 * np.pi * (0.5 * t + np.arange(n - 1) / 8.0)) + 0.08
    _agrees_with_brute_force(p, link_frames(p, q))


def test_curved_rolling_counter_example_agrees_with_brute_force():
    traj, profile = compile_gait("curved-rolling")
    f = link_frames(profile, traj.angles)
    first = _agrees_with_brute_force(profile, f, traj.time)
    assert first[[a == 0 and b == 8 for a, b in nonadjacent_pairs(9)]] >= 0


def test_chapter_wave_agrees_with_brute_force():
    traj, profile = compile_gait("sim16-wave")
    f = link_frames(profile, traj.angles[::4])
    first = _agrees_with_brute_force(profile, f, traj.time[::4])
    assert (first < 0).all()
