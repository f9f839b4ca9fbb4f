# Fig. 2: the excitation ODE alone (docs/model/excitation.md), per condition and
# stimulation frequency.


rule excitation:
    """Excitation ODE alone at one stimulation frequency (docs/model/excitation.md)."""
    output:
        out("excitation/{condition}/f{freq}Hz.nc"),
    log:
        log_file("excitation/{condition}/f{freq}Hz.log"),
    benchmark:
        out("benchmarks/excitation/{condition}/f{freq}Hz.tsv")
    conda:
        ENV
    params:
        parameters=lambda w: job_parameters(w, plan.EXCITATION_GROUPS),
        args=lambda w: checked(w, "excitation", job_args(w, plan.EXCITATION_GROUPS)),
        options=cli_args(
            ("--duration-ms", EXC["duration_ms"]), ("--sample-ms", EXC["sample_ms"])
        ),
        provenance=PROVENANCE_ARGS,
    shell:
        "myofiber excitation {params.args} {params.provenance} --frequency {wildcards.freq}"
        " {params.options} --out {output:q} 2> {log:q}"
