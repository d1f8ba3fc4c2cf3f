"""Conversions between Python sequences and the C library's ``double *`` plus length arrays.

numpy is used when it can be imported and the environment does not set MRCRASH_NO_NUMPY to a
non-empty value other than "0" (so that both code paths can be exercised on one interpreter);
otherwise arrays are the standard library's ``array('d')``. Output arrays are allocated in their
final Python type and the C library writes into their memory directly, so no series is copied
twice. Inputs may be any sequence of numbers, an ``array('d')`` or a numpy array.
"""

import os
from array import array
from ctypes import POINTER, c_double, c_int

_flag = os.environ.get("MRCRASH_NO_NUMPY", "")
if _flag and _flag != "0":
    np = None
else:
    try:
        import numpy as np
    except ImportError:
        np = None

_DoublePtr = POINTER(c_double)


def new(n):
    """A zeroed output array of n doubles and a ``double *`` to its memory: (array, pointer).

    For n = 0 the pointer is to a scratch double: the library refuses NULL even for no values.
    """
    if n == 0:
        out = np.zeros(0) if np is not None else array("d")
        return out, (c_double * 1)()
    if np is not None:
        out = np.zeros(n)
        return out, out.ctypes.data_as(_DoublePtr)
    out = array("d", bytes(8 * n))
    return out, (c_double * n).from_buffer(out)


def doubles(values, what, length=None):
    """An input array as (object to keep alive, ``double *``, length).

    ``length`` (if given) is the required number of values; ValueError names ``what`` otherwise.
    """
    if np is not None and isinstance(values, np.ndarray):
        arr = np.ascontiguousarray(values, dtype=np.float64).ravel()
        n = arr.shape[0]
        ptr = arr.ctypes.data_as(_DoublePtr)
    else:
        try:
            seq = [float(v) for v in values]
        except TypeError:
            raise TypeError("%s must be a sequence of numbers, not %s"
                            % (what, type(values).__name__)) from None
        n = len(seq)
        arr = (c_double * n)(*seq)
        ptr = arr
    if length is not None and n != length:
        raise ValueError("%s must have %d values, not %d" % (what, length, n))
    return arr, ptr, n


def ints(values, what):
    """An input array of C ints as (object to keep alive, ``int *``, length)."""
    seq = [int(v) for v in values]
    arr = (c_int * len(seq))(*seq)
    return arr, arr, len(seq)


def from_pointer(ptr, n):
    """A copy of n doubles at a C pointer (valid only during a callback) as an output array."""
    if np is not None:
        if n == 0:
            return np.zeros(0)
        return np.ctypeslib.as_array(ptr, shape=(n,)).copy()
    return array("d", ptr[:n])


def rows(flat, m, n):
    """An m-by-n row-major output array: a 2-D numpy array, or a list of m ``array('d')`` rows."""
    if np is not None:
        return flat.reshape(m, n)
    return [flat[i * n:(i + 1) * n] for i in range(m)]


def matrix(values, what):
    """A 2-D input (sequence of equal-length rows or a 2-D numpy array) as (keep, ptr, m, n)."""
    if np is not None and isinstance(values, np.ndarray):
        if values.ndim != 2:
            raise ValueError("%s must be 2-D, not %d-D" % (what, values.ndim))
        m, n = values.shape
        keep, ptr, _ = doubles(values, what)
        return keep, ptr, m, n
    table = [list(row) for row in values]
    m = len(table)
    n = len(table[0]) if m else 0
    for i, row in enumerate(table):
        if len(row) != n:
            raise ValueError("%s: row %d has %d values, row 0 has %d" % (what, i, len(row), n))
    keep, ptr, _ = doubles([v for row in table for v in row], what)
    return keep, ptr, m, n
