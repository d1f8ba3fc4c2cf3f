"""mrcrash.sweep on a Dask LocalCluster of 2 worker processes against the same sweep on 2 local
threads: 2,000 crashes of the 2-DoF integrated-M1 model (20 speeds x 25 voltages x 4 damper sizes,
two peaks). Prints both wall times (best of two, after a warm-up that starts the workers' networks)
and their ratio (target: Dask within 1.3x of the threads), and checks that the tables are
identical. Needs dask.distributed (python/install_deps.sh; run with /usr/bin/python3).
--sizes K takes K damper sizes (500 K crashes): the cluster's fixed cost per call (scheduling,
shipping chunks and results) weighs less in a larger sweep.
Usage: /usr/bin/python3 examples/python/bench_dask.py [--sizes K]
"""
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
import mrcrash  # noqa: E402


def main():
    import argparse
    import distributed
    ap = argparse.ArgumentParser(description="mrcrash.sweep on a Dask LocalCluster against threads")
    ap.add_argument("--sizes", type=int, default=4, help="damper sizes in the grid (500 crashes each)")
    args = ap.parse_args()
    if args.sizes < 1:
        ap.error("--sizes must be >= 1")
    sizes = [0.5 + 1.5 * i / max(args.sizes - 1, 1) for i in range(args.sizes)]
    grid = {"speed_kmh": [30 + 60 * i / 19 for i in range(20)],
            "voltage": [2.25 * i / 24 for i in range(25)], "size": sizes}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        mrcrash.sweep("2dof_integrated_m1", grid={"speed": [5.0, 6.0]}, client=client, chunk=1)
        best_t, best_d, same = 1e30, 1e30, True
        for _ in range(2):
            t0 = time.perf_counter()
            local = mrcrash.sweep("2dof_integrated_m1", grid=grid, workers=2, table="dicts")
            best_t = min(best_t, time.perf_counter() - t0)
            t0 = time.perf_counter()
            remote = mrcrash.sweep("2dof_integrated_m1", grid=grid, client=client, table="dicts")
            best_d = min(best_d, time.perf_counter() - t0)
            same = same and local == remote
    print("{:,} crashes: 2 threads %.2f s, Dask 2 workers %.2f s, ratio %.2f (target <= 1.3); "
          "identical: %s".format(500 * len(sizes)) % (best_t, best_d, best_d / best_t, same))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
