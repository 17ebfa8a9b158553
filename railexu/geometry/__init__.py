"""railexu.geometry: design centreline (curvature, cant, grade) and rail geometry."""
from .alignment import Alignment, case_study_alignment, roll_frames
from .centreline import CentrelineData
from .rotations import matrix_to_rotvec, rotvec_to_matrix
from .layout import CROWN_HEIGHT_60E1, GAUGE_TO_CROWN_60E1, RailLayout, TrackGeometry, gauge_to_crown_60e1

__all__ = ["Alignment", "CentrelineData", "case_study_alignment", "roll_frames", "RailLayout",
           "TrackGeometry", "GAUGE_TO_CROWN_60E1", "gauge_to_crown_60e1", "CROWN_HEIGHT_60E1",
           "rotvec_to_matrix", "matrix_to_rotvec"]
