"""railexu.vehicle: the coach (any number of bogies and wheelsets, or a train of coaches) on
Exudyn: its data, its model builder and the thin adapter that installs the Exudyn user
functions. The co-simulation step and the run loop are :mod:`railexu.cosim`'s.

Public API
----------
* :class:`VehicleParameters` (``default()``, ``from_toml``, ``with_overrides``),
  :class:`TrainParameters`
* :func:`build_vehicle` -> :class:`VehicleModel` (Exudyn system)
* :class:`ExudynVehicleAdapter` (PreNewtonResidual, PostNewton, PreStep -> a coupler)
* :class:`ContactJacobian` (the contact's stiffness and damping in Exudyn's Newton Jacobian,
  physics unchanged)
* :class:`RigidRails` (the design centreline is :mod:`railexu.geometry.centreline`'s)
* :func:`suspension_frequencies`, :func:`curving_offsets`, :func:`solver_settings`
* :func:`default_wheel_contact` (railexu.contact S1002/60E1, two wheels per wheelset)
"""
from .parameters import TrainParameters, VehicleParameters, manchester_scaled
from .model import VehicleModel, build_vehicle
from .rigid import RigidRails
from .adapter import ExudynVehicleAdapter
from .jacobian import ContactJacobian
from .contact_adapter import RailexuWheelContact, default_wheel_contact
from .run import curving_offsets, solver_settings, suspension_frequencies

__all__ = [
    "VehicleParameters", "TrainParameters", "manchester_scaled", "VehicleModel",
    "build_vehicle", "RigidRails", "ExudynVehicleAdapter", "ContactJacobian",
    "RailexuWheelContact", "default_wheel_contact", "curving_offsets", "solver_settings",
    "suspension_frequencies",
]
