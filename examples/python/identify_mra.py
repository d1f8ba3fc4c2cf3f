"""Identification of an MR damper's Spencer (modified Bouc-Wen) parameters from a test record.

The record is a CSV file with a header and the columns time_s, displacement_m, velocity_ms,
force_N and optionally voltage_V (the commanded voltage; --voltage gives a constant one instead).
The device is run through the library's co-simulation (mrc_mra_advance from sample to sample, the
stroke a cubic Hermite through the measured displacement and velocity), starting from y = z = 0 and
u at the first voltage, and the chosen parameters (--params, default all 14; the others stay at
the paper's Table 2 values) are fitted by scipy's least squares on the force. Parameters bounded
below by 0 are fitted in logarithms (so they stay positive), x0 as it is. Standard errors come from
the Jacobian at the optimum, s^2 (J^T J)^-1 with s^2 the residual variance. Prints the parameters
with their standard errors and the RMS force error; --csv prints parameter,value,std_error lines
and a last line rms_force_error_N,<value>,.

--generate FILE writes a synthetic record instead: sinusoidal strokes (2.5 Hz, 15 mm) at 0, 0.75,
1.5 and 2.25 V, the force of a device with --true parameters (default Table 2) plus Gaussian noise
of --noise times the force's RMS (default 0.01), from --seed.

Usage: python3 examples/python/identify_mra.py --data FILE [--params c0a,c0b,...] [--csv]
       python3 examples/python/identify_mra.py --generate FILE [--true c0a=3000,...] [--noise 0.01]
"""
import argparse
import csv
import math
import os
import random
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
import mrcrash  # noqa: E402
from mrcrash import MRA, PARAM_NAMES, param_bounds, param_default  # noqa: E402


def read_record(path, voltage=None):
    cols = {"time_s": [], "displacement_m": [], "velocity_ms": [], "force_N": [], "voltage_V": []}
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in ("time_s", "displacement_m", "velocity_ms", "force_N")
                   if c not in (reader.fieldnames or [])]
        if missing:
            raise SystemExit("identify_mra: %s lacks the column(s) %s" % (path, ", ".join(missing)))
        has_v = "voltage_V" in reader.fieldnames
        for i, row in enumerate(reader):
            for c in cols:
                if c == "voltage_V" and not has_v:
                    continue
                try:
                    value = float(row[c])
                except (TypeError, ValueError):
                    raise SystemExit("identify_mra: row %d, column %s: %r is not a number"
                                     % (i + 1, c, row[c])) from None
                if not math.isfinite(value):
                    raise SystemExit("identify_mra: row %d, column %s is not finite" % (i + 1, c))
                cols[c].append(value)
    n = len(cols["time_s"])
    if not has_v:
        cols["voltage_V"] = [float(voltage or 0.0)] * n
    elif voltage is not None:
        cols["voltage_V"] = [float(voltage)] * n
    if n < 3:
        raise SystemExit("identify_mra: %s has %d rows; at least 3 are needed" % (path, n))
    return cols


def simulate(params, rec):
    """The force at every sample of the record by co-simulation of a device with params."""
    dev = MRA(**params)
    t, d, v, u = rec["time_s"], rec["displacement_m"], rec["velocity_ms"], rec["voltage_V"]
    dev.voltage = u[0]
    dev.reset()
    dev.set_stroke(d[0], v[0])
    out = [dev.force(d[0], v[0])]
    for i in range(1, len(t)):
        if u[i] != u[i - 1]:
            dev.voltage = u[i]
        out.append(dev.advance(t[i] - t[i - 1], d[i], v[i]))
    dev.close()
    return out


class Fit:
    """The map between the fitted vector and the device's parameters."""

    def __init__(self, names, fixed):
        self.names = names
        self.fixed = fixed
        self.log = [param_bounds(n)[0] >= 0.0 for n in names]

    def params(self, x):
        p = dict(self.fixed)
        for name, lg, xi in zip(self.names, self.log, x):
            p[name] = math.exp(xi) if lg else xi
        return p

    def start(self, p):
        return [math.log(p[n]) if lg else p[n] for n, lg in zip(self.names, self.log)]

    def bounds(self):
        lo = []
        for n, lg in zip(self.names, self.log):
            b = param_bounds(n)[0]
            lo.append((math.log(b) if b > 0 else -math.inf) if lg else -math.inf)
        return lo, [math.inf] * len(self.names)


def identify(rec, names, start=None):
    """(fitted parameters, standard errors, RMS force error) of the chosen names."""
    import numpy as np
    from scipy.optimize import least_squares
    start = dict(start or {n: param_default(n) for n in PARAM_NAMES})
    for n in names:
        lo, hi = param_bounds(n)
        if not (lo <= start[n] <= hi) or (n == "eta" and start[n] <= 0):
            raise SystemExit("identify_mra: starting %s = %g is outside its physical range [%g, %g]"
                             % (n, start[n], lo, hi))
    fit = Fit(names, start)
    f_meas = np.asarray(rec["force_N"])
    scale = float(np.sqrt(np.mean(f_meas ** 2))) or 1.0

    def residual(x):
        try:
            return (np.asarray(simulate(fit.params(x), rec)) - f_meas) / scale
        except mrcrash.MrcrashError:
            return np.full(len(f_meas), 1e3)

    sol = least_squares(residual, fit.start(start), bounds=fit.bounds(), method="trf",
                        x_scale="jac", xtol=1e-10, ftol=1e-10)
    r = sol.fun * scale
    m, k = len(r), len(names)
    s2 = float(r @ r) / max(1, m - k)
    jac = sol.jac * scale
    try:
        cov = np.linalg.inv(jac.T @ jac) * s2
        sd_x = np.sqrt(np.maximum(np.diag(cov), 0.0))
    except np.linalg.LinAlgError:
        sd_x = np.full(k, math.inf)
    p = fit.params(sol.x)
    # d p / d x = p for a logarithm
    errors = {n: (p[n] * sd_x[i] if fit.log[i] else sd_x[i]) for i, n in enumerate(names)}
    return p, errors, float(np.sqrt(np.mean(r ** 2)))


def generate(path, true, noise, seed):
    rng = random.Random(seed)
    dt, freq, amp = 2e-3, 2.5, 0.015
    rec = {c: [] for c in ("time_s", "displacement_m", "velocity_ms", "voltage_V")}
    steps = int(round(1.0 / freq / dt))  # one cycle per voltage
    for j, volts in enumerate((0.0, 0.75, 1.5, 2.25)):
        for i in range(steps):
            t = (j * steps + i) * dt
            w = 2 * math.pi * freq
            rec["time_s"].append(t)
            rec["displacement_m"].append(amp * math.sin(w * t))
            rec["velocity_ms"].append(amp * w * math.cos(w * t))
            rec["voltage_V"].append(volts)
    p = {n: param_default(n) for n in PARAM_NAMES}
    p.update(true)
    force = simulate(p, rec)
    rms = math.sqrt(sum(f * f for f in force) / len(force))
    force = [f + rng.gauss(0.0, noise * rms) for f in force]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "displacement_m", "velocity_ms", "force_N", "voltage_V"])
        for i in range(len(force)):
            w.writerow(["%.9g" % rec["time_s"][i], "%.17g" % rec["displacement_m"][i],
                        "%.17g" % rec["velocity_ms"][i], "%.17g" % force[i],
                        "%.17g" % rec["voltage_V"][i]])


def parse_assignments(text):
    out = {}
    for item in filter(None, (text or "").split(",")):
        name, _, value = item.partition("=")
        if name not in PARAM_NAMES:
            raise SystemExit("identify_mra: unknown parameter %r; names are %s"
                             % (name, ", ".join(PARAM_NAMES)))
        out[name] = float(value)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", help="CSV record to fit")
    ap.add_argument("--params", default="all", help="comma-separated names to fit (default all)")
    ap.add_argument("--voltage", type=float, help="constant commanded voltage (V)")
    ap.add_argument("--csv", action="store_true", help="print parameter,value,std_error CSV")
    ap.add_argument("--generate", help="write a synthetic record to this file")
    ap.add_argument("--true", help="true parameters of the synthetic record (name=value,...)")
    ap.add_argument("--noise", type=float, default=0.01)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    if a.generate:
        generate(a.generate, parse_assignments(a.true), a.noise, a.seed)
        return 0
    if not a.data:
        ap.error("--data FILE (or --generate FILE) is required")
    names = list(PARAM_NAMES) if a.params == "all" else [n for n in a.params.split(",") if n]
    for n in names:
        if n not in PARAM_NAMES:
            raise SystemExit("identify_mra: unknown parameter %r; names are %s"
                             % (n, ", ".join(PARAM_NAMES)))
    rec = read_record(a.data, a.voltage)
    p, err, rms = identify(rec, names)
    if a.csv:
        print("parameter,value,std_error")
        for n in names:
            print("%s,%.10g,%.4g" % (n, p[n], err[n]))
        print("rms_force_error_N,%.6g," % rms)
    else:
        for n in names:
            print("%-8s = %14.6g  +- %.3g" % (n, p[n], err[n]))
        print("RMS force error: %.4g N over %d samples" % (rms, len(rec["time_s"])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
