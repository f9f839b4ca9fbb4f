# Protocol files (docs/protocols.md): the configured files for the
# configured figure sets, and the protocol studies (the work loop, the
# quick length steps, ...), each job one built-in protocol with its variables.


rule protocol:
    """One protocol file for one figure set: every replicate's traces and
    their summaries (myofiber simulate)."""
    input:
        lambda w: PLAN.protocol_files[w.pname],
    output:
        out("protocols/{condition}/{pname}.nc"),
    log:
        log_file("protocols/{condition}/{pname}.log"),
    benchmark:
        out("benchmarks/protocols/{condition}/{pname}.tsv")
    conda:
        ENV
    threads: 1
    resources:
        runtime=20,
        mem_mb=2000,
    params:
        parameters=job_parameters,
        args=job_args,
        replicates=lambda w: PLAN.protocol_replicates(w.pname, w.condition),
        seed=config["seed"],
        wildcards=wildcards_json,
        provenance=PROVENANCE_ARGS,
    shell:
        "myofiber simulate {input:q} {params.args} {params.provenance} --replicates {params.replicates}"
        " --seed {params.seed} --jobs {threads} --condition {wildcards.condition:q}"
        " --wildcards {params.wildcards} --out {output:q} 2> {log:q}"


rule protocol_data:
    """The generic figure's dataset of one protocol run."""
    input:
        out("protocols/{condition}/{pname}.nc"),
    output:
        out("protocols/{condition}/{pname}.fig.nc"),
    log:
        log_file("protocols/{condition}/{pname}.fig.log"),
    benchmark:
        out("benchmarks/protocols/{condition}/{pname}.fig.tsv")
    localrule: True
    conda:
        ENV
    params:
        provenance=PROVENANCE_ARGS,
    shell:
        "myofiber aggregate protocol {input:q} {params.provenance} --out {output:q} 2> {log:q}"


rule plot_protocol:
    """The generic figure of one protocol run: force, position and R_active
    against time, and the force-length loop when the length varies."""
    input:
        out("protocols/{condition}/{pname}.fig.nc"),
    output:
        report(
            out("protocols/{condition}/{pname}.png"),
            caption="../report/protocol.rst",
            category="Protocols",
            subcategory="{condition}",
            labels={"figure": "{pname}", "panels": "traces"},
        ),
    log:
        log_file("protocols/{condition}/{pname}.plot.log"),
    benchmark:
        out("benchmarks/protocols/{condition}/{pname}.plot.tsv")
    localrule: True
    conda:
        ENV
    params:
        style=FIG_STYLE,
    shell:
        "myofiber figure protocol {input:q} --style {params.style:q} --out {output:q} 2> {log:q}"


rule protocol_study:
    """One job of a protocol study (docs/protocols.md): the study's built-in
    protocol at one point of its grid, with the variables the plan derives."""
    output:
        out("{study}/{condition}/{gridpoint}.nc"),
    log:
        log_file("{study}/{condition}/{gridpoint}.log"),
    benchmark:
        out("benchmarks/{study}/{condition}/{gridpoint}.tsv")
    wildcard_constraints:
        study=STUDIES.keys_regex(),
        gridpoint=STUDIES.point_regex(),
    conda:
        ENV
    threads: 1
    resources:
        runtime=20,
        mem_mb=2000,
    params:
        parameters=job_parameters,
        args=job_args,
        protocol=lambda w: STUDIES.protocol(w.study),
        variables=lambda w: PLAN.study_variables(w.study, w.condition, w.gridpoint),
        replicates=lambda w: STUDIES.replicates(w.study),
        seed=config["seed"],
        wildcards=lambda w: STUDIES.wildcards(w.study, w.condition, w.gridpoint),
        provenance=PROVENANCE_ARGS,
    shell:
        "myofiber simulate {params.protocol} {params.args} {params.provenance} {params.variables}"
        " --replicates {params.replicates} --seed {params.seed} --jobs {threads}"
        " --condition {wildcards.condition:q} --wildcards {params.wildcards} --out {output:q} 2> {log:q}"
