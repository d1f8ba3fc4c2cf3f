"""Threads speed-up of mrcrash.sweep: crashes of the 2-DoF integrated-M1 model over a speed x
voltage x damper-size grid (20 x 25 x 40 = 20,000 cases by default), two peaks each (occupant
deceleration, front crush), run with 1 and then 2 (or --threads) worker threads. Prints the wall
time of each, the speed-up, the cost per crash and the wall time that 1,000,000 such crashes
would take at the best rate measured, and from the CPU time per crash on idle cores (both
extrapolations: the target is <= 40 s on a 2-core machine). On a shared machine the wall times,
and so the speed-up, show the load; CPU/wall above 1 shows threads running at once. Also checks that the threaded table equals the single-thread one bit for bit.
Usage: python3 examples/python/bench_sweep.py [--cases N] [--threads T]
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
import mrcrash  # noqa: E402


def grid(cases):
    n_speed, n_volt = 20, 25
    n_size = max(1, cases // (n_speed * n_volt))
    return {
        "speed_kmh": [30.0 + 60.0 * i / (n_speed - 1) for i in range(n_speed)],
        "voltage": [2.25 * i / (n_volt - 1) for i in range(n_volt)],
        "size": [0.5 + 1.5 * i / max(1, n_size - 1) for i in range(n_size)],
    }


def gil_check(g):
    """Loop iterations of the main thread while another thread is inside one long mrc_batch_run
    (a single chunk): with the GIL held through the call there would be next to none."""
    import threading
    small = dict(g, size=g["size"][:2])
    done = []
    worker = threading.Thread(target=lambda: done.append(
        mrcrash.sweep("2dof_integrated_m1", grid=small, workers=1, chunk=10 ** 9, table="dicts")))
    count = 0
    t0 = time.perf_counter()
    worker.start()
    while worker.is_alive():
        count += 1
    return count, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=20000)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    g = grid(args.cases)
    n = len(g["speed_kmh"]) * len(g["voltage"]) * len(g["size"])
    times, tables, cpus = {}, {}, {}
    for workers in (1, args.threads):
        t0, c0 = time.perf_counter(), time.process_time()
        tables[workers] = mrcrash.sweep("2dof_integrated_m1", grid=g, outputs=("decel", "crush"),
                                        workers=workers, table="dicts")
        times[workers] = time.perf_counter() - t0
        cpu = cpus[workers] = time.process_time() - c0
        # CPU / wall above 1 means the threads ran at once (the GIL was released)
        print("%d thread(s): %d crashes in %.2f s wall (%.2f s CPU, CPU/wall %.2f), %.1f us per crash"
              % (workers, n, times[workers], cpu, cpu / times[workers], 1e6 * times[workers] / n))
    same = tables[1] == tables[args.threads]
    count, wall = gil_check(g)
    print("GIL: the main thread looped %d times during a %.2f s single-call batch in another thread"
          " (released: ctypes drops it for the call)" % (count, wall))
    failed = sum(1 for r in tables[1] if r["status"] != 0)
    best = min(times.values()) / n
    print("machine load average: %.2f over %d cores" % (os.getloadavg()[0], os.cpu_count() or 1))
    print("speed-up 1 -> %d threads: %.2fx (target >= 1.8x); tables identical: %s; failed cases: %d"
          % (args.threads, times[1] / times[args.threads], same, failed))
    print("extrapolated: 1,000,000 crashes in %.0f s wall at the best rate measured here (target <= 40 s)"
          % (best * 1e6))
    cpu = min(cpus.values()) / n
    print("CPU per crash %.1f us: on %d otherwise idle cores 1,000,000 crashes would take about %.0f s"
          % (1e6 * cpu, args.threads, cpu * 1e6 / args.threads))
    return 0 if same and failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
