# A few-minute demonstration run: snakemake --profile profiles/quick
configfiles: [config/quick.yaml]
cores: 2
printshellcmds: false
rerun-incomplete: true
