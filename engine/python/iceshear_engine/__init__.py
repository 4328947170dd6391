"""Python interface to our LIGGGHTS build, shaped like LAMMPS' own ``lammps`` class (named
``iceshear_engine``, not ``liggghts``: that is LIGGGHTS' own Python module).

LIGGGHTS 3.8.0's ``library.h`` is the 2013-era LAMMPS C API (``lammps_open_no_mpi``,
``lammps_command``, ``lammps_extract_*``, ``lammps_gather_atoms``...). PyPI's ``lammps``
package targets a much newer C API, so this small ctypes module is what we use instead.

    from iceshear_engine import lammps
    lmp = lammps(cmdargs=["-log", "none", "-var", "seed", "1"])
    lmp.file("inputs/pack.in")
    ke = lmp.extract_compute("ke", STYLE_GLOBAL, TYPE_SCALAR)
    lmp.close()

The shared library is found from ``$ICESHEAR_LIBLIGGGHTS``, else ``<repo>/lib/libliggghts.so``
(``make engine`` links it there).
"""

from __future__ import annotations

import ctypes
import os
from ctypes import POINTER, byref, c_char_p, c_double, c_int, c_void_p
from pathlib import Path
from typing import Optional, Sequence

from .driver import run_until_below  # noqa: F401  (re-export)

__all__ = ["lammps", "run_until_below", "STYLE_GLOBAL", "STYLE_ATOM", "STYLE_LOCAL",
           "TYPE_SCALAR", "TYPE_VECTOR", "TYPE_ARRAY", "VAR_EQUAL", "VAR_ATOM"]

# the integer codes of library.cpp (same as LAMMPS of that era)
STYLE_GLOBAL, STYLE_ATOM, STYLE_LOCAL = 0, 1, 2
TYPE_SCALAR, TYPE_VECTOR, TYPE_ARRAY = 0, 1, 2
VAR_EQUAL, VAR_ATOM = 0, 1

_REPO = Path(__file__).resolve().parents[3]


def library_path() -> Path:
    """Where libliggghts.so is expected."""
    env = os.environ.get("ICESHEAR_LIBLIGGGHTS")
    return Path(env) if env else _REPO / "lib" / "libliggghts.so"


def _load(path: Path) -> ctypes.CDLL:
    if not path.exists():
        raise FileNotFoundError(
            f"LIGGGHTS shared library not found at {path}; run `make engine` "
            "or set ICESHEAR_LIBLIGGGHTS to a libliggghts.so")
    # Open MPI loads its components with dlopen and needs libmpi's symbols global.
    for name in ("libmpi.so.40", "libmpi.so"):
        try:
            ctypes.CDLL(name, mode=ctypes.RTLD_GLOBAL)
            break
        except OSError:
            continue
    return ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)


class lammps:  # noqa: N801  (the name LAMMPS users know)
    """One LIGGGHTS instance in this process (serial, ``lammps_open_no_mpi``)."""

    def __init__(self, name: str = "", cmdargs: Optional[Sequence[str]] = None,
                 ptr: Optional[int] = None) -> None:
        self.lib = _load(library_path())
        self._declare()
        if ptr is not None:
            self.lmp = c_void_p(ptr)
            self.opened = False
            return
        args = ["liggghts"] + list(cmdargs or [])
        argv = (c_char_p * len(args))(*[a.encode() for a in args])
        self.lmp = c_void_p()
        self.lib.lammps_open_no_mpi(len(args), argv, byref(self.lmp))
        if not self.lmp:
            raise RuntimeError("lammps_open_no_mpi failed")
        self.opened = True

    def _declare(self) -> None:
        L = self.lib
        L.lammps_open_no_mpi.argtypes = [c_int, POINTER(c_char_p), POINTER(c_void_p)]
        L.lammps_open_no_mpi.restype = None
        L.lammps_close.argtypes = [c_void_p]
        L.lammps_file.argtypes = [c_void_p, c_char_p]
        L.lammps_command.argtypes = [c_void_p, c_char_p]
        L.lammps_command.restype = c_char_p
        L.lammps_free.argtypes = [c_void_p]
        L.lammps_extract_global.argtypes = [c_void_p, c_char_p]
        L.lammps_extract_global.restype = c_void_p
        L.lammps_extract_atom.argtypes = [c_void_p, c_char_p]
        L.lammps_extract_atom.restype = c_void_p
        L.lammps_extract_compute.argtypes = [c_void_p, c_char_p, c_int, c_int]
        L.lammps_extract_compute.restype = c_void_p
        L.lammps_extract_fix.argtypes = [c_void_p, c_char_p, c_int, c_int, c_int, c_int]
        L.lammps_extract_fix.restype = c_void_p
        L.lammps_extract_variable.argtypes = [c_void_p, c_char_p, c_char_p]
        L.lammps_extract_variable.restype = c_void_p
        L.lammps_get_natoms.argtypes = [c_void_p]
        L.lammps_get_natoms.restype = c_int
        L.lammps_gather_atoms.argtypes = [c_void_p, c_char_p, c_int, c_int, c_void_p]
        L.lammps_scatter_atoms.argtypes = [c_void_p, c_char_p, c_int, c_int, c_void_p]

    # -- lifecycle -----------------------------------------------------------------------
    def close(self) -> None:
        if self.opened and self.lmp:
            self.lib.lammps_close(self.lmp)
        self.lmp = None
        self.opened = False

    def __enter__(self) -> "lammps":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- input ---------------------------------------------------------------------------
    def file(self, path: str) -> None:
        if not Path(path).exists():
            raise FileNotFoundError(f"input deck {path} does not exist")
        self.lib.lammps_file(self.lmp, str(path).encode())

    def command(self, cmd: str) -> None:
        self.lib.lammps_command(self.lmp, cmd.encode())

    # -- extraction ----------------------------------------------------------------------
    def extract_global(self, name: str, type: int):
        """type 0: int, 1: double (e.g. 'ntimestep' is int, 'dt' double)."""
        ptr = self.lib.lammps_extract_global(self.lmp, name.encode())
        if not ptr:
            return None
        if type == 0:
            return ctypes.cast(ptr, POINTER(c_int))[0]
        return ctypes.cast(ptr, POINTER(c_double))[0]

    def extract_atom(self, name: str, type: int):
        """type 0: int vector, 1: int array, 2: double vector, 3: double array (raw pointers)."""
        ptr = self.lib.lammps_extract_atom(self.lmp, name.encode())
        if not ptr:
            return None
        return ctypes.cast(ptr, {0: POINTER(c_int), 1: POINTER(POINTER(c_int)),
                                 2: POINTER(c_double), 3: POINTER(POINTER(c_double))}[type])

    def extract_compute(self, id: str, style: int, type: int):
        ptr = self.lib.lammps_extract_compute(self.lmp, id.encode(), style, type)
        if not ptr:
            return None
        if style == STYLE_GLOBAL and type == TYPE_SCALAR:
            return ctypes.cast(ptr, POINTER(c_double))[0]
        if type == TYPE_ARRAY:
            return ctypes.cast(ptr, POINTER(POINTER(c_double)))
        return ctypes.cast(ptr, POINTER(c_double))

    def extract_fix(self, id: str, style: int, type: int, i: int = 0, j: int = 0):
        ptr = self.lib.lammps_extract_fix(self.lmp, id.encode(), style, type, i, j)
        if not ptr:
            return None
        if style == STYLE_GLOBAL:
            # library.cpp allocates a double for global fix values: copy, then free
            value = ctypes.cast(ptr, POINTER(c_double))[0]
            self.lib.lammps_free(ptr)
            return value
        if type == TYPE_ARRAY:
            return ctypes.cast(ptr, POINTER(POINTER(c_double)))
        return ctypes.cast(ptr, POINTER(c_double))

    def extract_variable(self, name: str, group: Optional[str], type: int):
        g = group.encode() if group else None
        ptr = self.lib.lammps_extract_variable(self.lmp, name.encode(), g)
        if not ptr:
            return None
        if type == VAR_EQUAL:
            value = ctypes.cast(ptr, POINTER(c_double))[0]
            self.lib.lammps_free(ptr)
            return value
        n = self.get_natoms()
        arr = ctypes.cast(ptr, POINTER(c_double))
        values = [arr[k] for k in range(n)]
        self.lib.lammps_free(ptr)
        return values

    def get_natoms(self) -> int:
        return self.lib.lammps_get_natoms(self.lmp)

    def gather_atoms(self, name: str, type: int, count: int):
        """type 0: int, 1: double; returns a ctypes array of natoms*count values ordered by id."""
        n = self.get_natoms()
        data = ((c_int if type == 0 else c_double) * (n * count))()
        self.lib.lammps_gather_atoms(self.lmp, name.encode(), type, count, data)
        return data

    def scatter_atoms(self, name: str, type: int, count: int, data) -> None:
        self.lib.lammps_scatter_atoms(self.lmp, name.encode(), type, count, data)
