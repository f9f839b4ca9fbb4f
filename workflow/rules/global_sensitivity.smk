# Global sensitivity of the central claim (docs/sensitivity.md):
# a Morris screening (SALib) around each set of studies.global_sensitivity.
# One job per sample point (its F-V curves at the study's frequencies and
# the length clamps its outputs need: `myofiber isotonic` and `myofiber
# isometric` runs in one `myofiber batch`), then one gather job per set
# (`myofiber morris`).
# Its plan (points, recipes, seeds, files): myofiber.plan.morris.


rule gsa_point:
    """One sample point: its F-V curves at every frequency of the study and
    the length clamps its outputs read, seeded from (base seed, point)."""
    output:
        GSA.point_files("{gset}", "{point}"),
    log:
        log_file("sensitivity_global/{gset}/{point}.log"),
    benchmark:
        out("benchmarks/sensitivity_global/{gset}/{point}.tsv")
    conda:
        ENV
    threads: 1
    resources:
        runtime=20,
        mem_mb=1000,
    params:
        parameters=lambda w: GSA.parameters(w.gset, w.point),
        commands=lambda w, threads: GSA.point_commands(
            w.gset, w.point, PROVENANCE_ARGS, threads
        ),
    shell:
        "myofiber batch {params.commands} 2> {log:q}"


rule gsa_morris:
    """The Morris statistics (SALib), noise floors and robustness of one set,
    and its figures in the configured style (a `figures.style` edit reruns
    this gather, not the points)."""
    input:
        points=lambda w: [
            p for point in GSA.points for p in GSA.point_files(w.gset, point)
        ],
        targets=config["validation"]["targets"],
    output:
        json=GSA.file("{gset}", "morris.json"),
        md=report(
            GSA.file("{gset}", "morris.md"),
            caption="../report/global_sensitivity.rst",
            category="Global sensitivity",
            subcategory="{gset}",
            labels={"figure": "Morris table", "panels": "table"},
        ),
        png=[
            report(
                p,
                caption="../report/global_sensitivity.rst",
                category="Global sensitivity",
                subcategory="{gset}",
                labels={"figure": Path(p).stem, "panels": "one"},
            )
            for p in GSA.figures("{gset}", "png")
        ],
        other=[p for ext in FORMATS if ext != "png" for p in GSA.figures("{gset}", ext)],
    log:
        log_file("sensitivity_global/{gset}/morris.log"),
    benchmark:
        out("benchmarks/sensitivity_global/{gset}/morris.tsv")
    localrule: True
    conda:
        ENV
    params:
        factors=json.dumps(GSA.study["factors"]),
        options=cli_args(
            ("--trajectories", GSA.study["trajectories"]),
            ("--levels", GSA.study["levels"]),
            ("--seed", config["seed"]),
            ("--repeats", GSA.study["repeats"]),
            ("--outputs", *GSA.study["outputs"]),
            ("--frequencies", *GSA.freqs),
            ("--resamples", GSA.study["resamples"]),
            ("--bootstrap-seed", config["validation"]["bootstrap_seed"]),
            ("--formats", *FORMATS),
        ),
        figure_dir=lambda w: GSA.file(w.gset, "figures"),
        style=FIG_STYLE,
    shell:
        "myofiber morris {input.points:q} --set-name {wildcards.gset:q} --factors {params.factors:q}"
        " {params.options} --targets {input.targets:q} --out-json {output.json:q}"
        " --out-md {output.md:q} --figure-dir {params.figure_dir:q} --style {params.style:q} 2> {log:q}"


rule global_sensitivity:
    """The Morris screening of every set of studies.global_sensitivity (not
    part of `all` unless the config says so: the quick profile does)."""
    input:
        GSA.outputs(),
    localrule: True
