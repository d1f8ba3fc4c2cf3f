"""mrcrash.sweep on a Dask cluster: a real LocalCluster of 2 worker processes (each loading the
library itself) runs the chunks of a grid and the table equals the local threaded run bit for bit (peaks,
statistics and a severity metric), failing cases included. Skipped, saying so, where dask.distributed is not importable (it is
Debian's python3-distributed, python/install_deps.sh installs it)."""

import math
import unittest

import mrcrash

from support import Case

try:
    import distributed
except ImportError as exc:  # the interpreter has no dask.distributed
    distributed = None
    WHY = "dask.distributed is not importable (%s): run python/install_deps.sh and use " \
          "/usr/bin/python3" % exc

MODEL = "2dof_integrated_m1"


@unittest.skipIf(distributed is None, WHY if distributed is None else "")
class DaskSweep(Case):
    @classmethod
    def setUpClass(cls):
        cls.cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                               dashboard_address=None, silence_logs=40)
        cls.client = distributed.Client(cls.cluster)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.cluster.close()

    def test_cluster_equals_local_run(self):
        self.assertEqual(len(self.client.scheduler_info()["workers"]), 2)
        grid = {"speed_kmh": [35.0, 65.0], "voltage": [0.0, 2.25], "size": [0.5, 1.0, 2.0],
                "mass:front": [582.0, -1.0]}
        outputs = ["decel", "crush", "stat:steps", "metric:olc:occupant"]
        local = mrcrash.sweep(MODEL, grid=grid, outputs=outputs, table="dicts", workers=2)
        remote = mrcrash.sweep(MODEL, grid=grid, outputs=outputs, table="dicts",
                               client=self.client, chunk=5)
        self.assertEqual(len(remote), 24)
        for a, b in zip(local, remote):
            self.assertEqual(a["status"], b["status"])
            for k in outputs:
                if math.isnan(a[k]):
                    self.assertTrue(math.isnan(b[k]), (k, a, b))
                else:
                    self.assertEqual(a[k].hex(), b[k].hex(), (k, a, b))
        self.assertEqual(sum(r["status"] != 0 for r in remote), 12)  # the negative masses
        # two worker processes of their own
        pids = self.client.run(lambda: __import__("os").getpid())
        self.assertEqual(len(set(pids.values())), 2)


if __name__ == "__main__":
    unittest.main()
