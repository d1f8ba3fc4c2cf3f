"""The weighted product method of the paper's eq 16, ranking alternatives over several criteria.

``wpm(x, weights, sense=None)`` takes an m-by-n table (alternative i, criterion j; every value
finite and > 0), n weights (>= 0) and optionally n senses ("min"/"max" or Sense members; default
all minimised), and returns the normalized ratios r_ij, the weighted cells w_ij = r_ij^weight_j
(those of the paper's Tables 8 and 10) and the scores prod_j w_ij of each alternative.
"""

import collections

from . import _arrays
from ._core import Sense, check, lib

#: normalized and weighted as m-by-n tables (2-D numpy arrays or lists of rows), scores of m.
WpmResult = collections.namedtuple("WpmResult", "normalized weighted scores")

_SENSE_WORDS = {"min": Sense.MINIMIZE, "minimize": Sense.MINIMIZE, "minimise": Sense.MINIMIZE,
                "max": Sense.MAXIMIZE, "maximize": Sense.MAXIMIZE, "maximise": Sense.MAXIMIZE}


def _sense_value(s):
    if isinstance(s, str):
        try:
            return _SENSE_WORDS[s.lower()]
        except KeyError:
            raise ValueError("unknown sense %r; use 'min' or 'max'" % (s,)) from None
    return int(s)  # a key the library does not know gets its MRC_ERR_KEY


def wpm(x, weights, sense=None):
    """Weighted product method over the table x; see the module text. Returns a WpmResult."""
    xk, xp, m, n = _arrays.matrix(x, "x")
    wk, wp, _ = _arrays.doubles(weights, "weights", n)
    if sense is None:
        sk = sp = None
    else:
        sk, sp, ns = _arrays.ints([_sense_value(s) for s in sense], "sense")
        if ns != n:
            raise ValueError("sense must have %d values, not %d" % (n, ns))
    r, rp = _arrays.new(m * n)
    w, wtp = _arrays.new(m * n)
    scores, scp = _arrays.new(m)
    check(lib.mrc_wpm(m, n, xp, wp, sp, rp, wtp, scp))
    return WpmResult(_arrays.rows(r, m, n), _arrays.rows(w, m, n), scores)
