# The attribution study (docs/attribution.md): which difference between the paper's text
# and the authors' program moves which result, one factor at a time.


ATT = config["studies"]["attribution"]


rule attribution:
    """Targets of paper, reference and every one-in / one-out variant."""
    input:
        PLAN.attribution_inputs,
    output:
        json=out("attribution/attribution.json"),
        md=report(
            out("attribution/attribution.md"),
            caption="../report/attribution.rst",
            category="Attribution",
            subcategory="paper vs reference",
            labels={"figure": "attribution table", "panels": "table"},
        ),
        png=report(
            out("attribution/attribution.png"),
            caption="../report/attribution.rst",
            category="Attribution",
            subcategory="paper vs reference",
            labels={"figure": "attribution matrix", "panels": "one in, one out"},
        ),
        other=[out(f"attribution/attribution.{ext}") for ext in FORMATS if ext != "png"],
    log:
        log_file("attribution/attribution.log"),
    benchmark:
        out("benchmarks/attribution/attribution.tsv")
    localrule: True
    priority: 1
    conda:
        ENV
    params:
        variants=PLAN.attribution_variants,
        factors=PLAN.attribution_factors,
        options=cli_args(
            ("--fv-frequencies", *map(fmt_num, ATT["frequencies"])),
            ("--clamp-frequencies", *map(fmt_num, ATT["clamp_frequencies"])),
            ("--seed", config["validation"]["bootstrap_seed"]),
        ),
        style=FIG_STYLE,
    shell:
        "myofiber attribution {input:q} --variants {params.variants:q} --factors {params.factors:q}"
        " {params.options} --out-json {output.json:q} --out-md {output.md:q}"
        " --out-figure {output.png:q} {output.other:q} --style {params.style:q} 2> {log:q}"
