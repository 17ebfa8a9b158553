"""railexu.cosim: the co-simulation layer, which owns the time step.

* :mod:`~railexu.cosim.interfaces`: RailState, RailLoads, RailProvider, ContactEvaluator,
  WheelLayout, StepRecord;
* :mod:`~railexu.cosim.coupler`: the Coupler (the forward-stepping scheme);
* its parts: :mod:`~railexu.cosim.kinematics` (wheel kinematics on the centreline),
  :mod:`~railexu.cosim.drive` (speed drive), :class:`~railexu.cosim.coupler.NewtonRelaxation`,
  :class:`~railexu.cosim.coupler.IterateReuse` (late Newton iterates on the contact's
  linearisation),
  :mod:`~railexu.cosim.recording` (channels, progress), :mod:`~railexu.cosim.monitor`
  (instability), :mod:`~railexu.cosim.frames` (visualisation frames);
* :mod:`~railexu.cosim.flexible`: the FE track as a RailProvider;
  :mod:`~railexu.cosim.shared`: the wheels' contact shared with its background thread;
  :mod:`~railexu.cosim.fused`: the coupler's evaluation of an iterate in one compiled call;
* :mod:`~railexu.cosim.runner`: ``run_vehicle`` / ``make_vehicle``;
  :mod:`~railexu.cosim.run`: ``run_case``.
"""
from __future__ import annotations

from . import coupler, flexible, interfaces, monitor, run, runner
from .coupler import *  # noqa: F401,F403
from .flexible import *  # noqa: F401,F403
from .interfaces import *  # noqa: F401,F403
from .monitor import *  # noqa: F401,F403
from .run import *  # noqa: F401,F403
from .runner import *  # noqa: F401,F403

__all__ = sorted({*coupler.__all__, *flexible.__all__, *interfaces.__all__, *monitor.__all__,
                  *run.__all__, *runner.__all__})
