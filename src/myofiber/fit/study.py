"""The fit's study (docs/fitting.md): optuna's ask-and-tell over the spec's
parameters, stored in a journal file in the output directory (it resumes,
and worker processes on one or several machines can share it), then the
best few candidates evaluated again at fresh seeds with more replicates,
and the outputs written atomically.

Budget: `trials` completed trials.  A trial stopped by SIGTERM is told
FAIL (it counts for nothing; its number is not reused), so a resumed study
continues to exactly its budget.  Counting and asking happen under a lock
file, so two workers never overshoot it."""

from __future__ import annotations

import contextlib
import json
import math
import os
import platform
import signal
import sys
import threading
from pathlib import Path

import numpy as np

from .. import ensemble as ens
from ..morris import point_seed
from .evaluate import evaluate, params_at, recipe
from .spec import FitSpec, SpecError

JOURNAL = "study.journal"
LOCK = "study.lock"
REEVAL_OFFSET = 1 << 20  # the re-evaluation's seed: point_seed(seed, REEVAL_OFFSET), no trial's
SAMPLER_OFFSET = 1 << 21
OUTPUTS = ("fit.json", "best.yaml", "trials.csv", "fit.md")


class StudyError(SpecError):
    """A study directory that does not fit the command (another spec, a broken journal)."""


# ---- signals: SIGTERM raises ensemble.Terminated, never inside a write -----------------
class _Guard:
    def __init__(self):
        self.critical = 0
        self.pending = None
        self.old = {}

    def _handler(self, signum, frame):
        if self.critical:
            self.pending = signum
        else:
            raise ens.Terminated(signum)

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self.old = {s: signal.signal(s, self._handler) for s in ens.STOP_SIGNALS}
        return self

    def __exit__(self, *exc):
        for s, h in self.old.items():
            signal.signal(s, h)

    @contextlib.contextmanager
    def write(self):
        """A block that a signal does not interrupt (a journal append)."""
        self.critical += 1
        try:
            yield
        finally:
            self.critical -= 1
            if not self.critical and self.pending is not None:
                signum, self.pending = self.pending, None
                raise ens.Terminated(signum)


@contextlib.contextmanager
def _locked(path: Path):
    import fcntl

    with open(path, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


# ---- the study ------------------------------------------------------------------------------
def storage(out: Path):
    """optuna's journal storage in `out` (a file: resumable, shared by
    workers through its lock; on NFS see docs/fitting.md)."""
    from optuna.storages.journal import JournalFileBackend, JournalStorage

    return JournalStorage(JournalFileBackend(str(out / JOURNAL)))


def sampler(spec: FitSpec, n_done: int):
    """The spec's sampler, seeded from (seed, trials completed so far): a
    run with --jobs 1 is reproducible, and so is its continuation."""
    import optuna

    s = point_seed(spec.seed, SAMPLER_OFFSET + n_done)
    if spec.sampler == "random":
        return optuna.samplers.RandomSampler(seed=s)
    if spec.sampler == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=s, n_startup_trials=min(4, spec.trials),
                                            warn_independent_sampling=False)
    return optuna.samplers.TPESampler(seed=s, n_startup_trials=min(10, max(4, spec.trials // 3)),
                                      constant_liar=True)


def open_study(spec: FitSpec, out: Path, restart: bool = False):
    """The study in `out` (created if new); refused when it was begun from
    another spec (by hash) unless `restart`, which starts it again."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    out.mkdir(parents=True, exist_ok=True)
    journal = out / JOURNAL
    if restart:
        import shutil

        for name in (JOURNAL, *OUTPUTS):
            (out / name).unlink(missing_ok=True)
        shutil.rmtree(out / "figures", ignore_errors=True)
    st = storage(out)
    with _locked(out / LOCK):
        names = [s.study_name for s in optuna.get_all_study_summaries(st, include_best_trial=False)] \
            if journal.stat().st_size else []
        if spec.name in names:
            study = optuna.load_study(study_name=spec.name, storage=st)
            got = study.user_attrs.get("spec_sha256")
            if got != spec.hash():
                raise StudyError(f"fit spec {spec.path}: the study in {out} was begun from another spec or seed "
                                 f"(hash {str(got)[:12]}, this one {spec.hash()[:12]}); give --restart to start "
                                 "it again")
        elif names:
            raise StudyError(f"{out}: holds the study {names[0]!r}, not {spec.name!r}; give --restart or another --out")
        else:
            study = optuna.create_study(study_name=spec.name, storage=st, direction="minimize")
            study.set_user_attr("spec_sha256", spec.hash())
            study.set_user_attr("spec_text", spec.text)
    return study


def _distributions(spec: FitSpec) -> dict:
    from optuna.distributions import FloatDistribution, IntDistribution

    return {p.key: (IntDistribution(0, 1) if p.kind == "overlay" else FloatDistribution(p.lo, p.hi))
            for p in spec.parameters}


def _count(study):
    from optuna.trial import TrialState

    trials = study.get_trials(deepcopy=False)
    return ([t for t in trials if t.state == TrialState.COMPLETE],
            [t for t in trials if t.state == TrialState.RUNNING])


def _fail_stale(study, guard):
    """RUNNING trials left by a dead process of this host (SIGKILL): FAIL."""
    from optuna.trial import TrialState

    host = platform.node()
    for t in _count(study)[1]:
        if t.user_attrs.get("host") == host and not _pid_alive(int(t.user_attrs.get("pid", 0))):
            with guard.write():
                study.tell(t.number, state=TrialState.FAIL, skip_if_finished=True)


def _clean(x):
    """JSON-safe (NaN -> null), as the validation report writes its numbers."""
    from ..validation.scoring import _clean as clean

    return clean(x)


def _work(spec, point, seed, factor=1, n_boot=0):
    return evaluate(spec, point, seed, factor, n_boot)


def _ask(study, spec, budget, lock, guard, dists, inflight):
    """A new trial, or None when the budget is reached (completed + running);
    it is in `inflight` before a signal can stop the process."""
    with _locked(lock):
        done, running = _count(study)
        if len(done) + len(running) >= budget:
            return None
        with guard.write():
            trial = study.ask(dists)
            inflight[trial.number] = trial
            seed = point_seed(spec.seed, trial.number)
            trial.set_user_attr("seed", seed)
            trial.set_user_attr("host", platform.node())
            trial.set_user_attr("pid", os.getpid())
    return trial, {p.key: trial.params[p.key] for p in spec.parameters}, seed


def _tell(study, trial, res, guard):
    with guard.write():
        trial.set_user_attr("targets", _clean(res["targets"]))
        trial.set_user_attr("groups", _clean(res["groups"]))
        if res["error"]:
            trial.set_user_attr("error", res["error"])
        study.tell(trial, res["objective"])


def optimize(spec: FitSpec, study, out: Path, budget: int, jobs: int = 1, progress=None, guard=None) -> None:
    """Ask, evaluate (on `jobs` processes), tell, until `budget` trials are
    complete or running."""
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    from optuna.trial import TrialState

    lock = out / LOCK
    dists = _distributions(spec)
    inflight = {}
    try:
        if jobs <= 1:
            while (got := _ask(study, spec, budget, lock, guard, dists, inflight)) is not None:
                trial, point, seed = got
                res = _work(spec, point, seed)
                _tell(study, trial, res, guard)
                del inflight[trial.number]
                progress and progress(trial.number, point, res)
            return
        with ProcessPoolExecutor(max_workers=jobs, initializer=ens._worker_init, initargs=(os.getpid(),)) as pool:
            futures = {}
            try:
                while True:
                    while len(futures) < jobs and (got := _ask(study, spec, budget, lock, guard, dists, inflight)):
                        trial, point, seed = got
                        futures[pool.submit(_work, spec, point, seed)] = (trial, point)
                    if not futures:
                        return
                    ready, _ = wait(futures, return_when=FIRST_COMPLETED)
                    for f in ready:
                        trial, point = futures.pop(f)
                        res = f.result()
                        _tell(study, trial, res, guard)
                        del inflight[trial.number]
                        progress and progress(trial.number, point, res)
            except KeyboardInterrupt:
                ens._stop_workers(pool)
                raise
    except KeyboardInterrupt:  # SIGTERM (ensemble.Terminated) or Ctrl-C: the running trials FAIL
        guard.critical += 1  # no second signal inside these writes
        try:
            for trial in inflight.values():
                study.tell(trial, state=TrialState.FAIL, skip_if_finished=True)
        finally:
            guard.critical -= 1
        raise


# ---- re-evaluation and the result ------------------------------------------------------------
def _point_of(spec, trial) -> dict:
    return {p.key: trial.params[p.key] for p in spec.parameters}


def reevaluate(spec: FitSpec, study, jobs: int, guard, n_boot: int) -> list[dict]:
    """The best `candidates` completed trials evaluated again at a fresh seed
    (the same for each) with `factor` x the replicates; cached in the study (a stopped
    re-evaluation resumes), not counted as trials."""
    done, _ = _count(study)
    top = sorted(done, key=lambda t: (t.value, t.number))[:spec.reevaluate["candidates"]]
    factor = spec.reevaluate["factor"]
    cached = study.user_attrs
    todo = [t for t in top if f"reeval:{t.number}" not in cached]
    # one fresh seed for every candidate: their differences are then free of
    # the seeds' noise (common random numbers), which is what the ranking needs
    seed = point_seed(spec.seed, REEVAL_OFFSET)
    jobs_items = [(t, _point_of(spec, t), seed) for t in todo]
    if jobs <= 1 or len(jobs_items) <= 1:
        results = ((t, p, s, evaluate(spec, p, s, factor, n_boot)) for t, p, s in jobs_items)
        for t, p, s, res in results:
            with guard.write():
                study.set_user_attr(f"reeval:{t.number}", _clean(dict(res, seed=s, factor=factor)))
    else:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=jobs, initializer=ens._worker_init, initargs=(os.getpid(),)) as pool:
            try:
                futs = [(t, s, pool.submit(_work, spec, p, s, factor, n_boot)) for t, p, s in jobs_items]
                for t, s, f in futs:
                    res = f.result()
                    with guard.write():
                        study.set_user_attr(f"reeval:{t.number}", _clean(dict(res, seed=s, factor=factor)))
            except KeyboardInterrupt:
                ens._stop_workers(pool)
                raise
    cached = study.user_attrs
    return [dict(cached[f"reeval:{t.number}"], trial=t.number, trial_objective=t.value, point=_point_of(spec, t),
                 trial_seed=t.user_attrs.get("seed")) for t in top]


def _param_entry(p, v) -> dict:
    if p.kind == "overlay":
        return {"value": int(v), "factor": int(v), "kind": "overlay"}
    if p.kind == "scale":
        return {"value": p.base * v, "factor": v, "kind": "scale", "unit": p.unit}
    return {"value": v, "factor": v / p.base if p.base else None, "kind": "range", "unit": p.unit}


def _sd_eff(t, est) -> float:
    """The spread a target allows at the best point: its sd (or its band's
    half-width) and the model's sem there, in quadrature."""
    if t.rule == "z":
        width = t.sd
    else:
        from .. import validation as val

        lo, hi = val.band_limits(t.spec.get("band"))
        width = (hi - lo) / 2 if math.isfinite(lo) and math.isfinite(hi) else abs(lo if math.isfinite(lo) else hi)
    sem = est.get("sem")
    sem = sem if sem is not None and math.isfinite(sem) else 0.0
    return math.hypot(width or 1.0, sem) / math.sqrt(t.weight)


def _observations(t, est) -> list:
    """(value of a trial's estimate, its allowed spread) per number a target
    gives: its value; a data file: each row's model value, against the
    row's sd and the best point's sem there."""
    if t.data is None:
        return [(lambda e: e.get("value"), _sd_eff(t, est))]

    def row(j):
        return lambda e: ((e.get("rows") or [])[j:j + 1] or [{}])[0].get("model")

    out = []
    for j, r in enumerate(est.get("rows") or []):
        sem = r.get("sem")
        sem = sem if sem is not None and math.isfinite(sem) else 0.0
        out.append((row(j), math.hypot(r["sd"], sem) / math.sqrt(t.weight)))
    return out


def uncertainty(spec: FitSpec, done, candidates) -> dict:
    """How well the targets pin each parameter down.  `uncertainty`: the
    Gauss-Newton (Laplace) standard deviation at the best point,
    sqrt(diag((J^T W J)^-1)), with J the targets' slopes against the
    continuous parameters (least squares over the better half of the
    completed trials, at least parameters + 2 of them; overlays enter as
    0/1 covariates) and W = 1 / (sd or band half-width, and the best
    point's sem)^2 (a data file: a row of J per row of the file); in the
    parameter's factor (scale) or unit (range); None where the targets do
    not pin it down.  Also the spread of the re-evaluated candidates and the range of the trials within 1 of the
    best trial's objective."""
    best = min(candidates, key=lambda c: (c["objective"], c["trial"]))
    keys = [p.key for p in spec.parameters]
    cont = [i for i, p in enumerate(spec.parameters) if p.kind != "overlay"]
    ranked = sorted(done, key=lambda t: (t.value, t.number))
    use = ranked[:max(len(keys) + 2, len(ranked) // 2)]
    X = np.array([[t.params[k] for k in keys] for t in use], float)
    sd = {}
    if len(use) >= len(keys) + 2:
        A = np.column_stack([np.ones(len(use)), X])
        rows = []
        for t in spec.targets:
            for get, width in _observations(t, best["targets"][t.id]):
                y = np.array([get(u.user_attrs.get("targets", {}).get(t.id) or {}) for u in use], float)
                ok = np.isfinite(y)
                if ok.sum() < len(keys) + 2:
                    continue
                coef, *_ = np.linalg.lstsq(A[ok], y[ok], rcond=None)
                rows.append(coef[1:] / width)
        if rows:
            J = np.array(rows)[:, cont]
            F = J.T @ J
            if np.linalg.cond(F) < 1e12:
                cov = np.linalg.inv(F)
                sd = {keys[i]: float(math.sqrt(max(cov[j, j], 0.0))) for j, i in enumerate(cont)}
    out = {}
    best_obj = min(t.value for t in done)
    near = [t for t in done if t.value <= best_obj + 1.0]
    for p in spec.parameters:
        cand = np.array([c["point"][p.key] for c in candidates], float)
        nv = np.array([t.params[p.key] for t in near], float)
        out[p.key] = {"candidates": {"mean": float(cand.mean()),
                                     "sd": float(cand.std(ddof=1)) if cand.size > 1 else None,
                                     "min": float(cand.min()), "max": float(cand.max()), "n": int(cand.size)},
                      "within_1": {"min": float(nv.min()), "max": float(nv.max()), "n": int(nv.size)},
                      "uncertainty": sd.get(p.key),
                      "interval95": None if p.key not in sd else
                      [best["point"][p.key] - 1.96 * sd[p.key], best["point"][p.key] + 1.96 * sd[p.key]],
                      "method": "Gauss-Newton at the best point, slopes from the trials",
                      "in": "factor" if p.kind in ("scale", "overlay") else p.unit}
    return out


def best_overlay(spec: FitSpec, point: dict) -> tuple[str, object]:
    """best.yaml's text (an overlay file: the fixed and the chosen overlays
    included, every fitted value set absolutely) and the parameter set it
    gives on top of the spec's set, checked to equal the best point's."""
    import yaml

    from ..params import overlay_info, overlay_is_path

    rec = recipe(spec, point, "base")
    ps = params_at(spec, point, "base")
    names = []
    # an overlay file given by path cannot be included (includes are names): its settings are set
    for ov in rec["overlays"]:
        if overlay_is_path(ov):
            names += [n for n in overlay_info(ov)["resolved"] if n not in names]
    rec["overlays"] = [ov for ov in rec["overlays"] if not overlay_is_path(ov)]
    for o in rec["overrides"]:
        n = o.split("=", 1)[0].rstrip("*")
        if n not in names:
            names.append(n)
    doc = {"name": f"{spec.name}_best",
           "description": f"best point of the fit {spec.name!r} (fit.json beside this file), on the set "
                          f"{spec.set!r}",
           "include": rec["overlays"],
           "set": {n: (bool(ps[n]) if isinstance(ps[n], bool) else ps[n]) for n in names}}
    if not doc["include"]:
        del doc["include"]
    text = ("# written by `myofiber fit`: an overlay file; run the fitted model with\n"
            f"#   myofiber twitch --set {spec.set} --overlay best.yaml ...\n"
            f"# spec {spec.path} (sha256 {spec.hash()[:16]}), seed {spec.seed}, parameters hash {ps.hash()};\n"
            "# the provenance in full: fit.json\n"
            + yaml.safe_dump(doc, sort_keys=False))
    return text, ps


def check_overlay_file(path: Path, spec: FitSpec, ps) -> None:
    from ..params import resolve

    got = resolve(spec.set, [str(path)])
    if got.hash() != ps.hash():
        diff = sorted(k for k in ps.values if got[k] != ps[k])
        raise RuntimeError(f"{path}: does not reproduce the best point ({', '.join(diff)})")
