"""MODEL.md §7: "a run at h_max/2 must agree with one at h_max within its
statistical error".  Isotonic case (paper set, 40 Hz, 100 pN by default),
n replicates per step size; the activation phase is recomputed with the
same h_max.  Observables over the §9 analysis window [t_ramp + 0.05 s,
0.5 s]: shortening velocity (least-squares slope of the loaded node) and
ATP rate (hydrolyses per second).  Passes if halving h_max changes both
means by less than their standard error.  Slipped runs are excluded and
counted.  Not part of pytest (slow); its output is kept in
NOTES-engine.md.

Run: python benchmarks/check_hmax.py [--reps 32] [--freq 40] [--load 100]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from myofiber import engine
from myofiber import protocols
from myofiber.params import resolve


def replicate_stats(ps, freq, load, reps, base_seed):
    act = protocols.activation(ps, freq, ps["loading_duration"])
    y, t_act, spikes, t_off = act.y, act.t_ms, act.spikes, act.t_off_ms
    t_ramp = load / ps["load_rate"]
    v, atp, slips, viol = [], [], 0, 0
    for child in np.random.SeedSequence(base_seed).spawn(reps):
        res = engine.run_phase(ps, y, t_act, ps["loading_duration"], spikes, t_off, "force", load,
                               seed=child)
        viol += res.diagnostics.get("r_bound_violations", 0) + res.diagnostics["bind_bound_violations"]
        if res.slipped:
            slips += 1
            continue
        m = res.t >= t_ramp + ps["window_offset"] - 1e-12
        tw = res.t[m]
        v.append(-np.polyfit(tw, res.x_load[m], 1)[0])
        atp.append((res.atp_cum[m][-1] - res.atp_cum[m][0]) / (tw[-1] - tw[0]))
    return np.array(v), np.array(atp), slips, viol


def summary(x):
    return x.mean(), x.std(ddof=1) / math.sqrt(len(x))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=32)
    ap.add_argument("--freq", type=float, default=40.0)
    ap.add_argument("--load", type=float, default=100.0)
    ap.add_argument("--seed", type=int, default=20261214)
    ap.add_argument("--set", default="paper")
    args = ap.parse_args(argv)
    t_start = time.perf_counter()
    ok_all = True
    base = resolve(args.set)
    h = base["h_max"]
    out = {}
    for label, ps in (("h_max", base), ("h_max/2", base.with_overrides(f"h_max={h / 2}"))):
        out[label] = replicate_stats(ps, args.freq, args.load, args.reps, args.seed)
    print(f"\n{args.set}, {args.freq:g} Hz, {args.load:g} pN, {args.reps} replicates, "
          f"h_max = {h} ms vs {h / 2} ms")
    for k, name, unit in ((0, "velocity", "nm/s"), (1, "ATP rate", "1/s")):
        (m1, s1), (m2, s2) = summary(out["h_max"][k]), summary(out["h_max/2"][k])
        diff = m2 - m1
        se = max(s1, s2)
        se_diff = math.hypot(s1, s2)
        ok = abs(diff) < se
        ok_all &= ok
        print(f"  {name:9s} h: {m1:9.2f} +- {s1:6.2f}  h/2: {m2:9.2f} +- {s2:6.2f} {unit}   "
              f"change {diff:+8.2f} (SE {se:.2f}, SE of diff {se_diff:.2f})  "
              f"{'PASS' if ok else 'FAIL'} |change| < SE")
    print(f"  slipped: h {out['h_max'][2]}, h/2 {out['h_max/2'][2]} of {args.reps}")
    print(f"  bound violations (R_active, sites): {out['h_max'][3]}, {out['h_max/2'][3]}")
    print(f"\noverall: {'PASS' if ok_all else 'FAIL'}  ({time.perf_counter() - t_start:.0f} s)")
    return 0 if ok_all else 1


if __name__ == "__main__":
    raise SystemExit(main())
