# Stochastic simulations (MODEL.md §8): one job per (condition, frequency,
# load) for the force-velocity runs, one per (condition, frequency) for the
# length clamp, one per (condition, protocol) for twitch and tetanus.

SEED = config["seed"]


rule isotonic:
    output:
        "results/isotonic/{condition}/f{freq}Hz/T{load}pN.nc",
    params:
        parameters=lambda w: param_subset(w.condition, ALL_GROUPS),
        args=lambda w: param_args(w.condition),
        replicates=lambda w: replicates_of(w.condition),
        seed=SEED,
        wildcards=wildcards_json,
    log:
        "results/logs/isotonic/{condition}/f{freq}Hz/T{load}pN.log",
    resources:
        runtime=20,
        mem_mb=1000,
    shell:
        "MYOFIBER_SNAKEMAKE_RULE=isotonic myofiber isotonic {params.args} --frequency {wildcards.freq}"
        " --load-pN {wildcards.load} --replicates {params.replicates} --seed {params.seed}"
        " --condition {wildcards.condition} --wildcards {params.wildcards} --out {output} > {log} 2>&1"


rule fv:
    input:
        lambda w: expand("results/isotonic/{condition}/f{freq}Hz/T{load}pN.nc", condition=w.condition,
                         freq=w.freq, load=loads_pN(w.condition)),
    output:
        "results/fv/{condition}/f{freq}Hz.nc",
    shell:
        "myofiber aggregate fv {input} --out {output}"


rule isometric:
    output:
        "results/isometric/{condition}/f{freq}Hz.nc",
    params:
        parameters=lambda w: param_subset(w.condition, ALL_GROUPS),
        args=lambda w: param_args(w.condition),
        replicates=config["replicates"]["isometric"],
        seed=SEED,
        wildcards=wildcards_json,
    log:
        "results/logs/isometric/{condition}/f{freq}Hz.log",
    resources:
        runtime=20,
        mem_mb=1000,
    shell:
        "MYOFIBER_SNAKEMAKE_RULE=isometric myofiber isometric {params.args} --frequency {wildcards.freq}"
        " --replicates {params.replicates} --seed {params.seed} --condition {wildcards.condition}"
        " --wildcards {params.wildcards} --out {output} > {log} 2>&1"


rule series:
    output:
        "results/series/{condition}/{protocol}.nc",
    wildcard_constraints:
        protocol="twitch|tetanus",
    params:
        parameters=lambda w: param_subset(w.condition, ALL_GROUPS),
        args=lambda w: param_args(w.condition),
        replicates=config["replicates"]["series"],
        seed=SEED,
        wildcards=wildcards_json,
    log:
        "results/logs/series/{condition}/{protocol}.log",
    resources:
        runtime=30,
        mem_mb=2000,
    shell:
        "MYOFIBER_SNAKEMAKE_RULE=series myofiber {wildcards.protocol} {params.args}"
        " --replicates {params.replicates} --seed {params.seed} --condition {wildcards.condition}"
        " --wildcards {params.wildcards} --out {output} > {log} 2>&1"
