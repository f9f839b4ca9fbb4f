"""The whole fit of a spec (docs/fitting.md): the study up to its budget,
the re-evaluation of the best candidates, the uncertainty, and the output
files.  The command (`myofiber fit`) is in the CLI package."""

from __future__ import annotations

import json
from pathlib import Path


def _write(path: Path, text: str) -> None:
    from .. import io

    tmp = io.temp_path(path)
    try:
        tmp.write_text(text)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def run(spec, out: Path, jobs: int = 1, trials: int | None = None, restart: bool = False, command: str = "",
        progress=None) -> dict | None:
    """The whole fit: the study, the re-evaluation, the outputs (fit.json,
    best.yaml, trials.csv, fit.md; the figures are the command's, drawn
    from them).  `progress(number, point, result)`: called per finished
    trial, with a `close()`.  Returns the fit document, or None when other
    workers still run trials (their last one writes the outputs)."""
    from .. import io
    from . import report
    from . import study as st

    budget = spec.trials if trials is None else trials
    with st._Guard() as guard:
        s = st.open_study(spec, out, restart)
        st._fail_stale(s, guard)
        done, _ = st._count(s)
        s.sampler = st.sampler(spec, len(done))
        prog = progress(budget, min(len(done), budget)) if progress else None
        try:
            st.optimize(spec, s, out, budget, jobs, prog, guard)
        finally:
            prog and prog.close()
        with st._locked(out / st.LOCK):
            done, running = st._count(s)
            if running or len(done) < budget:
                return None
            cands = st.reevaluate(spec, s, jobs, guard, _boot(spec))
            unc = st.uncertainty(spec, done, cands)
            best = min(cands, key=lambda c: (c["objective"], c["trial"]))
            text, ps = st.best_overlay(spec, best["point"])
            failed = sum(t.state.name == "FAIL" for t in s.get_trials(deepcopy=False))
            prov = io.provenance(ps, command or "myofiber.fit", spec_sha256=spec.hash(), spec_text=spec.text,
                                 spec_path=str(spec.path))
            prov = {k: v for k, v in prov.items() if k != "parameters"}
            prov["software_versions"] = json.loads(prov["software_versions"])
            prov["parameter_recipe"] = json.loads(prov["parameter_recipe"])
            doc = report.document(spec, done, failed, cands, unc, prov, budget)
            outputs = {"fit.json": report.to_json(doc), "trials.csv": report.trials_csv(spec, done),
                       "fit.md": report.to_markdown(doc, command)}
            # best.yaml: written to a temp name, checked to reproduce the best point, then renamed
            tmp = io.temp_path(out / "best.yaml")
            try:
                tmp.write_text(text)
                st.check_overlay_file(tmp, spec, ps)
                with guard.write():
                    for name, body in outputs.items():
                        _write(out / name, body)
                    tmp.replace(out / "best.yaml")
            finally:
                tmp.unlink(missing_ok=True)
    return doc


def _boot(spec) -> int:
    from .. import validation as val

    return int(val.load_targets(spec.targets_file).get("bootstrap", {}).get("resamples", val.N_BOOT))
