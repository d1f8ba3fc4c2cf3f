"""The weighted product method (the paper's eq 16): a hand-computed case, maximised criteria,
the paper's Table 8 recomputed from its own Table 7, the array types, and each refusal."""

import math
import unittest

import mrcrash
from mrcrash import MrcrashError, Status, wpm

from support import Case, tolist

# The paper's Table 7 (1-DoF): displacement (m) then deceleration (g) at 35, 45, 65, 85 km/h.
TABLE7 = [
    [0.4407, 0.5666, 0.8185, 1.0703, 17.8851, 22.9952, 33.2153, 43.4354],  # base
    [0.3637, 0.4665, 0.6722, 0.8779, 16.269, 20.9468, 30.3027, 39.6588],  # integrated
    [1.2566, 1.6031, 2.2962, 2.9893, 4.7084, 6.1078, 8.907, 11.7063],  # extended
]
# The paper's Table 8: the weighted cells, then the scores.
TABLE8 = [
    [0.9716, 0.9713, 0.9709, 0.9707, 0.8751, 0.8758, 0.8767, 0.8771],
    [1.0, 1.0, 1.0, 1.0, 0.8834, 0.8840, 0.8848, 0.8851],
    [0.8303, 0.8310, 0.8317, 0.8321, 1.0, 1.0, 1.0, 1.0],
]
SCORES8 = [0.5241, 0.6116, 0.4775]
WEIGHTS = [0.15] * 4 + [0.10] * 4  # 0.6 displacement, 0.4 deceleration over four speeds


def rows_of(table):
    return [tolist(r) for r in table]


class Wpm(Case):
    def test_by_hand(self):
        res = wpm([[1.0, 2.0], [2.0, 1.0], [4.0, 4.0]], [0.5, 2.0])
        self.assertIsInstance(res, mrcrash.WpmResult)
        self.assertEqual(rows_of(res.normalized), [[1.0, 0.5], [0.5, 1.0], [0.25, 0.25]])
        w = rows_of(res.weighted)
        for got, want in zip(w, [[1.0, 0.25], [math.sqrt(0.5), 1.0], [0.5, 0.0625]]):
            self.assertAllClose(got, want, 1e-15)
        self.assertAllClose(res.scores, [0.25, math.sqrt(0.5), 0.03125], 1e-15)

    def test_maximised_criterion(self):
        res = wpm([[1.0, 2.0], [2.0, 1.0]], [1.0, 1.0], sense=["min", mrcrash.Sense.MAXIMIZE])
        self.assertEqual(rows_of(res.normalized), [[1.0, 1.0], [0.5, 0.5]])
        self.assertAllClose(res.scores, [1.0, 0.25], 1e-15)

    def test_paper_table_8_from_table_7(self):
        res = wpm(TABLE7, WEIGHTS)
        for got, want in zip(rows_of(res.weighted), TABLE8):
            self.assertAllClose(got, want, 0, 0.51e-4)  # printed to four decimals
        self.assertAllClose(res.scores, SCORES8, 0, 0.51e-4)
        ranking = sorted(range(3), key=lambda i: -res.scores[i])
        self.assertEqual(ranking, [1, 0, 2])  # integrated, base, extended

    def test_array_types(self):
        res = wpm(TABLE7, WEIGHTS)
        if mrcrash.HAVE_NUMPY:
            import numpy as np
            self.assertEqual(res.weighted.shape, (3, 8))
            again = wpm(np.array(TABLE7), np.array(WEIGHTS))
            self.assertEqual(list(again.scores), list(res.scores))
        else:
            self.assertEqual(len(res.weighted), 3)
            self.assertEqual(res.scores.typecode, "d")

    def test_refusals(self):
        for x, w, sense, status in (
                ([[1.0, 0.0]], [1.0, 1.0], None, Status.ERR_VALUE),
                ([[1.0, -2.0]], [1.0, 1.0], None, Status.ERR_VALUE),
                ([[1.0, math.nan]], [1.0, 1.0], None, Status.ERR_VALUE),
                ([[1.0, 2.0]], [1.0, -1.0], None, Status.ERR_VALUE),
                ([], [], None, Status.ERR_RANGE),
                ([[1.0, 2.0]], [1.0, 1.0], [0, 7], Status.ERR_KEY)):
            with self.assertRaises(MrcrashError) as ctx:
                wpm(x, w, sense)
            self.assertStatus(ctx, status)
        with self.assertRaises(ValueError):
            wpm([[1.0, 2.0], [1.0]], [1.0, 1.0])
        with self.assertRaises(ValueError):
            wpm([[1.0, 2.0]], [1.0])
        with self.assertRaises(ValueError):
            wpm([[1.0, 2.0]], [1.0, 1.0], ["min"])
        with self.assertRaises(ValueError):
            wpm([[1.0, 2.0]], [1.0, 1.0], ["min", "sideways"])


if __name__ == "__main__":
    unittest.main()
