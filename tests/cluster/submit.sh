#!/usr/bin/env bash
# Stand-in for a batch scheduler's submit command (cluster-generic executor):
# start the job script as a separate background process in its own session,
# with nothing inherited but the environment, and print a job id.
set -euo pipefail
jobscript="$1"
logdir="${TMPDIR:-/tmp}/myofiber-cluster-jobs"
mkdir -p "$logdir"
id="job$$-$RANDOM"
setsid bash "$jobscript" > "$logdir/$id.out" 2>&1 < /dev/null &
echo "$id"
