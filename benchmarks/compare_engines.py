"""Does the engine sample the same process as the engine of commit b1752cd
(issue 10)?  Isotonic ensembles (paper set, 40 Hz, loads 30, 100, 200 pN,
128 replicates each, §8 protocol) with whichever `myofiber` is importable:

    # the old engine, from an export of that commit
    mkdir -p /tmp/old && git archive b1752cd src | tar -x -C /tmp/old
    PYTHONPATH=/tmp/old/src python benchmarks/compare_engines.py run /tmp/old.json
    # this engine
    PYTHONPATH=src python benchmarks/compare_engines.py run /tmp/new.json
    python benchmarks/compare_engines.py compare /tmp/old.json /tmp/new.json
    # speed of either engine in the same session (events per CPU second)
    PYTHONPATH=/tmp/old/src python benchmarks/compare_engines.py speed

Criterion: for velocity, ATP rate and efficiency (MODEL.md §9, over the
analysis window), |mean_new - mean_old| < 4 sqrt(sem_old^2 + sem_new^2) at
every load.  Slipped runs have NaN observables; they are excluded from the
means and their counts are compared too (printed, not a criterion).
Output kept in NOTES-engine.md.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

NAMES = ("velocity", "atp_rate", "efficiency")


def run(out, set_name, freq, loads, reps, seed):
    import myofiber
    from myofiber import observables as obs
    from myofiber import protocols
    from myofiber.params import resolve

    ps = resolve(set_name)
    act = protocols.activation(ps, freq, ps["loading_duration"])
    data = {"set": set_name, "frequency_hz": freq, "replicates": reps, "seed": seed,
            "package": myofiber.__file__, "loads": {}}
    t_start = time.perf_counter()
    for load in loads:
        rows = {k: [] for k in NAMES}
        slips = 0
        for child in np.random.SeedSequence([seed, int(load)]).spawn(reps):
            res, _ = protocols.isotonic(ps, act, load, child)
            slips += int(res.slipped)
            o = obs.isotonic(res, load, ps)
            for k in NAMES:
                rows[k].append(float(o[k]))
        data["loads"][str(load)] = {"slipped": slips, **rows}
    data["wall_s"] = time.perf_counter() - t_start
    with open(out, "w") as fh:
        json.dump(data, fh)
    print(f"{out}: {len(loads)} loads x {reps} replicates in {data['wall_s']:.1f} s")


def speed(reps, r_fixed=0.458):
    """Events per CPU second of the benchmark replicate (paper, 40 Hz, 100 pN),
    whole and motors alone, with whichever engine is importable."""
    import time

    from myofiber import engine, protocols
    from myofiber.params import resolve

    ps = resolve("paper")
    act = protocols.activation(ps, 40.0, ps["loading_duration"])

    def one(seed, **kw):
        c = time.thread_time()
        r = engine.run_phase(ps, act.y, act.t_ms, ps["loading_duration"], act.spikes, act.t_off_ms,
                             "force", 100.0, seed=seed, **kw)
        return r.diagnostics["n_events"] / (time.thread_time() - c)

    one(0), one(0, r_active_fixed=r_fixed)  # compile / load the cache
    w = np.median([one(1 + r) for r in range(reps)])
    m = np.median([one(1 + r, r_active_fixed=r_fixed) for r in range(reps)])
    print(f"{engine.__file__}: whole {w:,.0f}  motors alone {m:,.0f} events per CPU s  ratio {w / m:.2f}")


def twitch(out, reps, seed):
    """Per-replicate twitch measures (paper, §8 twitch from rest, length
    control), where R_active moves fastest: baseline force (mean over the
    50 ms before the stimulus), peak rise above it, time of the peak, and
    the mean rise over 0-300 ms."""
    import myofiber
    from myofiber import protocols
    from myofiber.params import resolve

    ps = resolve("paper")
    stim = protocols.twitch_stimulus(ps)
    rows = {k: [] for k in TWITCH}
    for child in np.random.SeedSequence([seed, 1]).spawn(reps):
        res, t = protocols.prestimulated(ps, stim, child)
        f = res.force
        base = float(np.mean(f[(t >= -50.0) & (t < 0.0)]))
        after = t >= 0.0
        k = int(np.argmax(f[after]))
        rows["baseline"].append(base)
        rows["peak_rise"].append(float(f[after][k] - base))
        rows["time_to_peak"].append(float(t[after][k]))
        rows["mean_rise_300ms"].append(float(np.mean(f[after & (t <= 300.0)]) - base))
    data = {"package": myofiber.__file__, "replicates": reps, "seed": seed, "twitch": rows}
    with open(out, "w") as fh:
        json.dump(data, fh)
    print(f"{out}: {reps} twitch replicates")


TWITCH = ("baseline", "peak_rise", "time_to_peak", "mean_rise_300ms")


def compare_twitch(old_file, new_file, k_sem=4.0):
    old, new = (json.load(open(f)) for f in (old_file, new_file))
    print(f"old: {old['package']}\nnew: {new['package']}\ntwitch, {new['replicates']} replicates")
    ok = True
    for k in TWITCH:
        (m1, s1, _), (m2, s2, _) = _stat(old["twitch"][k]), _stat(new["twitch"][k])
        z = (m2 - m1) / math.hypot(s1, s2)
        ok &= abs(z) < k_sem
        print(f"{k:>16} {m1:10.3f} +- {s1:7.3f} {m2:10.3f} +- {s2:7.3f} {z:+6.2f} "
              f"{'PASS' if abs(z) < k_sem else 'FAIL'}")
    print("overall:", "PASS" if ok else "FAIL")
    return 0 if ok else 1


def _stat(x):
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return x.mean(), x.std(ddof=1) / math.sqrt(len(x)), len(x)


def compare(old_file, new_file, k_sem=4.0):
    old, new = (json.load(open(f)) for f in (old_file, new_file))
    ok = True
    print(f"old: {old.get('package')}\nnew: {new.get('package')}")
    print(f"{new['set']}, {new['frequency_hz']:g} Hz, {new['replicates']} replicates per load; "
          f"pass if |new - old| < {k_sem:g} combined sem")
    print(f"{'load':>6} {'observable':>11} {'old':>22} {'new':>22} {'z':>6}")
    for load, o in old["loads"].items():
        n = new["loads"][load]
        for k in NAMES:
            (m1, s1, n1), (m2, s2, n2) = _stat(o[k]), _stat(n[k])
            z = (m2 - m1) / math.hypot(s1, s2)
            good = abs(z) < k_sem
            ok &= good
            print(f"{float(load):6.0f} {k:>11} {m1:12.4g} +- {s1:7.3g} {m2:12.4g} +- {s2:7.3g} "
                  f"{z:+6.2f} {'PASS' if good else 'FAIL'}")
        print(f"{'':6} {'slipped':>11} {o['slipped']:>22d} {n['slipped']:>22d}")
    print(f"wall: old {old['wall_s']:.1f} s, new {new['wall_s']:.1f} s (same machine, not "
          f"necessarily the same load)")
    print("overall:", "PASS" if ok else "FAIL")
    return 0 if ok else 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("out")
    r.add_argument("--set", default="paper")
    r.add_argument("--freq", type=float, default=40.0)
    r.add_argument("--loads", type=float, nargs="+", default=[30.0, 100.0, 200.0])
    r.add_argument("--reps", type=int, default=128)
    r.add_argument("--seed", type=int, default=20261215)
    c = sub.add_parser("compare")
    c.add_argument("old")
    c.add_argument("new")
    tw = sub.add_parser("twitch")
    tw.add_argument("out")
    tw.add_argument("--reps", type=int, default=128)
    tw.add_argument("--seed", type=int, default=20261215)
    tc = sub.add_parser("compare-twitch")
    tc.add_argument("old")
    tc.add_argument("new")
    sp = sub.add_parser("speed")
    sp.add_argument("--reps", type=int, default=7)
    args = ap.parse_args(argv)
    if args.cmd == "twitch":
        twitch(args.out, args.reps, args.seed)
        return 0
    if args.cmd == "compare-twitch":
        return compare_twitch(args.old, args.new)
    if args.cmd == "speed":
        speed(args.reps)
        return 0
    if args.cmd == "run":
        run(args.out, args.set, args.freq, args.loads, args.reps, args.seed)
        return 0
    return compare(args.old, args.new)


if __name__ == "__main__":
    sys.exit(main())
