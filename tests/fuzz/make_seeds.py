#!/usr/bin/env python3
"""make_seeds.py -- writes the seed corpus of the fuzz harnesses (corpus/<harness>/) and the
regression inputs of the defects the harnesses found (regress/<harness>/, or pending/<harness>/
while the defect is not fixed), by encoding call programs exactly as the harnesses decode them:
a choice is one byte taken modulo the number of choices, an id one byte, an integer two bytes (big
end first), and a real either a byte < 224 followed by two bytes spreading [lo, hi] or the bytes
0xff 0x0f followed by the 8 bytes of the double itself (used here, so that seeds hold exact
values). The seeds include the paper's eight models at their default options, each run with every
method. Run from anywhere: python3 tests/fuzz/make_seeds.py."""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def b(*xs):
    return bytes(xs)


def real(x):
    return b(0xFF, 0x0F) + struct.pack("<d", x)


def u16(v):
    return b((v >> 8) & 0xFF, v & 0xFF)


def raw(x):
    return struct.pack("<d", x)


def write(folder, harness, name, data):
    d = os.path.join(HERE, folder, harness)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# ---- fuzz_net: ops are one byte modulo 20 --------------------------------------------------------
OP_FIXED, OP_MASS, OP_MASSLESS, OP_SPRING, OP_DASHPOT, OP_MRA, OP_FINALIZE = range(7)
OP_INITIAL, OP_SET_MASS, OP_COEF, OP_MRA_PARAM, OP_MRA_STATE, OP_VOLT, OP_SCHED, OP_CTL = range(7, 15)
OP_MODEL, OP_RUN, OP_READ, OP_RHS = 15, 16, 18, 19
METHOD_INDEX = {1: 0, 2: 1, 3: 2, 4: 3}  # RK4, RK45, RK45_HYST, RODAS


def net_model(model, fields=()):
    """mrc_model_build(model) with some options set: fields are (bit, encoded value)."""
    mask = 0
    body = b""
    for bit, enc in sorted(fields):
        mask |= 1 << bit
        body += enc
    return b(OP_MODEL, model + 1) + u16(mask) + body


def net_run(method, t_end, rtol=1e-6, atol=1e-9, h=None, max_steps=4000, sample_dt=1e-3):
    hsel = 0 if h is None else 1
    if method == 1 and h is None:
        h = 2e-5
    enc = b(OP_RUN, METHOD_INDEX[method]) + real(rtol) + real(atol) + real(t_end) + b(hsel)
    enc += real(h if h is not None else 1e-4)
    enc += u16((max_steps - 1) % 4000)
    enc += b(200) + real(sample_dt) + b(0)
    return enc


def net_controller(elem, gain, offset, node, mode=0, t_switch=0.0):
    return b(OP_CTL, elem, mode) + real(gain) + real(offset) + real(t_switch) + b(node)


def net_seeds():
    for model in range(8):
        for method in (1, 2, 3, 4):
            t_end = 0.08 if method == 3 else 0.03
            h = 2e-5 if method == 1 else None
            steps = 4000 if method != 4 else 400
            data = net_model(model) + net_run(method, t_end, h=h, max_steps=steps, sample_dt=t_end / 50)
            data += b(OP_READ, 5, 1, 1) + b(OP_RHS) + real(0.01)
            write("corpus", "net", "model%d_method%d" % (model, method), data)
    # a network built call by call: barrier, two masses, a massless node, every element kind
    data = b(OP_FIXED) + real(0.0)
    data += b(OP_MASS) + real(582.0) + real(0.0) + real(9.7)
    data += b(OP_MASS) + real(291.0) + real(0.0) + real(9.7)
    data += b(OP_MASSLESS) + real(0.0)
    data += b(OP_SPRING, 1, 0) + real(74681.0) + real(0.0)
    data += b(OP_DASHPOT, 1, 0) + real(18176.0)
    data += b(OP_SPRING, 2, 3) + real(45821.0) + real(0.0)
    data += b(OP_DASHPOT, 2, 3) + real(11196.0)
    data += b(OP_MRA, 3, 1, 2, 14) + real(0.0) + real(2.25)
    data += b(OP_SCHED, 4, 3) + real(0.0) + real(0.0) + real(0.01) + real(2.0) + real(0.01) + real(1.0)
    data += b(OP_FINALIZE)
    data += b(OP_READ, 7, 1) + b(OP_READ, 6, 3, 4) + b(OP_READ, 2, 4) + b(OP_READ, 4, 4, 3)
    data += net_run(3, 0.06, sample_dt=1e-3)
    data += b(OP_SET_MASS, 1) + real(600.0) + b(OP_COEF, 0) + real(80000.0)
    data += net_controller(4, 0.3, 0.5, 2)
    data += net_run(4, 0.02, max_steps=300, sample_dt=1e-3)
    write("corpus", "net", "built_2dof_mra", data)
    # out-of-range ids, a self loop and a floating massless node
    data = b(OP_MASS) + real(10.0) + real(0.0) + real(1.0) + b(OP_MASSLESS) + real(0.0)
    data += b(OP_SPRING, 0, 0) + real(1e3) + real(0.0) + b(OP_SPRING, 0, 233) + real(1e3) + real(0.0)
    data += b(OP_SPRING, 0, 1) + real(1e3) + real(0.0) + b(OP_FINALIZE)
    data += b(OP_DASHPOT, 0, 1) + real(10.0) + b(OP_FINALIZE) + b(OP_FINALIZE)
    data += b(OP_READ, 0, 234) + net_run(2, 0.01)
    write("corpus", "net", "bad_ids", data)

    # Issue 16, defect 2: the 1-DoF extended model (873 kg, 9.72 m/s, k 344150, c 2427, 2 MRAs)
    # under the controller 0.5 |v_M|, RK4 with h = 1.66e-5 to 0.05 s, samples every 1e-5 s: the
    # located maximum of f*d of the dashpot (746.46 J) is below a stored sample of f*d (748.34 J).
    data = net_model(2, [(0, real(9.72))]) + net_controller(2, 0.5, 0.0, 1)
    data += net_run(1, 0.05, h=1.66e-5, sample_dt=1e-5)
    write("regress", "net", "issue16_defect2_peak_fd_below_sample", data)


# ---- fuzz_mra: ops are one byte modulo 15 --------------------------------------------------------
def mra_seeds():
    adv = lambda dt, d, ddot, f=1: b(8) + real(dt) + real(d) + real(ddot) + b(f)
    data = b(0, 1 + 2) + real(400.0) + b(1) + real(2.25) + b(3)
    for k in range(1, 9):
        data += adv(1e-3, 0.01 * k, 10.0)
    data += b(4, 1) + real(0.05) + real(5.0) + b(12) + b(13, 1)
    write("corpus", "mra", "cosim_stroke", data)
    data = b(6, 2) + b(7) + real(0.02) + real(-3.0)
    for k in range(6):
        data += adv(2e-3, 0.02 - 0.004 * k, -2.0)
    data += b(2) + real(0.001) + real(1e-3) + real(1.0) + b(5, 0) + real(0.0) + real(1e-3) + real(0.0) + real(0.01) + real(0.3)
    write("corpus", "mra", "linear_interp_reversal", data)
    # Issue 16, defect 1: defaults (0 V), one advance; the filtered voltage comes back -2.4e-15
    # and mrc_mra_set_state refuses the state just read (the fuzzer's first finding, 3 bytes:
    # 0x26 0x31 0xf6; here with exact values).
    write("regress", "mra", "issue16_defect1_negative_u", b(11) + raw(0.029952808669263351) + raw(-0.3) + raw(-20.0))


# ---- fuzz_ode ----------------------------------------------------------------------------------
def ode_head(family, n, A, bvec, lam=None, mu=1.0, fault=0, tf=1.0, w=0.1, jac_fault=1):
    enc = b(family) + (b(n - 1) if family != 3 else b())
    nn = n if family != 3 else 2
    for i in range(nn):
        for j in range(nn):
            enc += real(A[i][j])
        enc += real(bvec[i])
        if family == 1:
            enc += real(lam[i])
    return enc + real(mu) + b(fault) + real(tf) + real(w) + b(jac_fault)


def ode_opts(method_index, rtol=1e-6, atol=1e-9, h=1e-3, auto_h=True, max_steps=2999):
    return b(method_index) + real(rtol) + real(atol) + real(h) + b(1 if auto_h else 0) + u16(max_steps)


def ode_init(t0, y):
    return real(t0) + b"".join(real(v) for v in y)


def ode_seeds():
    steps = b(0, 30) + real(0.1) + b(4, 0x80, 0x00) + b(0, 30) + real(0.2) + b(4, 0xFF, 0xFF) + b(3) + real(0.4) + b(7, 3)
    z4 = [[0.0] * 4 for _ in range(4)]
    for mi, name in ((0, "rk4"), (1, "rk45"), (2, "rodas")):
        write("corpus", "ode", "decay_" + name,
              ode_head(1, 2, z4, [0, 0, 0, 0], lam=[1.0, 1e3]) + ode_opts(mi) + ode_init(0.0, [1.0, -2.0]) + steps)
        A = [[-1.0, 2.0, 0, 0], [-2.0, -1.0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]
        write("corpus", "ode", "linear_" + name,
              ode_head(0, 2, A, [0.5, 0.0, 0, 0]) + ode_opts(mi) + b(6) + ode_init(0.0, [1.0, 0.0]) + steps)
        write("corpus", "ode", "vdp_" + name,
              ode_head(3, 2, z4, [0, 0], mu=100.0) + ode_opts(mi) + b(6) + ode_init(0.0, [2.0, 0.0]) + steps)
    write("corpus", "ode", "nan_after_half",
          ode_head(1, 1, z4, [0, 0, 0, 0], lam=[1.0], fault=1, tf=0.5) + ode_opts(1) + ode_init(0.0, [1.0]) + b(3) + real(0.5) + b(3) + real(0.5))
    write("corpus", "ode", "reject_window",
          ode_head(2, 3, [[-1.0, 0.5, 0, 0], [0, -2.0, 0.1, 0], [0.3, 0, -0.5, 0], [0, 0, 0, 0]], [0.1, 0.2, 0.3, 0],
                   fault=5, tf=0.1, w=0.05) + ode_opts(2) + b(6) + ode_init(0.0, [1.0, 0.5, -0.5]) + b(3) + real(0.4) + steps)


# ---- fuzz_opt: a case is one byte (odd: mrc_maximize, even: mrc_wpm) ----------------------------
def opt_max(family, a, b_off, x0_sel, tol, c=0.0, s=1.0, k=0.0, split=0.0, bad_side=0, bad=0, stop=None, x0_theta=None):
    enc = b(1, family) + real(c) + real(s) + real(k) + real(split) + b(bad_side, bad)
    enc += b(0, stop - 1) if stop else b(1)
    enc += real(a) + real(b_off) + b(1) + b(x0_sel)
    if x0_sel < 200:
        enc += u16(int(round(x0_theta * 65535)))
    return enc + real(tol)


def opt_seeds():
    # Table 8's kind of matrix: 4 models x 4 criteria (displacement and deceleration at 2 speeds)
    x = [0.62, 0.98, 30.0, 55.0]
    data = b(0, 4, 4, 1, 7)
    for i in range(4):
        data += b"".join(real(v * (1.0 + 0.05 * i)) for v in x)
    for j in range(4):
        data += real(0.3 if j < 2 else 0.2) + b(0 if j % 2 else 5)
    write("corpus", "opt", "wpm_table8", data)
    data = b(0, 2, 2, 1, 7) + real(1.0) + real(2.0) + real(3.0) + real(4.0) + real(0.5) + b(4) + real(0.5) + b(9)
    write("corpus", "opt", "wpm_bad_sense", data)
    data = opt_max(0, -1.0, 3.0, 0, 1e-8, c=0.3, s=2.0, k=1.0, x0_theta=0.2)
    data += opt_max(2, 0.0, 3.0, 0, 1e-6, c=0.1, s=2.0, x0_theta=0.5)
    data += opt_max(0, 0.0, 1.0, 205, 1e-6, c=2.0, s=1.0, k=0.0)  # the maximum at the end b
    data += opt_max(4, -1.0, 2.0, 0, 1e-9, c=0.7, stop=5, x0_theta=0.9)
    write("corpus", "opt", "maximize_mix", data)
    # Issue 16, defect 3: g NaN for t < 0.5 and 1 otherwise, from x0 = a = 0 on [0, 1]:
    # evaluations at t = -1e-6 and MRC_OK with g_max = NaN; and +inf at the end b.
    write("regress", "opt", "issue16_defect3_nan_left",
          opt_max(3, 0.0, 1.0, 205, 1e-6, s=0.0, k=1.0, split=0.5, bad_side=0, bad=0))
    write("regress", "opt", "issue16_defect3_inf_at_end",
          opt_max(3, 0.0, 1.0, 205, 1e-6, s=0.0, k=1.0, split=1.0, bad_side=1, bad=1))


if __name__ == "__main__":
    net_seeds()
    mra_seeds()
    ode_seeds()
    opt_seeds()
