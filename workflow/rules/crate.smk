# The run as a Workflow Run RO-Crate: `snakemake crate` (after `all`).


rule crate:
    """The output root as a Workflow Run RO-Crate: every output with its
    provenance, the workflow and configuration that made them.  No
    benchmark file: it would land in the root after the crate recorded it."""
    input:
        rules.all.input,
    output:
        metadata=out("ro-crate-metadata.json"),
        workflow=directory(out("workflow")),
    log:
        log_file("crate.log"),
    localrule: True
    conda:
        ENV
    params:
        root=lambda w, output: os.path.dirname(output.metadata),
    shell:
        "myofiber crate {params.root:q} --workflow-dir . 2> {log:q}"
