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
