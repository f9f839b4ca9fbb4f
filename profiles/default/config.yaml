# This machine: 2 cores.  `snakemake` picks this profile up by itself.
cores: 2
printshellcmds: true
keep-going: false
rerun-incomplete: true
