"""benchmarks/engine_ratio.py: the engine's speed ratio against a reference
commit, read off the two benches' outputs; bad input is one line and exit 2."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import engine_ratio as er  # noqa: E402

REF_OUT = """warm-up (compile/load cache): 0.43 s
replicate 0: events 17361  updates 29761  wall 0.140 s  events/s 123,842  slipped False
replicate 1: events 17375  updates 29775  wall 0.140 s  events/s 130,236  slipped False
replicate 2: events 17598  updates 29998  wall 0.140 s  events/s 125,629  slipped False
best wall time of one 0.5 s loading replicate: 0.140 s
"""
CUR_OUT = """replicate 0: events 17100  wall 0.0514 s (CPU 0.0514 s)  events/s 332,746  slipped False | motors alone
(medians)                            per wall s    per CPU s
events/s, whole coupled replicate       353,405      353,364
events/s, motors alone                  482,402      482,684
"""


def test_rates_read_from_each_bench():
    # the reference: the median over its replicates; today's: the printed median per wall s
    assert er.reference_rate(REF_OUT) == 125629.0
    assert er.current_rate(CUR_OUT) == 353405.0
    with pytest.raises(ValueError, match="whole coupled"):
        er.current_rate(REF_OUT)
    with pytest.raises(ValueError, match="replicate line"):
        er.reference_rate("warm-up only\n")


def test_unknown_reference_commit_is_one_line_and_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        er.main(["--reference", "0000000000", "--workdir", str(tmp_path)])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "'0000000000'" in err and len(err.splitlines()) == 1
    assert not any(tmp_path.iterdir())  # nothing half-written
    with pytest.raises(SystemExit) as e:
        er.main(["--rounds", "0"])
    assert e.value.code == 2
