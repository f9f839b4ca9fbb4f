# The validation report (docs/model/targets.md): one column per figure set.


rule validation:
    """The validation report against the paper's numbers (docs/model/targets.md)."""
    input:
        files=PLAN.validation_inputs,
        targets=config["validation"]["targets"],
    output:
        md=report(
            out("validation/report.md"),
            caption="../report/validation.rst",
            category="Validation",
            subcategory="all sets",
            labels={"figure": "validation report", "panels": "table"},
        ),
        json=out("validation/report.json"),
    log:
        log_file("validation/report.log"),
    benchmark:
        out("benchmarks/validation/report.tsv")
    localrule: True
    conda:
        ENV
    params:
        columns=PLAN.validation_columns,
        seed=config["validation"]["bootstrap_seed"],
    shell:
        "myofiber validate {input.files:q} --targets {input.targets:q} --columns {params.columns:q}"
        " --seed {params.seed} --out-md {output.md:q} --out-json {output.json:q} 2> {log:q}"
