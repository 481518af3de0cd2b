"""``ship-env vessel``: list the presets, fit a data vessel (natural periods, fit errors,
long-wave limits; the model to .npz, the RAO plot), make a BEM database with Capytaine;
--help on every level, and every bad input exits 2 with one line on stderr."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from agents.cli import main
from ship_env.statespace import LinearModel
from ship_env.vessels.database import packaged_names, read_plain

ROOT = Path(__file__).resolve().parent.parent
REPORT_KEYS = {"natural_periods_s", "fit_error_pct", "long_wave", "vessel"}


def _run(argv: list[str], capsys) -> tuple[int, str, str]:
    status = main(argv)
    out = capsys.readouterr()
    return status, out.out, out.err


@pytest.mark.parametrize("argv", [["vessel"], ["vessel", "list"], ["vessel", "fit"], ["vessel", "bem"]])
def test_help_on_every_level(argv: list[str], capsys) -> None:
    with pytest.raises(SystemExit) as stop:
        main([*argv, "--help"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.startswith(f"usage: ship-env {' '.join(argv)}")


def test_list_text_and_json(capsys) -> None:
    from ship_env.vessels.presets import DATA_PRESETS, PRESETS

    status, out, err = _run(["vessel", "list"], capsys)
    assert status == 0 and err == ""
    lines = out.splitlines()
    assert lines[0].split() == ["preset", "data", "description"]
    for name, text in PRESETS.items():
        row = next(line for line in lines if line.split()[0] == name)
        assert row.split()[1] == ("yes" if name in DATA_PRESETS else "no") and text in row
    status, out, err = _run(["vessel", "list", "--json"], capsys)
    payload = json.loads(out)
    assert status == 0 and err == "" and out.count("\n") == 1
    assert payload == {"presets": [{"name": n, "description": t, "data": n in DATA_PRESETS}
                                   for n, t in PRESETS.items()]}


# Natural periods the data give (heave, pitch, roll; s): DD-963 (Wigley hull, 161 m), S-175.
PLAUSIBLE_PERIODS = {"dd963": {"heave": (4.5, 7.0), "pitch": (4.5, 7.0), "roll": (9.0, 14.0)},
                     "s175": {"heave": (6.5, 8.5), "pitch": (6.5, 8.5), "roll": (15.0, 22.0)}}


@pytest.mark.parametrize("name", ["dd963", "s175"])
@pytest.mark.parametrize("speed, heading", [(0.0, 180.0), (5.0, 135.0)])
def test_fit_json_keys_and_values(name: str, speed: float, heading: float, capsys) -> None:
    status, out, err = _run(["vessel", "fit", name, "--speed", str(speed), "--heading", str(heading), "--json"],
                            capsys)
    assert status == 0 and err == "" and out.count("\n") == 1
    report = json.loads(out)
    assert REPORT_KEYS <= set(report) and report["vessel"] == name
    assert (report["speed"], report["heading"]) == (speed, heading)
    assert set(report["natural_periods_s"]) == set(report["fit_error_pct"]) == {"heave", "pitch", "roll"}
    for motion, (low, high) in PLAUSIBLE_PERIODS[name].items():
        assert low < report["natural_periods_s"][motion] < high, (motion, report["natural_periods_s"])
    errors = report["fit_error_pct"]
    assert errors["heave"] is not None and errors["pitch"] is not None
    assert all(e < 5.0 for e in errors.values() if e is not None), errors
    if heading == 180.0 and name == "s175":
        assert errors["roll"] is None        # no roll in head seas: its fit error means nothing
    if heading == 135.0:
        assert errors["roll"] is not None
    long_wave = report["long_wave"]
    assert long_wave["frequency"] == pytest.approx(0.2)
    assert long_wave["heave_rao"] == pytest.approx(1.0, abs=0.03)
    assert long_wave["pitch_rao_over_k"] == pytest.approx(1.0, abs=0.15)
    assert report["stable"] is True and report["states"] == sum(report["fit_order"].values())
    assert report["out"] is None and report["plot"] is None


def test_fit_text(capsys) -> None:
    status, out, err = _run(["vessel", "fit", "dd963"], capsys)
    assert status == 0 and err == ""
    assert out.startswith("dd963: rational fit at speed 0 m/s, heading 180 deg")
    assert "natural periods: heave" in out and "fit error" in out and "heave RAO 0.99" in out


def test_fit_writes_a_stable_model_and_a_plot(tmp_path: Path, capsys) -> None:
    npz, png = tmp_path / "sub" / "s175.npz", tmp_path / "s175.png"
    status, out, err = _run(["vessel", "fit", "s175", "--heading", "150", "--out", str(npz), "--plot", str(png),
                             "--json"], capsys)
    assert status == 0 and err == ""
    report = json.loads(out)
    assert (report["out"], report["plot"]) == (str(npz), str(png))
    with np.load(npz) as data:
        model = LinearModel(data["A"], data["B"], data["C"], data["D"], tuple(data["state_names"]),
                            tuple(data["input_names"]), tuple(data["output_names"]))
        saved = json.loads(str(data["report"]))
    assert model.is_stable() and model.n_states == report["states"]
    assert model.input_names == ("wave_elevation",)
    assert model.output_names[:6] == ("heave", "heave_velocity", "pitch", "pitch_rate", "roll", "roll_rate")
    assert saved == {k: v for k, v in report.items() if k not in ("states", "stable", "out", "plot")}
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # The model's heave is the fitted response: |H(i w)| -> about 1 in long waves.
    assert abs(model.frequency_response(np.array([0.25]))[0, 0, 0]) == pytest.approx(1.0, abs=0.05)


def test_fit_of_a_vessel_file_equals_the_preset(capsys) -> None:
    assert "dd963_wigley" in packaged_names()
    path = ROOT / "ship_env" / "vessels" / "data" / "dd963_wigley.json"
    status, out, _ = _run(["vessel", "fit", str(path), "--json"], capsys)
    from_file = json.loads(out)
    _, out, _ = _run(["vessel", "fit", "dd963", "--json"], capsys)
    preset = json.loads(out)
    assert status == 0 and from_file["vessel"] == "dd963_wigley"
    assert from_file["natural_periods_s"] == preset["natural_periods_s"]
    assert from_file["fit_error_pct"] == preset["fit_error_pct"]


@pytest.mark.parametrize("argv, fragment", [
    (["vessel"], "needs an action: list, fit, bem"),
    (["vessel", "show"], "invalid choice: 'show'"),
    (["vessel", "fit"], "required: PATH|NAME"),
    (["vessel", "fit", "nosuch"], "vessel 'nosuch' is not valid: give a data preset (dd963, s175) or a vessel file"),
    (["vessel", "fit", "missing.json"], "vessel 'missing.json': no such file"),
    (["vessel", "fit", "dd963-papers"], "'dd963-papers' is a rational model family, not hydrodynamic data"),
    (["vessel", "fit", "semisub"], "'semisub' is a rational model family"),
    (["vessel", "fit", "dd963", "--speed", "20"], "--speed 20 is outside the valid range [0, 12] m/s"),
    (["vessel", "fit", "dd963", "--speed", "-1"], "--speed -1 is outside the valid range [0, 12] m/s"),
    (["vessel", "fit", "dd963", "--heading", "400"], "--heading 400 is outside the valid range [0, 360] deg"),
    (["vessel", "fit", "dd963", "--heading", "north"], "--heading must be a finite number, got 'north'"),
    (["vessel", "fit", "dd963", "--speed", "10", "--heading", "0"], "waves overtaken"),
    (["vessel", "fit", "dd963", "--out", "model.txt"], "--out must end in .npz, got 'model.txt'"),
    (["vessel", "fit", "dd963", "--plot", "rao.jpg"], "--plot must end in .png, got 'rao.jpg'"),
    (["vessel", "fit", "ship_env/vessels/data/dd963_wigley_u4.72.json"], "data at speed 4.72 m/s"),
    (["vessel", "bem", "--hull", "box", "--out", "x.json"], "--hull box needs --length, --beam, --draft (m)"),
    (["vessel", "bem", "--hull", "hull", "--out", "x.json"], "invalid choice: 'hull'"),
    (["vessel", "bem", "--hull", "box", "--length", "-20", "--out", "x.json"],
     "--length must be a positive number, got '-20'"),
    (["vessel", "bem", "--hull", "mesh", "--out", "x.json"], "--hull mesh needs --mesh FILE"),
    (["vessel", "bem", "--hull", "mesh", "--mesh", "nosuch.stl", "--out", "x.json"], "--mesh 'nosuch.stl': no such file"),
    (["vessel", "bem", "--hull", "mesh", "--mesh", "README.md", "--length", "3", "--out", "x.json"],
     "--length is not used with --hull mesh"),
    (["vessel", "bem", "--hull", "wigley", "--length", "9", "--beam", "1", "--draft", "1", "--panel-size", "1",
      "--out", "x.json"], "--panel-size is for --hull box, not --hull wigley"),
    (["vessel", "bem", "--hull", "box", "--length", "9", "--beam", "1", "--draft", "1", "--frequencies", "0.5,0.2",
      "--out", "x.json"], "--frequencies must be positive and strictly increasing (rad/s), got [0.5, 0.2]"),
    (["vessel", "bem", "--hull", "box", "--length", "9", "--beam", "1", "--draft", "1", "--frequencies", "0.2,,0.5",
      "--out", "x.json"], "entry 2 of 3 is empty"),
    (["vessel", "bem", "--hull", "box", "--length", "9", "--beam", "1", "--draft", "1", "--headings", "90,360",
      "--out", "x.json"], "--headings must be strictly increasing and in [0, 360) deg, got [90.0, 360.0]"),
    (["vessel", "bem", "--hull", "box", "--length", "9", "--beam", "1", "--draft", "1", "--gyradii", "1,2",
      "--out", "x.json"], "--gyradii must be three positive numbers K44,K55,K66 (m), got [1.0, 2.0]"),
    (["vessel", "bem", "--hull", "box", "--length", "9", "--beam", "1", "--draft", "1", "--vcg", "1", "--gm", "1",
      "--out", "x.json"], "--gm: not allowed with argument --vcg"),
    (["vessel", "bem", "--hull", "box", "--length", "9", "--beam", "1", "--draft", "1", "--out", "x.txt"],
     "--out must end in .json (the plain format), got 'x.txt'"),
])
def test_bad_inputs_exit_2_with_one_line(argv: list[str], fragment: str, capsys, monkeypatch) -> None:
    monkeypatch.chdir(ROOT)
    status, out, err = _run(argv, capsys)
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and fragment in err, err


def test_a_bad_vessel_in_a_child_process_has_no_traceback(child_env) -> None:
    proc = subprocess.run([sys.executable, "-m", "agents.cli", "vessel", "fit", "dd963-papers"],
                          capture_output=True, text=True, env=child_env, cwd=ROOT)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr and "dd963-papers" in proc.stderr


def test_unusable_out_is_refused_before_the_work(tmp_path: Path, capsys) -> None:
    folder = tmp_path / "model.npz"
    folder.mkdir()
    status, out, err = _run(["vessel", "fit", "dd963", "--out", str(folder)], capsys)
    assert status == 2 and out == "" and "--out" in err and "is a directory" in err
    status, _, err = _run(["vessel", "fit", "dd963", "--plot", "/proc/rao.png"], capsys)
    assert status == 2 and "--plot /proc/rao.png: cannot write" in err


BEM_ARGS = ["vessel", "bem", "--hull", "box", "--length", "20", "--beam", "8", "--draft", "2", "--panel-size", "2",
            "--frequencies", "0.2,0.6,1.0", "--headings", "180"]


def test_bem_without_capytaine_names_the_extra(monkeypatch, tmp_path: Path, capsys) -> None:
    monkeypatch.setitem(sys.modules, "capytaine", None)     # import capytaine -> ImportError
    out = tmp_path / "box.json"
    status, stdout, err = _run([*BEM_ARGS, "--out", str(out)], capsys)
    assert status == 2 and stdout == "" and not out.exists()
    assert len(err.strip().splitlines()) == 1
    assert 'ship-env vessel bem needs Capytaine, the bem extra: pip install ".[bem]"' in err


@pytest.mark.bem
def test_bem_writes_a_plain_database(tmp_path: Path, capsys) -> None:
    pytest.importorskip("capytaine")
    out = tmp_path / "box.json"
    status, stdout, err = _run([*BEM_ARGS, "--vcg", "0.5", "--out", str(out), "--json"], capsys)
    assert status == 0 and err == ""
    summary = json.loads(stdout)
    assert summary["out"] == str(out) and summary["frequencies"] == 3 and summary["headings_deg"] == [180.0]
    db = read_plain(out)
    assert db.name == "box barge" and db.frequencies.tolist() == [0.2, 0.6, 1.0]
    assert db.mass == pytest.approx(1025.0 * 20 * 8 * 2) and db.cog[2] == 0.5
    heave = db.motion_rao(180.0)[0, 2]                       # long waves: the barge follows the surface
    assert abs(heave) == pytest.approx(1.0, abs=0.05) and abs(np.angle(heave, deg=True)) < 2.0
