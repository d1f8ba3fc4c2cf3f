#!/usr/bin/env python3
"""Regenerates the paper's figures as PNG files through the mrcrash Python binding.

One PNG per figure, written into the folder given on the command line:
  fig04_mra_characterisation.png  Fig. 4: one MRA driven by a 1.5 cm, 2.5 Hz sinusoidal stroke at
                                  0, 0.75, 1.5 and 2.25 V: force vs time, displacement, velocity.
  fig07_1dof_kinematics.png       Fig. 7: 1-DoF base, integrated and extended models at 35 km/h,
                                  2.25 V: displacement, velocity and deceleration vs time.
  fig08_1dof_mra_force_voltage.png  Fig. 8: MRA force of the 1-DoF integrated model at 35 km/h
                                  for each voltage: vs time, stroke, stroke rate.
  fig09_1dof_mra_force_speed.png  Fig. 9: the same at 2.25 V for 35, 45, 65 and 85 km/h.
  fig11_2dof_kinematics.png       Fig. 11: the five 2-DoF models at 35 km/h, 2.25 V: displacement,
                                  velocity and deceleration of the occupant cabin M2 and front M1.
  fig12_2dof_peaks_vs_speed.png   Fig. 12: peak displacement and deceleration of M2 and M1 vs
                                  impact speed, 35-85 km/h, 2.25 V (the paper's Table 9 marked).
  fig13_2dof_mra_force.png        Fig. 13: MRA force of the 2-DoF integrated M1 and M2 models at
                                  35 km/h, 2.25 V: vs time, stroke, stroke rate.
MRA forces are per device (each model element stands for two identical MRAs). Usage:
  PYTHONPATH=python python3 examples/python/figures.py docs/figures [--only fig04,fig12]
Needs numpy and matplotlib besides the binding.
"""

import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import mrcrash  # noqa: E402

G = mrcrash.G  # the paper prints decelerations in g with 9.81 m/s^2
VOLTAGES = (0.0, 0.75, 1.5, 2.25)
SPEEDS_KMH = (35, 45, 65, 85)
RUN = dict(rtol=1e-8, atol=1e-10)  # tight enough that no curve changes visibly when tightened

LABEL = {
    "1dof_base": "base", "1dof_integrated": "integrated", "1dof_extended": "extended",
    "2dof_base": "base", "2dof_integrated_m1": "integrated M1", "2dof_extended_m1": "extended M1",
    "2dof_integrated_m2": "integrated M2", "2dof_extended_m2": "extended M2",
}
MODELS_2DOF = ("2dof_base", "2dof_integrated_m1", "2dof_extended_m1", "2dof_integrated_m2",
               "2dof_extended_m2")
# The paper's Table 9: occupant cabin M2, max displacement (m) and deceleration (g) at 35-85 km/h.
TABLE9 = {
    "2dof_base": ((0.5334, 0.6858, 0.9906, 1.2955), (11.8476, 15.2326, 22.0026, 28.7727)),
    "2dof_integrated_m1": ((0.4718, 0.6079, 0.8800, 1.1522), (13.5796, 17.429, 25.1279, 32.8267)),
    "2dof_extended_m1": ((1.2614, 1.6282, 2.3617, 3.0952), (4.2584, 5.4326, 7.7811, 10.1295)),
    "2dof_integrated_m2": ((0.4752, 0.6135, 0.8902, 1.1669), (13.4408, 17.2303, 24.8098, 32.3898)),
    "2dof_extended_m2": ((0.8542, 1.1093, 1.6198, 2.1305), (14.3038, 18.3907, 26.5643, 34.7379)),
}


def simulate(model, t_end, sample_dt=2.5e-4, **options):
    """(model network, result) of one run; the caller closes both."""
    net = mrcrash.build_model(model, **options)
    return net, net.run(t_end=t_end, sample_dt=sample_dt, **RUN)


def mra_series(model, t_end, **options):
    """Time, stroke (m), stroke rate (m/s) and force per device (N) of a model's MRA element."""
    net, res = simulate(model, t_end, **options)
    with net, res:
        count = net.mra_count(net.mra)
        return (res.time, res.d(net.mra), res.ddot(net.mra), res.force(net.mra) / count)


def save(fig, folder, name):
    path = os.path.join(folder, name)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    print(path)


def arrow_along(ax, x, y, i, color):
    """An arrow on a curve at sample i, pointing the way the curve is travelled."""
    ax.annotate("", xy=(x[i + 1], y[i + 1]), xytext=(x[i], y[i]),
                arrowprops=dict(arrowstyle="-|>", color=color, lw=1.5, mutation_scale=16))


# ---- Fig. 4 ---------------------------------------------------------------------------------
def fig04(folder):
    amplitude, hz, dt, periods = 0.015, 2.5, 2.5e-4, 3
    w = 2 * np.pi * hz
    t = np.arange(0.0, periods / hz + dt / 2, dt)
    d, ddot = amplitude * np.sin(w * t), amplitude * w * np.cos(w * t)
    last = t >= (periods - 1) / hz - dt / 2  # the last period: the steady loop
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for v in VOLTAGES:
        with mrcrash.MRA(voltage=v) as device:  # u starts at v: the device was on before
            force = device.drive(t, d, ddot)
        line, = axes[0].plot(t, force / 1e3, label="%.2f V" % v)
        c = line.get_color()
        axes[1].plot(d[last] * 100, force[last] / 1e3, color=c, label="%.2f V" % v)
        axes[2].plot(ddot[last] * 100, force[last] / 1e3, color=c, label="%.2f V" % v)
        if v == VOLTAGES[-1]:
            k = np.flatnonzero(last)[0] + int(0.1 / hz / dt)
            arrow_along(axes[1], d * 100, force / 1e3, k, c)
            # just past the stroke's turning point, where the loop is open
            k = np.flatnonzero(last)[0] + int(0.262 / hz / dt)
            arrow_along(axes[2], ddot * 100, force / 1e3, k, c)
    axes[0].set(xlabel="time (s)", ylabel="force (kN)", title="(a) force vs time")
    axes[1].set(xlabel="displacement (cm)", ylabel="force (kN)",
                title="(b) force vs displacement (clockwise)")
    axes[2].set(xlabel="velocity (cm/s)", ylabel="force (kN)",
                title="(c) force vs velocity (anti-clockwise)")
    lo, hi = axes[0].get_ylim()
    axes[0].set_ylim(lo, hi + 0.3 * (hi - lo))  # room for the legend above the curves
    axes[0].legend(loc="upper center", ncol=4, fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    for ax in axes[1:]:
        ax.legend(loc="best", fontsize=8)
    fig.suptitle("Fig. 4: MRA response to a 1.5 cm, 2.5 Hz sinusoidal stroke (Table 2 parameters)")
    fig.tight_layout()
    save(fig, folder, "fig04_mra_characterisation.png")


# ---- Figs. 7 and 11 -------------------------------------------------------------------------
def kinematics(res, node):
    return res.x(node), res.v(node), -res.a(node) / G


def fig07(folder, t_end=0.4):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for model in ("1dof_base", "1dof_integrated", "1dof_extended"):
        net, res = simulate(model, t_end)
        with net, res:
            t = res.time
            for ax, series in zip(axes, kinematics(res, net.front)):
                ax.plot(t, series, label=LABEL[model])
    axes[0].set(xlabel="time (s)", ylabel="displacement (m)", title="(a) vehicle displacement")
    axes[1].set(xlabel="time (s)", ylabel="velocity (m/s)", title="(b) vehicle velocity")
    axes[2].set(xlabel="time (s)", ylabel="deceleration (g)", title="(c) vehicle deceleration")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle("Fig. 7: 1-DoF models at 35 km/h, MRAs at 2.25 V")
    fig.tight_layout()
    save(fig, folder, "fig07_1dof_kinematics.png")


def fig11(folder, t_end=0.4):
    fig, axes = plt.subplots(3, 2, figsize=(13, 11), sharex=True)
    for model in MODELS_2DOF:
        net, res = simulate(model, t_end)
        with net, res:
            t = res.time
            for col, node in enumerate((net.occupant, net.front)):
                for row, series in enumerate(kinematics(res, node)):
                    axes[row, col].plot(t, series, label=LABEL[model])
    for col, who in enumerate(("occupant cabin M2", "vehicle front M1")):
        axes[0, col].set(ylabel="displacement (m)", title="(a) %s: displacement" % who)
        axes[1, col].set(ylabel="velocity (m/s)", title="(b) %s: velocity" % who)
        axes[2, col].set(ylabel="deceleration (g)", title="(c) %s: deceleration" % who,
                         xlabel="time (s)")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle("Fig. 11: 2-DoF models at 35 km/h, MRAs at 2.25 V")
    fig.tight_layout()
    save(fig, folder, "fig11_2dof_kinematics.png")


# ---- Figs. 8, 9 and 13: MRA force loops -----------------------------------------------------
def force_panels(axes, t, d, ddot, f, label):
    line, = axes[0].plot(t, f / 1e3, label=label, lw=1.1)
    axes[1].plot(d, f / 1e3, color=line.get_color(), label=label, lw=1.1)
    axes[2].plot(ddot, f / 1e3, color=line.get_color(), label=label, lw=1.1)


def label_force_axes(axes):
    axes[0].set(xlabel="time (s)", ylabel="force per MRA (kN)", title="(a) force vs time")
    axes[1].set(xlabel="stroke (m)", ylabel="force per MRA (kN)", title="(b) force vs stroke")
    axes[2].set(xlabel="stroke rate (m/s)", ylabel="force per MRA (kN)",
                title="(c) force vs stroke rate")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.axvline(0.0, color="0.5", lw=0.6)
        ax.legend(loc="best", fontsize=8)


def fig08(folder, t_end=1.0):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for v in VOLTAGES:
        force_panels(axes, *mra_series("1dof_integrated", t_end, voltage=v), label="%.2f V" % v)
    label_force_axes(axes)
    fig.suptitle("Fig. 8: MRA of the 1-DoF integrated model at 35 km/h, per voltage")
    fig.tight_layout()
    save(fig, folder, "fig08_1dof_mra_force_voltage.png")


def fig09(folder, t_end=1.0):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for s in SPEEDS_KMH:
        force_panels(axes, *mra_series("1dof_integrated", t_end, speed=mrcrash.kmh(s)),
                     label="%d km/h" % s)
    label_force_axes(axes)
    fig.suptitle("Fig. 9: MRA of the 1-DoF integrated model at 2.25 V, per impact speed")
    fig.tight_layout()
    save(fig, folder, "fig09_1dof_mra_force_speed.png")


def fig13(folder, t_end=0.6):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for model in ("2dof_integrated_m1", "2dof_integrated_m2"):
        force_panels(axes, *mra_series(model, t_end), label=LABEL[model])
    label_force_axes(axes)
    fig.suptitle("Fig. 13: MRA of the 2-DoF integrated models at 35 km/h, 2.25 V")
    fig.tight_layout()
    save(fig, folder, "fig13_2dof_mra_force.png")


# ---- Fig. 12 --------------------------------------------------------------------------------
def fig12(folder, t_end=1.0):
    speeds = np.arange(35, 86, 5)
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2))
    for model in MODELS_2DOF:
        peaks = {"occupant": ([], []), "front": ([], [])}
        for s in speeds:
            net, res = simulate(model, t_end, sample_dt=0.0, speed=mrcrash.kmh(s))
            with net, res:
                for who in peaks:
                    node = getattr(net, who)
                    peaks[who][0].append(res.max_x(node).value)
                    peaks[who][1].append(res.max_abs_a(node).value / G)
        # the base model drawn wide underneath, so that curves it coincides with stay visible
        lw = 4.0 if model == "2dof_base" else 1.6
        alpha = 0.45 if model == "2dof_base" else 1.0
        style = dict(lw=lw, alpha=alpha)
        line, = axes[0].plot(speeds, peaks["occupant"][0], "-", label=LABEL[model] + ", M2",
                             **style)
        c = line.get_color()
        axes[0].plot(speeds, peaks["front"][0], "--", color=c, label=LABEL[model] + ", M1",
                     **style)
        axes[1].plot(speeds, peaks["occupant"][1], "-", color=c, label=LABEL[model] + ", M2",
                     **style)
        axes[1].plot(speeds, peaks["front"][1], "--", color=c, label=LABEL[model] + ", M1",
                     **style)
        disp, decel = TABLE9[model]
        axes[0].plot(SPEEDS_KMH, disp, "o", mfc="none", color=c)
        axes[1].plot(SPEEDS_KMH, decel, "o", mfc="none", color=c)
    axes[0].plot([], [], "o", mfc="none", color="0.3", label="paper, Table 9 (M2)")
    axes[1].plot([], [], "o", mfc="none", color="0.3", label="paper, Table 9 (M2)")
    axes[0].set(xlabel="impact speed (km/h)", ylabel="peak displacement (m)",
                title="(a) peak displacement vs speed")
    axes[1].set(xlabel="impact speed (km/h)", ylabel="peak deceleration (g)",
                title="(b) peak deceleration vs speed")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=7, ncol=2)
    fig.suptitle("Fig. 12: 2-DoF models at 2.25 V, peaks over %g s (M2 solid, M1 dashed)" % t_end)
    fig.tight_layout()
    save(fig, folder, "fig12_2dof_peaks_vs_speed.png")


FIGURES = {"fig04": fig04, "fig07": fig07, "fig08": fig08, "fig09": fig09, "fig11": fig11,
           "fig12": fig12, "fig13": fig13}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", help="folder to write the PNG files into (created if needed)")
    parser.add_argument("--only", default="", help="comma-separated subset, e.g. fig04,fig12")
    args = parser.parse_args(argv)
    chosen = [f for f in args.only.split(",") if f] or list(FIGURES)
    unknown = [f for f in chosen if f not in FIGURES]
    if unknown:
        parser.error("unknown figure(s) %s; choose from %s"
                     % (", ".join(unknown), ", ".join(FIGURES)))
    os.makedirs(args.folder, exist_ok=True)
    for name in chosen:
        FIGURES[name](args.folder)
    return 0


if __name__ == "__main__":
    sys.exit(main())
