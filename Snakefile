# myofiber: every figure of Xu & Chen 2026 and the validation report from one DAG.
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

include: "workflow/rules/common.smk"
include: "workflow/rules/excitation.smk"
include: "workflow/rules/simulation.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/validation.smk"


rule all:
    input:
        rules.fig2.output,
        [f"results/figures/{fig}{ext}" for fig in FIGURE_INPUTS for ext in FORMATS],
        rules.validation.output,
