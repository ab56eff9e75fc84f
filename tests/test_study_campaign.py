"""The study campaign's table, figures and claims (tools/study_campaign.py) on small synthetic tables: CI
checks the figure and claim code; the full-scale runs themselves are GPU work outside CI."""

import csv
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


sys.path.insert(0, str(ROOT / "tools"))
import study_campaign

G = 9.81
FRICTION = {"all": (0.52, 0.5), "mu=0": (0.0, 0.0), "mu_gg=0": (0.0, 0.5)}


def _row(run, phi, h, *, case="all", spin=0.0, delta=None, d_c=None, t_c=0.036, rebound=1e-4, x=0.0):
    """A run row as the sweep table writes it; by default δ and D_c follow the study's laws."""
    big_h = h + 0.02
    delta = delta if delta is not None else 0.002 * big_h**0.4 / phi**4.5
    d_c = d_c if d_c is not None else 0.06 * big_h**0.25
    gg, gp = FRICTION[case]
    return {"run": run, "status": "ok", "packing_fraction": phi, "drop_height": h, "penetration_depth": delta,
            "crater_diameter": d_c, "final_stop_time": t_c, "rebound": rebound, "peak_deceleration": 100 * h * phi**4,
            "friction_sand_sand": gg, "friction_sand_steel": gp, "spin_ratio": spin,
            "spin_axis_label": "horizontal" if spin else "none", "impact_x": x, "impact_y": 0.0,
            "device_name": "test", "wall_s": 1.0, "date": "2026-12-17"}


def _study_table(**changes):
    rows = []
    for phi in (0.55, 0.60, 0.63):
        for h in (0.075, 0.25, 0.5, 1.0):
            rows.append(_row(f"r{phi}-{h}", phi, h))
    rows.append(_row("r-0.1", 0.55, 0.1))
    base = rows[0]
    rows.append(_row("mu0", 0.55, 0.075, case="mu=0", delta=4 * base["penetration_depth"],
                     d_c=1.5 * base["crater_diameter"], rebound=0.0))
    rows.append(_row("mugg0", 0.55, 0.075, case="mu_gg=0", delta=3.8 * base["penetration_depth"],
                     d_c=1.45 * base["crater_diameter"], rebound=0.0))
    plain = rows[-3]
    for k in (0.1, 0.5, 1.0, 2.0):
        f = k / 2
        rows.append(_row(f"spin{k}", 0.55, 0.1, spin=k, delta=plain["penetration_depth"] * (1 + 0.4 * f),
                         d_c=plain["crater_diameter"] * (1 + 0.2 * f), rebound=1e-4 * (1 - 0.9 * f)))
    for r in rows:
        r.update(changes.get(r["run"], {}))
    return rows


def _write_study(tmp_path, rows):
    keys = sorted({k for r in rows for k in r})
    with open(tmp_path / "runs.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    (tmp_path / "traj").mkdir()
    from demwarp.results import Trajectory

    t = np.linspace(0, 0.1, 500)
    for r in rows:
        v = -np.sqrt(2 * G * r["drop_height"]) * np.clip(1 - t / 0.03, -0.05, None)
        tr = Trajectory(time=t, depth=np.cumsum(-v) * (t[1] - t[0]), velocity_y=v, deceleration=np.gradient(v, t),
                        position=np.zeros((t.size, 3)), velocity=np.column_stack([0 * t, 0 * t, v]),
                        angular_velocity=np.zeros((t.size, 3)), force=np.zeros((t.size, 3)))
        study_campaign.write_trajectory(tmp_path / "traj" / f"{r['run']}.npz", tr, every=1)


def _verdicts(table):
    return {claim: holds for _, claim, _, _, holds in table}


def test_claims_hold_on_a_table_that_follows_the_study(tmp_path):
    _write_study(tmp_path, _study_table())
    verdicts = _verdicts(study_campaign.figures(tmp_path))
    assert set(verdicts.values()) == {"yes"}, verdicts
    for name in ("fig2_morphology.png", "fig3_depth_collapse.png", "fig4_deceleration.png", "fig5_velocity.png",
                 "fig7_friction.png", "fig8_spin.png", "claims.md"):
        assert (tmp_path / name).stat().st_size > 0, name
    assert "| 2a | D_c ∝ H^{1/4} |" in (tmp_path / "claims.md").read_text()


def test_a_ratio_claim_gives_its_runs_spread(tmp_path):
    """A ratio claim states its spread: the lowest and highest ratio of one run of each case (two frictional runs at
    h = 0.075 m on the loose bed, 10 % apart in δ, under one frictionless run)."""
    rows = _study_table()
    rows.append({**rows[0], "run": "r0.55-0.075-x", "impact_x": 0.015,
                 "penetration_depth": rows[0]["penetration_depth"] * 1.1})
    _write_study(tmp_path, rows)
    (value,) = [v for _, c, _, v, _ in study_campaign.figures(tmp_path) if c.startswith("δ about 4×")]
    assert value == "3.81 (runs' range 3.64-4.00; 1 against 2 runs)", value


def test_one_beds_runs_stay_one_bed_across_a_rounding_edge(tmp_path):
    """Each run's bed relaxes to its own φ: runs of the loose bed at 0.553 and 0.555 (either side of a rounding edge) are
    one bed, so each bed still has its four heights and every claim is judged."""
    rows = _study_table()
    for i, r in enumerate(rows):
        r["packing_fraction"] += (0.004 if r["packing_fraction"] == 0.55 else 0.0) + (0.001 if i % 2 else -0.001)
    _write_study(tmp_path, rows)
    table = study_campaign.figures(tmp_path)
    assert set(_verdicts(table).values()) == {"yes"}, _verdicts(table)
    (t_c,) = [value for _, claim, _, value, _ in table if claim == "t_c ≈ t_o, independent of V_p"]
    assert "5 heights" in t_c, t_c


def test_claims_fail_on_a_table_that_does_not(tmp_path):
    """D_c growing as H^0.5, δ the same on every bed, a_peak falling with φ, a frictionless δ no larger, no rebound
    anywhere."""
    rows = _study_table()
    for r in rows:
        r["crater_diameter"] = 0.06 * (r["drop_height"] + 0.02) ** 0.5 * (1 + (r["packing_fraction"] - 0.55) * 5)
        r["rebound"] = 0.0
        r["peak_deceleration"] = 100 * r["drop_height"] / r["packing_fraction"]
        if r["run"] in ("mu0", "mugg0"):
            r["penetration_depth"] = rows[0]["penetration_depth"]
        elif not r["spin_ratio"]:
            r["penetration_depth"] = 0.01 * (r["drop_height"] + 0.02) ** 0.4
    _write_study(tmp_path, rows)
    verdicts = _verdicts(study_campaign.figures(tmp_path))
    for claim in ("D_c ∝ H^{1/4}", "D_c independent of φ", "δ grows as φ falls (at each h)",
                  "a_y,peak grows with φ (at each h)", "the projectile rebounds before it stops", "δ about 4× larger without friction (μ = 0)"):
        assert verdicts[claim].startswith("no"), (claim, verdicts)
    assert verdicts["D_c ∝ H^{1/4}"] == "no: above" and verdicts["the projectile rebounds before it stops"] == \
        "no: below", verdicts


def test_a_longer_window_of_the_same_case_replaces_the_shorter_run(tmp_path):
    """The frictionless case first ran to 0.1 s while still sinking (D_c and δ unfinished), then again to 0.2 s: the
    claims stand on the longer run, and the shorter one stays in the runs table, marked."""
    rows = _study_table()
    base = rows[0]
    for r in rows:
        r["set:stages.impact.duration"] = 0.1
    (mu0,) = [r for r in rows if r["run"] == "mu0"]
    rows.append({**mu0, "run": "mu0-long", "set:stages.impact.duration": 0.2})
    mu0.update(penetration_depth=base["penetration_depth"], crater_diameter=3 * base["crater_diameter"])
    _write_study(tmp_path, rows)
    verdicts = _verdicts(study_campaign.figures(tmp_path))
    assert set(verdicts.values()) == {"yes"}, verdicts
    text = (tmp_path / "claims.md").read_text()
    assert "1 replaced by a longer window" in text and "| mu0 (replaced) |" in text and "| mu0-long |" in text


def test_the_scales_agree_where_the_same_rule_gives_the_same_verdict(tmp_path):
    """claims.md sets the full-scale claims against the reduced scale's claims.json, judged by the same rules: an
    exponent missed on the other side is no agreement, a ratio within the bounds at both scales is, a case not run
    is "not yet"; without the file the section is not written."""
    import json

    rows = _study_table()
    for r in rows:
        r["crater_diameter"] = 0.06 * (r["drop_height"] + 0.02) ** 0.5  # the exponent above 1/4
    for r in rows:
        if r["run"] in ("mu0", "mugg0"):
            r["crater_diameter"] = 1.5 * rows[0]["crater_diameter"]
    _write_study(tmp_path, rows)
    study_campaign.figures(tmp_path)
    assert "full scale against the reduced scale" not in (tmp_path / "claims.md").read_text()
    engine = {"crater_exponent": [0.10, 0.01, 4], "final_stop_time": [[0.05, 0.021], [0.2, 0.022]],
              "rebound": [2e-6, 3e-6], "mu0_depth_ratio": [4.2, 0.3, [3, 8]], "mu0_diameter_ratio": [1.5, 0.1, [3, 8]],
              "mugg0_depth_ratio": [None, None, [0, 8]]}
    (tmp_path / "reduced").mkdir()
    (tmp_path / "reduced" / "claims.json").write_text(json.dumps({"t_o": 0.0211, "demwarp": engine,
                                                                  "LIGGGHTS": engine}))
    study_campaign.figures(tmp_path)
    text = (tmp_path / "claims.md").read_text()
    agree = {line.split(" | ")[0].lstrip("| "): line.rstrip(" |").rsplit(" | ", 1)[-1]
             for line in text.split("## The full scale against the reduced scale")[1].splitlines()
             if line.startswith("| ") and "---" not in line and "agree?" not in line}
    assert agree["D_c ∝ H^{1/4}"] == "no", agree  # above at full scale, below at reduced
    assert agree["t_c ≈ t_o, independent of V_p"] == "yes", agree
    assert agree["δ about 4× larger without friction (μ = 0)"] == "yes", agree
    assert agree["D_c about 1.5× larger without friction"] == "yes", agree
    assert agree["grain-grain friction decides: μ_gg = 0 ≈ μ = 0"] == "not yet", agree
    assert not any(k.startswith("D_c independent of φ") for k in agree)  # (no phi.json yet)
    # the dense reduced bed (reduced/phi.json): D_c spread 4 % in demwarp, no run in LIGGGHTS; the full scale's
    # beds here share one D_c(H), so both scales say yes
    (tmp_path / "reduced" / "phi.json").write_text(json.dumps({"demwarp": {"spread": 0.04}}))
    study_campaign.figures(tmp_path)
    (line,) = [x for x in (tmp_path / "claims.md").read_text().splitlines() if "D_c independent of φ ([" in x]
    assert line.endswith("| yes | spread 4 % (yes) | no dense-bed run (not measured) | yes |"), line


def test_too_few_runs_withhold_the_verdict(tmp_path):
    rows = [r for r in _study_table() if r["packing_fraction"] == 0.55 and r["drop_height"] in (0.075, 0.25)]
    _write_study(tmp_path, rows)
    verdicts = _verdicts(study_campaign.figures(tmp_path))
    assert verdicts["D_c independent of φ"] in ("not measured", "not yet: too few runs")
    assert verdicts["t_c ≈ t_o, independent of V_p"] == "not yet: too few runs"


def test_ingest_keeps_one_row_per_run(tmp_path):
    """A slot's packed table merges into runs.csv: a run seen again replaces its row, failed runs are left out."""
    src = tmp_path / "slot"
    (src / "traj").mkdir(parents=True)
    rows = [_row("a", 0.55, 0.1), {**_row("b", 0.55, 0.25), "status": "failed"}]
    keys = sorted({k for r in rows for k in r})
    for name in ("table.csv",):
        with open(src / name, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=keys)
            w.writeheader()
            w.writerows(rows)
    study = tmp_path / "study"
    study_campaign.ingest(src, study)
    study_campaign.ingest(src, study)
    got, _ = study_campaign.load_runs(study)
    assert [r["run"] for r in got] == ["a"]
    assert got[0]["penetration_depth"] == pytest.approx(rows[0]["penetration_depth"])
    assert not got[0].get("code_commit")  # (no gpu.txt: the slot's tree is not known)
    (src / "gpu.txt").write_text("name, memory.total\nNVIDIA H100, 81559 MiB\ntree: abc1234\n")
    study_campaign.ingest(src, study)
    got, _ = study_campaign.load_runs(study)
    assert got[0]["code_commit"] == "abc1234"


def test_a_superseded_measure_is_left_out_and_struck_through(tmp_path):
    """superseded.csv names a measure taken by code since fixed (the h = 1 m crater read at the wall): the claims
    and figures leave it out, the runs table strikes it through and gives the reason; a line naming a measure runs.csv
    lacks stops with the file's name."""
    walls = [f"r{phi}-1.0" for phi in (0.55, 0.6, 0.63)]
    rows = _study_table(**{run: {"crater_diameter": 0.119} for run in walls})
    _write_study(tmp_path, rows)
    assert _verdicts(study_campaign.figures(tmp_path))["D_c ∝ H^{1/4}"] == "no: above"
    (tmp_path / "superseded.csv").write_text("run,measure,reason\n" + "".join(
        f"{run},crater_diameter,the rim at the wall\n" for run in walls))
    assert set(_verdicts(study_campaign.figures(tmp_path)).values()) == {"yes"}
    text = (tmp_path / "claims.md").read_text()
    assert "~~119.0~~" in text and "- r0.55-1.0, crater_diameter: the rim at the wall" in text
    (tmp_path / "superseded.csv").write_text("run,measure,reason\nr0.55-1.0,crater_width,typo\n")
    with pytest.raises(SystemExit, match="superseded.csv: no run 'r0.55-1.0' with a measure 'crater_width'"):
        study_campaign.figures(tmp_path)


def test_beds_are_compared_at_the_heights_they_share(tmp_path):
    """D_c ∝ H^0.2 on every bed, the same curve, but the densest bed run only at the two lowest heights: its
    D_c/H^{1/4} read over its own heights would sit apart from the others' over all heights; at the shared heights
    the beds agree."""
    rows = [r for r in _study_table() if not (r["packing_fraction"] == 0.63 and r["drop_height"] > 0.25)]
    for r in rows:
        r["crater_diameter"] = 0.06 * (r["drop_height"] + r["penetration_depth"]) ** 0.2
    _write_study(tmp_path, rows)
    (value,) = [v for _, claim, _, v, _ in study_campaign.figures(tmp_path) if claim == "D_c independent of φ"]
    assert "h = 0.075, 0.25 m, the heights every φ has" in value and "spread 0 %" in value, value


def test_a_slot_of_two_sweeps_packs_one_table(tmp_path):
    """tools/gpu_checks.sh study runs several sweeps in one slot, each packed into the slot's folder: the table keeps
    every sweep's rows (a run in both takes the later sweep's row)."""
    for name, runs in (("a", [("r1", "interrupted"), ("r2", "pending")]), ("b", [("r3", "pending"), ("r1", "failed")])):
        (tmp_path / name).mkdir()
        with open(tmp_path / name / "table.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=["run", "status"])
            w.writeheader()
            w.writerows({"run": run, "status": status} for run, status in runs)
        study_campaign.pack(tmp_path / name, tmp_path / "slot")
    rows = study_campaign._read(tmp_path / "slot" / "table.csv")
    assert {r["run"]: r["status"] for r in rows} == {"r1": "failed", "r2": "pending", "r3": "pending"}


def test_the_level_diameter_is_judged_only_where_the_runs_have_it(tmp_path):
    """Runs packed since 2026-12-24 also carry D_c at the surface level: the claim is judged on it as on the rim's
    D_c (here 30 % apart between the beds, so "no"); a table without the column has no such row."""
    (tmp_path / "old").mkdir()
    _write_study(tmp_path / "old", _study_table())
    claims = {c for _, c, _, _, _ in study_campaign.figures(tmp_path / "old")}
    assert "D_c independent of φ (D_c at the surface level)" not in claims
    rows = _study_table()
    for r in rows:
        r["crater_diameter_level"] = 0.8 * r["crater_diameter"] * (1.3 if r["packing_fraction"] > 0.6 else 1.0)
    _write_study(tmp_path, rows)
    verdicts = _verdicts(study_campaign.figures(tmp_path))
    assert verdicts["D_c independent of φ (D_c at the surface level)"] == "no"
    assert verdicts["D_c independent of φ"] == "yes"
