"""railexu.contact: wheel-rail contact (profiles, search, Hertz, Kalker, Polach, forces).

Knows profiles and frames, not Exudyn. The numba cores (``*_core``) and their
field constants stay in their modules; the names below are the public API.
"""
from __future__ import annotations

from . import (analysis, conicity, creep, detection, forces, geometry, hertz, kalker, normal, polach,
               profiles, readers, spline)
from .analysis import (ContactGeometryTable, RollingRadiusDifference, contact_geometry,
                       rolling_radius_difference)
from .conicity import ConicityResult, conicity_tolerance, equivalent_conicity
from .creep import contact_frame, creepages
from .detection import ContactPoint, WheelRailPair, detect
from .forces import ContactModel, WheelContactResult, WheelRailContact, normal_stiffness
from .geometry import WheelsetGeometry, gauge_point_offset, rail_centre_distance
from .hertz import HertzResult, hertz_contact
from .kalker import kalker_coefficients
from .normal import hysteresis_normal_force
from .polach import PolachParameters, polach_forces
from .profiles import Profile, rail_60e1, s1002
from .readers import read_profile, write_profile
from .spline import ProfileSpline

__all__ = [
    "Profile", "s1002", "rail_60e1", "read_profile", "write_profile", "ProfileSpline",
    "WheelsetGeometry", "gauge_point_offset", "rail_centre_distance",
    "WheelRailPair", "ContactPoint", "detect",
    "HertzResult", "hertz_contact", "hysteresis_normal_force", "kalker_coefficients",
    "PolachParameters", "polach_forces", "contact_frame", "creepages",
    "ContactModel", "WheelRailContact", "WheelContactResult", "normal_stiffness",
    "ContactGeometryTable", "contact_geometry", "RollingRadiusDifference", "rolling_radius_difference",
    "equivalent_conicity", "ConicityResult", "conicity_tolerance",
]
