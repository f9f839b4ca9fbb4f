# The calibration study (docs/fitting.md): `snakemake calibrate` runs
# `myofiber fit` on the spec of config `calibrate.spec` (the default study:
# can the paper's numbers all be met at once?).  Its own target, in no
# profile part of `all`.  The study is stored in its output directory, so
# an interrupted job continues where it stopped when run again.
# `snakemake calibrated` then builds the calibrated figure set
# (`calibrate.figure_set`, myofiber.plan.calibrated) and the validation
# report with its column: the fit is a checkpoint, because the set's jobs
# read its best point.

CAL = config.get("calibrate", {})


checkpoint calibrate_fit:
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
    benchmark:
        out("benchmarks/calibrate", "fit.tsv")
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


use rule validation as validation_calibrated with:
    input:
        files=PLAN.calibrated_validation_inputs,
        targets=config["validation"]["targets"],
    output:
        md=report(
            out("validation/report_calibrated.md"),
            caption="../report/validation.rst",
            category="Validation",
            subcategory="with the calibrated set",
            labels={"figure": "validation report", "panels": "table"},
        ),
        json=out("validation/report_calibrated.json"),
    log:
        log_file("validation/report_calibrated.log"),
    benchmark:
        out("benchmarks/validation/report_calibrated.tsv")
    params:
        columns=PLAN.calibrated_validation_columns,
        seed=config["validation"]["bootstrap_seed"],


rule calibrated:
    """The calibrated figure set and the validation report with its column
    (not in `all`; runs the fit first if it has not run)."""
    input:
        calibrated_outputs,
    localrule: True
