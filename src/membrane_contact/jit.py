"""The package's numba decorator: an on-disk kernel cache that can never serve stale code.

Every kernel module uses ``from .jit import njit`` instead of numba's. numba's own ``cache=True``
checks only the source file of the function it compiles, so a kernel whose callee (in another
file) changed keeps its old machine code (numba issue #1833). Here the cache of *every* kernel
lives in a directory keyed by one digest of all the package source a kernel can depend on::

    <root>/<digest[:16]>/numba-<numba version>/<module>.<function>-<line>.py<XY>.nbi|.nbc

- ``digest`` = :func:`membrane_contact.sources.digest` of
  :func:`membrane_contact.sources.closure` of the *kernel modules* (every package module whose
  import statements name this module or numba), so an edit of any of those files, or of any
  package module they import, selects a new, empty directory. The full digest is also the source
  stamp of every index file (a 16-hex-digit prefix collision cannot serve foreign code).
- ``root`` = ``$MEMBRANE_CONTACT_CACHE_DIR`` if set, else ``$NUMBA_CACHE_DIR/membrane-contact``
  if numba's own cache directory is set, else ``$XDG_CACHE_HOME/membrane-contact/numba``
  (default ``~/.cache/membrane-contact/numba``). Read when the first kernel module is imported.
  ``__pycache__/*.nbi|*.nbc`` next to the sources are never consulted.
- Safe for a cache shared by several processes or nodes (a cluster file system): each data file
  is named by a hash of its index key (signature, target CPU and flags, bytecode hash), so two
  writers of different keys never share a file name; files are written to a unique temporary
  name and renamed into place (atomic); data before index, so an index entry never points at a
  missing or partial file; an index update lost to a concurrent writer is retried, and at worst
  costs a recompile. Unreadable or corrupt files count as a miss.
- Before saving, the digest is recomputed: a process whose sources were edited while it ran
  does not save (its code may predate the edit).
- Only our dispatchers get this cache class; numba's global configuration (``NUMBA_CACHE_DIR``,
  the locator list) is neither read for placement by numba nor changed, so other code is not
  affected.

Command line::

    python -m membrane_contact.jit            # the cache directory of these sources
    python -m membrane_contact.jit --prune    # delete the other digest directories of the root
"""
from __future__ import annotations

import functools
import hashlib
import os
import sys
import warnings
from pathlib import Path

import numba
from numba.core import caching
from numba.core.dispatcher import Dispatcher

from . import sources

ENV_VAR = "MEMBRANE_CONTACT_CACHE_DIR"
__all__ = ["njit", "cache_root", "cache_dir", "kernel_modules", "kernel_digest",
           "sources_unchanged", "ENV_VAR"]


def cache_root() -> Path:
    """The directory holding one subdirectory per source digest."""
    env = os.environ.get(ENV_VAR)
    if env:
        return Path(env).expanduser()
    if numba.config.CACHE_DIR:
        return Path(numba.config.CACHE_DIR).expanduser() / "membrane-contact"
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(xdg) / "membrane-contact" / "numba"


def _names_kernel_machinery(path: Path) -> bool:
    """True if the import statements of ``path`` bring in this module's decorator (``from .jit
    import njit`` at any depth of relative import, or the module itself) or anything of numba. A module that takes only helpers
    from here (``from .jit import cache_dir``, as warmup does) holds no kernel."""
    me = f"{sources.PACKAGE}.jit"

    def numba_name(name):
        return name == "numba" or name.startswith("numba.")

    for level, mod, names in sources.import_statements(path):
        names = set(names)
        if not names:  # import x
            if numba_name(mod) or mod == me:
                return True
            continue
        if level == 0 and numba_name(mod):
            return True
        mod = sources.absolute(path, level, mod)  # from .jit / ..jit / membrane_contact.jit
        if mod == me and names & {"njit", "*"}:
            return True
        if "jit" in names and mod == sources.PACKAGE:
            return True
    return False


def kernel_modules() -> list[Path]:
    """Every package source file that uses this decorator (or numba directly), from a scan of the
    package's import statements (this module itself excluded)."""
    here = Path(__file__).resolve()
    return sorted(f.resolve() for f in sources.PKG_DIR.rglob("*.py")
                  if f.resolve() != here and "__pycache__" not in f.parts
                  and _names_kernel_machinery(f))


@functools.lru_cache(maxsize=None)
def _kernel_files() -> tuple[Path, ...]:
    files = set(sources.closure(str(f) for f in kernel_modules()))
    return tuple(sorted(files | {Path(__file__).resolve()}))


@functools.lru_cache(maxsize=None)
def _digest_of(stats) -> str:
    return sources.digest(_kernel_files())


def _current_digest() -> str:
    """Digest of the kernel files as they are on disk now (re-hashed only if a stat changed)."""
    return _digest_of(tuple((st.st_mtime_ns, st.st_size, st.st_ino)
                            for st in map(os.stat, _kernel_files())))


@functools.lru_cache(maxsize=None)
def kernel_digest() -> str:
    """SHA-256 of the closure of the kernel modules (and this module), fixed at the first call
    of the process (when the first kernel is decorated)."""
    return _current_digest()


def cache_dir() -> Path:
    """Where the kernels of the current sources are cached."""
    return cache_root() / kernel_digest()[:16] / f"numba-{numba.__version__}"


_stale_warned = False


def sources_unchanged() -> bool:
    """True if the sources on disk still have the digest this process was keyed by (only then
    are kernels compiled now saved to :func:`cache_dir`)."""
    global _stale_warned
    try:
        fresh = _current_digest() == kernel_digest()
    except OSError:
        fresh = False
    if not fresh and not _stale_warned:
        _stale_warned = True
        warnings.warn("membrane_contact sources changed while this process ran: compiled kernels "
                      "are not saved to the cache", RuntimeWarning, stacklevel=3)
    return fresh


class _DigestLocator(caching._CacheLocator):
    """All kernels of one source digest in one directory, independent of where the sources are."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(cache_dir())

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return kernel_digest()

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        self = cls(py_func, py_file)
        try:
            self.ensure_cache_path()
        except OSError:
            return None
        return self


class _DigestCacheImpl(caching.CompileResultCacheImpl):
    """numba's compile-result cache with our locator only (``NUMBA_CACHE_LOCATOR_CLASSES`` and
    the in-tree ``__pycache__`` locator are not consulted) and the dotted module name in the
    file names."""

    _locator_classes = [_DigestLocator]

    def __init__(self, py_func):
        self._lineno = py_func.__code__.co_firstlineno
        source_path = os.path.abspath(py_func.__code__.co_filename)
        locator = _DigestLocator.from_function(py_func, source_path)
        if locator is None:
            raise OSError(f"kernel cache directory {cache_dir()} is not writable")
        self._locator = locator
        modname = (sources.module_name(Path(source_path))
                   or os.path.splitext(os.path.basename(source_path))[0])
        fullname = f"{modname}.{py_func.__qualname__}"
        self._filename_base = self.get_filename_base(fullname, getattr(sys, "abiflags", ""))


class _KeyedIndexDataCacheFile(caching.IndexDataCacheFile):
    """Index and data files safe to share between concurrent processes (see the module doc)."""

    def _data_name_for(self, key) -> str:
        tag = hashlib.sha256(repr(key).encode()).hexdigest()[:20]
        return self._data_name_pattern.replace("{number:d}", tag)

    def save(self, key, data):
        name = self._data_name_for(key)
        self._save_data(name, data)  # data first: an index entry never points at nothing
        for _ in range(5):
            overloads = self._load_index()
            if overloads.get(key) == name:
                return
            overloads[key] = name
            self._save_index(overloads)  # re-read: a concurrent writer may have won the rename

    def _load_index(self):
        try:
            return super()._load_index()
        except Exception:  # truncated, corrupt or foreign: a miss
            return {}

    def load(self, key):
        try:
            return super().load(key)
        except Exception:
            return None


class _DigestFunctionCache(caching.FunctionCache):
    _impl_class = _DigestCacheImpl

    def __init__(self, py_func):
        super().__init__(py_func)
        self._cache_file = _KeyedIndexDataCacheFile(
            cache_path=self._cache_path, filename_base=self._impl.filename_base,
            source_stamp=self._impl.locator.get_source_stamp())

    def _save_overload(self, sig, data):
        if self._enabled and sources_unchanged():
            super()._save_overload(sig, data)


def _enable_cache(disp) -> None:
    try:
        disp._cache = _DigestFunctionCache(disp.py_func)
    except OSError as exc:
        warnings.warn(f"numba kernels are compiled without a disk cache: {exc}", RuntimeWarning,
                      stacklevel=3)


def njit(*args, cache: bool = True, **kws):
    """``numba.njit`` whose ``cache`` (on by default) is the digest-keyed cache of this module.

    Used as ``@njit``, ``@njit(cache=True)`` or ``@njit(signature, ...)``.
    """
    func = None
    sigs = None
    if args and callable(args[0]) and not isinstance(args[0], (str, numba.core.types.Type)):
        func, args = args[0], args[1:]
    if args:
        sigs = args[0] if isinstance(args[0], list) else [args[0]]
        args = args[1:]

    def wrapper(f):
        disp = numba.njit(*args, cache=False, **kws)(f)
        if not isinstance(disp, Dispatcher):  # NUMBA_DISABLE_JIT: the plain function
            return disp
        if cache:
            _enable_cache(disp)
        if sigs is not None:
            from numba.core import typeinfer

            with typeinfer.register_dispatcher(disp):
                for sig in sigs:
                    disp.compile(sig)
            disp.disable_compile()
        return disp

    return wrapper(func) if func is not None else wrapper


def prune() -> list[Path]:
    """Delete every digest directory of the cache root except the current sources' one (safe
    while other processes use them: a vanished file is a miss). Returns the deleted ones."""
    import re
    import shutil

    keep = kernel_digest()[:16]
    root = cache_root()
    gone = [d for d in (root.iterdir() if root.is_dir() else ())
            if d.is_dir() and re.fullmatch(r"[0-9a-f]{16}", d.name) and d.name != keep]
    for d in gone:
        shutil.rmtree(d, ignore_errors=True)
    return gone


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m membrane_contact.jit",
                                 description="The compiled-kernel cache of these sources.")
    ap.add_argument("--prune", action="store_true",
                    help="delete the cache directories of other source digests")
    a = ap.parse_args(argv)
    if a.prune:
        for d in prune():
            print(f"deleted {d}")
    print(cache_dir())
    return 0


if __name__ == "__main__":
    sys.exit(main())
