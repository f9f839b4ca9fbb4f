"""The sampler comparison of docs/fitting.md: each sampler recovers known
parameters from targets the model itself made, over three seeds.

    python docs/fitting/compare_samplers.py [--stochastic] [--samplers tpe cmaes] > table.md

Deterministic: kon_Tn x 0.9 and koff_Tn x 1.15 from the excitation's mean
R_active at 20 and 100 Hz (30 trials).  --stochastic: q_bind x 1.2 from a
40 Hz clamp force (12 trials, 8 replicates; the recovery test's setting)."""

import argparse
import json
import sys
import tempfile
import textwrap
from pathlib import Path

from myofiber import cli, params
from myofiber.fit import evaluate
from myofiber.fit import spec as fspec

SAMPLERS = ("tpe", "cmaes", "random")
SEEDS = (1, 2, 3)


def deterministic(tmp: Path):
    truth = {"kon_Tn": 0.9, "koff_Tn": 1.15}
    probe = tmp / "probe.yaml"
    probe.write_text(_spec("tpe", 1, 30, 0.5, 0.5))
    s = fspec.load(probe)
    t = evaluate.evaluate(s, truth, 0)["targets"]
    v20, v100 = t["excitation_r_active_f20"]["value"], t["excitation_r_active_f100"]["value"]
    return truth, lambda sampler, seed: _spec(sampler, seed, 30, v20, v100)


def _spec(sampler, seed, trials, v20, v100):
    return textwrap.dedent(f"""\
        name: compare
        set: paper
        parameters:
          - {{param: kon_Tn, scale: [0.7, 1.3]}}
          - {{param: koff_Tn, scale: [0.7, 1.3]}}
        targets:
          - {{id: excitation_r_active_f20, value: {v20:.8g}, sd: 0.001}}
          - {{id: excitation_r_active_f100, value: {v100:.8g}, sd: 0.001}}
        budget: {{trials: {trials}, replicates: {{isometric: 1}}}}
        sampler: {sampler}
        seed: {seed}
        """)


def stochastic(tmp: Path):
    from myofiber.protocols import paper as ens

    truth = {"q_bind": 1.2}
    ps = params.resolve("paper", (), ["q_bind*=1.2"])
    target = float(ens.isometric_ensemble(ps, 40.0, 48, 777, jobs=2)["isometric_force"].values.mean())
    return truth, lambda sampler, seed: textwrap.dedent(f"""\
        name: compare
        set: paper
        parameters:
          - {{param: q_bind, scale: [0.8, 1.5]}}
        targets:
          - {{id: clamp_force_f40, value: {target:.3f}, sd: 1.5}}
        budget:
          trials: 12
          replicates: {{isometric: 8}}
          reevaluate: {{candidates: 3, factor: 6}}
        sampler: {sampler}
        seed: {seed}
        """)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--stochastic", action="store_true")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--samplers", nargs="+", default=list(SAMPLERS), choices=SAMPLERS)
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    truth, make = (stochastic if a.stochastic else deterministic)(tmp)
    print("| sampler | seed | best objective | " + " | ".join(f"{k} (truth {v:g})" for k, v in truth.items())
          + " | largest error |")
    print("|---|---|---|" + "---|" * len(truth) + "---|")
    for sampler in a.samplers:
        for seed in SEEDS:
            spec = tmp / f"{sampler}{seed}.yaml"
            spec.write_text(make(sampler, seed))
            out = tmp / f"{sampler}{seed}"
            rc = cli.main(["fit", str(spec), "--out", str(out), "--no-figures", "--jobs", str(a.jobs)])
            if rc:
                sys.exit(rc)
            doc = json.loads((out / "fit.json").read_text())
            got = {k: doc["best"]["parameters"][k]["factor"] for k in truth}
            err = max(abs(got[k] - truth[k]) for k in truth)
            print(f"| {sampler} | {seed} | {doc['best']['objective']:.3g} | "
                  + " | ".join(f"{got[k]:.3f} ± {doc['best']['parameters'][k]['uncertainty'] or float('nan'):.3f}"
                               for k in truth) + f" | {err:.3f} |", flush=True)


if __name__ == "__main__":
    main()
