# The validation report (MODEL.md §12): paper vs reference, side by side.

AUDIT = ST["audit"]["condition"]
ISO = ST["isometric"]

VALIDATION_INPUTS = (
    _fv(BASE, ST["frequency"]["frequencies"])
    + _fv(ST["phosphate"]["condition"], ST["phosphate"]["frequencies"])
    + _fv(AUDIT, ST["audit"]["frequencies"])
    + [f"results/isometric/{c}/f{fmt_num(f)}Hz.nc" for c in ISO["conditions"] for f in ISO["frequencies"]]
    + [f"results/series/{c}/{p}.nc" for c in ST["series"]["conditions"] for p in ("twitch", "tetanus")]
)


rule validation:
    input:
        VALIDATION_INPUTS,
    output:
        md=report("results/validation/report.md", category="Validation", caption="../report/validation.rst"),
        json="results/validation/report.json",
    shell:
        "myofiber validate {input} --out-md {output.md} --out-json {output.json}"
        " --command-note 'snakemake --cores 2 results/validation/report.md'"
