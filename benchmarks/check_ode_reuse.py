"""How far does the engine's reuse of the ROS2 factor (`excitation.ros2_grid`,
ROS2 as a W-method) move the excitation solution, compared with the ODE's
own step-size error?

The excitation ODE alone (A held at its rest value, no motors) through a
train at F Hz for 0.5 s from rest, on the engine's grid (h_max, h_ap near
spikes: `excitation.next_step_end`), three ways:
  * fresh: every step `ros2_stages(..., fresh=True)` (3603603's grid steps);
  * reuse: `ros2_grid` with engine.ODE_REUSE_STEPS;
  * half: fresh steps of h/2 (each grid step as two), the reference for the
    step-size error.
Printed: the largest |R_active| difference over the grid points, reuse vs
fresh against fresh vs half, and the same for Ca in the myoplasm.

    PYTHONPATH=src python benchmarks/check_ode_reuse.py [--freq 40] [--reuse 8]
"""

from __future__ import annotations

import argparse

import numpy as np
from numba import njit

from myofiber import engine
from myofiber import excitation as ex
from myofiber.params import resolve


@njit
def _run(y, p, spikes, t_off, t_end, ws, wg, wst, mode, n_reuse, R, CA):
    J, w, v, ip, dia, straight = ws
    t = 0.0
    k = 0
    while t < t_end and k < R.shape[0]:
        t_next = ex.next_step_end(t, t_end, p, spikes, t_off)
        h = t_next - t
        if mode == 0:
            ex.ros2_stages(t, y, h, p, spikes, t_off, J, w, v, ip, dia, straight, True)
        elif mode == 1:
            ex.ros2_grid(t, y, h, p, spikes, t_off, J, w, v, ip, dia, straight, wg, wst, n_reuse)
        else:
            ex.ros2_stages(t, y, 0.5 * h, p, spikes, t_off, J, w, v, ip, dia, straight, True)
            ex.ros2_stages(t + 0.5 * h, y, 0.5 * h, p, spikes, t_off, J, w, v, ip, dia, straight, True)
        t = t_next
        R[k] = (y[ex.D2] + y[ex.A]) / p.Tn_tot
        CA[k] = y[ex.TMP + ex.CA]
        k += 1
    return k


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", default="paper")
    ap.add_argument("--freq", type=float, default=40.0)
    ap.add_argument("--reuse", type=int, default=engine.ODE_REUSE_STEPS)
    a = ap.parse_args(argv)
    ps = resolve(a.set)
    p = ps.to_record()
    t_end = 500.0
    spikes = ex.spike_train(a.freq, 0.0, t_end)
    out = {}
    for mode, name in ((0, "fresh"), (1, "reuse"), (2, "half")):
        y = ex.rest_state(ps, p)
        ws = ex.make_workspace(p)
        wg, wst = np.zeros_like(ws[1]), np.array([-1.0, 0.0, 0.0])
        R, CA = np.zeros(100_000), np.zeros(100_000)
        k = _run(y, p, spikes, t_end, t_end, ws, wg, wst, mode, float(a.reuse), R, CA)
        out[name] = (R[:k], CA[:k])
    (rf, cf), (rr, cr), (rh, ch) = out["fresh"], out["reuse"], out["half"]
    print(f"{a.set}, {a.freq:g} Hz, 0.5 s from rest, {rf.size} grid steps, reuse {a.reuse}")
    print(f"  max |R_active|: reuse - fresh {np.max(np.abs(rr - rf)):.3e}   fresh - half {np.max(np.abs(rf - rh)):.3e}"
          f"   (R_active at the end {rf[-1]:.6f})")
    print(f"  max |Ca_TMP| : reuse - fresh {np.max(np.abs(cr - cf)):.3e}   fresh - half {np.max(np.abs(cf - ch)):.3e}")


if __name__ == "__main__":
    main()
