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


# report columns: roles (read by config/validation_targets.yaml) -> conditions
VALIDATION_COLUMNS = {
    "paper": {"base": BASE, "phosphate": ST["phosphate"]["condition"],
              "ca_precipitation": ST["ca_precipitation"]["condition"]},
    "reference": {"base": AUDIT},
}


rule validation:
    input:
        files=VALIDATION_INPUTS,
        targets="config/validation_targets.yaml",
    params:
        columns=json.dumps(VALIDATION_COLUMNS),
    output:
        md=report("results/validation/report.md", category="Validation", caption="../report/validation.rst"),
        json="results/validation/report.json",
    shell:
        "myofiber validate {input.files:q} --targets {input.targets:q} --columns {params.columns:q}"
        " --out-md {output.md:q} --out-json {output.json:q}"
        " --command-note 'snakemake --cores 2 results/validation/report.md'"
