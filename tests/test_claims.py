"""The MovingAI claim checker computes real, self-consistent statistics."""

from __future__ import annotations

import math

from ibjps.experiments.claims import check_map, markdown


def test_claims_on_arena(movingai_dir):
    r = check_map(movingai_dir / "dao" / "arena.map.scen", per_map=24, smooth_every=2)
    assert r["map"] == "arena" and r["queries"] >= 20
    med, share = r["median"], r["share"]
    # pruning never lengthens a path: the median ratio cannot exceed 1, and no turn is added
    assert med["c_len"] <= 1.0 + 1e-12 and med["c_turns"] <= 0
    for key in ("a", "a_first", "b_nodes", "b_time", "e_time", "d_len"):
        assert med[key] > 0 and math.isfinite(med[key])
    for key, value in share.items():
        assert 0.0 <= value <= 1.0, key
    assert 0.5 < r["ibjps_len_over_opt_median"] < 2.0
    table = markdown([r])
    assert table.count("\n") == 2 and "| arena | " in table
