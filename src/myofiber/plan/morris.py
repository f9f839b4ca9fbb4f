"""The plan of the global sensitivity (Morris) study: the sample points,
their recipes and seeds, the file names.  The design is drawn when a point's
recipe is first asked for (SALib is imported then); its size is known
without it."""

from __future__ import annotations

import shlex
from pathlib import Path

from .. import morris as gsa
from ..params import ParameterError, load_spec, resolve
from .names import PlanError, fail, fmt_num


class MorrisPlan:
    def __init__(self, config, targets, conditions, files):
        self.study = G = config["studies"]["global_sensitivity"]
        self.seed = config["seed"]
        self.conditions, self.files, self.params_dir = conditions, files, conditions.params_dir
        self.points = gsa.point_names(G["trajectories"] * (len(G["factors"]) + 1), G["repeats"])
        self.freqs = [fmt_num(f) for f in G["frequencies"]]
        self.clamp_freqs = self._check(targets)
        self._recipes = {}

    def _check(self, targets):
        """Config mistakes of the study: unknown parameters, overlays or
        outputs (cheap checks: no parameter set is resolved)."""
        G = self.study
        try:
            gsa.check_factors(G["factors"])
            _, clamp = gsa.required_files(G["outputs"], targets, G["frequencies"])
        except ValueError as exc:
            fail(f"studies.global_sensitivity: {exc}")
        specs = load_spec(self.params_dir)
        for f in G["factors"]:
            p = f.get("param")
            if p is not None and (p not in specs or specs[p].kind != "float"):
                fail(f"studies.global_sensitivity.factors: {p!r} is not a real-valued parameter of paper.yaml")
            o = f.get("overlay")
            if o is not None and not (Path(self.params_dir) / "overlays" / f"{o}.yaml").is_file():
                fail(f"studies.global_sensitivity.factors: unknown overlay {o!r}")
        return [fmt_num(f) for f in clamp]

    def recipe(self, point):
        """(base seed, {"overlays", "overrides"} added to the set's recipe) of one
        sample point (the repeats of the set's own point add nothing)."""
        G = self.study
        if not self._recipes:
            X = gsa.design(G["factors"], G["trajectories"], G["levels"], self.seed)
            off = {f["overlay"]: gsa.off_settings(f["overlay"], base_dir=self.params_dir)
                   for f in G["factors"] if "overlay" in f}
            for i, name in enumerate(self.points):
                rec = gsa.point_recipe(G["factors"], X[i], off) if i < len(X) else {"overlays": [], "overrides": []}
                self._recipes[name] = (gsa.point_seed(self.seed, i), rec)
        try:
            return self._recipes[point]
        except KeyError:
            raise PlanError(f"no sample point {point!r} in the design") from None

    def args(self, gset, point):
        c, rec = self.conditions[gset], self.recipe(point)[1]
        return self.conditions.recipe_args(c["set"], c["overlays"] + rec["overlays"], c["overrides"] + rec["overrides"])

    def parameters(self, gset, point):
        """The resolved values a point's jobs read (its set's condition plus the
        point's recipe): like every simulating rule's `parameters`, an edit of
        any of them reruns the point."""
        c, rec = self.conditions[gset], self.recipe(point)[1]
        try:
            ps = resolve(c["set"], c["overlays"] + rec["overlays"], c["overrides"] + rec["overrides"],
                         base_dir=self.params_dir)
        except ParameterError as exc:
            fail(f"studies.global_sensitivity, point {point}: {exc}")
        return ps.canonical_json()

    def loads(self, gset):
        return " ".join(self.conditions.loads_pN(gset, self.study["loads_TB"]))

    def condition(self, gset, point):
        return gsa.condition_name(gset, point)

    def file(self, s, *parts):
        return self.files.out("sensitivity_global", s, *parts)

    def point_files(self, s, point):
        """A point's F-V files and clamps."""
        return [self.file(s, "points", point, f"f{f}Hz.nc") for f in self.freqs] + [
            self.file(s, "points", point, f"clamp_f{f}Hz.nc") for f in self.clamp_freqs]

    def point_commands(self, gset, point, provenance="", jobs=1):
        """One point's runs as the arguments of `myofiber batch` (shell-quoted):
        an F-V curve per frequency, then a length clamp per clamp frequency,
        each with `--out` first (so it reads like the other rules' commands)
        and the point's recipe, seed, condition and worker count (the rule's
        threads).  One process runs them all: the start-up is paid once per
        point, not once per run."""
        shared = " ".join(x for x in (self.args(gset, point), provenance) if x)
        seed, cond = self.recipe(point)[0], shlex.quote(self.condition(gset, point))
        reps, files = self.study["replicates"], self.point_files(gset, point)
        fv, clamps = files[:len(self.freqs)], files[len(self.freqs):]
        runs = [f"isotonic --out {shlex.quote(out)} {shared} --frequency {f} --load-pN {self.loads(gset)}"
                f" --replicates {reps['isotonic']} --seed {seed} --jobs {jobs} --condition {cond}"
                for f, out in zip(self.freqs, fv)]
        runs += [f"isometric --out {shlex.quote(out)} {shared} --frequency {f} --replicates {reps['isometric']}"
                 f" --seed {seed} --jobs {jobs} --condition {cond}" for f, out in zip(self.clamp_freqs, clamps)]
        return " --then ".join(runs)

    def figures(self, s, ext):
        """The gather's figures: one mu*-sigma plane per output, the robustness."""
        outs = [o for o in self.study["outputs"] if o not in gsa.DERIVED]
        return [self.file(s, "figures", f"{stem}.{ext}") for stem in gsa.figure_names(outs + list(gsa.DERIVED))]

    def outputs(self):
        return [self.file(s, "morris.json") for s in self.study["sets"]]
