"""The package as a user installs it: from a wheel, used from outside the checkout.

Reference: the wheel format (PEP 427) and the project's own promise that ``railexu cases``
and ``railexu run <bundled case>`` work from any installation, not only an editable one.
The wheel is built from this checkout and unpacked with ``pip install --no-deps --target``
into a temporary folder; the commands run with the working directory outside the
checkout, so that neither ``cases/`` nor the source tree can be found by accident.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import railexu

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(site folder, wheel path): the wheel of this checkout installed without dependencies.

    With ``RAILEXU_WHEEL_DIR`` set, the wheel is built into that (empty) folder and kept there
    (the CI installs this wheel into a fresh environment afterwards instead of building it
    again)."""
    tmp = tmp_path_factory.mktemp("wheel")
    dist = Path(os.environ.get("RAILEXU_WHEEL_DIR") or tmp / "dist")
    if list(dist.glob("railexu-*.whl")):
        pytest.fail(f"RAILEXU_WHEEL_DIR = {dist} already holds a wheel: it must be empty")
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dist),
                        str(REPO)], capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        pytest.fail(f"pip wheel failed:\n{r.stdout}\n{r.stderr}")
    (whl,) = dist.glob("railexu-*.whl")
    site = tmp / "site"
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site),
                        str(whl)], capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        pytest.fail(f"pip install --target failed:\n{r.stdout}\n{r.stderr}")
    return site, whl


def _railexu(site: Path, cwd: Path, *args, timeout=600):
    env = dict(os.environ, PYTHONPATH=str(site), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "railexu", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)


def test_wheel_ships_cases_and_data(installed):
    """The wheel holds every bundled case and the vehicle data set, and its version is the
    package's one version."""
    site, whl = installed
    names = zipfile.ZipFile(whl).namelist()
    cases = sorted(Path(n).name for n in names if n.startswith("railexu/cases/") and n.endswith(".toml"))
    assert cases == sorted(p.name for p in (REPO / "railexu" / "cases").glob("*.toml"))
    assert {"paper_C1.toml", "paper_S2.toml", "paper_S6.toml", "smoke.toml"} <= set(cases)
    assert "railexu/vehicle/data/passenger_coach.toml" in names
    assert f"railexu-{railexu.__version__}-" in whl.name


def test_installed_cases_version_and_smoke_run(installed, tmp_path):
    """From the installed wheel, outside the checkout: ``railexu --version``, ``railexu cases``
    (lists the paper's cases) and a shortened run of the bundled smoke case (completes and
    writes a summary whose case file lies inside the installed package)."""
    site, _ = installed
    r = _railexu(site, tmp_path, "--version")
    assert r.returncode == 0 and r.stdout.strip().splitlines()[-1] == f"railexu {railexu.__version__}"
    r = _railexu(site, tmp_path, "cases")
    assert r.returncode == 0, r.stderr
    for n in ("paper_C1", "paper_S2", "paper_S6", "smoke"):
        assert n in r.stdout
    r = _railexu(site, tmp_path, "run", "smoke", "--set", "run.s_end=1.0", "--out", "smoke", "--quiet")
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "smoke" / "summary.json").read_text())
    assert s["status"] == "completed"
    assert Path(s["case_file"]).resolve().is_relative_to(site.resolve())


def test_wheel_carries_the_compiled_kernels(installed, tmp_path, monkeypatch):
    """The wheel carries numba's cache of the kernels (compiled at the build on this machine):
    from the installed wheel, runs on the flexible and the rigid track, with straight rail
    elements and with a train, and ``railexu compile`` (the short runs that call every kernel
    of a run) compile nothing. Reference: numba's compilation events (the notice of
    ``railexu.cosim.recording.CompileNotice``, tested against numba itself)."""
    site, whl = installed
    names = zipfile.ZipFile(whl).namelist()
    for kernel in ("contact/__pycache__/forces.evaluate_wheels_core-",
                   "fem/__pycache__/solvers._ldl_finish_core-"):
        assert any(n.startswith("railexu/" + kernel) and n.endswith(".nbi") for n in names), kernel
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)    # numba's cache in the package
    for case, *sets in (("smoke", "run.s_end=0.5"),
                        ("smoke", "run.s_end=0.5", "track.flexible=false"),   # rigid rails
                        ("paper_S2", "run.s_begin=-10", "run.s_end=-9.5"),
                        ("train2_straight", "run.s_end=0.5")):
        args = [a for kv in sets for a in ("--set", kv)]
        r = _railexu(site, tmp_path, "run", case, *args, "--out", "run")
        assert r.returncode == 0, r.stderr
        assert "compiling the numba kernels" not in r.stderr, (case, sets, r.stderr[-2000:])
    r = _railexu(site, tmp_path, "compile")
    assert r.returncode == 0, r.stderr
    assert "every kernel loaded from the cache" in r.stdout, r.stderr[-2000:]
