"""The coupler's evaluation of an iterate in one compiled call (railexu.cosim.fused).

Reference: the same evaluation made one part at a time (the vehicle's wheelset states, the
wheel kinematics, the flexible rails' sections, the contact, the relaxation), each part a
kernel validated in its own tests (the kinematics and projection against closed forms, the
rail interpolation against the beam's shape functions, the contact against closed forms and
an exact contact solver). The fused call must give the same bits, on Newton iterates with
full scans, local refinements and relaxed loads, with the contact shared with the track's
background thread and without.
"""
from __future__ import annotations

import numpy as np
import pytest

from railexu.cosim.coupler import Coupler
from railexu.cosim.flexible import FlexibleRails
from railexu.cosim.interfaces import WheelLayout
from railexu.cosim.irregular import IrregularRails
from railexu.cosim.shared import SharedWheelContact
from railexu.geometry.defects import DippedJoint
from railexu.geometry import Alignment, RailLayout, TrackGeometry
from railexu.track import TrackModel, TrackParameters
from railexu.vehicle.adapter import applied_loads_core, wheelset_states_core
from railexu.vehicle.contact_adapter import default_wheel_contact
from railexu.vehicle.parameters import VehicleParameters

S_WS = np.array([30.5, 28.0, 22.5, 20.0])    # wheelset arc lengths [m], leading first
SPEED = 30.0                                  # [m/s]


class RotVecVehicle:
    """Four free wheelsets as ``NodeRigidBodyRotVecLG`` coordinates (``x = ref + q``,
    rotation vector ``ref + q``, body-fixed angular velocity in ``q_t``). With ``loads``, the
    applied loads of the Exudyn adapter with a contact Jacobian (``applied_loads_core`` on
    connector arrays of seed 5), computed by the vehicle (``write_loads``) or, offered as
    ``load_args``, in the fused call (``write_applied``)."""

    def __init__(self, ref, compiled: bool, loads: bool = False):
        n = ref.shape[0]
        self.loads = loads
        self.gen = self.torque = None
        self.n_write_loads = 0
        if loads:
            rng = np.random.default_rng(5)
            self._base = rng.normal(size=6 * (n + 1)) * 1e3
            self._gen = np.zeros(6 * (n + 1))
            self._torque = np.zeros((n, 3))
            self._jac = (rng.normal(size=(n, 3, 3)), rng.normal(size=(n, 6, 6)) * 1e7,
                         rng.normal(size=(n, 6, 6)) * 1e4, rng.normal(size=(n, 3)))
            self._corr = np.zeros((n, 6))
            self._keep = np.zeros((n, 6))
            if compiled:
                self.load_args = (self._base, self._gen, self._torque, *self._jac, self._corr,
                                  self._keep)
        self.idx = 6 * np.arange(n, dtype=np.int64)
        self.ref = np.ascontiguousarray(ref)
        self.ws_pos = np.zeros((n, 3))
        self.ws_rot = np.zeros((n, 3, 3))
        self.ws_vel = np.zeros((n, 3))
        self.ws_omega = np.zeros((n, 3))
        self.state_args = ((self.idx, self.ref, self.ws_pos, self.ws_rot, self.ws_vel,
                            self.ws_omega) if compiled else None)
        self.F = None

    def wheelset_states(self, q, qt):
        wheelset_states_core(q, qt, self.idx, self.ref, self.ws_pos, self.ws_rot, self.ws_vel,
                             self.ws_omega)
        return self.ws_pos, self.ws_rot, self.ws_vel, self.ws_omega

    def write_loads(self, F, drive=None):
        self.n_write_loads += 1
        if not self.loads:
            self.F = F.copy()
            return
        applied_loads_core(self._base, F, np.zeros(3) if drive is None else drive, self._gen,
                           self._torque, *self._jac, self.ws_pos, self.ws_rot, self.ws_vel,
                           self.ws_omega, self._corr)
        self.F = F[:, 0:6].copy()
        self.gen, self.torque = self._gen.copy(), self._torque.copy()

    def write_applied(self, drive=None):
        self.F = self._keep.copy()
        self.gen, self.torque = self._gen.copy(), self._torque.copy()


@pytest.fixture(scope="module")
def setting():
    p = TrackParameters()
    geo = TrackGeometry(Alignment.straight(0.0, 60.0), RailLayout.iberian())
    return geo, TrackModel.build(geo, p, "S2", 0.0, 60.0)


def _rails(setting, background: bool):
    geo, model = setting
    rails = FlexibleRails(model, 2e-4, background=background)
    sides = np.tile([0, 1], 4)
    s = np.repeat(S_WS, 2)
    rails.static_equilibrium(sides, s, np.tile([0.0, 0.0, -72950.0], (8, 1)), np.zeros((8, 3)))
    return rails


def _reference(geo, rails, r0):
    """Reference coordinates of the wheelsets about 0.05 mm into the rails."""
    rp, rf, _, _ = rails.sections(np.tile([0, 1], 4), np.repeat(S_WS, 2))
    crown = rp + geo.layout.crown_height * rf[:, :, 2]
    ref = np.zeros((4, 6))
    ref[:, 0] = S_WS
    ref[:, 2] = 0.5 * (crown[0::2, 2] + crown[1::2, 2]) + r0 - 5e-5
    return ref


@pytest.mark.parametrize("background, loads, late", [(False, False, False), (True, False, False),
                                                     (True, True, False), (True, True, True)])
def test_fused_evaluation_equals_the_parts_one_by_one(setting, background, loads, late):
    """... and with ``loads``, the vehicle's applied loads computed in the same call; with
    ``late``, the vehicle's thread gives up on the other thread's wheels at once
    (``max_spin = 0``), so that evaluations complete outside the compiled call and the
    vehicle computes their loads itself (its ``write_loads``)."""
    geo, model = setting
    p = VehicleParameters.default()
    r0 = p.geometry.wheel_radius
    rails = _rails(setting, background)
    try:
        ref = _reference(geo, rails, r0)
        base_f = default_wheel_contact(geo, p, n_wheelsets=4)
        base_g = default_wheel_contact(geo, p, n_wheelsets=4)
        c_f = (SharedWheelContact.sharing(base_f, rails) if background
               else SharedWheelContact.alone(base_f))
        c_g = SharedWheelContact.alone(base_g)
        if late:
            c_f.max_spin = 0
        cl = geo.alignment.kernel_data
        lay = WheelLayout(4)
        fused = Coupler(rails, c_f, cl, lay, S_WS, 2e-4, drive=None, limits=None)
        parts = Coupler(rails, c_g, cl, lay, S_WS, 2e-4, drive=None, limits=None)
        v_f = RotVecVehicle(ref, compiled=True, loads=loads)
        v_g = RotVecVehicle(ref, compiled=False, loads=loads)
        rng = np.random.default_rng(11)
        qt = np.zeros(24)
        qt[0::6] = SPEED
        qt[4::6] = SPEED / r0
        n_loaded = 0
        for step in range(40):
            for it, relax in enumerate((1.0, 1.0, 0.5, 0.25)):
                q = np.zeros(24)
                q[1::6] = rng.uniform(-3e-3, 3e-3, 4)              # lateral [m]
                q[2::6] = rng.uniform(-4e-5, 4e-5, 4)              # vertical [m]
                q[5::6] = rng.uniform(-3e-3, 3e-3, 4)              # yaw [rad]
                q[0::6] = SPEED * 2e-4 * step
                qq = qt.copy()
                qq[1::6] = rng.uniform(-0.05, 0.05, 4)
                for coup, veh in ((fused, v_f), (parts, v_g)):
                    coup.evaluate(veh, q, qq, 2e-4 * step, relax=relax, full=(it == 0))
                assert fused.out_wheel.tobytes() == parts.out_wheel.tobytes(), (step, it)
                assert fused.qyx.tobytes() == parts.qyx.tobytes(), (step, it)
                assert np.array_equal(fused.n_active, parts.n_active)
                assert v_f.F.tobytes() == v_g.F.tobytes()
                if loads:
                    assert v_f.gen.tobytes() == v_g.gen.tobytes()
                    assert v_f.torque.tobytes() == v_g.torque.tobytes()
                    assert np.any(v_f.torque != 0.0) and fused._fused.has_loads
                for a, b in zip(fused.rail_state, parts.rail_state):
                    assert np.asarray(a).tobytes() == np.asarray(b).tobytes()
                for name in ("s_ws", "s_wheel", "y_ws", "aoa", "wheel_pos"):
                    assert (getattr(fused.kin, name).tobytes()
                            == getattr(parts.kin, name).tobytes()), name
                assert c_f.c.out_reg.tobytes() == c_g.c.out_reg.tobytes()
                n_loaded = max(n_loaded, int(np.count_nonzero(fused.out_wheel[:, 2])))
            for c in (c_f, c_g):
                c.commit()
            rails.advance(2e-4 * (step + 1), fused.last_rail_loads(2e-4 * (step + 1)))
        assert fused._fused is not None and parts._fused is None   # the two paths ran
        if loads and not late:
            assert v_f.n_write_loads == 0
        assert n_loaded >= 6                                        # loaded wheels compared
        assert c_f.n_wheels_total == 8 * 40 * 4
        if background:
            assert c_f.n_wheels_here <= c_f.n_wheels_total
        if late and v_f.n_write_loads == 0:
            # which evaluations come late depends on the scheduling of the two threads: 34-74
            # of the 160 on an idle 2-core machine, none when other processes hold the cores
            pytest.skip("the background thread never came late: the vehicle's path of the "
                        "loads was not taken (the results above are bit-identical)")
    finally:
        rails.close()


def test_parts_without_a_compiled_form_are_evaluated_one_by_one(setting):
    """A contact without the shared job (a plain contact adapter) or rails that wrap the
    flexible rails (irregular rails with a dipped joint) leave the coupler on the evaluation
    part by part, on the rails' own sections."""
    geo, model = setting
    p = VehicleParameters.default()
    rails = _rails(setting, False)
    ref = _reference(geo, rails, p.geometry.wheel_radius)
    coup = Coupler(rails, default_wheel_contact(geo, p, n_wheelsets=4),
                   geo.alignment.kernel_data, WheelLayout(4), S_WS, 2e-4, drive=None,
                   limits=None)
    veh = RotVecVehicle(ref, compiled=True)
    qt = np.zeros(24)
    qt[0::6] = SPEED
    coup.evaluate(veh, np.zeros(24), qt, 0.0)
    assert coup._fused is None
    assert np.count_nonzero(coup.out_wheel[:, 2]) == 8
    # irregular rails forward the flexible rails' attributes, but their sections differ
    irr = IrregularRails(rails, defects=[DippedJoint(s0=28.0, total_angle=0.02, length=1.0)])
    plain = SharedWheelContact.alone(default_wheel_contact(geo, p, n_wheelsets=4))
    coup = Coupler(irr, plain, geo.alignment.kernel_data, WheelLayout(4), S_WS, 2e-4,
                   drive=None, limits=None)
    coup.evaluate(veh, np.zeros(24), qt, 0.0)
    assert coup._fused is None
    sides = np.tile([0, 1], 4)
    sec = irr.sections(sides, coup.kin.s_wheel)
    assert np.asarray(coup.rail_state[0]).tobytes() == sec[0].tobytes()
    dip = rails.sections(sides, coup.kin.s_wheel)[0][:, 2] - sec[0][:, 2]
    assert dip[2:4].min() > 2e-3                     # the wheels of wheelset 2 in the dip
