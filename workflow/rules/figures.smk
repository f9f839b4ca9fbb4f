# Figure datasets (one NetCDF per figure and figure set, aggregated from the
# simulation files) and their panels, registered in the Snakemake report
# (PNG only) by category, figure set and figure.  What each figure is built
# from, its caption and its place in the report come from the figure
# registry (myofiber.figures.registry, through the study plan, myofiber.plan).


rule figure_data:
    """One figure's dataset for one figure set, from its simulation files."""
    input:
        lambda w: FIG.figure_inputs(w.figset, w.fig),
    output:
        out("figures/{figset}/{fig}.nc"),
    log:
        log_file("figures/{figset}/{fig}.log"),
    benchmark:
        out("benchmarks/figures/{figset}/{fig}.tsv")
    localrule: True
    conda:
        ENV
    params:
        builder=lambda w: figure_job(w).figure.name,
        options=lambda w: FIG.figure_options(w.figset, w.fig),
        provenance=PROVENANCE_ARGS,
    shell:
        "myofiber aggregate {params.builder} {input:q} --options {params.options:q} {params.provenance}"
        " --out {output:q} 2> {log:q}"


for _fig, _job in FIG.jobs.items():

    rule:
        """One figure of one figure set, drawn from its dataset (the PNG goes
        into the report)."""
        name:
            f"plot_{_fig}"
        input:
            out(f"figures/{{figset}}/{_fig}.nc"),
        output:
            png=report(
                out(f"figures/{{figset}}/{_fig}.png"),
                caption=f"../report/{_job.figure.caption_file}",
                category=_job.category,
                subcategory="{figset}",
                labels={"figure": _job.label, "panels": _job.panels},
            ),
            other=[
                out(f"figures/{{figset}}/{_fig}.{ext}")
                for ext in FORMATS
                if ext != "png"
            ],
        log:
            log_file(f"figures/{{figset}}/{_fig}.plot.log"),
        benchmark:
            out(f"benchmarks/figures/{{figset}}/{_fig}.plot.tsv")
        localrule: True
        conda:
            ENV
        params:
            **_job.figure.report_params,
            builder=_job.figure.name,
            style=FIG_STYLE,
        shell:
            "myofiber figure {params.builder} {input:q} --style {params.style:q} --out {output:q} 2> {log:q}"


rule audit_data:
    """The audit figure's dataset: the figure sets side by side."""
    input:
        FIG.AUDIT_INPUTS,
    output:
        out("figures/audit.nc"),
    log:
        log_file("figures/audit.log"),
    benchmark:
        out("benchmarks/figures/audit.tsv")
    localrule: True
    conda:
        ENV
    params:
        options=FIG.AUDIT_OPTIONS,
        provenance=PROVENANCE_ARGS,
    shell:
        "myofiber aggregate audit {input:q} --options {params.options:q} {params.provenance}"
        " --out {output:q} 2> {log:q}"


rule plot_audit:
    """The audit figure: paper set against the authors' program."""
    input:
        out("figures/audit.nc"),
    output:
        png=report(
            out("figures/audit.png"),
            caption=f"../report/{FIG.audit.figure.caption_file}",
            category=FIG.audit.category,
            subcategory="all sets",
            labels={"figure": FIG.audit.label, "panels": FIG.audit.panels},
        ),
        other=[out(f"figures/audit.{ext}") for ext in FORMATS if ext != "png"],
    log:
        log_file("figures/audit.plot.log"),
    benchmark:
        out("benchmarks/figures/audit.plot.tsv")
    localrule: True
    conda:
        ENV
    params:
        **FIG.audit.figure.report_params,
        style=FIG_STYLE,
    shell:
        "myofiber figure audit {input:q} --style {params.style:q} --out {output:q} 2> {log:q}"
