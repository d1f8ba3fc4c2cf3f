"""Draws the Occupant Load Criterion's construction over the occupant pulse of the paper's 2-DoF
model (integrated MRA at M1, 35 km/h, 2.25 V): the vehicle's velocity, the virtual occupant that
flies freely at v0 for 65 mm and then slows uniformly to meet the vehicle's velocity at 300 mm,
and the two areas between them (65 mm and 235 mm of relative displacement). Writes the PNG given
as the first argument (default docs/figures/olc_2dof.png). Needs matplotlib.

    PYTHONPATH=python MRCRASH_LIBRARY=build/libmrcrash.so python3 examples/python/olc_figure.py
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import mrcrash  # noqa: E402
from mrcrash import severity  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "..", "docs", "figures", "olc_2dof.png")


def main():
    v0 = mrcrash.kmh(35.0)
    model = mrcrash.build_model("2dof_integrated_m1", speed=v0, voltage=2.25)
    res = mrcrash.run(model, t_end=0.2, sample_dt=1e-4, method="rk45_hyst", rtol=1e-9, atol=1e-12)
    t, v = list(res.time), list(res.v(model.occupant))
    with severity.result_pulse(res, model.occupant, v0) as p:
        olc = p.olc()
        asi = p.asi()
    t1, t2 = olc.t1, olc.t2
    v2 = next(vi for ti, vi in zip(t, v) if ti >= t2)
    occ = [v0 if ti <= t1 else max(v0 - olc.value * severity.G * (ti - t1), v2) if ti <= t2 else None
           for ti in t]
    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
    ax.plot([1e3 * x for x in t], v, color="k", lw=1.6, label="vehicle cabin M2, v(t)")
    ts = [x for x, o in zip(t, occ) if o is not None]
    os_ = [o for o in occ if o is not None]
    ax.plot([1e3 * x for x in ts], os_, color="tab:red", lw=1.6, label="virtual occupant")
    free = [(x, vi) for x, vi in zip(t, v) if x <= t1]
    rest = [(x, vi, o) for x, vi, o in zip(t, v, occ) if t1 <= x <= t2]
    ax.fill_between([1e3 * x for x, _ in free], [vi for _, vi in free], v0, color="tab:blue", alpha=0.3,
                    label="free flight: 65 mm")
    ax.fill_between([1e3 * x for x, _, _ in rest], [vi for _, vi, _ in rest], [o for _, _, o in rest],
                    color="tab:orange", alpha=0.3, label="restrained: 235 mm")
    ax.axvline(1e3 * t1, color="grey", ls=":", lw=1)
    ax.axvline(1e3 * t2, color="grey", ls=":", lw=1)
    ax.annotate("t1 = %.1f ms" % (1e3 * t1), (1e3 * t1, 0.3), xytext=(4, 0), textcoords="offset points")
    ax.annotate("t2 = %.1f ms" % (1e3 * t2), (1e3 * t2, 0.3), xytext=(4, 0), textcoords="offset points")
    ax.set_xlim(0, 1e3 * min(t[-1], 2.2 * t2))
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("velocity (m/s)")
    ax.set_title("OLC = %.2f g (ASI = %.3f): 2-DoF integrated M1, 35 km/h, 2.25 V" % (olc.value, asi.value))
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT)
    model.close()
    print("wrote %s: OLC %.4f g, t1 %.5f s, t2 %.5f s" % (os.path.normpath(OUT), olc.value, t1, t2))


if __name__ == "__main__":
    main()
