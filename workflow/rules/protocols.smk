# Protocol files (docs/protocols.md): the configured files for the
# configured figure sets, and the two protocol studies, the work loop and
# the quick length steps, each job one built-in protocol with its variables.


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
    threads: 2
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


rule work_loop:
    """One work loop (built-in protocol work_loop) at one stimulation
    frequency and burst phase: net work, ATP and efficiency per cycle."""
    output:
        out("work_loop/{condition}/f{freq}Hz_p{phase}.nc"),
    log:
        log_file("work_loop/{condition}/f{freq}Hz_p{phase}.log"),
    benchmark:
        out("benchmarks/work_loop/{condition}/f{freq}Hz_p{phase}.tsv")
    conda:
        ENV
    threads: 2
    resources:
        runtime=20,
        mem_mb=2000,
    params:
        parameters=job_parameters,
        args=job_args,
        variables=work_loop_vars,
        replicates=WL["replicates"],
        seed=config["seed"],
        wildcards=wildcards_json,
        provenance=PROVENANCE_ARGS,
    shell:
        "myofiber simulate work_loop {params.args} {params.provenance} {params.variables}"
        " --replicates {params.replicates} --seed {params.seed} --jobs {threads}"
        " --condition {wildcards.condition:q} --wildcards {params.wildcards} --out {output:q} 2> {log:q}"


rule length_step:
    """One quick length step (built-in protocol length_step) on the
    isometric plateau: T1 and T2 relative to the force before the step."""
    output:
        out("length_steps/{condition}/step{step}nm.nc"),
    log:
        log_file("length_steps/{condition}/step{step}nm.log"),
    benchmark:
        out("benchmarks/length_steps/{condition}/step{step}nm.tsv")
    conda:
        ENV
    threads: 2
    resources:
        runtime=20,
        mem_mb=2000,
    params:
        parameters=job_parameters,
        args=job_args,
        frequency=LS["frequency"],
        replicates=LS["replicates"],
        seed=config["seed"],
        wildcards=wildcards_json,
        provenance=PROVENANCE_ARGS,
    shell:
        "myofiber simulate length_step {params.args} {params.provenance} --var frequency_hz={params.frequency}"
        " --var step_nm={wildcards.step} --replicates {params.replicates} --seed {params.seed} --jobs {threads}"
        " --condition {wildcards.condition:q} --wildcards {params.wildcards} --out {output:q} 2> {log:q}"
