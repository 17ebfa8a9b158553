"""Full wheel-rail contact evaluation: detection -> Hertz -> eq. 10 -> creep -> Polach.

One wheel
---------
For each contact point with interference ``delta > 0`` (one per separate
contact region of the wheel, up to ``max_points``, see
:mod:`railexu.contact.detection`; a tread and a flange-root contact at the
same time are two points):

1. Hertz (:mod:`.hertz`) from the curvatures of wheel and rail at the contact
   point, ``A = (k_wx + k_rx)/2``, ``B = (k_wy + k_ry)/2``: stiffness ``K``
   and the semi-axes per load ``a = ca N^(1/3)``, ``b = cb N^(1/3)``.
2. Normal force, eq. 10 (:mod:`.normal`) with the interference rate
   ``delta_dot = -(v_w - v_r) . n`` and the contact state ``delta_dot_minus``.
3. Velocities of the material points at the contact point ``p`` (the midpoint
   of the wheel and rail points): wheel ``v_ws + omega_ws x (p - x_ws)``,
   rail ``v_sec + omega_sec x (p - r_sec)``; creepages (:mod:`.creep`) in the
   contact frame ``[t, l_c, n]`` with the reference speed
   ``V = max(|v_ws . xi_rail|, v_min)`` (flag bit 2 when ``v_min`` is used).
4. Kalker's coefficients (:mod:`.kalker`) at ``a/b`` and ``nu``; Polach's forces
   (:mod:`.polach`), optionally with falling friction ``mu(w)``,
   ``w = s_C V`` (the slip speed).
5. Force of the rail on the wheel ``F = N n + Fx t + Fy l_c`` (global).

Equivalent force systems
------------------------
* On the wheelset at its centre ``x_ws``: ``F``, ``M = (p - x_ws) x F``.
* On the rail at the cross-section centre ``r_sec`` (paper eq. 15):
  ``f_e = -F``, ``n_e = s x (-F)`` with ``s = p - r_sec``.
  Summed over the contact points.

Paper channels (conventions.py): ``X = F . xi``, ``Y = F . (z x xi)/|z x xi|``,
``Q = F . z`` with ``xi`` the rail tangent and ``z = (0, 0, 1)``.

Contact state and Newton iterations
-----------------------------------
``state[w, j] = (delta_dot_minus, u_w)`` holds, for slot ``j`` of wheel
``w``, the hysteresis state of eq. 10 and the wheel profile parameter ``u_w``
[m] of the contact point it belongs to (``u_w = NaN``: empty slot). A contact
point of a new evaluation takes the state of the committed point within
``MATCH_DISTANCE`` of its ``u_w`` (the same contact, moved a little along the
profile), else it is a new contact with ``delta_dot_minus = 0``. Trial
evaluations (every Newton iteration) *read* the state; only
:func:`commit_state_core` / :meth:`WheelRailContact.commit` (after an
accepted step) update it: in contact ``delta_dot_minus = max(inherited,
delta_dot)`` (the largest approach rate of the contact period, i.e. the rate
at its start for an impact); out of contact the slot is emptied. When the
state is below ``v_floor`` (contact that began at rest) ``v_floor`` is used in
eq. 10.

The first evaluation of a time step scans the whole wheel profile
(:func:`railexu.contact.detection.detect_core`); the later Newton iterates of
the same step refine that step's points locally
(:func:`railexu.contact.detection.detect_local_core`), selected by
``ctl[0]`` (``MODE_SCAN`` 0, ``MODE_LOCAL`` 1) with the bracket half-width ``ctl[1]`` [m].

Adaptive rescan (``MODE_AUTO``, ``full="auto"``): a full scan also returns its *margin*, the
smallest gap of a local minimum of the gap function that the scan does not report (at most
``REFINE_GAP`` of the detection, 0.5 mm; the reported rows include the near-contact
candidates that do not touch yet, and the local refinement tracks them too). A contact that
the rows do not track can only appear once the gap somewhere changed by that margin. The gap
changes by no more than the motion of the wheel surface relative to the rail: with the
relative pose of the wheelset to the rail section (lateral and vertical offset from the crown
point in the rail frame, yaw and roll of the axle), ``|dy| + |dz| + L (|d yaw| + |d roll|)``
bounds it, ``L = e0 + r0 + RESCAN_PROFILE_LEVER``. In the adaptive mode a wheel is refined
locally while that bound since its last scan stays below ``RESCAN_FRACTION`` of the margin,
for at most ``RESCAN_MAX_STEPS`` evaluations; otherwise, and after a local refinement that
lost a point or saw one leave its bracket, it is scanned again.

Record layouts (float64)
------------------------
Contact record ``rec[k]`` (input from detection, per region, :data:`REC`):
``p_w(3) p_r(3) n(3) delta k_wx k_wy k_rx k_ry region valid u_w``.

Region output ``out_reg[w, r, k]`` (:data:`OUT`): see the ``O_*`` indices.

Wheel output ``out_wheel[w, k]`` (12): force on the wheelset (3), moment on
the wheelset about its centre (3), force on the rail section (3), moment on
the rail about the section centre (3); global components.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

from .._validate import ParameterError, check_nonnegative, check_positive, check_range
from .detection import (NF, F_ACTIVE, F_DELTA, F_PW, F_PR, F_N, F_KW_ROLL, F_KW_LAT,
                        F_KR_LAT, F_KR_LONG, F_REGION, F_UW, MAX_POINTS, WheelRailPair,
                        detect_local_core, detect_scan_core)
from .creep import contact_frame_core, creepages_core
from .hertz import hertz_core
from .kalker import _TABLE as _KALKER_TABLE, kalker_core
from .normal import DEFAULT_V_FLOOR, hysteresis_normal_force_core
from .polach import falling_friction_core, polach_core

__all__ = [
    "ContactModel", "WheelRailContact", "WheelContactResult", "normal_stiffness",
    "contact_region_core", "wheel_from_records_core", "commit_state_core", "wheel_summary_core",
    "REC", "OUT", "PAR", "MATCH_DISTANCE", "LOCAL_HALF_WIDTH",
    "O_REGION", "O_UW", "O_DMM",
    "O_ACTIVE", "O_DELTA", "O_DELTA_DOT", "O_N", "O_A", "O_B", "O_XI_X", "O_XI_Y", "O_PHI",
    "O_FX", "O_FY", "O_F", "O_P", "O_X", "O_Y", "O_Q", "O_MU", "O_K", "O_C11", "O_C22",
    "O_C23", "O_FLAGS", "O_NORMAL", "O_V",
    "FLAG_KALKER_CLIPPED", "FLAG_LOW_SPEED", "FLAG_HERTZ_FAILED", "FLAG_CURVATURE_LIMITED",
    "evaluate_wheel_core", "evaluate_wheels_core", "evaluate_wheel_of_core", "flange_normal_force",
    "flange_normal_force_core",
    "scan_mode",
    "MODE_SCAN", "MODE_LOCAL", "MODE_AUTO", "RESCAN_FRACTION", "RESCAN_MAX_STEPS",
    "RESCAN_PROFILE_LEVER", "SCAN_N",
]

#: largest distance along the wheel profile [m] over which a contact point keeps its
#: hysteresis state from one accepted step to the next
MATCH_DISTANCE = 3e-3
#: half-width of the local refinement bracket inside a step's Newton iterations [m]
LOCAL_HALF_WIDTH = 1.5e-3
#: ``ctl[0]`` modes of :func:`evaluate_wheel_core`: full scan, local refinement, adaptive
MODE_SCAN, MODE_LOCAL, MODE_AUTO = 0, 1, 2
#: adaptive mode: fraction of a scan's margin that the bound on the change of the relative
#: wheel-rail pose may use up before the wheel is scanned again [-]
RESCAN_FRACTION = 0.25
#: adaptive mode: most adaptive evaluations (time steps) between two full scans of a wheel
RESCAN_MAX_STEPS = 50
#: adaptive mode: lever arm added to the tape-circle distance and the radius for the effect
#: of a rotation on the gap (half the width of a wheel profile, rounded up) [m]
RESCAN_PROFILE_LEVER = 0.1
#: per-wheel scan state of the adaptive mode: relative pose at the last full scan (lateral,
#: vertical offset [m] of the wheelset centre from the crown point in the rail frame, yaw and
#: roll of the axle in the rail frame [rad]), the scan's margin [m] and the evaluations since
SCAN_Y, SCAN_Z, SCAN_YAW, SCAN_ROLL, SCAN_MARGIN, SCAN_AGE = 0, 1, 2, 3, 4, 5
#: length of a wheel's scan state
SCAN_N = 6

# contact record (input) indices
R_PW, R_PR, R_N, R_DELTA, R_KWX, R_KWY, R_KRX, R_KRY, R_REGION, R_VALID, R_UW = (
    0, 3, 6, 9, 10, 11, 12, 13, 14, 15, 16)
#: length of a contact record
REC = 17

# region output indices
O_ACTIVE = 0
O_DELTA = 1
O_DELTA_DOT = 2
O_N = 3
O_A = 4
O_B = 5
O_XI_X = 6
O_XI_Y = 7
O_PHI = 8
O_FX = 9
O_FY = 10
O_F = 11          # 11..13 force on the wheel, global
O_P = 14          # 14..16 contact point, global
O_X = 17
O_Y = 18
O_Q = 19
O_MU = 20
O_K = 21
O_C11 = 22
O_C22 = 23
O_C23 = 24
O_FLAGS = 25
O_NORMAL = 26     # 26..28
O_V = 29
O_REGION = 30     # 0 tread, 1 flange
O_UW = 31         # wheel profile parameter of the point [m]
O_DMM = 32        # delta_dot_minus used (inherited state) [m/s]
#: length of a contact-point output row
OUT = 33

FLAG_KALKER_CLIPPED = 1
FLAG_LOW_SPEED = 2
FLAG_HERTZ_FAILED = 4
FLAG_CURVATURE_LIMITED = 8

# parameter vector indices
P_ESTAR, P_G, P_NU, P_E, P_MU0, P_KA, P_KS, P_AR, P_BD, P_VMIN, P_VFLOOR = range(11)
#: length of the parameter vector
PAR = 11


@dataclass(frozen=True)
class ContactModel:
    """Material and law parameters of the wheel-rail contact (frozen).

    Attributes
    ----------
    E : float, Young's modulus of wheel and rail steel [Pa]
    nu : float, Poisson's ratio [-], in [0, 0.5]
    restitution : float, coefficient of restitution e of eq. 10 [-], in (0, 1]
    mu : float, friction coefficient (mu0 with falling friction) [-], > 0
    kA : float, Polach's reduction factor in the adhesion area [-], in (0, 1]
    kS : float, Polach's reduction factor in the slip area [-], in (0, kA]
    A_ratio : float, falling friction mu_inf/mu0 [-], in (0, 1]; 1 = constant mu
    B_decay : float, falling-friction decay [s/m], >= 0
    v_min : float, minimum reference speed of the creepages [m/s], > 0
        (``V = max(|v_ws . xi|, v_min)``; below it the creep law acts as a
        regularised Coulomb law and the region's flag bit 2 is set)
    v_floor : float, minimum ``delta_dot_minus`` used in eq. 10 [m/s], > 0
    min_curvature_ratio : float, smallest ``min(A,B)/max(A,B)`` of the Hertz
        curvature sums [-], in (0, 1]; conformal contacts (flange root, worn
        profiles, B <= 0) are evaluated at this ratio and flagged (bit 8)
    """

    E: float = 2.1e11
    nu: float = 0.3
    restitution: float = 0.9
    mu: float = 0.3
    kA: float = 1.0
    kS: float = 1.0
    A_ratio: float = 1.0
    B_decay: float = 0.0
    v_min: float = 0.1
    v_floor: float = DEFAULT_V_FLOOR
    min_curvature_ratio: float = 0.01

    def __post_init__(self):
        check_positive("E", self.E, "Pa")
        check_range("nu", self.nu, 0.0, 0.5, "-")
        check_range("restitution", self.restitution, 0.0, 1.0, "-", lo_open=True)
        check_positive("mu", self.mu, "-")
        check_range("kA", self.kA, 0.0, 1.0, "-", lo_open=True)
        check_range("kS", self.kS, 0.0, self.kA, "-", lo_open=True)
        check_range("A_ratio", self.A_ratio, 0.0, 1.0, "-", lo_open=True)
        check_nonnegative("B_decay", self.B_decay, "s/m")
        check_positive("v_min", self.v_min, "m/s")
        check_positive("v_floor", self.v_floor, "m/s")
        check_range("min_curvature_ratio", self.min_curvature_ratio, 0.0, 1.0, "-", lo_open=True)

    @property
    def E_star(self) -> float:
        """Combined modulus of two equal steels, ``E / (2 (1 - nu^2))`` [Pa]."""
        return self.E / (2.0 * (1.0 - self.nu ** 2))

    @property
    def G(self) -> float:
        """Shear modulus ``E / (2 (1 + nu))`` [Pa]."""
        return self.E / (2.0 * (1.0 + self.nu))

    def vector(self) -> np.ndarray:
        """Parameter vector for the numba cores (layout ``P_*``), shape (PAR,)."""
        p = np.empty(PAR)
        p[P_ESTAR] = self.E_star
        p[P_G] = self.G
        p[P_NU] = self.nu
        p[P_E] = self.restitution
        p[P_MU0] = self.mu
        p[P_KA] = self.kA
        p[P_KS] = self.kS
        p[P_AR] = self.A_ratio
        p[P_BD] = self.B_decay
        p[P_VMIN] = self.v_min
        p[P_VFLOOR] = self.v_floor
        return p


# ----------------------------------------------------------------------------
# numba cores
# ----------------------------------------------------------------------------

@numba.njit(cache=True)
def contact_region_core(rec, ws_pos, ws_vel, ws_omega, rail_pos, rail_frame, rail_vel,
                        rail_omega, dmm, par, ktab, out):
    """Forces of one contact region (numba). Fills ``out`` (OUT,).

    Parameters
    ----------
    rec : ndarray (REC,), contact record (see module docstring)
    ws_pos, ws_vel, ws_omega : ndarray (3,), wheelset centre position [m],
        velocity [m/s], angular velocity [rad/s] (global)
    rail_pos : ndarray (3,), rail cross-section centre [m]
    rail_frame : ndarray (3,3), rail frame, columns xi, eta, zeta
    rail_vel, rail_omega : ndarray (3,), rail section velocity [m/s] and angular
        velocity [rad/s]
    dmm : float, state delta_dot_minus of this region [m/s]
    par : ndarray (PAR,), :meth:`ContactModel.vector`
    ktab : ndarray, Kalker table (:func:`railexu.contact.kalker.kalker_table`)
    out : ndarray (OUT,), output row (zeroed here)

    Returns
    -------
    bool, True if the region carries load
    """
    for k in range(OUT):
        out[k] = 0.0
    if rec[R_VALID] < 0.5:
        return False
    delta = rec[R_DELTA]
    out[O_DELTA] = delta
    p = np.empty(3)
    nrm = np.empty(3)
    for i in range(3):
        p[i] = 0.5 * (rec[R_PW + i] + rec[R_PR + i])
        nrm[i] = rec[R_N + i]
    nn = math.sqrt(nrm[0] ** 2 + nrm[1] ** 2 + nrm[2] ** 2)
    for i in range(3):
        nrm[i] /= nn
        out[O_P + i] = p[i]
        out[O_NORMAL + i] = nrm[i]
    # material-point velocities
    rw0 = p[0] - ws_pos[0]
    rw1 = p[1] - ws_pos[1]
    rw2 = p[2] - ws_pos[2]
    rr0 = p[0] - rail_pos[0]
    rr1 = p[1] - rail_pos[1]
    rr2 = p[2] - rail_pos[2]
    dv = np.empty(3)
    dv[0] = (ws_vel[0] + ws_omega[1] * rw2 - ws_omega[2] * rw1) - (rail_vel[0] + rail_omega[1] * rr2 - rail_omega[2] * rr1)
    dv[1] = (ws_vel[1] + ws_omega[2] * rw0 - ws_omega[0] * rw2) - (rail_vel[1] + rail_omega[2] * rr0 - rail_omega[0] * rr2)
    dv[2] = (ws_vel[2] + ws_omega[0] * rw1 - ws_omega[1] * rw0) - (rail_vel[2] + rail_omega[0] * rr1 - rail_omega[1] * rr0)
    delta_dot = -(dv[0] * nrm[0] + dv[1] * nrm[1] + dv[2] * nrm[2])
    out[O_DELTA_DOT] = delta_dot
    if delta <= 0.0:
        return False
    flags = 0
    A = 0.5 * (rec[R_KWX] + rec[R_KRX])
    B = 0.5 * (rec[R_KWY] + rec[R_KRY])
    ca, cb, K, ok = hertz_core(A, B, par[P_ESTAR])
    if not ok:
        out[O_FLAGS] = FLAG_HERTZ_FAILED
        return False
    N = hysteresis_normal_force_core(delta, delta_dot, dmm, K, par[P_E], par[P_VFLOOR])
    out[O_K] = K
    out[O_N] = N
    if N <= 0.0:
        out[O_FLAGS] = flags
        return False
    out[O_ACTIVE] = 1.0
    n13 = N ** (1.0 / 3.0)
    a = ca * n13
    b = cb * n13
    out[O_A] = a
    out[O_B] = b
    # contact frame and creepages
    xi = np.empty(3)
    for i in range(3):
        xi[i] = rail_frame[i, 0]
    fr = np.empty((3, 3))
    contact_frame_core(nrm, xi, fr)
    V = abs(ws_vel[0] * xi[0] + ws_vel[1] * xi[1] + ws_vel[2] * xi[2])
    if V < par[P_VMIN]:
        V = par[P_VMIN]
        flags |= FLAG_LOW_SPEED
    out[O_V] = V
    dw = np.empty(3)
    for i in range(3):
        dw[i] = ws_omega[i] - rail_omega[i]
    sx, sy, phi = creepages_core(dv, dw, fr, V)
    out[O_XI_X] = sx
    out[O_XI_Y] = sy
    out[O_PHI] = phi
    c11, c22, c23, c33, clipped = kalker_core(a / b, par[P_NU], ktab)
    if clipped:
        flags |= FLAG_KALKER_CLIPPED
    out[O_C11] = c11
    out[O_C22] = c22
    out[O_C23] = c23
    mu = par[P_MU0]
    if par[P_AR] < 1.0:
        sya = sy + phi * a
        if abs(sya) > abs(sy):
            sC = math.sqrt(sx * sx + sya * sya)
        else:
            sC = math.sqrt(sx * sx + sy * sy)
        mu = falling_friction_core(par[P_MU0], par[P_AR], par[P_BD], sC * V)
    out[O_MU] = mu
    Fx, Fy = polach_core(sx, sy, phi, N, a, b, par[P_G], mu, c11, c22, c23, par[P_KA], par[P_KS])
    out[O_FX] = Fx
    out[O_FY] = Fy
    F0 = N * nrm[0] + Fx * fr[0, 0] + Fy * fr[0, 1]
    F1 = N * nrm[1] + Fx * fr[1, 0] + Fy * fr[1, 1]
    F2 = N * nrm[2] + Fx * fr[2, 0] + Fy * fr[2, 1]
    out[O_F] = F0
    out[O_F + 1] = F1
    out[O_F + 2] = F2
    # paper channels
    out[O_X] = F0 * xi[0] + F1 * xi[1] + F2 * xi[2]
    y0 = -xi[1]
    y1 = xi[0]
    yn = math.sqrt(y0 * y0 + y1 * y1)
    out[O_Y] = (F0 * y0 + F1 * y1) / yn
    out[O_Q] = F2
    out[O_FLAGS] = flags
    return True


@numba.njit(cache=True)
def wheel_from_records_core(recs, n_rec, ws_pos, ws_vel, ws_omega, rail_pos, rail_frame,
                            rail_vel, rail_omega, state_w, par, ktab, out_reg, out_wheel):
    """Forces of one wheel from its contact records (numba).

    Parameters
    ----------
    recs : ndarray (>=n_rec, REC), contact records; record ``j`` fills output row ``j``
    n_rec : int, number of records to use, at most ``out_reg.shape[0]``
    ws_pos, ws_vel, ws_omega, rail_pos, rail_frame, rail_vel, rail_omega : see
        :func:`contact_region_core`
    state_w : ndarray (n_slots, 2), committed ``(delta_dot_minus [m/s], u_w [m])`` per slot
        (read only; see the module docstring)
    par : ndarray (PAR,)
    ktab : ndarray, Kalker table
    out_reg : ndarray (n_points, OUT), point outputs (rows of absent points zeroed)
    out_wheel : ndarray (12,), equivalent force systems (see module docstring)

    Returns
    -------
    int, number of loaded contact points
    """
    for k in range(12):
        out_wheel[k] = 0.0
    for r in range(out_reg.shape[0]):
        for k in range(OUT):
            out_reg[r, k] = 0.0
    n_active = 0
    for j in range(min(n_rec, out_reg.shape[0])):
        if recs[j, R_VALID] < 0.5:
            continue
        u = recs[j, R_UW]
        dmm = 0.0
        dbest = MATCH_DISTANCE
        for sl in range(state_w.shape[0]):
            us = state_w[sl, 1]
            if us == us and abs(us - u) <= dbest:
                dbest = abs(us - u)
                dmm = state_w[sl, 0]
        act = contact_region_core(recs[j], ws_pos, ws_vel, ws_omega, rail_pos, rail_frame,
                                  rail_vel, rail_omega, dmm, par, ktab, out_reg[j])
        out_reg[j, O_REGION] = recs[j, R_REGION]
        out_reg[j, O_UW] = u
        out_reg[j, O_DMM] = dmm
        if not act:
            continue
        n_active += 1
        F0 = out_reg[j, O_F]
        F1 = out_reg[j, O_F + 1]
        F2 = out_reg[j, O_F + 2]
        w0 = out_reg[j, O_P] - ws_pos[0]
        w1 = out_reg[j, O_P + 1] - ws_pos[1]
        w2 = out_reg[j, O_P + 2] - ws_pos[2]
        s0 = out_reg[j, O_P] - rail_pos[0]
        s1 = out_reg[j, O_P + 1] - rail_pos[1]
        s2 = out_reg[j, O_P + 2] - rail_pos[2]
        out_wheel[0] += F0
        out_wheel[1] += F1
        out_wheel[2] += F2
        out_wheel[3] += w1 * F2 - w2 * F1
        out_wheel[4] += w2 * F0 - w0 * F2
        out_wheel[5] += w0 * F1 - w1 * F0
        out_wheel[6] -= F0
        out_wheel[7] -= F1
        out_wheel[8] -= F2
        out_wheel[9] -= s1 * F2 - s2 * F1
        out_wheel[10] -= s2 * F0 - s0 * F2
        out_wheel[11] -= s0 * F1 - s1 * F0
    return n_active


@numba.njit(cache=True)
def commit_state_core(out_reg, state):
    """Update the contact states after an accepted step (numba).

    Parameters
    ----------
    out_reg : ndarray (n_wheels, n_points, OUT), point outputs of the accepted state
    state : ndarray (n_wheels, n_points, 2), ``(delta_dot_minus [m/s], u_w [m])``, replaced:
        a point with ``delta > 0`` stores ``max(inherited, delta_dot)`` and its ``u_w``; other
        slots are emptied (``(0, NaN)``)
    """
    for w in range(state.shape[0]):
        for r in range(state.shape[1]):
            if out_reg[w, r, O_DELTA] > 0.0:
                dd = out_reg[w, r, O_DELTA_DOT]
                dm = out_reg[w, r, O_DMM]
                state[w, r, 0] = dd if dd > dm else dm
                state[w, r, 1] = out_reg[w, r, O_UW]
            else:
                state[w, r, 0] = 0.0
                state[w, r, 1] = np.nan


@numba.njit(cache=True)
def wheel_summary_core(out_reg, qyx, n_loaded):
    """Per-wheel sums of the paper-frame forces and the count of loaded points (numba).

    Parameters
    ----------
    out_reg : ndarray (n_wheels, n_points, OUT), point outputs of an evaluation
    qyx : ndarray (n_wheels, 3), out: ``(Q, Y, X)`` summed over the points [N]
    n_loaded : ndarray (n_wheels,) int64, out: points that are active and interfere
        (``delta > 0``)
    """
    for w in range(out_reg.shape[0]):
        q = 0.0
        y = 0.0
        x = 0.0
        n = 0
        for r in range(out_reg.shape[1]):
            q += out_reg[w, r, O_Q]
            y += out_reg[w, r, O_Y]
            x += out_reg[w, r, O_X]
            if out_reg[w, r, O_ACTIVE] > 0.0 and out_reg[w, r, O_DELTA] > 0.0:
                n += 1
        qyx[w, 0] = q
        qyx[w, 1] = y
        qyx[w, 2] = x
        n_loaded[w] = n


# ----------------------------------------------------------------------------
# detection-coupled cores
# ----------------------------------------------------------------------------


@numba.njit(cache=True)
def _records_from_detection(det, recs, min_ratio):
    """Convert detect_core rows (n_points, NF) into contact records (n_points, REC).

    The lateral curvature sum is limited to ``B >= min_ratio * A`` (and A
    likewise) so that conformal (flange-root) contacts keep a finite Hertz
    ellipse; returns a bit mask of the points where the limit acted."""
    clipped = 0
    for k in range(det.shape[0]):
        for j in range(REC):
            recs[k, j] = 0.0
        if det[k, F_ACTIVE] < 0.5:
            continue
        for i in range(3):
            recs[k, R_PW + i] = det[k, F_PW + i]
            recs[k, R_PR + i] = det[k, F_PR + i]
            recs[k, R_N + i] = det[k, F_N + i]
        recs[k, R_DELTA] = det[k, F_DELTA]
        kwx = det[k, F_KW_ROLL]
        krx = det[k, F_KR_LONG]
        kwy = det[k, F_KW_LAT]
        kry = det[k, F_KR_LAT]
        A = 0.5 * (kwx + krx)
        B = 0.5 * (kwy + kry)
        if A > 0.0 and B < min_ratio * A:
            kwy = 2.0 * min_ratio * A - kry
            clipped |= 1 << k
        elif B > 0.0 and A < min_ratio * B:
            kwx = 2.0 * min_ratio * B - krx
            clipped |= 1 << k
        recs[k, R_KWX] = kwx
        recs[k, R_KWY] = kwy
        recs[k, R_KRX] = krx
        recs[k, R_KRY] = kry
        recs[k, R_REGION] = det[k, F_REGION]
        recs[k, R_VALID] = 1.0
        recs[k, R_UW] = det[k, F_UW]
    return clipped


@numba.njit(cache=True)
def evaluate_wheel_core(fk, fc, tk, tc, rk, rc, rscan, side_sign, e0, r0, crown_height, n_scan,
                        ws_pos, ws_rot, ws_vel, ws_omega, rail_pos, rail_frame, rail_vel,
                        rail_omega, state_w, par, ktab, min_ratio, ctl, scan_w, det, recs,
                        out_reg, out_wheel):
    """Full evaluation of one wheel: detection + forces (numba).

    Parameters
    ----------
    fk, fc, tk, tc, rk, rc, rscan : spline arrays of the wheel-rail pair
        (``WheelRailPair.arrays``, see :mod:`railexu.contact.detection`)
    side_sign : float, +1 left, -1 right
    e0, r0 : float, tape-circle half distance and nominal radius [m]
    crown_height : float, crown point above the rail section centre along zeta [m]
    n_scan : int, coarse wheel samples of the detection
    ws_pos, ws_rot, ws_vel, ws_omega : wheelset centre position (3,) [m], rotation
        (3,3) (columns = body axes), velocity (3,) [m/s], angular velocity (3,) [rad/s]
    rail_pos, rail_frame, rail_vel, rail_omega : rail cross-section centre (3,) [m],
        frame (3,3) columns xi, eta, zeta, velocity (3,) [m/s], angular velocity (3,)
    state_w : ndarray (n_points, 2), committed contact state (read only)
    par : ndarray (PAR,), ContactModel.vector()
    ktab : Kalker table
    min_ratio : float, smallest curvature-sum ratio min(A,B)/max(A,B) kept [-]
    ctl : ndarray (2,), ``[mode, half_width]``: mode ``MODE_SCAN`` (0) full scan,
        ``MODE_LOCAL`` (1) local refinement of the points in ``det`` (bracket half-width [m]),
        ``MODE_AUTO`` (2) the adaptive choice between the two (module docstring)
    scan_w : ndarray (SCAN_N,), the wheel's scan state (``SCAN_*``; read and updated in
        every mode: a full scan stores its margin, a local refinement that loses a point or
        sees one leave its bracket clears it)
    det : ndarray (n_points, NF) detection rows (input in local mode; output)
    recs : ndarray (n_points, REC) work array
    out_reg : ndarray (n_points, OUT), point outputs
    out_wheel : ndarray (12,), wheelset force/moment and rail force/moment

    Returns
    -------
    int, number of loaded contact points
    """
    crown = np.empty(3)
    for i in range(3):
        crown[i] = rail_pos[i] + crown_height * rail_frame[i, 2]
    mode = int(ctl[0] + 0.5)
    # relative pose of the wheelset to the rail section, in the rail frame
    py = 0.0
    pz = 0.0
    yaw = 0.0
    roll = 0.0
    for i in range(3):
        d = ws_pos[i] - crown[i]
        py += d * rail_frame[i, 1]
        pz += d * rail_frame[i, 2]
        yaw += ws_rot[i, 1] * rail_frame[i, 0]
        roll += ws_rot[i, 1] * rail_frame[i, 2]
    if mode == MODE_AUTO:
        lever = e0 + r0 + RESCAN_PROFILE_LEVER
        bound = (abs(py - scan_w[SCAN_Y]) + abs(pz - scan_w[SCAN_Z])
                 + lever * (abs(yaw - scan_w[SCAN_YAW]) + abs(roll - scan_w[SCAN_ROLL])))
        if (scan_w[SCAN_MARGIN] > 0.0 and scan_w[SCAN_AGE] < RESCAN_MAX_STEPS
                and bound < RESCAN_FRACTION * scan_w[SCAN_MARGIN]):
            mode = MODE_LOCAL
            scan_w[SCAN_AGE] += 1.0
        else:
            mode = MODE_SCAN
    if mode == MODE_LOCAL:
        # a point that left its bracket, or a lost point, asks for a scan at the next
        # adaptive evaluation
        n_old = 0
        u_old = np.empty(det.shape[0])
        for r in range(det.shape[0]):
            if det[r, F_ACTIVE] > 0.5:
                u_old[n_old] = det[r, F_UW]
                n_old += 1
        detect_local_core(fk, fc, tk, tc, rk, rc, rscan, side_sign, e0, r0, ws_pos, ws_rot, crown,
                          rail_frame, ctl[1], det)
        n_new = 0
        for r in range(det.shape[0]):
            if det[r, F_ACTIVE] > 0.5:
                n_new += 1
                dmin = 1e300
                for j in range(n_old):
                    dmin = min(dmin, abs(det[r, F_UW] - u_old[j]))
                if dmin > 0.5 * ctl[1]:
                    scan_w[SCAN_MARGIN] = 0.0
        if n_new < n_old:
            scan_w[SCAN_MARGIN] = 0.0
    else:
        _, margin = detect_scan_core(fk, fc, tk, tc, rk, rc, rscan, side_sign, e0, r0, ws_pos,
                                     ws_rot, crown, rail_frame, n_scan, det)
        scan_w[SCAN_Y] = py
        scan_w[SCAN_Z] = pz
        scan_w[SCAN_YAW] = yaw
        scan_w[SCAN_ROLL] = roll
        scan_w[SCAN_MARGIN] = margin
        scan_w[SCAN_AGE] = 0.0
    clipped = _records_from_detection(det, recs, min_ratio)
    n = wheel_from_records_core(recs, det.shape[0], ws_pos, ws_vel, ws_omega, rail_pos, rail_frame,
                                rail_vel, rail_omega, state_w, par, ktab, out_reg, out_wheel)
    for k in range(det.shape[0]):
        if (clipped >> k) & 1:
            out_reg[k, O_FLAGS] = float(int(out_reg[k, O_FLAGS]) | FLAG_CURVATURE_LIMITED)
    return n


@numba.njit(cache=True)
def evaluate_wheels_core(pair_idx, side_sign, e0, r0, crown_height, n_scan,
                         FK, nFK, FC, TK, nTK, TC, RK, nRK, RC, RS, nRS,
                         ws_pos, ws_rot, ws_vel, ws_omega, rail_pos, rail_frame, rail_vel,
                         rail_omega, state, par, ktab, min_ratio, ctl, scan, det, recs, out_reg,
                         out_wheel):
    """Batched evaluation of all wheels of a vehicle (one call per Newton iteration).

    Per wheel ``w`` (``nw`` wheels), arrays indexed ``[w]``:
    ``pair_idx`` int64 (nw,) index of the packed profile pair; ``side_sign``,
    ``e0``, ``r0``, ``crown_height`` float (nw,); ``n_scan`` int64 (nw,);
    ``ws_pos, ws_vel, ws_omega`` (nw,3); ``ws_rot`` (nw,3,3); ``rail_pos,
    rail_vel, rail_omega`` (nw,3); ``rail_frame`` (nw,3,3); ``state`` (nw,np,2).

    Packed pairs ``p`` (padded): ``FK (np,L)`` with lengths ``nFK (np,)``,
    ``FC (np,L-1,8)``; same for ``TK/nTK/TC`` and ``RK/nRK/RC``; ``RS (np,M,3)``
    with ``nRS (np,)`` rows.

    ``ctl (2,)``: see :func:`evaluate_wheel_core`; ``scan (nw, SCAN_N)`` the wheels' scan
    states. Work arrays: ``det (nw,np,NF)``,
    ``recs (nw,np,REC)``. Outputs: ``out_reg (nw,np,OUT)``, ``out_wheel (nw,12)``.

    Returns
    -------
    int, total number of loaded contact points
    """
    total = 0
    for w in range(pair_idx.shape[0]):
        total += evaluate_wheel_of_core(w, pair_idx, side_sign, e0, r0, crown_height, n_scan,
                                        FK, nFK, FC, TK, nTK, TC, RK, nRK, RC, RS, nRS,
                                        ws_pos, ws_rot, ws_vel, ws_omega, rail_pos, rail_frame,
                                        rail_vel, rail_omega, state, par, ktab, min_ratio, ctl,
                                        scan, det, recs, out_reg, out_wheel)
    return total


@numba.njit(cache=True)
def evaluate_wheel_of_core(w, pair_idx, side_sign, e0, r0, crown_height, n_scan,
                           FK, nFK, FC, TK, nTK, TC, RK, nRK, RC, RS, nRS,
                           ws_pos, ws_rot, ws_vel, ws_omega, rail_pos, rail_frame, rail_vel,
                           rail_omega, state, par, ktab, min_ratio, ctl, scan, det, recs, out_reg,
                           out_wheel):
    """Wheel ``w`` of :func:`evaluate_wheels_core` (the same arguments after ``w``): it reads
    and writes only the wheel's rows ``[w]`` of the per-wheel arrays, so that threads may
    evaluate different wheels of one batch at the same time.

    Returns
    -------
    int, number of loaded contact points of the wheel
    """
    p = pair_idx[w]
    mf = nFK[p]
    mt = nTK[p]
    mr = nRK[p]
    ms = nRS[p]
    return evaluate_wheel_core(FK[p, :mf], FC[p, :mf - 1], TK[p, :mt], TC[p, :mt - 1],
                               RK[p, :mr], RC[p, :mr - 1], RS[p, :ms], side_sign[w],
                               e0[w], r0[w], crown_height[w], n_scan[w],
                               ws_pos[w], ws_rot[w], ws_vel[w], ws_omega[w],
                               rail_pos[w], rail_frame[w], rail_vel[w], rail_omega[w],
                               state[w], par, ktab, min_ratio, ctl, scan[w], det[w], recs[w],
                               out_reg[w], out_wheel[w])


# ----------------------------------------------------------------------------
# Python API
# ----------------------------------------------------------------------------

@dataclass(frozen=True)
class WheelContactResult:
    """Contact forces of one wheel (copies of the core outputs), one entry per contact point.

    Attributes
    ----------
    force_wheel, moment_wheel : ndarray (3,), force [N] and moment about the
        wheelset centre [N m] of the rail on the wheel (global), summed over the points
    force_rail, moment_rail : ndarray (3,), equivalent force system on the rail
        at the cross-section centre (paper eq. 15) [N], [N m]
    regions : tuple of str, per point ``"tread"`` or ``"flange"`` (``""`` for an empty slot)
    active : ndarray (n,) bool, point carries load
    Q, Y, X : ndarray (n,), paper-frame channels of the force on the wheel [N]
    N : ndarray (n,), normal force [N]
    a, b : ndarray (n,), contact semi-axes (rolling, lateral) [m]
    delta, delta_dot : ndarray (n,), interference [m] and its rate [m/s]
    xi_x, xi_y, phi : ndarray (n,), creepages [-], [-], [1/m]
    Fx, Fy : ndarray (n,), creep forces in the contact frame [N]
    point, normal : ndarray (n,3), contact point [m] and normal (global)
    flags : ndarray (n,) int, FLAG_* bits
    raw : ndarray (n, OUT), the full point rows
    """

    force_wheel: np.ndarray
    moment_wheel: np.ndarray
    force_rail: np.ndarray
    moment_rail: np.ndarray
    active: np.ndarray
    Q: np.ndarray
    Y: np.ndarray
    X: np.ndarray
    N: np.ndarray
    a: np.ndarray
    b: np.ndarray
    delta: np.ndarray
    delta_dot: np.ndarray
    xi_x: np.ndarray
    xi_y: np.ndarray
    phi: np.ndarray
    Fx: np.ndarray
    Fy: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    flags: np.ndarray
    raw: np.ndarray
    regions: tuple = ()

    @classmethod
    def from_rows(cls, out_wheel: np.ndarray, out_reg: np.ndarray) -> "WheelContactResult":
        """Build from one wheel's ``out_wheel (12,)`` and ``out_reg (n_points, OUT)``."""
        r = np.array(out_reg, dtype=float, copy=True)
        w = np.array(out_wheel, dtype=float, copy=True)
        regions = tuple(("tread", "flange")[int(x[O_REGION])] if x[O_DELTA] != 0.0 else ""
                        for x in r)
        return cls(force_wheel=w[0:3], moment_wheel=w[3:6], force_rail=w[6:9],
                   moment_rail=w[9:12], active=r[:, O_ACTIVE] > 0.5, Q=r[:, O_Q], Y=r[:, O_Y],
                   X=r[:, O_X], N=r[:, O_N], a=r[:, O_A], b=r[:, O_B], delta=r[:, O_DELTA],
                   delta_dot=r[:, O_DELTA_DOT], xi_x=r[:, O_XI_X], xi_y=r[:, O_XI_Y],
                   phi=r[:, O_PHI], Fx=r[:, O_FX], Fy=r[:, O_FY], point=r[:, O_P:O_P + 3],
                   normal=r[:, O_NORMAL:O_NORMAL + 3], flags=r[:, O_FLAGS].astype(int), raw=r,
                   regions=regions)

    @property
    def n_points(self) -> int:
        """Number of loaded contact points."""
        return int(self.active.sum())

    @property
    def flange_force(self) -> float:
        """Normal force of the loaded points on the flange [N] (:func:`flange_normal_force`)."""
        return float(flange_normal_force(self.raw))

    def plot(self, ax=None, path=None):
        """Bar chart of Q, Y, X and N per loaded contact point.

        Parameters
        ----------
        ax : matplotlib Axes or None, axes to draw on (a new figure when None)
        path : str or Path or None, image file to save the figure to

        Returns
        -------
        matplotlib Axes
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(5, 3))
        x = np.arange(4)
        idx = np.nonzero(self.active)[0]
        wdt = 0.8 / max(1, len(idx))
        for n, k in enumerate(idx):
            vals = np.array([self.Q[k], self.Y[k], self.X[k], self.N[k]]) / 1e3
            ax.bar(x + wdt * n, vals, width=wdt, label=f"point {k + 1} ({self.regions[k]})")
        ax.set_xticks(x + 0.4 - 0.5 * wdt, ["Q", "Y", "X", "N"])
        ax.set_ylabel("force on the wheel [kN]")
        if len(idx):
            ax.legend()
        if path is not None:
            ax.figure.tight_layout()
            ax.figure.savefig(path)
        return ax


@numba.njit(cache=True)
def flange_normal_force_core(out_reg, out):  # pragma: no cover - compiled
    """Normal force of the loaded contact points on the flange part of the wheel profile, per
    wheel (numba; :func:`flange_normal_force` for arrays of any leading shape).

    Parameters
    ----------
    out_reg : ndarray (n_wheels, n_points, OUT), contact-point outputs (O_* indices)
    out : ndarray (n_wheels,), output [N]
    """
    for w in range(out_reg.shape[0]):
        f = 0.0
        for r in range(out_reg.shape[1]):
            if out_reg[w, r, O_ACTIVE] > 0.5 and out_reg[w, r, O_REGION] > 0.5:
                f += out_reg[w, r, O_N]
        out[w] = f


def flange_normal_force(out_reg: np.ndarray) -> np.ndarray:
    """Normal force of the loaded contact points on the flange part of the wheel profile [N].

    Parameters
    ----------
    out_reg : ndarray (..., n_points, OUT), contact-point outputs (O_* indices)

    Returns
    -------
    ndarray (...), summed over the points
    """
    out_reg = np.asarray(out_reg, dtype=float)
    lead = out_reg.shape[:-2]
    flat = np.ascontiguousarray(out_reg.reshape((-1,) + out_reg.shape[-2:]))
    out = np.empty(flat.shape[0])
    flange_normal_force_core(flat, out)
    return out.reshape(lead)


def normal_stiffness(out_reg: np.ndarray) -> np.ndarray:
    """Stiffness of the loaded contact points' normal forces, per wheel [N/m].

    ``K = sum_points k n n^T`` with ``k = df_n/d delta = 1.5 f_n / delta``, the derivative of
    the normal force law (reference paper, eq. 10: ``f_n = K_H delta^1.5 [1 + c delta_dot]``)
    along the normal at a fixed interference rate and contact geometry, and ``n`` the unit
    normal: the change of the force on the wheel is ``-K dx`` for a displacement ``dx`` of the
    wheel. Points cut to zero force (no adhesion) and absent points add nothing. A
    closed form, so a contact point that appears, vanishes or merges with another nearby does
    not spoil it as it does a finite difference (a jump of the force over the difference's
    step).

    Parameters
    ----------
    out_reg : ndarray (..., n_points, OUT), contact-point outputs (O_* indices)

    Returns
    -------
    ndarray (..., 3, 3) [N/m]
    """
    out_reg = np.asarray(out_reg, dtype=float)
    delta = out_reg[..., O_DELTA]
    fn = out_reg[..., O_N]
    act = (out_reg[..., O_ACTIVE] > 0.5) & (delta > 0.0) & (fn > 0.0)
    k = np.where(act, 1.5 * fn / np.where(act, delta, 1.0), 0.0)
    n = out_reg[..., O_NORMAL:O_NORMAL + 3]
    return np.einsum("...p,...pa,...pb->...ab", k, n, n)


def _pack(arrs, width_extra=()):
    n = max(a.shape[0] for a in arrs)
    out = np.zeros((len(arrs), n) + arrs[0].shape[1:])
    for i, a in enumerate(arrs):
        out[i, :a.shape[0]] = a
    return np.ascontiguousarray(out), np.array([a.shape[0] for a in arrs], dtype=np.int64)


def scan_mode(full) -> float:
    """``ctl[0]`` of :func:`evaluate_wheel_core` for ``full``: True (``MODE_SCAN``), False
    (``MODE_LOCAL``) or ``"auto"`` (``MODE_AUTO``)."""
    if isinstance(full, str):
        if full != "auto":
            raise ParameterError(f"full = {full!r} is invalid: must be True, False or 'auto'")
        return float(MODE_AUTO)
    return float(MODE_SCAN if full else MODE_LOCAL)


class WheelRailContact:
    """Contact of all wheels of a vehicle with the rails (numba core, batched).

    Parameters
    ----------
    pairs : sequence of WheelRailPair, one per wheel (e.g. 8: wheelset 1 left,
        wheelset 1 right, ...); identical pair objects are packed once
    model : ContactModel, material and law parameters
    crown_height : float or sequence of float, height of the rail crown point
        above the rail cross-section centre along zeta [m] (per wheel or common)

    Notes
    -----
    Stateful: :attr:`state` (n_wheels, n_points, 2) holds ``(delta_dot_minus, u_w)`` per
    wheel and contact slot (module docstring). :meth:`evaluate` is a *trial* evaluation (call it at every Newton
    iteration; it does not touch the state); :meth:`commit` updates the state
    from the last evaluation and must be called once per accepted step.
    The output arrays returned by :meth:`evaluate` are internal buffers,
    overwritten by the next call.
    """

    def __init__(self, pairs, model: ContactModel | None = None, crown_height=0.0):
        pairs = list(pairs)
        if not pairs:
            raise ParameterError("pairs is invalid: at least one WheelRailPair is required")
        for i, p in enumerate(pairs):
            if not isinstance(p, WheelRailPair):
                raise ParameterError(f"pairs[{i}] is invalid: must be a WheelRailPair, got {type(p).__name__}")
        self.model = ContactModel() if model is None else model
        if not isinstance(self.model, ContactModel):
            raise ParameterError("model is invalid: must be a ContactModel")
        nw = len(pairs)
        uniq, idx = [], []
        for p in pairs:
            for j, q in enumerate(uniq):
                if q.arrays is p.arrays:
                    idx.append(j)
                    break
            else:
                uniq.append(p)
                idx.append(len(uniq) - 1)
        ch = np.broadcast_to(np.asarray(crown_height, dtype=float), (nw,)).copy()
        check_nonnegative("crown_height", ch, "m")
        self.n_wheels = nw
        self.pairs = tuple(pairs)
        FK, nFK = _pack([q.arrays[0] for q in uniq])
        FC, _ = _pack([q.arrays[1] for q in uniq])
        TK, nTK = _pack([q.arrays[2] for q in uniq])
        TC, _ = _pack([q.arrays[3] for q in uniq])
        RK, nRK = _pack([q.arrays[4] for q in uniq])
        RC, _ = _pack([q.arrays[5] for q in uniq])
        RS, nRS = _pack([q.arrays[6] for q in uniq])
        self._static = (
            np.array(idx, dtype=np.int64),
            np.array([p.sign for p in pairs], dtype=float),
            np.array([p.e0 for p in pairs], dtype=float),
            np.array([p.r0 for p in pairs], dtype=float),
            ch,
            np.array([p.n_scan for p in pairs], dtype=np.int64),
            FK, nFK, FC, TK, nTK, TC, RK, nRK, RC, RS, nRS,
        )
        npt = max(int(p.max_points) for p in pairs)
        self.n_points = npt
        self.state = np.zeros((nw, npt, 2))
        self.state[:, :, 1] = np.nan
        self._par = self.model.vector()
        self._ktab = _KALKER_TABLE
        self.ctl = np.array([0.0, LOCAL_HALF_WIDTH])
        self.scan = np.zeros((nw, SCAN_N))
        self._det = np.zeros((nw, npt, NF))
        self._recs = np.zeros((nw, npt, REC))
        self.out_reg = np.zeros((nw, npt, OUT))
        self.out_wheel = np.zeros((nw, 12))

    def core_args(self):
        """Arguments of :func:`evaluate_wheels_core` around the kinematic inputs.

        Returns
        -------
        (static, tail) : tuples; call
            ``evaluate_wheels_core(*static, ws_pos, ws_rot, ws_vel, ws_omega,
            rail_pos, rail_frame, rail_vel, rail_omega, *tail)``
            with ``tail = (state, par, ktab, min_ratio, ctl, scan, det, recs, out_reg,
            out_wheel)``; ``ctl[0]`` selects the full scan (``MODE_SCAN``), the local
            refinement (``MODE_LOCAL``) or the adaptive choice (``MODE_AUTO``).
        """
        tail = (self.state, self._par, self._ktab, float(self.model.min_curvature_ratio),
                self.ctl, self.scan, self._det, self._recs, self.out_reg, self.out_wheel)
        return self._static, tail

    def evaluate(self, ws_pos, ws_rot, ws_vel, ws_omega, rail_pos, rail_frame, rail_vel,
                 rail_omega, full: bool = True):
        """Trial evaluation of all wheels (state untouched).

        Parameters
        ----------
        ws_pos : array (n_wheels, 3), wheelset centre of each wheel's wheelset [m]
        ws_rot : array (n_wheels, 3, 3), wheelset rotation (columns = body axes)
        ws_vel : array (n_wheels, 3), wheelset centre velocity [m/s]
        ws_omega : array (n_wheels, 3), wheelset angular velocity (global) [rad/s]
        rail_pos : array (n_wheels, 3), rail cross-section centre at the wheel [m]
        rail_frame : array (n_wheels, 3, 3), rail frame, columns xi, eta, zeta
        rail_vel : array (n_wheels, 3), rail section velocity [m/s]
        rail_omega : array (n_wheels, 3), rail section angular velocity [rad/s]
        full : bool or "auto", scan the whole wheel profiles (True), refine the points of
            the last evaluation locally (False: later Newton iterates of the same time step),
            or ``"auto"``: scan only the wheels whose pose relative to the rail changed by
            more than allowed since their last scan, refine the others (module docstring)

        Returns
        -------
        out_wheel : ndarray (n_wheels, 12), [F_wheel(3), M_wheel(3) about the
            wheelset centre, F_rail(3), M_rail(3) about the section centre]
        out_reg : ndarray (n_wheels, n_points, OUT), per-point diagnostics (O_* indices)
        """
        nw = self.n_wheels
        args = []
        for name, a, shp in (("ws_pos", ws_pos, (nw, 3)), ("ws_rot", ws_rot, (nw, 3, 3)),
                             ("ws_vel", ws_vel, (nw, 3)), ("ws_omega", ws_omega, (nw, 3)),
                             ("rail_pos", rail_pos, (nw, 3)), ("rail_frame", rail_frame, (nw, 3, 3)),
                             ("rail_vel", rail_vel, (nw, 3)), ("rail_omega", rail_omega, (nw, 3))):
            arr = np.ascontiguousarray(a, dtype=float)
            if arr.shape != shp:
                raise ParameterError(f"{name} has shape {arr.shape}, must be {shp}")
            args.append(arr)
        static, tail = self.core_args()
        self.ctl[0] = scan_mode(full)
        evaluate_wheels_core(*static, *args, *tail)
        return self.out_wheel, self.out_reg

    def commit(self) -> None:
        """Accept the last evaluation: update the state of every contact point."""
        commit_state_core(self.out_reg, self.state)

    def reset_state(self) -> None:
        """Forget the contact history (all points out of contact) and the scan states."""
        self.state[:, :, 0] = 0.0
        self.state[:, :, 1] = np.nan
        self.scan[:] = 0.0

    def result(self, wheel: int) -> WheelContactResult:
        """Result object of one wheel from the last evaluation.

        Parameters
        ----------
        wheel : int, wheel index in [0, n_wheels)
        """
        check_range("wheel", wheel, 0, self.n_wheels - 1)
        return WheelContactResult.from_rows(self.out_wheel[int(wheel)], self.out_reg[int(wheel)])
