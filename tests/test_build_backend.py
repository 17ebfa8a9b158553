"""The build backend's wheel edit (numba's cache added to a wheel): the RECORD checked here
against the archive itself, with the digest of PEP 376 / PEP 427 computed in the test."""
import base64
import csv
import hashlib
import importlib.util
import io
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _backend():
    spec = importlib.util.spec_from_file_location("railexu_build",
                                                  ROOT / "buildsys" / "railexu_build.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _wheel(path):
    files = {"pk/__init__.py": b"x = 1\n",
             "pk-0.1.dist-info/METADATA": b"Metadata-Version: 2.1\nName: pk\nVersion: 0.1\n",
             "pk-0.1.dist-info/WHEEL": b"Wheel-Version: 1.0\nRoot-Is-Purelib: true\n"}
    rows = []
    for n, b in files.items():
        h = base64.urlsafe_b64encode(hashlib.sha256(b).digest()).decode().rstrip("=")
        rows.append(f"{n},sha256={h},{len(b)}")
    rows.append("pk-0.1.dist-info/RECORD,,")
    with zipfile.ZipFile(path, "w") as z:
        for n, b in files.items():
            z.writestr(n, b)
        z.writestr("pk-0.1.dist-info/RECORD", "\n".join(rows) + "\n")
    return path


def test_added_files_are_in_the_wheel_and_its_record(tmp_path):
    be = _backend()
    whl = _wheel(tmp_path / "pk-0.1-py3-none-any.whl")
    new = {"pk/__pycache__/k.f-3.py311.nbi": b"\x80index" * 7,
           "pk/__pycache__/k.f-3.py311.1.nbc": bytes(range(256)) * 3}
    be.add_files_to_wheel(str(whl), new)
    with zipfile.ZipFile(whl) as z:
        names = z.namelist()
        rows = list(csv.reader(io.StringIO(z.read("pk-0.1.dist-info/RECORD").decode())))
        listed = {r[0]: r for r in rows}
        assert sorted(listed) == sorted(names)               # every file listed, once
        assert len(rows) == len(names)
        for n in names:
            path, digest, size = listed[n]
            if n.endswith("RECORD"):
                assert digest == "" and size == ""
                continue
            data = z.read(n)
            want = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).decode().rstrip("=")
            assert digest == "sha256=" + want and int(size) == len(data)
        for n, b in new.items():
            assert z.read(n) == b
        assert z.read("pk/__init__.py") == b"x = 1\n"


def test_a_file_already_in_the_wheel_is_an_error(tmp_path):
    be = _backend()
    whl = _wheel(tmp_path / "pk-0.1-py3-none-any.whl")
    with pytest.raises(ValueError, match="already holds"):
        be.add_files_to_wheel(str(whl), {"pk/__init__.py": b""})


@pytest.mark.parametrize("value, expected", [("0", False), ("1", True), ("off", False)])
def test_the_precompile_switch(monkeypatch, value, expected):
    be = _backend()
    monkeypatch.setenv(be.PRECOMPILE_ENV, value)
    assert be._precompile() is expected
    # setuptools' own requirements stubbed (they need the setuptools of an isolated build)
    monkeypatch.setattr(be._setuptools, "get_requires_for_build_wheel", lambda cs=None: ["wheel"])
    req = be.get_requires_for_build_wheel()
    assert req[0] == "wheel"
    assert any(r.startswith("numba") for r in req) is expected


def test_a_bad_precompile_switch_is_an_error(monkeypatch):
    be = _backend()
    monkeypatch.setenv(be.PRECOMPILE_ENV, "maybe")
    with pytest.raises(ValueError, match="RAILEXU_PRECOMPILE='maybe'"):
        be._precompile()
