"""Process equivalence of two engines: does a new engine sample the same
stochastic process as the engine of another commit (3603603)?

A grid of conditions, each an ensemble of independent replicates run with
whichever `myofiber` is importable:
  * isotonic (the §8 protocol: ODE-only activation, then the load ramp):
    both sets x 20, 40, 100 Hz x a light, a middle and a heavy load
    (LOADS: fractions of the set's isometric force, fixed numbers so that
    both engines run the same loads); velocity, ATP rate and efficiency
    over the §9 analysis window;
  * isometric at the three frequencies (both sets): the isometric force;
  * twitch from rest (both sets): baseline, peak amplitude, time to peak
    (`observables.twitch_metrics` of each replicate's trace).

    PYTHONPATH=/path/to/3603603/src python benchmarks/equivalence.py run /tmp/old.json
    PYTHONPATH=src python benchmarks/equivalence.py run /tmp/new.json
    python benchmarks/equivalence.py compare /tmp/old.json /tmp/new.json

Per condition and observable: z = (mean_new - mean_old) / sqrt(sem_old^2 +
sem_new^2), over the replicates that did not slip; |z| < 4 passes.  Per
isotonic condition, the velocity distributions are compared by the
two-sample Kolmogorov-Smirnov and Anderson-Darling k-sample tests
(scipy.stats), reported as p-values; the slip counts are printed.  Both
runs use the same seed list, but two engines that consume their random
streams differently give independent samples (the z-scores assume that).
`run --method frm` runs the plain First Reaction Method of the same
engine instead (tests/test_equivalence.py uses that for its short version).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings

import numpy as np

SETS = ("paper", "reference")
FREQS = (20.0, 40.0, 100.0)
# light, middle and heavy loads (pN) per set and frequency: about 0.15, 0.45
# and 0.75 of the isometric force of that condition at 3603603
LOADS = {("paper", 20.0): (15.0, 45.0, 75.0), ("paper", 40.0): (30.0, 100.0, 160.0),
         ("paper", 100.0): (40.0, 120.0, 200.0),
         ("reference", 20.0): (15.0, 45.0, 75.0), ("reference", 40.0): (30.0, 100.0, 160.0),
         ("reference", 100.0): (40.0, 120.0, 200.0)}
ISO = ("velocity", "atp_rate", "efficiency")
TWITCH = ("baseline", "peak_amplitude", "time_to_peak")


def _isotonic(ps, f, loads, reps, seed, method, out):
    from myofiber import engine, protocols
    from myofiber import observables as obs

    act = protocols.activation(ps, f, ps["loading_duration"])
    for load in loads:
        rows = {k: [] for k in ISO}
        slips = 0
        for child in np.random.SeedSequence([seed, int(load), int(f)]).spawn(reps):
            if method == "direct":
                res, _ = protocols.isotonic(ps, act, load, child)
            else:
                res, _ = engine.run_phase_retry(ps, act.y, act.t_ms, ps["loading_duration"], act.spikes,
                                                act.t_off_ms, "force", load, seed=child, method=method)
            slips += int(res.slipped)
            o = obs.isotonic(res, load, ps)
            for k in ISO:
                rows[k].append(float(o[k]))
        out[f"isotonic {f:g} Hz {load:g} pN"] = {"slipped": slips, **rows}


def _isometric(ps, f, reps, seed, method, out):
    from myofiber import engine, protocols
    from myofiber import observables as obs

    act = protocols.activation(ps, f, ps["isometric_duration"])
    vals = []
    for child in np.random.SeedSequence([seed, 7, int(f)]).spawn(reps):
        res = engine.run_phase(ps, act.y, act.t_ms, ps["isometric_duration"], act.spikes, act.t_off_ms,
                               "length", seed=child, method=method)
        vals.append(float(obs.isometric_force(res, ps)))
    out[f"isometric {f:g} Hz"] = {"isometric_force": vals}


def _twitch(ps, reps, seed, method, out):
    from myofiber import engine, protocols
    from myofiber import excitation as ex
    from myofiber import observables as obs

    stim = protocols.twitch_stimulus(ps)
    t_pre = ps["t_pre"] * 1e3
    rec_ms, rec_s = engine.uniform_records(0.0, (t_pre + stim.after_ms) * 1e-3, ps["record_dt"])
    segs = [engine.Segment(t_pre, "length"), engine.Segment(float(rec_ms[-1]), "length")]
    y = ex.rest_state(ps, ps.to_record())
    rows = {k: [] for k in TWITCH}
    for child in np.random.SeedSequence([seed, 1]).spawn(reps):
        res = engine.run_segments(ps, y, 0.0, segs, rec_ms, stim.spikes_ms + t_pre, stim.t_off_ms + t_pre,
                                  child, method=method, record_t_s=rec_s)
        m = obs.twitch_metrics(rec_ms - t_pre, res.force)
        for k in TWITCH:
            rows[k].append(float(m[k]))
    out["twitch"] = rows


def run(path, reps, seed, method="direct", sets=SETS, freqs=FREQS, parts=("isotonic", "isometric", "twitch"),
        loading_s=None, quiet=False):
    """Run the grid; write (and return) {set: {condition: {observable: [per replicate]}}}."""
    import myofiber
    from myofiber.params import resolve

    t0 = time.perf_counter()
    data = {"package": myofiber.__file__, "replicates": reps, "seed": seed, "method": method, "sets": {}}
    for s in sets:
        ps = resolve(s) if loading_s is None else resolve(s, overrides={"loading_duration": loading_s})
        out = data["sets"].setdefault(s, {})
        for f in freqs:
            if "isotonic" in parts:
                _isotonic(ps, f, LOADS[(s, f)], reps, seed, method, out)
            if "isometric" in parts:
                _isometric(ps, f, reps, seed, method, out)
            quiet or print(f"{s} {f:g} Hz done ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
        if "twitch" in parts:
            _twitch(ps, reps, seed, method, out)
    data["wall_s"] = time.perf_counter() - t0
    if path:
        with open(path, "w") as fh:
            json.dump(data, fh)
    return data


def _stat(x):
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return x.mean(), x.std(ddof=1) / math.sqrt(len(x)), x


def table(old, new, k_sem=4.0):
    """Rows (set, condition, observable, mean_old, sem_old, mean_new, sem_new,
    z, ks_p, ad_p); ks_p / ad_p only for isotonic velocities (else NaN)."""
    from scipy import stats

    rows = []
    for s, conds in new["sets"].items():
        for cond, obs in conds.items():
            for k, v in obs.items():
                if k == "slipped":
                    continue
                (m1, s1, x1), (m2, s2, x2) = _stat(old["sets"][s][cond][k]), _stat(v)
                z = (m2 - m1) / math.hypot(s1, s2) if s1 > 0 or s2 > 0 else 0.0
                ks = ad = float("nan")
                if k == "velocity":
                    ks = float(stats.ks_2samp(x1, x2).pvalue)
                    with warnings.catch_warnings():  # its p-value is floored/capped at 0.001/0.25
                        warnings.simplefilter("ignore", UserWarning)
                        ad = float(stats.anderson_ksamp([x1, x2], variant="midrank").pvalue)
                rows.append((s, cond, k, m1, s1, m2, s2, z, ks, ad,
                             old["sets"][s][cond].get("slipped"), obs.get("slipped")))
    return rows


def compare(old_path, new_path, k_sem=4.0, out=print):
    old, new = (json.load(open(p)) for p in (old_path, new_path))
    out(f"old: {old['package']} ({old['method']}, {old['replicates']} replicates)\n"
        f"new: {new['package']} ({new['method']}, {new['replicates']} replicates)")
    rows = table(old, new, k_sem)
    out(f"| set | condition | observable | old | new | z | KS p | AD p | slipped old/new |\n"
        f"|---|---|---|---|---|---|---|---|---|")
    for s, cond, k, m1, s1, m2, s2, z, ks, ad, so, sn in rows:
        p = f"{ks:.2f} | {ad:.3f}" if k == "velocity" else " | "
        sl = f"{so}/{sn}" if so is not None else ""
        out(f"| {s} | {cond} | {k} | {m1:.5g} ± {s1:.2g} | {m2:.5g} ± {s2:.2g} | {z:+.2f} | {p} | {sl} |")
    zmax = max(abs(r[7]) for r in rows)
    kmin = min(r[8] for r in rows if r[2] == "velocity")
    ok = zmax < k_sem
    out(f"{len(rows)} rows; max |z| = {zmax:.2f} (pass if < {k_sem:g}); smallest KS p of the velocities "
        f"{kmin:.3f} over {sum(r[2] == 'velocity' for r in rows)} conditions -> {'PASS' if ok else 'FAIL'}")
    return 0 if ok else 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("out")
    r.add_argument("--reps", type=int, default=64)
    r.add_argument("--seed", type=int, default=20261221)
    r.add_argument("--method", choices=("direct", "frm"), default="direct")
    c = sub.add_parser("compare")
    c.add_argument("old")
    c.add_argument("new")
    a = ap.parse_args(argv)
    if a.cmd == "run":
        run(a.out, a.reps, a.seed, a.method)
        return 0
    return compare(a.old, a.new)


if __name__ == "__main__":
    sys.exit(main())
