# Figure datasets (one NetCDF per figure, aggregated from the simulation
# files) and panels (PNG/PDF), registered in the Snakemake report.

ST = config["studies"]
BASE = ST["frequency"]["condition"]
SENS = ST["sensitivity"]
FIG_STYLE = json.dumps(config["figures"]["style"], sort_keys=True)
FORMATS = [f".{e}" for e in config["figures"]["formats"]]


def _fv(cond, freqs):
    return [fv_file(cond, f) for f in freqs]


def _sensitivity(par):
    return [fv_file(sensitivity_condition(par, s), f) for s in SENS["scales"] for f in SENS["frequencies"]]


FIGURE_INPUTS = {
    "fig3": _fv(BASE, ST["frequency"]["frequencies"]),
    "fig4": _fv(BASE, [40, 100]),
    "fig5": _fv(BASE, ST["frequency"]["frequencies"]),
    "fig6": _fv(ST["phosphate"]["condition"], [40, 100]) + _fv(BASE, [100]),
    "figS1": [f"results/series/{BASE}/twitch.nc", f"results/series/{BASE}/tetanus.nc"],
    "figS2": _fv(BASE, [40, 100]),
    "figS3": _sensitivity("gamma"),
    "figS4": _sensitivity("kmR"),
    "figS5": _sensitivity("ka"),
    "figS6": _fv(ST["phosphate"]["condition"], [100]) + _fv(ST["ca_precipitation"]["condition"], [100])
    + [f"results/excitation/{ST['phosphate']['condition']}/f100Hz.nc",
       f"results/excitation/{ST['ca_precipitation']['condition']}/f100Hz.nc"],
    "audit": _fv(BASE, [40, 100]) + _fv(ST["audit"]["condition"], [40, 100])
    + [f"results/series/{BASE}/twitch.nc", f"results/series/{ST['audit']['condition']}/twitch.nc"],
}
FIGURE_OPTIONS = {
    "fig3": {"condition": BASE},
    "fig4": {"sizes": config["motor_units"], "condition": BASE, "frequencies": [40, 100], "reference_frequency": 100},
    "fig5": {"condition": BASE},
    "fig6": {"sizes": config["motor_units"], "condition": ST["phosphate"]["condition"], "reference_condition": BASE,
             "frequencies": [40, 100], "reference_frequency": 100},
    "figS2": {"condition": BASE, "frequencies": [40, 100]},
    "audit": {"conditions": [BASE, ST["audit"]["condition"]], "frequencies": [40, 100]},
    "figS3": {"parameter": "gamma", "frequencies": SENS["frequencies"]},
    "figS4": {"parameter": "kmR", "frequencies": SENS["frequencies"]},
    "figS5": {"parameter": "ka", "frequencies": SENS["frequencies"]},
    "figS6": {"frequency": 100, "parameter": "c_avail"},
}
FIGURE_TITLES = {
    "fig3": "Fig. 3: force-velocity and efficiency vs frequency",
    "fig4": "Fig. 4: motor units",
    "fig5": "Fig. 5: swing statistics",
    "fig6": "Fig. 6: motor units at 20 mM Pi",
    "figS1": "Fig. S1: twitch and tetanus",
    "figS2": "Fig. S2: error bars",
    "figS3": "Fig. S3: sensitivity to gamma",
    "figS4": "Fig. S4: sensitivity to k-R",
    "figS5": "Fig. S5: sensitivity to ka",
    "figS6": "Fig. S6: Ca precipitation",
    "audit": "Audit: paper vs reference",
}


rule figure_data:
    input:
        lambda w: FIGURE_INPUTS[w.fig],
    output:
        "results/figures/{fig}.nc",
    wildcard_constraints:
        fig="|".join(FIGURE_INPUTS),
    params:
        options=lambda w: json.dumps(FIGURE_OPTIONS.get(w.fig, {}), sort_keys=True),
    shell:
        "myofiber aggregate {wildcards.fig} {input} --options {params.options:q} --out {output}"


for _fig in FIGURE_INPUTS:

    rule:
        name:
            f"plot_{_fig}"
        input:
            f"results/figures/{_fig}.nc",
        output:
            report(
                multiext(f"results/figures/{_fig}", *FORMATS),
                category=FIGURE_TITLES[_fig],
                caption=f"../report/{_fig}.rst",
            ),
        params:
            style=FIG_STYLE,
            fig=_fig,
        shell:
            "myofiber figure {params.fig} {input} --style {params.style:q} --out {output}"
