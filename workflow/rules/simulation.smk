# Stochastic simulations (MODEL.md §8): one job per (condition, frequency,
# load) for the force-velocity runs, one per (condition, frequency) for the
# length clamp, one per (condition, protocol) for the isometric series.


rule isotonic:
    """Force-velocity replicates at one load (MODEL.md §8, isotonic)."""
    output:
        out("isotonic/{condition}/f{freq}Hz/T{load}pN.nc"),
    params:
        parameters=lambda w: param_subset(w.condition, ALL_GROUPS),
        args=lambda w: param_args(w.condition),
        replicates=lambda w: replicates_of(w.condition, "isotonic"),
        seed=config["seed"],
        wildcards=wildcards_json,
        provenance=PROVENANCE_ARGS,
    log:
        log_file("isotonic/{condition}/f{freq}Hz/T{load}pN.log"),
    benchmark:
        out("benchmarks/isotonic/{condition}/f{freq}Hz/T{load}pN.tsv")
    threads: 1
    resources:
        runtime=20,
        mem_mb=1000,
    conda:
        ENV
    shell:
        "myofiber isotonic {params.args} {params.provenance} --frequency {wildcards.freq}"
        " --load-pN {wildcards.load} --replicates {params.replicates} --seed {params.seed}"
        " --jobs {threads} --condition {wildcards.condition:q} --wildcards {params.wildcards}"
        " --out {output:q} 2> {log:q}"


rule fv:
    """One force-velocity dataset from the per-load files of a frequency."""
    localrule: True
    input:
        isotonic_files,
    output:
        out("fv/{condition}/f{freq}Hz.nc"),
    params:
        provenance=PROVENANCE_ARGS,
    log:
        log_file("fv/{condition}/f{freq}Hz.log"),
    conda:
        ENV
    shell:
        "myofiber aggregate fv {input:q} {params.provenance} --out {output:q} 2> {log:q}"


rule isometric:
    """Isometric steady state (length clamp) at one frequency (MODEL.md §8)."""
    output:
        out("isometric/{condition}/f{freq}Hz.nc"),
    params:
        parameters=lambda w: param_subset(w.condition, ALL_GROUPS),
        args=lambda w: param_args(w.condition),
        replicates=lambda w: replicates_of(w.condition, "isometric"),
        seed=config["seed"],
        wildcards=wildcards_json,
        provenance=PROVENANCE_ARGS,
    log:
        log_file("isometric/{condition}/f{freq}Hz.log"),
    benchmark:
        out("benchmarks/isometric/{condition}/f{freq}Hz.tsv")
    threads: 2
    resources:
        runtime=20,
        mem_mb=1000,
    conda:
        ENV
    shell:
        "myofiber isometric {params.args} {params.provenance} --frequency {wildcards.freq}"
        " --replicates {params.replicates} --seed {params.seed} --jobs {threads}"
        " --condition {wildcards.condition:q} --wildcards {params.wildcards} --out {output:q} 2> {log:q}"


rule series:
    """Twitch, tetanus or the twitch's no-stimulus control (MODEL.md §8)."""
    output:
        out("series/{condition}/{protocol}.nc"),
    params:
        parameters=lambda w: param_subset(w.condition, ALL_GROUPS),
        args=lambda w: param_args(w.condition),
        protocol=lambda w: SERIES_COMMANDS[w.protocol],
        replicates=lambda w: replicates_of(w.condition, "series"),
        seed=config["seed"],
        wildcards=wildcards_json,
        provenance=PROVENANCE_ARGS,
    log:
        log_file("series/{condition}/{protocol}.log"),
    benchmark:
        out("benchmarks/series/{condition}/{protocol}.tsv")
    threads: 2
    resources:
        runtime=30,
        mem_mb=2000,
    conda:
        ENV
    shell:
        "myofiber {params.protocol} {params.args} {params.provenance}"
        " --replicates {params.replicates} --seed {params.seed} --jobs {threads}"
        " --condition {wildcards.condition:q} --wildcards {params.wildcards} --out {output:q} 2> {log:q}"
