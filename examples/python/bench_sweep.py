"""Threads speed-up of mrcrash.sweep: crashes of the 2-DoF integrated-M1 model over a speed x
voltage x damper-size grid (20 x 25 x 40 = 20,000 cases by default), two peaks each (occupant
deceleration, front crush), run with 1 and then 2 (or --threads) worker threads, --repeat times
alternately so that a change of machine load hits both alike. For each run it prints the wall
time, the process CPU time, and where that CPU time went: inside the library's mrc_batch_run
calls (the thread CPU time of each call: the crashes themselves), in Python inside the chunks
(holding the GIL: setting up each call, building a thread's network at its first chunk) and
outside the chunks (one thread: the grid, the input matrix, the table). Then the best speed-up and
the 1,000,000-crash wall time extrapolated from the best rate (and from the CPU time per crash on
idle cores). On a shared machine wall times, and so the speed-up, show the load; the CPU time per
crash with 1 and with 2 threads is the fairer comparison. Also checks that the threaded table
equals the single-thread one bit for bit.
--million runs the full 1,000,000 crashes (20 x 25 x 2000) once with --threads threads and
prints wall, CPU and crashes per second (target: <= 40 s wall on 2 cores).
--processes compares, --repeat times, the CPU time per crash inside mrc_batch_run of one process
running the grid on 2 threads with that of 2 processes running half of it each on 1 thread at the
same time: if threads cost more per crash than independent processes, the cost is in the sweep.
Usage: python3 examples/python/bench_sweep.py [--cases N] [--threads T] [--repeat R] [--million]
       [--processes]
"""
import argparse
import json
import os
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
import mrcrash  # noqa: E402

_sweep = sys.modules["mrcrash.sweep"]  # the module (mrcrash.sweep is the function)


def grid(cases):
    n_speed, n_volt = 20, 25
    n_size = max(1, cases // (n_speed * n_volt))
    return {
        "speed_kmh": [30.0 + 60.0 * i / (n_speed - 1) for i in range(n_speed)],
        "voltage": [2.25 * i / (n_volt - 1) for i in range(n_volt)],
        "size": [0.5 + 1.5 * i / max(1, n_size - 1) for i in range(n_size)],
    }


class Accounting:
    """Thread CPU time inside mrc_batch_run and inside the chunks, summed over the threads: the
    sweep module's library handle and chunk function are wrapped for the duration (the wrappers
    add two clock reads per chunk)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.in_c = self.in_chunks = 0.0
        self.rows = 0

    def __enter__(self):
        real_lib, real_slice, acc = _sweep.lib, _sweep._run_slice, self

        class Lib:
            def __getattr__(self, name):
                return getattr(real_lib, name)

            def mrc_batch_run(self, *args):
                t0 = time.thread_time()
                try:
                    return real_lib.mrc_batch_run(*args)
                finally:
                    dt = time.thread_time() - t0
                    with acc.lock:
                        acc.in_c += dt
                        acc.rows += args[1]

        def run_slice(*args):
            t0 = time.thread_time()
            try:
                return real_slice(*args)
            finally:
                dt = time.thread_time() - t0
                with acc.lock:
                    acc.in_chunks += dt

        self.saved = real_lib, real_slice
        _sweep.lib, _sweep._run_slice = Lib(), run_slice
        return self

    def __exit__(self, *exc):
        _sweep.lib, _sweep._run_slice = self.saved


def run(g, workers):
    """One sweep: (table, wall s, process CPU s, Accounting)."""
    with Accounting() as acc:
        t0, c0 = time.perf_counter(), time.process_time()
        table = mrcrash.sweep("2dof_integrated_m1", grid=g, outputs=("decel", "crush"),
                              workers=workers, table="numpy" if mrcrash.HAVE_NUMPY else "dicts")
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return table, wall, cpu, acc


def report(n, workers, wall, cpu, acc):
    us = 1e6 / n
    print("%d thread(s): %d crashes in %.2f s wall, %.2f s CPU (CPU/wall %.2f); CPU per crash "
          "%.1f us = %.1f in mrc_batch_run + %.2f Python in chunks (GIL held) + %.2f outside "
          "chunks; %.0f crashes/s; load %.1f"
          % (workers, n, wall, cpu, cpu / wall, cpu * us, acc.in_c * us,
             (acc.in_chunks - acc.in_c) * us, (cpu - acc.in_chunks) * us, n / wall,
             os.getloadavg()[0]))


def same(a, b):
    if mrcrash.HAVE_NUMPY:
        return a.tobytes() == b.tobytes()
    return a == b


def gil_check(g):
    """Loop iterations of the main thread while another thread is inside one long mrc_batch_run
    (a single chunk): with the GIL held through the call there would be next to none."""
    small = dict(g, size=g["size"][:2])
    worker = threading.Thread(target=lambda: mrcrash.sweep(
        "2dof_integrated_m1", grid=small, workers=1, chunk=10 ** 9, table="dicts"))
    count = 0
    t0 = time.perf_counter()
    worker.start()
    while worker.is_alive():
        count += 1
    return count, time.perf_counter() - t0


def million(threads):
    g = grid(1000000)
    n = len(g["speed_kmh"]) * len(g["voltage"]) * len(g["size"])
    table, wall, cpu, acc = run(g, threads)
    report(n, threads, wall, cpu, acc)
    failed = int((table["status"] != 0).sum()) if mrcrash.HAVE_NUMPY else \
        sum(1 for r in table if r["status"] != 0)
    print("1,000,000-crash grid: %d crashes, %.1f s wall (target <= 40 s), %.1f s CPU, "
          "%.0f crashes/s, failed cases: %d" % (n, wall, cpu, n / wall, failed))
    return 0 if failed == 0 else 1


def in_c_per_crash(cases, workers):
    """(CPU s inside mrc_batch_run, crashes) of one sweep of the grid of `cases`."""
    g = grid(cases)
    _, _, _, acc = run(g, workers)
    return acc.in_c, acc.rows


def processes(cases, repeat):
    for _ in range(max(1, repeat)):
        in_c, rows = in_c_per_crash(cases, 2)
        print("1 process, 2 threads   : %.1f us per crash in mrc_batch_run (load %.1f)"
              % (1e6 * in_c / rows, os.getloadavg()[0]))
        children = [subprocess.Popen([sys.executable, os.path.abspath(__file__), "--child",
                                      "--cases", str(cases // 2)], stdout=subprocess.PIPE)
                    for _ in range(2)]
        got = [json.loads(c.communicate()[0]) for c in children]
        print("2 processes, 1 thread  : %.1f us per crash in mrc_batch_run (load %.1f)"
              % (1e6 * sum(x[0] for x in got) / sum(x[1] for x in got), os.getloadavg()[0]))
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=20000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--million", action="store_true")
    ap.add_argument("--processes", action="store_true")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:  # one of --processes' processes
        print(json.dumps(in_c_per_crash(args.cases, 1)))
        return 0
    if args.processes:
        return processes(args.cases, args.repeat)
    if args.million:
        return million(args.threads)
    g = grid(args.cases)
    n = len(g["speed_kmh"]) * len(g["voltage"]) * len(g["size"])
    walls = {1: [], args.threads: []}
    cpus = {1: [], args.threads: []}
    tables = {}
    for _ in range(max(1, args.repeat)):
        for workers in (1, args.threads):
            tables[workers], wall, cpu, acc = run(g, workers)
            walls[workers].append(wall)
            cpus[workers].append(acc.in_c / n)
            report(n, workers, wall, cpu, acc)
    identical = same(tables[1], tables[args.threads])
    count, wall = gil_check(g)
    print("GIL: the main thread looped %d times during a %.2f s single-call batch in another thread"
          " (released: ctypes drops it for the call)" % (count, wall))
    status = tables[1]["status"] if mrcrash.HAVE_NUMPY else [r["status"] for r in tables[1]]
    failed = sum(1 for s in status if s != 0)
    print("machine load average: %.2f over %d cores" % (os.getloadavg()[0], os.cpu_count() or 1))
    print("CPU per crash in mrc_batch_run, best of %d: %.1f us with 1 thread, %.1f us with %d "
          "(ratio %.3f)" % (len(cpus[1]), 1e6 * min(cpus[1]), 1e6 * min(cpus[args.threads]),
                            args.threads, min(cpus[args.threads]) / min(cpus[1])))
    print("speed-up 1 -> %d threads (best walls): %.2fx (target >= 1.8x); tables identical: %s; "
          "failed cases: %d" % (args.threads, min(walls[1]) / min(walls[args.threads]),
                                identical, failed))
    best = min(min(w) for w in walls.values()) / n
    print("extrapolated: 1,000,000 crashes in %.0f s wall at the best rate measured here "
          "(target <= 40 s)" % (best * 1e6))
    cpu = min(cpus[1])
    print("CPU per crash %.1f us: on %d otherwise idle cores 1,000,000 crashes would take about "
          "%.0f s" % (1e6 * cpu, args.threads, cpu * 1e6 / args.threads))
    return 0 if identical and failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
