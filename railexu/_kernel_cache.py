"""numba's on-disk kernel cache, invalidated by an edit of any railexu kernel module.

numba validates a cached kernel against the source of the file that defines it only. A
kernel compiled together with the kernels it calls from other files (the contact chain of
``railexu.contact.forces`` calls ``railexu.contact.detection``, which calls
``railexu.contact.spline``, ...) is therefore loaded unchanged after one of those other files
was edited: the run silently uses the old code of the callee. That is numba's documented
limitation ("Cache invalidation fails to recognize changes in functions defined in a
different file", numba documentation, *Notes on Caching*).

Importing this module (``railexu/__init__.py`` does it first) calls :func:`install`, which
puts cache locators in front of numba's own for the files below the
registered package roots (railexu's, by default). They keep numba's cache folders and file
names, and replace the source stamp of every kernel (numba's: the defining file's
modification time and size) by digests of contents: the defining file's, and one of the
sources of all kernel modules below the root (the ``.py`` files that use ``njit``, by path
relative to the root). An edit of any of them makes numba compile every railexu kernel again
on the next run (the cost of a first run), instead of loading stale code; a copy of the
package with its cache in another place, with other modification times (an installed wheel
that carries the kernels compiled at its build), loads the cache. Functions of other
packages keep numba's own locators.
"""
from __future__ import annotations

import functools
import hashlib
import os

__all__ = ["install", "register_root", "kernel_sources_digest"]

_ROOTS: list[str] = []
_INSTALLED = False


@functools.lru_cache(maxsize=None)
def _files_below(root: str) -> tuple[str, ...]:
    # the file list once per process (a module added while it runs is not seen)
    out = []
    for d, dirs, files in os.walk(root):
        dirs[:] = sorted(x for x in dirs if x != "__pycache__" and not x.startswith("."))
        out.extend(os.path.join(d, f) for f in sorted(files) if f.endswith(".py"))
    return tuple(out)


@functools.lru_cache(maxsize=None)
def _file_sha256(path: str, mtime_ns: int, size: int) -> tuple[bytes, bool]:
    # (SHA-256 of the contents, uses njit), keyed by the file's mtime and size: a file edited
    # while the process runs is read again; each file is read once for both digests below
    with open(path, "rb") as f:
        text = f.read()
    return hashlib.sha256(text).digest(), b"njit" in text


def _stat_key(path: str) -> tuple[str, int, int]:
    st = os.stat(path)
    return path, st.st_mtime_ns, st.st_size


@functools.lru_cache(maxsize=None)
def _digest(root: str, keys: tuple[tuple[str, int, int], ...]) -> str:
    h = hashlib.sha256()
    for key in keys:
        sha, kernels = _file_sha256(*key)
        if kernels:
            h.update(os.path.relpath(key[0], root).encode())
            h.update(sha)
    return h.hexdigest()


def _file_digest(path: str) -> str:
    return _file_sha256(*_stat_key(path))[0].hex()


def kernel_sources_digest(root: str) -> str:
    """SHA-256 digest of the kernel modules below ``root``: the paths relative to ``root`` and
    the contents of the ``.py`` files that use ``njit``.

    Parameters
    ----------
    root : str, folder of a package
    """
    root = os.path.abspath(root)
    return _digest(root, tuple(_stat_key(p) for p in _files_below(root)))


def _root_of(py_file: str) -> str | None:
    path = os.path.abspath(py_file)
    for root in _ROOTS:
        if path.startswith(root + os.sep):
            return root
    return None


def _locator_class(base):
    class _KernelSetLocator(base):
        # the source stamp: the digests of the defining file and of the kernel set, by
        # content and relative path only (no modification times), so that a copy of the
        # package with its cache, such as an installed wheel, loads the cache
        def get_source_stamp(self):
            return ("railexu-kernel-set", _file_digest(self._py_file),
                    kernel_sources_digest(self._railexu_root))

        @classmethod
        def from_function(cls, py_func, py_file):
            root = _root_of(py_file)
            if root is None:
                return None
            self = super().from_function(py_func, py_file)
            if self is not None:
                self._railexu_root = root
            return self

    name = "KernelSet" + base.__name__.lstrip("_")
    _KernelSetLocator.__name__ = _KernelSetLocator.__qualname__ = name
    return _KernelSetLocator


def register_root(root: str) -> None:
    """Treat the kernels below ``root`` as one set (see the module docstring).

    Parameters
    ----------
    root : str, folder of a package
    """
    root = os.path.abspath(root)
    if root not in _ROOTS:
        _ROOTS.append(root)


def install() -> bool:
    """Put the kernel-set locators in front of numba's (once per process) and register
    railexu's package folder. Returns False, leaving numba as it is, where this numba has
    not the locator classes it wraps."""
    global _INSTALLED
    register_root(os.path.dirname(os.path.abspath(__file__)))
    if _INSTALLED:
        return True
    from numba.core import caching

    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    bases = []
    for name in ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator"):
        cls = getattr(caching, name, None) or getattr(caching, "_" + name, None)
        if cls is None or impl is None or not hasattr(impl, "_locator_classes"):
            return False
        bases.append(cls)
    impl._locator_classes = [_locator_class(b) for b in bases] + list(impl._locator_classes)
    _INSTALLED = True
    return True


install()
