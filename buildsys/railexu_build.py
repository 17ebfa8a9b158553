"""PEP 517 build backend of railexu: setuptools', with numba's kernels compiled into the wheel.

A wheel built by this backend carries numba's on-disk cache of railexu's kernels
(``railexu/**/__pycache__/*.nbi, *.nbc``), compiled at the build by ``railexu compile`` (the
short runs of :data:`railexu.cosim.run.KERNEL_RUNS`) in the wheel's own files. The first run
after installing the wheel then loads the kernels instead of compiling them (about 35 s on a
2-core machine). numba's cache is valid for the CPU model, the Python version and the numba
version it was compiled with (numba's own checks); elsewhere numba compiles the kernels on
the first run, as without the cache. ``pip install .`` and an installation from the sdist
build the wheel on the machine they install on, so its kernels fit that machine.

The build then needs railexu's run-time dependencies (``get_requires_for_build_wheel`` asks
for them) and about a minute more. ``RAILEXU_PRECOMPILE=0`` builds the wheel without the
kernels (and without those build requirements). Editable installs and the sdist are
setuptools' own.
"""
from __future__ import annotations

import base64
import csv
import hashlib
import io
import os
import subprocess
import sys
import tempfile
import zipfile

from setuptools import build_meta as _setuptools
from setuptools.build_meta import (  # noqa: F401  (the hooks this backend does not change)
    build_editable, build_sdist, get_requires_for_build_editable, get_requires_for_build_sdist,
    prepare_metadata_for_build_editable, prepare_metadata_for_build_wheel)

__all__ = ["build_wheel", "build_sdist", "build_editable", "get_requires_for_build_wheel",
           "get_requires_for_build_sdist", "get_requires_for_build_editable",
           "prepare_metadata_for_build_wheel", "prepare_metadata_for_build_editable",
           "add_files_to_wheel", "PRECOMPILE_ENV", "CACHE_SUFFIXES"]

#: environment variable: "0" builds the wheel without the compiled kernels, "1" (default) with
PRECOMPILE_ENV = "RAILEXU_PRECOMPILE"
#: numba's cache files (index, data)
CACHE_SUFFIXES = (".nbi", ".nbc")

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _precompile() -> bool:
    value = os.environ.get(PRECOMPILE_ENV, "1").strip().lower()
    if value in ("1", "true", "yes", "on"):
        return True
    if value in ("0", "false", "no", "off"):
        return False
    raise ValueError(f"{PRECOMPILE_ENV}={value!r}: expected 1 (compile the kernels into the "
                     f"wheel) or 0 (do not)")


def _runtime_requirements() -> list[str]:
    import tomllib

    with open(os.path.join(_ROOT, "pyproject.toml"), "rb") as f:
        return list(tomllib.load(f)["project"]["dependencies"])


def get_requires_for_build_wheel(config_settings=None):
    """setuptools' requirements, and with the kernels compiled into the wheel railexu's
    run-time dependencies (the compilation runs railexu)."""
    req = list(_setuptools.get_requires_for_build_wheel(config_settings))
    return req + (_runtime_requirements() if _precompile() else [])


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    """setuptools' wheel, with numba's cache of the kernels added (see the module docstring)."""
    name = _setuptools.build_wheel(wheel_directory, config_settings, metadata_directory)
    if _precompile():
        _add_kernel_cache(os.path.join(wheel_directory, name))
    return name


def _add_kernel_cache(wheel: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        with zipfile.ZipFile(wheel) as z:
            z.extractall(tmp)
        env = dict(os.environ)
        env.pop("NUMBA_CACHE_DIR", None)      # numba's cache next to the wheel's files
        env.pop("NUMBA_DISABLE_JIT", None)
        env["PYTHONPATH"] = tmp + os.pathsep + env.get("PYTHONPATH", "")
        env.setdefault("MPLBACKEND", "Agg")
        env.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
        script = ("import os, sys, railexu\n"
                  "root = os.path.realpath(sys.argv[1])\n"
                  "here = os.path.realpath(os.path.dirname(railexu.__file__))\n"
                  "assert here.startswith(root + os.sep), (here, root)\n"
                  "from railexu.cli import main\n"
                  "sys.exit(main(['compile']))\n")
        done = subprocess.run([sys.executable, "-c", script, tmp], cwd=tmp, env=env)
        if done.returncode != 0:
            raise RuntimeError(f"railexu's kernels could not be compiled into the wheel (exit "
                               f"status {done.returncode}, see above); {PRECOMPILE_ENV}=0 "
                               f"builds the wheel without them")
        files = {}
        for d, _, names in os.walk(os.path.join(tmp, "railexu")):
            for n in sorted(names):
                if n.endswith(CACHE_SUFFIXES):
                    path = os.path.join(d, n)
                    with open(path, "rb") as f:
                        files[os.path.relpath(path, tmp).replace(os.sep, "/")] = f.read()
        if not files:
            raise RuntimeError("railexu compile wrote no numba cache into the wheel's files")
        add_files_to_wheel(wheel, files)


def _record_hash(data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=")
    return "sha256=" + digest.decode("ascii")


def add_files_to_wheel(wheel: str, files: dict[str, bytes]) -> None:
    """Add files to a wheel, in place, and list them in its ``RECORD`` (PEP 376 / PEP 427:
    path, ``sha256=`` urlsafe base64 digest without padding, size in bytes).

    Parameters
    ----------
    wheel : str, path of the ``.whl`` file
    files : dict, archive name (``/``-separated, relative to the wheel's root) -> content
    """
    with zipfile.ZipFile(wheel) as z:
        infos = z.infolist()
        contents = {i.filename: z.read(i) for i in infos}
    records = [n for n in contents if n.endswith(".dist-info/RECORD")]
    if len(records) != 1:
        raise ValueError(f"{wheel}: expected one .dist-info/RECORD, found {records}")
    record = records[0]
    clash = sorted(set(files) & set(contents))
    if clash:
        raise ValueError(f"{wheel}: already holds {clash[:3]}")
    rows = [r for r in csv.reader(io.StringIO(contents[record].decode("utf-8"))) if r and r[0] != record]
    rows += [[n, _record_hash(b), str(len(b))] for n, b in sorted(files.items())]
    rows.append([record, "", ""])
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerows(rows)
    tmp = wheel + ".part"
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for info in infos:
            if info.filename != record:
                z.writestr(info, contents[info.filename])
        for n, b in sorted(files.items()):
            z.writestr(n, b)
        z.writestr(record, out.getvalue())
    os.replace(tmp, wheel)
