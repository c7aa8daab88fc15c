"""The report's remedy table: one row per remedy run, headline metrics only, absent otherwise."""

from types import SimpleNamespace

from aprsph_report import document


def run(label, variant, **metrics):
    return SimpleNamespace(label=label, variant=variant, status="ok", metrics=metrics)


def test_remedy_table_lists_remedy_runs_with_their_metrics():
    problem = SimpleNamespace(runs=[run("d1", "apr", blip_max=0.07),
                                    run("remedy_plain_d1", "remedy_plain_1d", blip_max=0.2, wall_seconds=1.5),
                                    run("remedy_x_d1", "remedy_x_1d", blip_max=0.05, energy_drift=1e-5)])
    table = document.remedy_table(problem)
    assert table.headers == ("run", "status", "blip_max", "energy_drift", "wall_seconds")
    assert [r[0] for r in table.rows] == ["remedy_plain_d1", "remedy_x_d1"]
    assert table.rows[0][2:] == ("0.2", "–", "1.5")
    assert table.rows[1][2:] == ("0.05", "1e-05", "–")


def test_no_remedy_table_without_remedy_runs():
    problem = SimpleNamespace(runs=[run("d1", "apr", blip_max=0.07)])
    assert document.remedy_table(problem) is None


def margin(problem, check, defect, value):
    return {"problem": problem, "check": check, "defect": defect, "value": 1.0, "threshold": 0.5,
            "kind": "below", "margin": value}


def test_margin_table_lists_claims_weakest_first_with_verdicts():
    margins = [margin("p", "a", "d1", 3.0), margin("p", "b", "d2", 1.2), margin("q", "c", "d1", "inf"),
               margin("q", "d", "d3", 0.9)]
    table = document.margin_table(margins)
    assert [row[1] for row in table.rows] == ["d", "b", "a", "c"]
    assert [row[-1] for row in table.rows] == ["MISSED", "WEAK", "clear", "clear"]
    assert table.rows[-1][6] == "inf"


def test_margin_section_counts_weak_claims_and_says_how_to_measure_when_absent():
    blocks = document.margin_blocks([margin("p", "a", "d1", 3.0), margin("p", "b", "d2", 1.2)])
    assert "2 claims of 2 injected defects; 1 below the clear margin 1.5" in blocks[1].text
    absent = document.margin_blocks([])
    assert "aprsph verify --margins" in absent[1].text


def test_check_rows_carry_their_margins():
    problem = SimpleNamespace(name="p", checks=[{"name": "a", "pass": True}, {"name": "z", "pass": True}])
    rows = document.check_rows([problem], [margin("p", "a", "d1", 3.0), margin("p", "a", "d2", 1.7)])
    assert rows[0][8] == "d1: 3, d2: 1.7"
    assert rows[1][8] == "–"


def test_a_check_on_a_run_kept_to_fail_says_it_failed_as_kept_to():
    problem = SimpleNamespace(name="p", checks=[{"name": "a", "pass": True, "expected_to_fail": True},
                                                {"name": "b", "pass": False, "expected_to_fail": True},
                                                {"name": "c", "pass": False}])
    rows = document.check_rows([problem])
    assert [row[7] for row in rows] == ["pass (fails, as kept to)", "FAIL (kept to fail, but met)", "FAIL"]
