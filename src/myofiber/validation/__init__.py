"""The validation report (docs/model/targets.md): one row per target of a
targets file (config/validation_targets.yaml) — paper value, model mean ±
bootstrap sem, the band, the status — one column per parameter set.

The package holds the generic statistics only.  It knows no condition,
study or frequency: a target names its statistic, the *role* it reads
(e.g. `base`, `phosphate`) and its frequencies; `columns` maps, per report
column, each role to a condition name; input files are matched to
(column, role) by their `condition` attribute and the `kind` of their
`protocol` attribute.

* `targets`: the targets file and its schema, the columns, the bands;
* `inputs`: indexing the input files by (column, role, kind, frequency);
* `bootstrap`: the paired bootstrap over replicates;
* `statistics`: the registered statistics (`@statistic(name)`);
* `scoring`: estimating, scoring, the report and its Markdown and JSON.

Every name below is importable from `myofiber.validation` as before."""

from __future__ import annotations

from .bootstrap import COVERAGE, N_BOOT, _nrep, boot_draws, summarize_draws
from .inputs import NEEDS, NotRun, index
from .scoring import Row, build, estimate, evaluate, fmt_value, prepare, score, to_json, to_markdown
from .statistics import (POINT_STATISTICS, STATISTICS, TWITCH_BASELINE_MS, Prepared, hill_fit,
                         statistic)
from .targets import (band_limits, band_text, check_columns, check_roles, load_targets, schema, spec_from_id,
                      target_roles)

__all__ = ["COVERAGE", "N_BOOT", "NEEDS", "NotRun", "POINT_STATISTICS", "Prepared", "Row", "STATISTICS",
           "TWITCH_BASELINE_MS", "band_limits", "band_text", "boot_draws", "build", "check_columns", "check_roles",
           "estimate", "evaluate", "fmt_value", "hill_fit", "index", "load_targets", "prepare",
           "schema", "score", "spec_from_id", "statistic", "summarize_draws", "target_roles", "to_json",
           "to_markdown"]
