"""numba's on-disk cache sees an edit of a kernel module that another module's kernel calls.

Brute force: a two-module package written here (``a.f`` calls ``b.g``), run in fresh
processes; ``b.py`` is edited between runs and ``f``'s result must follow it, while an
unedited tree still loads ``f`` from the cache.
"""
import os
import subprocess
import sys
import textwrap

import pytest

import railexu  # noqa: F401  (installs the locators)
from railexu import _kernel_cache

RUN = textwrap.dedent("""
    import sys
    import railexu._kernel_cache as kc
    if sys.argv[1] == "1":
        kc.register_root(sys.argv[2])
    sys.path.insert(0, sys.argv[3])
    from pk.a import f
    print(f(), sum(f.stats.cache_hits.values()), sum(f.stats.cache_misses.values()))
""")


def _package(tmp_path):
    pk = tmp_path / "src" / "pk"
    pk.mkdir(parents=True)
    (pk / "__init__.py").write_text("")
    (pk / "a.py").write_text("import numba\nfrom .b import g\n\n\n@numba.njit(cache=True)\n"
                             "def f():\n    return g() + 10\n")
    (pk / "b.py").write_text("import numba\n\n\n@numba.njit(cache=True)\ndef g():\n"
                             "    return 1\n")
    return pk


def _run(tmp_path, pk, register: bool, env):
    script = tmp_path / "run.py"
    script.write_text(RUN)
    out = subprocess.run([sys.executable, str(script), "1" if register else "0", str(pk),
                          str(pk.parent)], capture_output=True, text=True, env=env, check=True)
    value, hits, misses = (int(x) for x in out.stdout.split()[-3:])
    return value, hits, misses


@pytest.mark.parametrize("cache_dir", [False, True], ids=["in_tree", "NUMBA_CACHE_DIR"])
def test_edit_of_a_callee_module_recompiles_the_caller(tmp_path, cache_dir):
    env = dict(os.environ)
    env.pop("NUMBA_CACHE_DIR", None)
    if cache_dir:
        env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba_cache")
    pk = _package(tmp_path)
    assert _run(tmp_path, pk, True, env) == (11, 0, 1)      # compiled
    assert _run(tmp_path, pk, True, env) == (11, 1, 0)      # loaded from the cache
    (pk / "b.py").write_text((pk / "b.py").read_text().replace("return 1", "return 2"))
    assert _run(tmp_path, pk, True, env) == (12, 0, 1)      # the edit seen: compiled again
    assert _run(tmp_path, pk, True, env) == (12, 1, 0)      # and cached again


def test_railexu_kernels_use_the_kernel_set_locator():
    from railexu.contact import forces, spline

    assert _kernel_cache.install()
    for disp in (forces.evaluate_wheels_core, spline.spline_eval):
        assert type(disp._cache._impl.locator).__name__.startswith("KernelSet")


def test_digest_follows_kernel_modules_only(tmp_path):
    pk = _package(tmp_path)
    d0 = _kernel_cache.kernel_sources_digest(str(pk))
    (pk / "notes.py").write_text("x = 1\n")                  # no kernel in it
    _kernel_cache._files_below.cache_clear()                 # the file list is kept per process
    assert _kernel_cache.kernel_sources_digest(str(pk)) == d0
    (pk / "b.py").write_text((pk / "b.py").read_text() + "\n# edited\n")
    assert _kernel_cache.kernel_sources_digest(str(pk)) != d0


def test_a_copy_of_the_package_with_its_cache_loads_it(tmp_path):
    # what an installed wheel with its compiled kernels is: the same files, elsewhere, with
    # other modification times
    import shutil
    import time

    env = dict(os.environ)
    env.pop("NUMBA_CACHE_DIR", None)
    pk = _package(tmp_path / "built")
    assert _run(tmp_path, pk, True, env) == (11, 0, 1)      # compiled next to the sources
    assert list((pk / "__pycache__").glob("a.f-*.nbi"))
    time.sleep(0.05)
    copy = tmp_path / "installed" / "src" / "pk"
    shutil.copytree(pk, copy)                                # new mtimes (copytree: copy2 keeps
    for p in copy.rglob("*.py"):                             # them; set them anew)
        os.utime(p, None)
    assert _run(tmp_path, copy, True, env) == (11, 1, 0)    # loaded, not compiled
    (copy / "b.py").write_text((copy / "b.py").read_text().replace("return 1", "return 3"))
    assert _run(tmp_path, copy, True, env) == (13, 0, 1)    # an edit still recompiles
