"""Sizing the MR absorber of the 2-DoF integrated-M1 model for a front overhang budget.

Design variables: the number of MRA devices (1 to 4), the commanded voltage (0 to 2.25 V) and a
damper size factor that scales c0a, c0b, alpha_a and alpha_b of Table 2 (0.25 to 4). Objective:
the occupant's peak deceleration, the worst over impacts at 35, 45, 65 and 85 km/h; constraint:
the front crush (peak x of M1) at most the budget (--budget, default 0.8 m) at every speed. Each
device count is a network of its own; for each, a grid of voltage x size (mrcrash.sweep, every
core) finds the best feasible design, which scipy's COBYLA then refines (the objective is a
maximum over speeds, not smooth where two speeds swap). Prints the optimum and writes the Pareto
front (crush budget against the best worst-case deceleration over the grid designs) to
docs/figures/overhang_pareto.png (--plot to choose another file, --no-plot for none).
Usage: python3 examples/python/optimize_overhang.py [--budget 0.8] [--voltage-range 0,2.25]
       [--size-range 0.25,4] [--counts 1,2,3,4]
"""
import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "python"))
import mrcrash  # noqa: E402

SPEEDS_KMH = (35.0, 45.0, 65.0, 85.0)
MODEL = "2dof_integrated_m1"


def evaluate(count, designs):
    """[(worst deceleration m/s^2, worst crush m)] of (voltage, size) designs with count devices."""
    rows = [{"speed_kmh": s, "voltage": v, "size": z} for (v, z) in designs for s in SPEEDS_KMH]
    t = mrcrash.sweep(MODEL, rows=rows, model_options={"mra_count": count}, table="dicts",
                      workers=None if len(rows) > 64 else 1)
    out = []
    for i in range(len(designs)):
        part = t[i * len(SPEEDS_KMH):(i + 1) * len(SPEEDS_KMH)]
        if any(r["status"] != 0 for r in part):
            out.append((math.inf, math.inf))
        else:
            out.append((max(r["decel"] for r in part), max(r["crush"] for r in part)))
    return out


def refine(count, start, budget, vr, sr):
    """COBYLA from a feasible start; returns (voltage, size, decel, crush)."""
    from scipy.optimize import minimize
    scale = (vr[1] - vr[0], sr[1] - sr[0])

    def design(x):
        return (min(vr[1], max(vr[0], vr[0] + x[0] * scale[0])),
                min(sr[1], max(sr[0], sr[0] + x[1] * scale[1])))

    cache = {}

    def values(x):
        key = tuple(x)
        if key not in cache:
            cache[key] = evaluate(count, [design(x)])[0]
        return cache[key]

    x0 = [(start[0] - vr[0]) / scale[0], (start[1] - sr[0]) / scale[1]]
    cons = [{"type": "ineq", "fun": lambda x: budget - values(x)[1]},
            {"type": "ineq", "fun": lambda x: x[0]}, {"type": "ineq", "fun": lambda x: 1 - x[0]},
            {"type": "ineq", "fun": lambda x: x[1]}, {"type": "ineq", "fun": lambda x: 1 - x[1]}]
    sol = minimize(lambda x: values(x)[0] / 100.0, x0, method="COBYLA", constraints=cons,
                   options={"rhobeg": 0.05, "maxiter": 60, "tol": 1e-4})
    best = min(((values(x), x) for x in [sol.x, x0] if values(x)[1] <= budget),
               key=lambda p: p[0][0])
    (decel, crush), x = best
    v, z = design(x)
    return v, z, decel, crush


def pair(text, what, lo_phys, hi_phys):
    try:
        lo, hi = (float(p) for p in text.split(","))
    except ValueError:
        raise SystemExit("optimize_overhang: %s %r must be two numbers lo,hi" % (what, text)) from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise SystemExit("optimize_overhang: %s (%g, %g) must be finite with lo < hi" % (what, lo, hi))
    if lo < lo_phys or hi > hi_phys:
        raise SystemExit("optimize_overhang: %s (%g, %g) lies outside the physical range [%g, %g]"
                         % (what, lo, hi, lo_phys, hi_phys))
    return lo, hi


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--budget", type=float, default=0.8, help="front crush budget, m")
    ap.add_argument("--voltage-range", default="0,2.25")
    ap.add_argument("--size-range", default="0.25,4")
    ap.add_argument("--counts", default="1,2,3,4")
    ap.add_argument("--grid", type=int, default=8, help="grid points per variable")
    ap.add_argument("--plot", default=os.path.join(HERE, "..", "..", "docs", "figures",
                                                   "overhang_pareto.png"))
    ap.add_argument("--no-plot", action="store_true")
    a = ap.parse_args(argv)
    if not (math.isfinite(a.budget) and a.budget > 0):
        raise SystemExit("optimize_overhang: --budget %g m must be finite and > 0" % a.budget)
    vr = pair(a.voltage_range, "--voltage-range", 0.0, 2.25)  # the paper's supply limit
    sr = pair(a.size_range, "--size-range", 1e-6, math.inf)
    counts = [int(c) for c in a.counts.split(",")]
    if any(c < 1 or c > 4 for c in counts):
        raise SystemExit("optimize_overhang: --counts %s must lie in 1..4" % a.counts)
    n = max(2, a.grid)
    volts = [vr[0] + (vr[1] - vr[0]) * i / (n - 1) for i in range(n)]
    sizes = [sr[0] * (sr[1] / sr[0]) ** (i / (n - 1)) for i in range(n)]  # geometric
    designs = [(v, z) for v in volts for z in sizes]
    everything, best = [], None
    for count in counts:
        vals = evaluate(count, designs)
        everything += [(count, d, v) for d, v in zip(designs, vals)]
        feasible = [(v[0], d) for d, v in zip(designs, vals) if v[1] <= a.budget]
        if not feasible:
            print("%d device(s): no grid design keeps the crush within %.3g m" % (count, a.budget))
            continue
        start = min(feasible)[1]
        v, z, decel, crush = refine(count, start, a.budget, vr, sr)
        print("%d device(s): voltage %.3f V, size %.3f: worst deceleration %.2f g, worst crush "
              "%.4f m" % (count, v, z, decel / mrcrash.G, crush))
        if best is None or decel < best[3]:
            best = (count, v, z, decel, crush)
    if best is None:
        print("no design meets the crush budget of %.3g m" % a.budget)
        return 1
    count, v, z, decel, crush = best
    print("optimum: %d device(s), %.3f V, size factor %.3f: occupant peak deceleration %.2f g "
          "(worst of %s km/h), front crush %.4f m <= %.3g m"
          % (count, v, z, decel / mrcrash.G, "/".join("%g" % s for s in SPEEDS_KMH), crush,
             a.budget))
    if not a.no_plot:
        plot(everything, best, a.budget, a.plot)
    return 0


def plot(everything, best, budget, path):
    """The Pareto front over the grid designs: for each crush budget, the best worst deceleration."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pts = sorted((v[1], v[0]) for (_, _, v) in everything if math.isfinite(v[0]))
    front, best_d = [], math.inf
    for crush, decel in pts:
        if decel < best_d:
            best_d = decel
            front.append((crush, decel))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([c for c, _ in pts], [d / mrcrash.G for _, d in pts], ".", color="0.7",
            label="grid designs (1-4 MRAs)")
    ax.step([c for c, _ in front], [d / mrcrash.G for _, d in front], where="post", color="C0",
            label="Pareto front")
    ax.plot([best[4]], [best[3] / mrcrash.G], "o", color="C3",
            label="optimum at %.2g m: %d MRA, %.2f V, size %.2f" % (budget, best[0], best[1], best[2]))
    ax.axvline(budget, color="C3", lw=0.8, ls="--")
    ax.set_xlabel("front crush budget (worst of 35/45/65/85 km/h), m")
    ax.set_ylabel("occupant peak deceleration (worst), g")
    ax.set_title("2-DoF integrated-M1: MRA count, voltage and size")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print("Pareto plot: %s" % os.path.relpath(path))


if __name__ == "__main__":
    sys.exit(main())
