"""The short version of the process-equivalence harness
(benchmarks/equivalence.py): the engine's Gillespie direct method with
thinning against its plain First Reaction Method (an independent exact
sampler of the same process, with exact per-site binding rates), on one
isotonic condition, with the harness's own statistics."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import equivalence as eq  # noqa: E402


@pytest.fixture(scope="module")
def runs():
    kw = dict(sets=("paper",), freqs=(40.0,), parts=("isotonic",), quiet=True)
    return eq.run(None, 16, 20261221, "direct", **kw), eq.run(None, 16, 20261221, "frm", **kw)


def test_direct_method_samples_the_frm_process(runs):
    """|z| < 4 for every mean (velocity, ATP rate, efficiency at three
    loads); KS p of the velocities above 0.001.  With 16 replicates the sem
    of the velocity is about 1% of the mean."""
    rows = eq.table(*runs)
    assert len(rows) == 9
    for s, cond, k, m1, s1, m2, s2, z, ks, ad, *_ in rows:
        assert np.isfinite(z) and abs(z) < 4.0, (cond, k, m1, m2, z)
        if k == "velocity":
            assert ks > 1e-3, (cond, ks)


def test_the_harness_sees_a_biased_engine(runs):
    """The same statistics reject an engine whose velocities are 10% slower
    (the test has power at this size)."""
    direct, frm = runs
    biased = {**frm, "sets": {"paper": {c: {k: (list(np.asarray(v) * 0.9) if k == "velocity" else v)
                                            for k, v in o.items()} for c, o in frm["sets"]["paper"].items()}}}
    rows = [r for r in eq.table(direct, biased) if r[2] == "velocity"]
    assert max(abs(r[7]) for r in rows) > 4.0
