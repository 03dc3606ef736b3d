"""The learned-policy baseline (scripts/examples/learned_policy.py) end to end, reduced: NMPC
demonstrations from 6 training starts (6-s episodes) collected with the vectorised env, the
numpy fit, and the evaluation of the NMPC, the classical IBVS law and the policy on 4 held-out
level-view starts (8-s episodes) at 240 x 240 px. Stated minimum: the policy succeeds from at
least 3 of the 4 starts (observed: 4, like the NMPC and the classical law); the full table
(64 training and 100 held-out starts, 20 s) is in src/python/README.md."""
import json

import learned_policy  # scripts/examples


def test_reduced_baseline_pipeline(tmp_path):
    out = tmp_path / "baseline.json"
    result = learned_policy.main(["--train", "6", "--test", "4", "--duration", "8",
                                  "--demo-duration", "6", "--out", str(out)])
    assert json.loads(out.read_text())["results"] == result["results"]
    assert result["train_starts"] == 6 and result["test_starts"] == 4
    assert result["pairs"] > 6 * 150  # most of the 200 decided steps of each demonstration
    assert max(result["policy"]["fit_rms"]) < 0.3  # m/s^2 and rad/s
    r = result["results"]
    assert set(r) == {"NMPC", "classical IBVS", "learned linear policy"}
    for name, summary in r.items():
        assert summary["runs"] == 4 and sum(summary["outcomes"].values()) == 4, name
    assert r["NMPC"]["success"] >= 3
    assert r["learned linear policy"]["success"] >= 3
