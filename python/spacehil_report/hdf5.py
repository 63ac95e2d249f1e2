"""Checked reading of HDF5 inputs: every problem becomes a ReportError naming the file.

h5py reports a truncated file, a file that is not HDF5 and a missing dataset with different
exception types and messages that mention neither the file nor what the report needed; the
user should instead read "paper.h5: dataset /theta_measured has shape (800, 6), expected
(N, 7)".
"""
import os

import h5py
import numpy as np

from .errors import ReportError


def _decode(value):
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray) and value.dtype.kind in "SO":
        return [_decode(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _open(path, what):
    if not os.path.exists(path):
        raise ReportError(path, f"{what} does not exist")
    if not os.path.isfile(path):
        raise ReportError(path, f"{what} is not a regular file")
    if os.path.getsize(path) == 0:
        raise ReportError(path, f"{what} is empty (0 bytes)")
    if not h5py.is_hdf5(path):
        raise ReportError(path, f"{what} is not an HDF5 file (no HDF5 signature)")
    errors = []
    # A log whose writer died keeps the SWMR-write flag set and only opens in SWMR-read mode;
    # files never written in SWMR mode may refuse that mode, so try both.
    for swmr in (False, True):
        try:
            return h5py.File(path, "r", swmr=swmr)
        except OSError as e:
            errors.append(str(e).splitlines()[0] if str(e) else type(e).__name__)
    raise ReportError(path, f"{what} cannot be opened, truncated or corrupt HDF5 ({errors[-1]})")


class H5Input:
    """An open HDF5 input whose datasets are read with shape checks.

    Shapes are tuples of ints and names; a name ("N", "K", "J") is bound by the first dataset
    that uses it, so all later datasets must agree with it (e.g. every N x 7 matrix has the
    same N as the time vector).
    """

    def __init__(self, path, what, dims=None):
        self.path = str(path)
        self.what = what
        self.file = _open(self.path, what)
        self.dims = dict(dims or {})
        self._dim_source = {name: "the log" for name in self.dims}

    def close(self):
        self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def fail(self, problem):
        raise ReportError(self.path, problem)

    def has(self, name):
        try:
            return name in self.file and isinstance(self.file[name], h5py.Dataset)
        except (OSError, KeyError, RuntimeError):
            return False

    def attr(self, name, default=KeyError, obj="/"):
        try:
            attrs = self.file[obj].attrs
            if name not in attrs:
                if default is KeyError:
                    self.fail(f"attribute {name!r} of {obj} is missing")
                return default
            return _decode(attrs[name])
        except (OSError, RuntimeError) as e:
            self.fail(f"attribute {name!r} of {obj} cannot be read ({e})")

    def attrs(self, obj="/"):
        try:
            return {k: _decode(v) for k, v in self.file[obj].attrs.items()}
        except (OSError, RuntimeError, KeyError) as e:
            self.fail(f"attributes of {obj} cannot be read ({e})")

    def array(self, name, shape, dtype=np.float64, allow_empty=False):
        """Dataset `name` as a numpy array of `dtype`, checked against `shape`."""
        if not self.has(name):
            self.fail(f"dataset {name} is missing")
        ds = self.file[name]
        self._check_shape(name, ds.shape, shape)
        if not allow_empty and 0 in ds.shape:
            self.fail(f"dataset {name} is empty")
        try:
            data = ds[()]
        except (OSError, RuntimeError, ValueError) as e:
            self.fail(f"dataset {name} cannot be read, file truncated or corrupt? ({e})")
        try:
            data = np.asarray(data, dtype=dtype)
        except (TypeError, ValueError):
            self.fail(f"dataset {name} has type {ds.dtype}, expected numbers")
        if dtype == np.float64 and data.size and not np.all(np.isfinite(data)):
            bad = int(np.count_nonzero(~np.isfinite(data)))
            self.fail(f"dataset {name} holds {bad} non-finite values (NaN or inf)")
        return data

    def _check_shape(self, name, actual, expected):
        def show(dims):
            return "(" + ", ".join(str(d) for d in dims) + (",)" if len(dims) == 1 else ")")

        def wanted():
            return show([f"{d}={self.dims[d]}" if isinstance(d, str) and d in self.dims else d
                         for d in expected])

        if len(actual) != len(expected):
            self.fail(f"dataset {name} has shape {show(actual)}, expected {wanted()}")
        for size, want in zip(actual, expected):
            if isinstance(want, str):
                if want in self.dims and self.dims[want] != size:
                    self.fail(f"dataset {name} has shape {show(actual)}, expected {wanted()} "
                              f"as in {self._dim_source[want]}")
            elif size != want:
                self.fail(f"dataset {name} has shape {show(actual)}, expected {wanted()}")
        for size, want in zip(actual, expected):
            if isinstance(want, str) and want not in self.dims:
                self.dims[want] = size
                self._dim_source[want] = name
