# Stochastic simulations (docs/model/protocols.md): one job per (condition,
# frequency) for the force-velocity curves and the length clamps, one per (condition,
# protocol) for the isometric series.  Each job is independent and minutes
# long; per-load jobs would spend more time starting than simulating.
# Every simulation job takes one core (--jobs 1: its replicates in turn, no
# worker pool): the DAG has more ready jobs than cores, and a two-core job
# left one core idle through its serial start-up and write.  The values do
# not depend on it (per-replicate seeds); `--set-threads series=4` gives a
# run of few large jobs its pool back.


rule isotonic:
    """Force-velocity curve at one frequency: replicates at every load of the
    condition's grid (docs/model/protocols.md, isotonic; the activation phase
    is shared)."""
    output:
        out("fv/{condition}/f{freq}Hz.nc"),
    log:
        log_file("fv/{condition}/f{freq}Hz.log"),
    benchmark:
        out("benchmarks/fv/{condition}/f{freq}Hz.tsv")
    conda:
        ENV
    threads: 1
    priority: PLAN.priority
    resources:
        runtime=30,
        mem_mb=1000,
    params:
        parameters=job_parameters,
        args=job_args,
        loads=lambda w: " ".join(C.loads_pN(w.condition)),
        replicates=lambda w: checked(
            w, "isotonic", C.replicates(w.condition, "isotonic")
        ),
        seed=config["seed"],
        wildcards=wildcards_json,
        provenance=PROVENANCE_ARGS,
    shell:
        "myofiber isotonic {params.args} {params.provenance} --frequency {wildcards.freq}"
        " --load-pN {params.loads} --replicates {params.replicates} --seed {params.seed}"
        " --jobs {threads} --condition {wildcards.condition:q} --wildcards {params.wildcards}"
        " --out {output:q} 2> {log:q}"


rule isometric:
    """Isometric steady state (length clamp) at one frequency (docs/model/protocols.md)."""
    output:
        out("isometric/{condition}/f{freq}Hz.nc"),
    log:
        log_file("isometric/{condition}/f{freq}Hz.log"),
    benchmark:
        out("benchmarks/isometric/{condition}/f{freq}Hz.tsv")
    conda:
        ENV
    threads: 1
    priority: PLAN.priority
    resources:
        runtime=20,
        mem_mb=1000,
    params:
        parameters=job_parameters,
        args=job_args,
        replicates=lambda w: checked(
            w, "isometric", C.replicates(w.condition, "isometric")
        ),
        seed=config["seed"],
        wildcards=wildcards_json,
        provenance=PROVENANCE_ARGS,
    shell:
        "myofiber isometric {params.args} {params.provenance} --frequency {wildcards.freq}"
        " --replicates {params.replicates} --seed {params.seed} --jobs {threads}"
        " --condition {wildcards.condition:q} --wildcards {params.wildcards} --out {output:q} 2> {log:q}"


rule series:
    """Twitch, tetanus or the twitch's no-stimulus control (docs/model/protocols.md)."""
    output:
        out("series/{condition}/{protocol}.nc"),
    log:
        log_file("series/{condition}/{protocol}.log"),
    benchmark:
        out("benchmarks/series/{condition}/{protocol}.tsv")
    conda:
        ENV
    threads: 1
    priority: PLAN.priority
    resources:
        runtime=30,
        mem_mb=2000,
    params:
        parameters=job_parameters,
        args=job_args,
        replicates=lambda w: checked(w, w.protocol, C.replicates(w.condition, "series")),
        seed=config["seed"],
        wildcards=wildcards_json,
        provenance=PROVENANCE_ARGS,
    shell:
        "myofiber series {wildcards.protocol} {params.args} {params.provenance}"
        " --replicates {params.replicates} --seed {params.seed} --jobs {threads}"
        " --condition {wildcards.condition:q} --wildcards {params.wildcards} --out {output:q} 2> {log:q}"
