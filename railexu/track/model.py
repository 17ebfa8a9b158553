"""FE track model: sparse M, C, K on the free dof plus rail interpolation and loading.

Rail interpolation (paper eqs. 12-14 and 16; DESIGN pitfall 7)
--------------------------------------------------------------
A query is a rail side and a centreline arc length ``s``. The element is the
rail element whose end-node stations bracket ``s``; its natural coordinate is
linear in ``s``, ``x = (s - s_1)/(s_2 - s_1)`` in [0, 1] (the rail nodes sit on
planes normal to the centreline at equally spaced stations; the three-node
element's ``xi = 2 x - 1``).

Every rail element kind is tabulated at the four points ``x = 0, 1/3, 2/3, 1``
from the element module's own functions and evaluated with one cubic Lagrange
basis (:func:`railexu.fem.elements.table_basis`); this is exact because all of
them are polynomials of degree <= 3 in ``x``:

* Undeformed geometry: the element's own axis -- the chord with the element
  frame (straight, ``S<n>``), the isoparametric quadratic curve (``C<n>``), or
  the cubic Hermite curve with the nodal tangents (``CE<n>``); frame
  ``xi = dr/dx / |.|``, ``zeta`` = Gram-Schmidt of the interpolated zeta hint,
  ``eta = zeta x xi`` (the frame the curved elements use in their stiffness).
* Displacement and rotation ``[delta; theta] = H(s) q_e`` (eq. 12) with the
  element's own interpolation in global axes: straight -- axial and twist
  linear, bending the Timoshenko interdependent (Friedman-Kosmatka) functions
  (:func:`~railexu.fem.elements.straight_interpolation_global`); C<n> --
  quadratic Lagrange of the nodal displacements and rotations; CE<n> -- the
  element's exact static field (:func:`~railexu.fem.elements.curved2_interpolation`).
* ``r = r_0 + delta`` (eq. 13); ``A = A_theta A_0`` with
  ``A_theta = I + skew(theta)`` (eq. 14, the small-rotation matrix, not
  re-orthonormalised); velocity ``H v_e``, angular velocity ``H v_theta``.
* Loads (eq. 16): a force ``f`` and moment ``n`` at the section centre give
  the nodal generalised forces ``H(s)^T [f; n]``, so the virtual work
  ``f . delta(s) + n . theta(s) = F_nodal . q`` holds exactly.

The batched kernels are numba-compiled; the per-element data sit in one
float table and one int table so a call passes few arrays.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numba
import numpy as np
import scipy.sparse as sp

from .._validate import ParameterError
from ..conventions import side_index
from ..fem.assembly import DofMap, assemble
from ..fem.elements import (TABLE_POINTS, curved2_geometry, curved_geometry, curved_interpolation, euler_bernoulli_batch,
                            shape_functions_3, spring_damper_batch, straight_interpolation_global, table_basis,
                            timoshenko_curved2_batch, timoshenko_curved3_batch,
                            timoshenko_straight_batch)
from ..geometry.layout import TrackGeometry
from .mesh import DEFAULT_RAIL_MODEL, RailModel, TrackMesh, build_mesh
from .parameters import TrackParameters

__all__ = ["TrackModel", "RailSection", "rail_sections_core", "loads_sparse_core"]

# float table layout per rail element: node count, end stations, then at the four
# table points x_j = 0, 1/3, 2/3, 1 the reference position (3), the zeta hint (3)
# and the interpolation H(x_j) (6 x 18, columns beyond the element's dofs zero)
_NN, _S0, _S1 = 0, 1, 2
_R = 3                     # 4 x 3
_Z = _R + 12               # 4 x 3
_H = _Z + 12               # 4 x 6 x 18
_NF = _H + 4 * 108


@dataclass(frozen=True)
class RailSection:
    """State of a rail cross-section centre.

    Attributes
    ----------
    position : (3,) [m]; frame : (3, 3) columns (xi, eta, zeta) (eq. 14, small-rotation update);
    velocity : (3,) [m/s]; omega : (3,) angular velocity [rad/s] (global axes)
    """

    position: np.ndarray
    frame: np.ndarray
    velocity: np.ndarray
    omega: np.ndarray


# ------------------------------------------------------------------ numba kernels
@numba.njit(cache=True)
def _interp(tab, e, s, H, r0, A0):
    """Fill H (6, 18), r0 (3,), A0 (3, 3) for element e at station s; return the node count.

    Every element kind is tabulated at the same four points (its interpolation
    is a polynomial of degree <= 3 in x), so one kernel serves them all with
    the basis of :func:`railexu.fem.elements.table_basis`.
    """
    nn = int(tab[e, _NN])
    x = (s - tab[e, _S0]) / (tab[e, _S1] - tab[e, _S0])
    N = np.empty(4)
    dN = np.empty(4)
    table_basis(x, N, dN)
    t = np.zeros(3)
    z = np.zeros(3)
    for k in range(3):
        r0[k] = 0.0
        for j in range(4):
            r0[k] += N[j] * tab[e, _R + 3 * j + k]
            t[k] += dN[j] * tab[e, _R + 3 * j + k]
            z[k] += N[j] * tab[e, _Z + 3 * j + k]
    nt = np.sqrt(t[0] ** 2 + t[1] ** 2 + t[2] ** 2)
    t /= nt
    dz = z[0] * t[0] + z[1] * t[1] + z[2] * t[2]
    z -= dz * t
    z /= np.sqrt(z[0] ** 2 + z[1] ** 2 + z[2] ** 2)
    for k in range(3):
        A0[k, 0] = t[k]
        A0[k, 2] = z[k]
    A0[0, 1] = z[1] * t[2] - z[2] * t[1]
    A0[1, 1] = z[2] * t[0] - z[0] * t[2]
    A0[2, 1] = z[0] * t[1] - z[1] * t[0]
    nd = 6 * nn
    for i in range(6):
        for c in range(18):
            H[i, c] = 0.0
    for j in range(4):
        off = _H + 108 * j
        for i in range(6):
            for c in range(nd):
                H[i, c] += N[j] * tab[e, off + 18 * i + c]
    return nn


@numba.njit(cache=True)
def _find(side_s0, side_off, side_cnt, side, s):
    lo = side_off[side]
    n = side_cnt[side]
    i = np.searchsorted(side_s0[lo:lo + n], s, side="right") - 1
    if i < 0:
        i = 0
    if i > n - 1:
        i = n - 1
    return lo + i


@numba.njit(cache=True)
def rail_sections_core(tab, dofs, side_s0, side_off, side_cnt, sides, s, u, v, pos, frm, vel,
                       om):
    """Rail cross-section centres at ``(sides[q], s[q])`` in the state ``(u, v)`` (numba; paper
    eqs. 12-14): the kernel of :meth:`TrackModel.rail_sections_batch`.

    Parameters
    ----------
    tab, dofs, side_s0, side_off, side_cnt : the rail interpolation tables of the track
        (:attr:`TrackModel.section_tables`)
    sides : ndarray (k,) int64, 0 left / 1 right
    s : ndarray (k,), centreline arc lengths [m]
    u, v : ndarray (n_free,), displacements [m, rad] and velocities [m/s, rad/s] of the free dof
    pos, frm, vel, om : outputs (k, 3) [m], (k, 3, 3), (k, 3) [m/s], (k, 3) [rad/s]
    """
    H = np.zeros((6, 18))
    r0 = np.zeros(3)
    A0 = np.zeros((3, 3))
    for q in range(s.size):
        e = _find(side_s0, side_off, side_cnt, sides[q], s[q])
        nn = _interp(tab, e, s[q], H, r0, A0)
        nd = 6 * nn
        d = np.zeros(6)
        w = np.zeros(6)
        for j in range(nd):
            g = dofs[e, j]
            uj = u[g]
            vj = v[g]
            for k in range(6):
                d[k] += H[k, j] * uj
                w[k] += H[k, j] * vj
        for k in range(3):
            pos[q, k] = r0[k] + d[k]
            vel[q, k] = w[k]
            om[q, k] = w[3 + k]
        th0, th1, th2 = d[3], d[4], d[5]
        # A = (I + skew(theta)) A0
        for c in range(3):
            a0 = A0[0, c]
            a1 = A0[1, c]
            a2 = A0[2, c]
            frm[q, 0, c] = a0 - th2 * a1 + th1 * a2
            frm[q, 1, c] = a1 + th2 * a0 - th0 * a2
            frm[q, 2, c] = a2 - th1 * a0 + th0 * a1


@numba.njit(cache=True)
def loads_sparse_core(tab, dofs, side_s0, side_off, side_cnt, sides, s, forces, moments, idx,
                      val):
    """Nodal equivalents ``H(s)^T [f; n]`` of section loads (numba; paper eq. 16) as (dof,
    value) pairs: the kernel of :meth:`TrackModel.loads_sparse`; returns their number ``m``
    (the first ``6 nn`` entries per load; repeats are not merged).

    Parameters
    ----------
    tab, dofs, side_s0, side_off, side_cnt : the rail interpolation tables of the track
        (:attr:`TrackModel.section_tables`)
    sides : ndarray (k,) int64, 0 left / 1 right
    s : ndarray (k,), centreline arc lengths [m]
    forces, moments : ndarray (k, 3), global forces [N] and moments [N m] on the sections
    idx, val : outputs (>= 18 k,), free-dof indices and values [N, N m] (the first ``m``)
    """
    H = np.zeros((6, 18))
    r0 = np.zeros(3)
    A0 = np.zeros((3, 3))
    m = 0
    for q in range(s.size):
        e = _find(side_s0, side_off, side_cnt, sides[q], s[q])
        nn = _interp(tab, e, s[q], H, r0, A0)
        for j in range(6 * nn):
            acc = 0.0
            for k in range(3):
                acc += H[k, j] * forces[q, k] + H[3 + k, j] * moments[q, k]
            idx[m] = dofs[e, j]
            val[m] = acc
            m += 1
    return m


# ------------------------------------------------------------------ model
class TrackModel:
    """Finite-element track: constant sparse matrices on the free dof and the rail interface.

    Build with :meth:`TrackModel.build`. Attributes: ``M, C, K`` (csr, free dof,
    [kg], [N s/m], [N/m]), ``n_free``, ``matrix_seconds`` (element matrices +
    assembly [s]), ``mesh_seconds``, ``mesh`` (:class:`TrackMesh`), ``dofmap``
    (:class:`DofMap`), ``geometry``, ``parameters``, ``rail_model``.
    State vectors ``u``, ``v`` passed to the rail methods are on the free dof.
    """

    def __init__(self, mesh: TrackMesh, dofmap: DofMap, M, C, K, matrix_seconds: float,
                 mesh_seconds: float, curved2_table=None):
        self.mesh = mesh
        self.dofmap = dofmap
        self.M, self.C, self.K = M, C, K
        self.n_free = dofmap.n_free
        self.matrix_seconds = matrix_seconds
        self.mesh_seconds = mesh_seconds
        self.geometry = mesh.geometry
        self.parameters = mesh.parameters
        self.rail_model = mesh.rail_model
        self._build_rail_tables(curved2_table)

    # -------------------------------------------------------------- construction
    @classmethod
    def build(cls, geometry: TrackGeometry, parameters: TrackParameters | None = None,
              rail_model=DEFAULT_RAIL_MODEL, s_start: float | None = None,
              s_end: float | None = None) -> "TrackModel":
        """Mesh the track and assemble M, C, K.

        Parameters
        ----------
        geometry : TrackGeometry, alignment and rail layout
        parameters : TrackParameters or None (paper defaults)
        rail_model : RailModel or str, "S<n>", "C1", "C2", "CE<n>" (default CE4)
        s_start, s_end : float or None, first and last sleeper stations [m] (None: alignment ends)
        """
        p = TrackParameters() if parameters is None else parameters
        s_start = geometry.alignment.s_min if s_start is None else float(s_start)
        s_end = geometry.alignment.s_max if s_end is None else float(s_end)
        t0 = time.perf_counter()
        mesh = build_mesh(geometry, p, rail_model, s_start, s_end)
        t1 = time.perf_counter()
        mask = np.zeros((mesh.n_nodes, 6), dtype=bool)
        mask[mesh.fixed_nodes] = True
        dm = DofMap(mesh.n_nodes, fixed=mask)
        X = mesh.nodes
        el = mesh.elements
        groups = {12: [], 18: [], 6: []}   # (dofs, K, M, C)

        def beam(conn, K, M, ray):
            groups[conn.shape[1] * 6].append((dm.element_dofs(conn), K, M, ray.alpha * M + ray.beta * K))

        if "rail_straight" in el:
            c = el["rail_straight"]["conn"]
            K, M = timoshenko_straight_batch(X[c[:, 0]], X[c[:, 1]], el["rail_straight"]["zeta"], p.rail)
            beam(c, K, M, p.rail_damping)
        if "rail_curved" in el:
            c = el["rail_curved"]["conn"]
            K, M = timoshenko_curved3_batch(X[c], el["rail_curved"]["frames"], p.rail)
            beam(c, K, M, p.rail_damping)
        H2 = None
        if "rail_curved2" in el:
            c = el["rail_curved2"]["conn"]
            Fr = el["rail_curved2"]["frames"]
            K, M, H2 = timoshenko_curved2_batch(X[c[:, 0]], X[c[:, 1]], Fr[:, 0], Fr[:, 1], p.rail,
                                                return_table=True)
            beam(c, K, M, p.rail_damping)
        c = el["sleeper"]["conn"]
        K, M = euler_bernoulli_batch(X[c[:, 0]], X[c[:, 1]], el["sleeper"]["zeta"], p.sleeper)
        beam(c, K, M, p.sleeper_damping)
        for name in ("pads", "ballast_below", "ballast_between", "boundary"):
            sd = getattr(p, name)
            c = el[name]["conn"]
            K, C = spring_damper_batch(sd.stiffness, sd.damping, el[name]["frames"])
            groups[12].append((dm.element_dofs(c), K, None, C))
        mn, mv = mesh.masses
        if mn.size:
            Mm = np.zeros((mn.size, 6, 6))
            Mm[:, [0, 1, 2], [0, 1, 2]] = mv[:, None]
            groups[6].append((dm.element_dofs(mn[:, None]), None, Mm, None))
        n = dm.n_free
        Kt = sp.csr_matrix((n, n))
        Mt = sp.csr_matrix((n, n))
        Ct = sp.csr_matrix((n, n))
        for size, items in groups.items():
            if not items:
                continue
            for slot, acc in ((1, "K"), (2, "M"), (3, "C")):
                sel = [it for it in items if it[slot] is not None]
                if not sel:
                    continue
                D = np.concatenate([it[0] for it in sel])
                A = np.concatenate([it[slot] for it in sel])
                Ag = assemble(n, D, A)
                if acc == "K":
                    Kt = Kt + Ag
                elif acc == "M":
                    Mt = Mt + Ag
                else:
                    Ct = Ct + Ag
        t2 = time.perf_counter()
        return cls(mesh, dm, Mt.tocsr(), Ct.tocsr(), Kt.tocsr(), matrix_seconds=t2 - t1,
                   mesh_seconds=t1 - t0, curved2_table=H2)

    def _build_rail_tables(self, curved2_table=None):
        """Tabulate every rail element's reference axis, zeta hint and interpolation
        ``H`` (eq. 12) at the four table points, from the element module's functions."""
        mesh, p = self.mesh, self.parameters
        X = mesh.nodes
        x4 = TABLE_POINTS
        if "rail_straight" in mesh.elements:
            d = mesh.elements["rail_straight"]
            c = d["conn"]
            X1, X2 = X[c[:, 0]], X[c[:, 1]]
            R4 = (1.0 - x4)[None, :, None] * X1[:, None] + x4[None, :, None] * X2[:, None]
            Z4 = np.repeat(d["zeta"][:, None], 4, axis=1)
            H4 = straight_interpolation_global(x4, X1, X2, d["zeta"], p.rail)
            nn = 2
        elif "rail_curved2" in mesh.elements:
            d = mesh.elements["rail_curved2"]
            c = d["conn"]
            Fr = d["frames"]
            R4, _, _ = curved2_geometry(X[c[:, 0]], X[c[:, 1]], Fr[:, 0], Fr[:, 1], x4)
            Z4 = (1.0 - x4)[None, :, None] * Fr[:, None, 0, :, 2] + x4[None, :, None] * Fr[:, None, 1, :, 2]
            if curved2_table is None:
                _, _, curved2_table = timoshenko_curved2_batch(X[c[:, 0]], X[c[:, 1]], Fr[:, 0], Fr[:, 1],
                                                               p.rail, return_table=True)
            H4 = curved2_table
            nn = 2
        else:
            d = mesh.elements["rail_curved"]
            c = d["conn"]
            R4, _, _ = curved_geometry(X[c], d["frames"], 2.0 * x4 - 1.0)
            Nq, _ = shape_functions_3(2.0 * x4 - 1.0)
            Z4 = np.einsum("pi,nik->npk", Nq, d["frames"][:, :, :, 2])
            H4 = np.broadcast_to(curved_interpolation(2.0 * x4 - 1.0), (c.shape[0], 4, 6, 18))
            nn = 3
        ne = c.shape[0]
        tab = np.zeros((ne, _NF))
        tab[:, _NN] = nn
        tab[:, _R:_R + 12] = R4.reshape(ne, 12)
        tab[:, _Z:_Z + 12] = Z4.reshape(ne, 12)
        Hp = np.zeros((ne, 4, 6, 18))
        Hp[..., :6 * nn] = H4
        tab[:, _H:_H + 432] = Hp.reshape(ne, 432)
        tab[:, _S0] = d["s"][:, 0]
        tab[:, _S1] = d["s"][:, -1]
        dofs = np.zeros((ne, 18), dtype=np.int64)
        ed = self.dofmap.element_dofs(c)
        if np.any(ed < 0):
            raise ParameterError("rail nodes must not be constrained")
        dofs[:, :ed.shape[1]] = ed
        side = d["side"]
        order = np.lexsort((tab[:, _S0], side))
        self._tab = np.ascontiguousarray(tab[order])
        self._dofs = np.ascontiguousarray(dofs[order])
        sides_sorted = side[order]
        self._side_cnt = np.array([np.sum(sides_sorted == 0), np.sum(sides_sorted == 1)], dtype=np.int64)
        self._side_off = np.array([0, self._side_cnt[0]], dtype=np.int64)
        self._side_s0 = np.ascontiguousarray(self._tab[:, _S0])
        self.s_lo = float(mesh.rail_s[0])
        self.s_hi = float(mesh.rail_s[-1])

    # -------------------------------------------------------------- rail interface
    def _check_s(self, s):
        if s.size and (s.min() < self.s_lo - 1e-9 or s.max() > self.s_hi + 1e-9):
            bad = s[(s < self.s_lo - 1e-9) | (s > self.s_hi + 1e-9)][0]
            raise ParameterError(f"s = {bad:.6g} is invalid: must lie in [{self.s_lo:.6g}, "
                                 f"{self.s_hi:.6g}] [m] (the FE track)")

    def _state(self, u, v):
        u = np.zeros(self.n_free) if u is None else np.asarray(u, dtype=float)
        v = np.zeros(self.n_free) if v is None else np.asarray(v, dtype=float)
        if u.shape != (self.n_free,) or v.shape != (self.n_free,):
            raise ParameterError(f"u, v shapes {u.shape}, {v.shape} are invalid: must be ({self.n_free},) "
                                 "(free dof)")
        return u, v

    @property
    def section_tables(self) -> tuple:
        """The rail interpolation tables ``(tab, dofs, side_s0, side_off, side_cnt)``, the
        first arguments of :func:`rail_sections_core`."""
        return self._tab, self._dofs, self._side_s0, self._side_off, self._side_cnt

    def rail_sections_batch(self, sides, s, u=None, v=None, check: bool = True):
        """Rail cross-section centres of several queries (numba; paper eqs. 12-14).

        Parameters
        ----------
        sides : array_like of int (k,), 0 = left, 1 = right
        s : array_like (k,), centreline arc lengths [m]
        u, v : (n_free,) arrays or None, displacements [m, rad] and velocities [m/s, rad/s]
        check : bool, validate shapes and ranges (set False in hot loops)

        Returns
        -------
        position (k, 3) [m], frame (k, 3, 3), velocity (k, 3) [m/s], omega (k, 3) [rad/s]
        """
        s = np.ascontiguousarray(s, dtype=float).reshape(-1)
        sides = np.ascontiguousarray(sides, dtype=np.int64).reshape(-1)
        if check:
            u, v = self._state(u, v)
            self._check_s(s)
            if sides.shape != s.shape or np.any((sides < 0) | (sides > 1)):
                raise ParameterError("sides must be 0 (left) or 1 (right), one per s")
        k = s.size
        pos = np.empty((k, 3))
        frm = np.empty((k, 3, 3))
        vel = np.empty((k, 3))
        om = np.empty((k, 3))
        rail_sections_core(*self.section_tables, sides, s, u, v, pos, frm, vel, om)
        return pos, frm, vel, om

    def rail_section(self, side, s: float, u=None, v=None) -> RailSection:
        """Rail cross-section centre at centreline station ``s`` (paper eqs. 12-14).

        Parameters
        ----------
        side : "left" | "right" | 0 | 1
        s : float, centreline arc length [m]
        u, v : (n_free,) arrays or None (zero), displacements and velocities on the free dof
        """
        pos, frm, vel, om = self.rail_sections_batch([side_index(side)], [float(s)], u, v)
        return RailSection(pos[0], frm[0], vel[0], om[0])

    def load_vector(self, side, s: float, force, moment=(0.0, 0.0, 0.0)):
        """Nodal forces equivalent to a force/moment at the rail section centre (eq. 16).

        Parameters
        ----------
        side : "left" | "right" | 0 | 1
        s : float, centreline arc length [m]
        force : (3,) global force [N]; moment : (3,) global moment [N m]

        Returns
        -------
        dof_idx (12,) or (18,) free-dof indices, values (same) [N, N m]
        """
        sd = side_index(side)
        sa = np.array([float(s)])
        self._check_s(sa)
        return self.loads_sparse([sd], sa, np.asarray(force, dtype=float).reshape(1, 3),
                                 np.asarray(moment, dtype=float).reshape(1, 3), check=False)

    def loads_sparse(self, sides, s, forces, moments=None, check: bool = True):
        """Nodal equivalents of several section loads as a few (dof, value) pairs (eq. 16).

        Parameters
        ----------
        sides : (k,) int, 0 left / 1 right; s : (k,) centreline arc lengths [m]
        forces : (k, 3) global forces [N]; moments : (k, 3) global moments [N m] or None
        check : bool, validate ranges (set False in hot loops)

        Returns
        -------
        idx (m,) int free-dof indices (repeats to be summed), values (m,) [N, N m];
        ``m <= 18 k``
        """
        s = np.ascontiguousarray(s, dtype=float).reshape(-1)
        sides = np.ascontiguousarray(sides, dtype=np.int64).reshape(-1)
        forces = np.ascontiguousarray(forces, dtype=float).reshape(-1, 3)
        moments = (np.zeros_like(forces) if moments is None
                   else np.ascontiguousarray(moments, dtype=float).reshape(-1, 3))
        if check:
            self._check_s(s)
        idx = np.empty(18 * s.size, dtype=np.int64)
        val = np.empty(18 * s.size)
        m = loads_sparse_core(self._tab, self._dofs, self._side_s0, self._side_off, self._side_cnt, sides,
                          s, forces, moments, idx, val)
        return idx[:m], val[:m]

    def add_loads_batch(self, f_vec, sides, s, forces, moments=None, check: bool = True) -> None:
        """Add the nodal equivalents of several section loads into ``f_vec`` in place (eq. 16).

        Parameters
        ----------
        f_vec : (n_free,) float array, modified in place [N, N m]
        sides : (k,) int, 0 left / 1 right; s : (k,) centreline arc lengths [m]
        forces : (k, 3) global forces [N]; moments : (k, 3) global moments [N m] or None
        check : bool, validate ranges (set False in hot loops)
        """
        if check and f_vec.shape != (self.n_free,):
            raise ParameterError(f"f_vec shape {f_vec.shape} is invalid: must be ({self.n_free},)")
        idx, val = self.loads_sparse(sides, s, forces, moments, check)
        np.add.at(f_vec, idx, val)

    # -------------------------------------------------------------- post-processing helpers
    def rail_displacements(self, u, side) -> tuple[np.ndarray, np.ndarray]:
        """Nodal rail displacements along the track.

        Parameters
        ----------
        u : (n_free,) displacements [m, rad]; side : "left" | "right" | 0 | 1

        Returns
        -------
        s (nr,) rail node stations [m], d (nr, 6) nodal [ux, uy, uz, rx, ry, rz]
        """
        nodes = self.mesh.rail_nodes[side_index(side)]
        return self.mesh.rail_s.copy(), self.dofmap.expand(u)[6 * nodes[:, None] + np.arange(6)]

    def node_values(self, u, nodes) -> np.ndarray:
        """Global dof values of nodes, (n, 6) (fixed dof = 0).

        Parameters
        ----------
        u : (n_free,) vector; nodes : array_like of int
        """
        return self.dofmap.expand(u)[6 * np.asarray(nodes)[:, None] + np.arange(6)]

    def spring_forces(self, u, group: str) -> np.ndarray:
        """Elastic forces of a spring group in the element frames, (n, 6): k * (u_b - u_a) local.

        Parameters
        ----------
        u : (n_free,) displacements; group : "pads" | "ballast_below" | "ballast_between" | "boundary"
        """
        el = self.mesh.elements[group]
        c, F = el["conn"], el["frames"]
        uf = self.dofmap.expand(u)
        du = uf[6 * c[:, 1, None] + np.arange(6)] - uf[6 * c[:, 0, None] + np.arange(6)]
        loc = np.concatenate([np.einsum("nji,nj->ni", F, du[:, :3]),
                              np.einsum("nji,nj->ni", F, du[:, 3:])], axis=1)
        return loc * getattr(self.parameters, group).stiffness[None, :]

    def __repr__(self) -> str:
        return (f"TrackModel({self.rail_model.name}, s {self.s_lo:g}..{self.s_hi:g} m, "
                f"n_free={self.n_free})")
