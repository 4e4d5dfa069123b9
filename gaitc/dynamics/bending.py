"""A planar chain bending on its servos at a strike: the elastic response the rigid rest leaves out.

The rest (``contact``, ``tipping``) moves the body as the commanded shape, rigid: where it strikes
the floor its velocity changes within a sample and every joint carries its share of that change at
once. A chain of rigid links joined by servos is not rigid: each servo is a torsional spring
``kp = stall torque / stall deflection`` with a damper ``kv`` (``gaitc.dynamics.servo``; a deviation
delta from the command gives ``tau = -kp delta - kv delta'``). At a strike the points the body
comes to rest on stop at once (the floor is far stiffer than the servos), but the links' hinges
give: the body's velocity jumps
to the one with the supports held and the joints free, the least change in the body's kinetic
metric (the impulse-momentum law of a hinged chain), and the joints then take the rest of the
change through their springs, in the chain's bending modes about those supports:

    M e'' + C e' + K e = G^T lambda,   G e' = 0,   e(0) = 0,   e'(0) = -P_M du

with u = (head link's centre velocity x, z, its rate of turn, the pitch joints' rates), M the
chain's mass matrix at the pose of the strike, K and C the servos' stiffness and damping on the
joint coordinates, G the supports' normal velocities, du the rigid rest's change of velocity at
the kink and P_M the M-orthogonal projector onto the motions the supports allow (``strike``).
Stiff servos make short, strong modes: the joint torque overshoots the rigid one while the body
springs back (the rebound); slow modes of a long or soft body spread the far joints' share over
longer than the rigid rest does (they read lower within a 20 ms window). The torque of every mode
in time follows from the eigen-decomposition of the damped system (``Response``).
"""

from __future__ import annotations

import numpy as np

from gaitc._record import record

#: rad^2/s^2 relative to the largest, below this a mode of the supported chain is rigid (no bending)
_RIGID = 1e-9


def chain_matrices(cx: np.ndarray, cz: np.ndarray, m: np.ndarray, Iy: np.ndarray, jx: np.ndarray,
                   jz: np.ndarray, flexes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The mass matrix M (n, n) of a planar chain and its link-centre Jacobian (N, 2, n).

    cx, cz: (N,) link centres (x along the floor, z up); m, Iy: (N,) masses and inertias about
    their pitch axes; jx, jz: (J,) joint positions (joint j between links j and j + 1); flexes: (J,)
    bool, the joints that bend in the plane (pitch joints; a yaw joint held straight does not).
    Coordinates: the head link's centre velocity (x, z), its rate of turn about +y and the rates of
    the bending joints (tail side relative to head side, about +y): n = 3 + flexes.sum().
    """
    N = cx.size
    bend = np.flatnonzero(flexes)
    n = 3 + bend.size
    Jv = np.zeros((N, 2, n))
    Jw = np.zeros((N, n))
    Jv[:, 0, 0] = 1.0
    Jv[:, 1, 1] = 1.0
    # a turn about +y of (dx, dz) moves a point by (dz, -dx) per rad
    Jv[:, 0, 2] = cz - cz[0]
    Jv[:, 1, 2] = -(cx - cx[0])
    Jw[:, 2] = 1.0
    for c, j in enumerate(bend):
        tail = slice(j + 1, N)
        Jv[tail, 0, 3 + c] = cz[tail] - jz[j]
        Jv[tail, 1, 3 + c] = -(cx[tail] - jx[j])
        Jw[tail, 3 + c] = 1.0
    M = np.einsum("k,kai,kaj->ij", m, Jv, Jv) + np.einsum("k,ki,kj->ij", Iy, Jw, Jw)
    return M, Jv


def point_rows(x: np.ndarray, z: np.ndarray, link: np.ndarray, cx: np.ndarray, cz: np.ndarray, jx: np.ndarray,
               jz: np.ndarray, flexes: np.ndarray, along: bool = False) -> np.ndarray:
    """(S, n) the velocity of points (x, z) (S,) on links ``link`` (S,) per coordinate: normal (z),
    or with ``along`` along the floor (x)."""
    bend = np.flatnonzero(flexes)
    G = np.zeros((x.size, 3 + bend.size))
    if along:
        G[:, 0] = 1.0
        G[:, 2] = z - cz[0]
        for c, j in enumerate(bend):
            G[:, 3 + c] = np.where(link > j, z - jz[j], 0.0)
        return G
    G[:, 1] = 1.0
    G[:, 2] = -(x - cx[0])
    for c, j in enumerate(bend):
        G[:, 3 + c] = np.where(link > j, -(x - jx[j]), 0.0)
    return G


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted
class Response:
    """The damped bending of a supported chain after a strike, in its modes.

    Joint torques ``tau(t) = Re(W exp(lam t) b)`` (W (J', 2e) the servos' torque of each state
    mode, lam (2e,) the eigenvalues, b (2e,) the strike's share of each); ``joints`` (J',) the
    bending joints' indices.
    """

    W: np.ndarray
    lam: np.ndarray
    b: np.ndarray
    joints: np.ndarray

    def averaged(self, t0: float, dt: float, samples: int) -> np.ndarray:
        """(J', samples) the torques averaged over ``[t0 + i dt, t0 + (i + 1) dt)``."""
        if self.lam.size == 0:
            return np.zeros((self.joints.size, samples))
        edges = t0 + dt * np.arange(samples + 1)
        e = np.exp(np.outer(self.lam, edges))  # (2e, samples + 1)
        integral = (e[:, 1:] - e[:, :-1]) / self.lam[:, None]
        return np.real(self.W @ (self.b[:, None] * integral)) / dt

    def at(self, t: np.ndarray) -> np.ndarray:
        """(J', len(t)) the torques at times t."""
        if self.lam.size == 0:
            return np.zeros((self.joints.size, np.size(t)))
        return np.real(self.W @ (self.b[:, None] * np.exp(np.outer(self.lam, np.atleast_1d(t)))))

    @property
    def decay(self) -> float:
        """s, the slowest mode's time constant (0: no mode)."""
        if self.lam.size == 0:
            return 0.0
        return float(1.0 / max(np.min(-self.lam.real), 1e-12))


def strike(M: np.ndarray, G: np.ndarray, du: np.ndarray, kp: np.ndarray, kv: np.ndarray,
           joints: np.ndarray) -> Response:
    """The bending response of a chain (mass matrix M (n, n), ``chain_matrices``) whose supports
    (normal velocity rows G (S, n), ``point_rows``) stop its rigid velocity change du (n,) at a
    strike; kp, kv (J',) the bending joints' servo stiffness and damping, ``joints`` their indices.

    The body's deviation from the rigid rest starts at zero with the velocity -P_M du (the part of
    the rigid change the hinged chain does not make at once) and decays in the supported chain's
    damped modes (module notes).
    """
    n = M.shape[0]
    # the motions the supports allow: an orthonormal basis Z of G's null space
    if G.size:
        _, sv, vt = np.linalg.svd(G)
        rank = int(np.sum(sv > 1e-9 * max(float(sv.max()), 1.0)))
        Z = vt[rank:].T
    else:
        Z = np.eye(n)
    return _bending(M, Z, -(Z.T @ (M @ du)), kp, kv, joints)


def _bending(M: np.ndarray, Z: np.ndarray, momentum: np.ndarray, kp: np.ndarray, kv: np.ndarray,
             joints: np.ndarray) -> Response:
    """The damped modes of the chain M restricted to the motions Z (n, m) and the response whose
    starting velocity has the generalised momentum ``momentum`` (m,) in them (Z^T M e'(0))."""
    n = M.shape[0]
    Mr = Z.T @ M @ Z
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    K[3:, 3:] = np.diag(kp)
    C[3:, 3:] = np.diag(kv)
    Kr, Cr = Z.T @ K @ Z, Z.T @ C @ Z
    # undamped modes, mass-normalised; the rigid ones (no spring) bend nothing
    w, V = np.linalg.eigh(Mr)
    Mh = V @ np.diag(1.0 / np.sqrt(w)) @ V.T  # Mr^-1/2
    om2, Q = np.linalg.eigh(Mh @ Kr @ Mh)
    keep = om2 > _RIGID * max(float(om2.max(initial=0.0)), 1e-300)
    Phi = Mh @ Q[:, keep]  # (m, e): Phi^T Mr Phi = I, Phi^T Kr Phi = diag(om2)
    e = Phi.shape[1]
    if e == 0:
        return Response(np.zeros((kp.size, 0)), np.zeros(0, complex), np.zeros(0, complex), joints)
    A = np.zeros((2 * e, 2 * e))
    A[:e, e:] = np.eye(e)
    A[e:, :e] = -np.diag(om2[keep])
    A[e:, e:] = -(Phi.T @ Cr @ Phi)
    lam, X = np.linalg.eig(A)
    x0 = np.concatenate([np.zeros(e), Phi.T @ momentum])  # modal velocities
    b = np.linalg.solve(X, x0.astype(complex))
    D = (Z @ Phi)[3:]  # (J', e) joint deflection per modal coordinate
    W = -(kp[:, None] * (D @ X[:e]) + kv[:, None] * (D @ X[e:]))
    return Response(W, lam, b, joints)


def rigid_torques(M: np.ndarray, G: np.ndarray, du: np.ndarray) -> np.ndarray:
    """(J',) N m s: the joint torque impulses that keep the shape through a rigid velocity change
    du (n,) with the supports' impulses (velocity rows G (S, n)): the generalised momentum balance
    ``M du = G^T p + (0, 0, 0, T)``, its first three rows solved for the supports' p (least
    squares: the smallest p where the supports are more than the three rows need)."""
    rhs = M @ du
    p = np.linalg.lstsq(G[:, :3].T, rhs[:3], rcond=None)[0]
    return rhs[3:] - G[:, 3:].T @ p


#: s, longest a strike's bending is followed (its slowest mode's five time constants, at most this)
LONGEST = 0.5
