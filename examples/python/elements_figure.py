#!/usr/bin/env python3
"""The paper's 2-DoF integrated-M1 model at 35 km/h (2.25 V), bonded as in the paper and with the
front structure acting on the barrier through contact and crush, as one PNG:
  fig_elements_2dof_contact_crush.png  displacement and velocity of the cabin M2 and front M1.
Bonded: the paper's network (k3|c3 and the MRA between M1 and the barrier, k4|c4 between M1 and
M2). Contact + crush: k3 is a crush element loading along the same line F = k3 d and unloading at
10 k3 (permanent set), c3 acts through a contact with the barrier (no tension), and the MRA is
bonded as in the paper. Usage:
  PYTHONPATH=python python3 examples/python/elements_figure.py docs/figures
Needs matplotlib (Debian python3-matplotlib) besides the binding.
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import mrcrash  # noqa: E402

RUN = dict(t_end=0.3, sample_dt=5e-4, rtol=1e-8, atol=1e-10)


def bonded():
    return mrcrash.build_model("2dof_integrated_m1", speed=mrcrash.kmh(35), voltage=2.25)


def contact_crush(o):
    """The same masses, MRA and M1-M2 structure; the barrier-side structure by crush + contact."""
    v0 = o["speed"]
    net = mrcrash.Network()
    barrier = net.add_fixed(0.0)
    front = net.add_mass(o["m1"], 0.0, v0)
    cabin = net.add_mass(o["m2"], 0.0, v0)
    k3, c3 = o["k3"], o["c3"]
    net.add_crush(front, barrier, [0.0, 1.0], [0.0, k3], 10.0 * k3)
    net.add_contact(front, barrier, 1e-9 * k3, c3)  # the damping, pushing only
    net.add_spring(cabin, front, o["k4"])
    net.add_dashpot(cabin, front, o["c4"])
    mra = mrcrash.MRA()
    mra.voltage = 2.25
    net.add_mra(front, barrier, mra, o["mra_count"])
    mra.close()
    net.finalize()
    return net, front, cabin


def main(argv):
    if len(argv) != 2:
        sys.stderr.write("usage: elements_figure.py OUTPUT_FOLDER\n")
        return 2
    out = argv[1]
    os.makedirs(out, exist_ok=True)
    runs = []
    with bonded() as model:
        with mrcrash.run(model, **RUN) as r:
            runs.append(("bonded", r.time, r.x(model.front), r.v(model.front), r.x(model.occupant),
                         r.v(model.occupant)))
        options = model.options
    net, front, cabin = contact_crush(options)
    with net:
        with mrcrash.run(net, **RUN) as r:
            runs.append(("contact + crush", r.time, r.x(front), r.v(front), r.x(cabin), r.v(cabin)))
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for (label, t, x1, v1, x2, v2), style in zip(runs, ("-", "--")):
        ax[0].plot(t, x2, "C0" + style, label="M2 " + label)
        ax[0].plot(t, x1, "C1" + style, label="M1 " + label)
        ax[1].plot(t, v2, "C0" + style, label="M2 " + label)
        ax[1].plot(t, v1, "C1" + style, label="M1 " + label)
    ax[0].set(xlabel="time (s)", ylabel="displacement (m)")
    ax[1].set(xlabel="time (s)", ylabel="velocity (m/s)")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle("2-DoF integrated M1, 35 km/h, 2.25 V: bonded vs contact + crush")
    fig.tight_layout()
    path = os.path.join(out, "fig_elements_2dof_contact_crush.png")
    fig.savefig(path, dpi=110)
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
