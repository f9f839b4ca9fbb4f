# myofiber: every figure of Xu & Chen 2026 for every figure set, the
# validation report and the attribution study from one DAG.
#   snakemake --cores 2                 everything (profiles/default)
#   snakemake --profile profiles/quick  a few-minute demonstration
#   snakemake --profile profiles/slurm  the same DAG on a SLURM cluster
# Rules are thin: they call the `myofiber` CLI.  Each simulation job's
# `params:` carries the resolved parameters it uses, so editing one
# parameter reruns exactly the jobs that read it.

from snakemake.utils import min_version, validate

min_version("8.0")


configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"


wildcard_constraints:
    condition=plan.CONDITION,
    figset=plan.CONDITION,
    freq=plan.NUMBER,
    load=plan.NUMBER,
    protocol="|".join(plan.SERIES),
    pname=r"[A-Za-z0-9_-]+",
    fig="|".join(FIG.FIGURE_NAMES),
    gset=plan.CONDITION,
    point="(p|base)[0-9]+",


include: "workflow/rules/excitation.smk"
include: "workflow/rules/simulation.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/validation.smk"
include: "workflow/rules/attribution.smk"
include: "workflow/rules/protocols.smk"
include: "workflow/rules/global_sensitivity.smk"


rule all:
    """Every figure of every figure set, the audit figure, the validation
    report, the attribution study and the configured protocol files (and
    the global sensitivity study where the config puts it in: the quick
    profile)."""
    default_target: True
    input:
        FIG.figure_outputs(),
        PLAN.protocol_outputs,
        PLAN.study_outputs,
        rules.plot_audit.output,
        rules.validation.output,
        rules.attribution.output,
        GSA.outputs() if GSA.study["in_all"] else [],
    localrule: True


include: "workflow/rules/crate.smk"
include: "workflow/rules/calibrate.smk"
