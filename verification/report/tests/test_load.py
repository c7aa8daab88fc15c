"""Loader tests: one-line errors for missing, foreign and truncated inputs; snapshot fields and trimming."""

import json

import h5py
import numpy as np
import pytest

import synthetic
from aprsph_report.load import LoadError, load_conservation, load_report, load_result, load_snapshot


def one_line(err):
    text = str(err.value)
    assert "\n" not in text
    return text


def test_missing_report_names_file(tmp_path):
    with pytest.raises(LoadError) as err:
        load_report(tmp_path)
    assert "report.json" in one_line(err) and "no such file" in one_line(err)


def test_foreign_json_names_schema(tmp_path):
    (tmp_path / "report.json").write_text(json.dumps({"schema": "something-else/2", "problems": []}))
    with pytest.raises(LoadError) as err:
        load_report(tmp_path)
    assert "foreign JSON" in one_line(err) and "something-else/2" in one_line(err)


def test_json_array_is_foreign(tmp_path):
    (tmp_path / "report.json").write_text("[1, 2]")
    with pytest.raises(LoadError) as err:
        load_report(tmp_path)
    assert "foreign JSON" in one_line(err)


def test_truncated_json(catalogue):
    path = catalogue / "report.json"
    path.write_text(path.read_text()[:200])
    with pytest.raises(LoadError) as err:
        load_report(catalogue)
    assert "truncated JSON" in one_line(err) and str(path) in one_line(err)


def test_empty_json_is_truncated(tmp_path):
    (tmp_path / "report.json").write_text("")
    with pytest.raises(LoadError) as err:
        load_report(tmp_path)
    assert "truncated" in one_line(err)


def test_invalid_json_in_the_middle(tmp_path):
    (tmp_path / "report.json").write_text('{"schema": "aprsph-report/1", oops, "meta": {}}')
    with pytest.raises(LoadError) as err:
        load_report(tmp_path)
    assert "invalid JSON at line 1" in one_line(err)


def test_report_missing_problem_key(tmp_path):
    data = {"schema": "aprsph-report/1", "meta": {}, "problems": [{"name": "x", "runs": []}]}
    (tmp_path / "report.json").write_text(json.dumps(data))
    with pytest.raises(LoadError) as err:
        load_report(tmp_path)
    assert "problems[0] lacks checks" in one_line(err)


def test_foreign_result_json(catalogue):
    run_dir = catalogue / "sound_wave" / "uniform_n16"
    (run_dir / "result.json").write_text(json.dumps({"schema": "aprsph-report/1"}))
    with pytest.raises(LoadError) as err:
        load_result(run_dir)
    assert "result.json" in one_line(err) and "aprsph-result/1" in one_line(err)


def test_report_reads_runs_and_their_result_json(catalogue):
    report = load_report(catalogue)
    assert [p.name for p in report.problems] == ["sound_wave", "blob"]
    run = report.problems[0].runs[0]
    assert run.dir == catalogue / "sound_wave" / "uniform_n16"
    assert run.on_disk["metrics"] == run.metrics
    assert run.final_snapshot.name == "snap_0001.h5"
    assert report.meta["tier"] == "smoke" and report.passed is False


def test_snapshot_without_aprsph_group(tmp_path):
    path = tmp_path / "snap.h5"
    synthetic.write_snapshot(path, 1, synthetic.sound_wave_fields(8), with_aprsph=False)
    with pytest.raises(LoadError) as err:
        load_snapshot(path)
    assert "no /aprsph group" in one_line(err) and str(path) in one_line(err)


def test_snapshot_with_foreign_format(tmp_path):
    path = tmp_path / "snap.h5"
    synthetic.write_snapshot(path, 1, synthetic.sound_wave_fields(8), format_tag="gadget-4")
    with pytest.raises(LoadError) as err:
        load_snapshot(path)
    assert "gadget-4" in one_line(err)


def test_snapshot_not_hdf5(tmp_path):
    path = tmp_path / "snap.h5"
    path.write_bytes(b"\x89HDF\r\n\x1a\n truncated")
    with pytest.raises(LoadError) as err:
        load_snapshot(path)
    assert "not a readable HDF5 file" in one_line(err)


def test_missing_snapshot(tmp_path):
    with pytest.raises(LoadError) as err:
        load_snapshot(tmp_path / "nope.h5")
    assert "no such file" in one_line(err)


def test_snapshot_fields_trimmed_to_dimension(catalogue):
    snap = load_snapshot(catalogue / "blob" / "apr_n24" / "snap_0000.h5")
    assert snap.dim == 2
    assert snap.fields["Coordinates"].shape == (576, 2)
    assert snap.fields["Velocities"].shape == (576, 2)
    assert snap.fields["RefinementLevel"].dtype == np.int8
    assert "ReferenceDensity" in snap.fields and "Fixed" in snap.fields
    assert snap.periodic.tolist() == [True, True] and snap.box_hi.tolist() == [1.0, 1.0]
    assert snap.attrs["format"] == "aprsph-snapshot-1" and snap.parameters["kernel"] == "quintic"
    assert snap.time == 0.25


def test_snapshot_missing_dataset_is_named(catalogue):
    path = catalogue / "blob" / "apr_n24" / "snap_0000.h5"
    with h5py.File(path, "a") as handle:
        del handle["PartType0/Masses"]
    with pytest.raises(LoadError) as err:
        load_snapshot(path)
    assert "PartType0/Masses" in one_line(err)


def test_conservation_csv(catalogue):
    ledger = load_conservation(catalogue / "blob" / "apr_n24" / "conservation.csv")
    assert ledger["time"].tolist() == [0.0, 0.125, 0.25]
    assert ledger["etot"].shape == (3,)


def test_conservation_csv_missing_column_and_ragged_row(tmp_path):
    path = tmp_path / "conservation.csv"
    path.write_text("time,n,mass\n0,1,1\n")
    with pytest.raises(LoadError) as err:
        load_conservation(path)
    assert "lacks px" in one_line(err)
    path.write_text("time,n,mass,px,py,pz,lx,ly,lz,ekin,etherm,etot\n0,1,1,0,0\n")
    with pytest.raises(LoadError) as err:
        load_conservation(path)
    assert "line 2" in one_line(err) and "truncated" in one_line(err)


def test_report_reads_the_catch_margins_of_its_defect_runs(catalogue):
    assert load_report(catalogue).margins == []
    entry = {"problem": "sound_wave", "check": "rho_l1", "defect": "kernel_norm", "margin": 2.5}
    (catalogue / "defects").mkdir()
    (catalogue / "defects" / "catch_margins.json").write_text(
        json.dumps({"schema": "aprsph-margins/1", "margins": [entry]}))
    assert load_report(catalogue).margins == [entry]


def test_catch_margins_without_a_defect_are_refused(catalogue):
    (catalogue / "catch_margins.json").write_text(
        json.dumps({"schema": "aprsph-margins/1", "margins": [{"problem": "p", "check": "c", "margin": 1}]}))
    with pytest.raises(LoadError) as err:
        load_report(catalogue)
    assert "margins[0] lacks defect" in one_line(err)
