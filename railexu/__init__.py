"""railexu: railway vehicle-track interaction on Exudyn with a flexible FE track.

The curated public API is re-exported here; frames, signs and units are
documented once in :mod:`railexu.conventions`.

Layers (each imports only those above it; ``tests/test_import_contract.py`` checks it)::

    geometry, fem            no other layer
    contact, track           geometry, fem
    vehicle (Exudyn)         data, model builder, adapter; never cosim
    cosim (Exudyn)           owns the time step: interfaces, Coupler, run_vehicle, run_case
    analysis, viz, studies   analysis reads run directories, never cosim

``case``, ``channels``, ``results`` and ``rundir`` are shared modules of the use layer.
"""
from __future__ import annotations

# first, before any kernel is defined: numba's cache then sees edits across kernel modules
from . import _kernel_cache  # noqa: F401
from ._validate import ParameterError
from .case import Case, load_case
from .contact import ContactModel, WheelsetGeometry, rail_60e1, read_profile, s1002
from .fem import BeamSection, Newmark, Rayleigh, Structure
from .geometry import Alignment, RailLayout, TrackGeometry
from .results import Results, load_results
from .track import RailModel, TrackModel, TrackParameters
from ._version import __version__


def run_case(case, out_dir=None, progress: bool = True):
    """Run a case file (or :class:`Case`) and write its results; see :func:`railexu.cosim.run_case`.

    Parameters
    ----------
    case : Case, path of a TOML case file, or a bundled case name
    out_dir : path or None, run directory for ``results.npz`` and ``summary.json``
    progress : bool, show a progress bar
    """
    from .cosim import run_case as _run

    return _run(case, out_dir, progress=progress)


__all__ = [
    "ParameterError", "__version__",
    "Alignment", "RailLayout", "TrackGeometry",
    "BeamSection", "Rayleigh", "Structure", "Newmark",
    "TrackParameters", "RailModel", "TrackModel",
    "s1002", "rail_60e1", "read_profile", "WheelsetGeometry", "ContactModel",
    "Case", "load_case", "run_case", "Results", "load_results",
]
