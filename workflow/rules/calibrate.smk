# The calibration study (docs/fitting.md): `snakemake calibrate` runs
# `myofiber fit` on the spec of config `calibrate.spec` (the default study:
# can the paper's numbers all be met at once?).  Its own target, in no
# profile part of `all`.  The study is stored in its output directory, so
# an interrupted job continues where it stopped when run again.

CAL = config.get("calibrate", {})


rule calibrate_fit:
    """The fit: its journal, fit.json, best.yaml (an overlay file),
    trials.csv, fit.md and figures, under <output_root>/calibrate/."""
    input:
        spec=CAL.get("spec", "config/fit/paper_calibration.yaml"),
        targets=config["validation"]["targets"],
    output:
        json=out("calibrate", "fit.json"),
        best=out("calibrate", "best.yaml"),
        csv=out("calibrate", "trials.csv"),
        md=out("calibrate", "fit.md"),
    log:
        log_file("calibrate", "fit.log"),
    conda:
        ENV
    threads: CAL.get("jobs", 2)
    resources:
        runtime=120,
        mem_mb=4000,
    params:
        dir=lambda w, output: os.path.dirname(output.json),
        formats=" ".join(FORMATS),
    shell:
        "myofiber fit {input.spec:q} --out {params.dir:q} --jobs {threads}"
        " --formats {params.formats} 2> {log:q}"


rule calibrate:
    """The calibration study (not in `all`)."""
    input:
        rules.calibrate_fit.output,
    localrule: True
