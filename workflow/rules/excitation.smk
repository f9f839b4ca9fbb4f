# Fig. 2: excitation alone (MODEL.md §1-4) at each stimulation frequency.

EXC = config["excitation"]
EXC_FREQS = [fmt_num(f) for f in EXC["frequencies"]]


rule excitation:
    output:
        "results/excitation/{condition}/f{freq}Hz.nc",
    params:
        parameters=lambda w: param_subset(w.condition, EXCITATION_GROUPS),
        args=lambda w: param_args(w.condition, EXCITATION_GROUPS),
        duration=EXC["duration_ms"],
        sample=EXC["sample_ms"],
    log:
        "results/logs/excitation/{condition}/f{freq}Hz.log",
    shell:
        "MYOFIBER_SNAKEMAKE_RULE=excitation myofiber excitation {params.args} --frequency {wildcards.freq}"
        " --duration-ms {params.duration} --sample-ms {params.sample} --out {output} > {log} 2>&1"


rule fig2_data:
    input:
        expand("results/excitation/{{condition}}/f{freq}Hz.nc", freq=EXC_FREQS),
    output:
        "results/figures/fig2_{condition}.nc",
    params:
        window=EXC["saturation_window_ms"],
    shell:
        "myofiber aggregate fig2 --window-ms {params.window} --out {output} {input}"


rule fig2:
    input:
        "results/figures/fig2_{condition}.nc".format(condition=EXC["condition"]),
    output:
        report(
            multiext("results/figures/fig2", *[f".{e}" for e in config["figures"]["formats"]]),
            category="Fig. 2: excitation",
            caption="../report/fig2.rst",
        ),
    params:
        style=json.dumps(config["figures"]["style"], sort_keys=True),
    shell:
        "myofiber figure fig2 {input} --style {params.style:q} --out {output}"
