"""`puppet style learn`: a style from takes, and every bad input one line with exit 2."""

from __future__ import annotations

import numpy as np
import pytest

import ik
from puppet.cli import main

from .conftest import MODELS

WAVE = MODELS / "marionette-wave.csv"


def take(tmp_path, rows: int, name: str = "take.csv", edit=None) -> str:
    """The bundled wave take cut to its first `rows` rows, edited by edit(lines)."""
    lines = WAVE.read_text().splitlines()
    header = [i for i, line in enumerate(lines) if line.startswith("time,")][0]
    lines = lines[: header + 1 + rows]
    if edit:
        lines = edit(lines)
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def test_a_style_is_learned_from_takes_and_loads(tmp_path, capsys):
    out = tmp_path / "wave.style"
    takes = [take(tmp_path, 40, "a.csv"), take(tmp_path, 30, "b.csv")]
    assert main(["style", "learn", *takes, "-o", str(out), "--iterations", "20"]) == 0
    said = capsys.readouterr()
    assert "wrote" in said.out and "from 70 poses" in said.out
    assert "20/20 iterations" in said.err  # the progress line
    style = ik.StyleModel.load(out)
    assert "jaw" not in style.joint_names and "l_elbow" in style.joint_names
    assert len(style.latent_train) == 70 and style.latent_dim == 2
    assert main(["style", "learn", takes[0], "-o", str(out)]) == 2  # it exists now
    assert "already exists" in capsys.readouterr().err


def nan_row(lines):
    lines[-1] = ",".join(["nan" if i == 3 else v for i, v in enumerate(lines[-1].split(","))])
    return lines


def other_puppet(lines):
    return [line.replace("# puppet: marionette", "# puppet: arm7") for line in lines]


@pytest.mark.parametrize(
    ("rows", "edit", "flags", "message"),
    [
        (5, None, [], "only 5 frames: a style needs at least 10"),
        (40, nan_row, [], "line 48: not a finite number"),
        (40, other_puppet, ["--puppet", "marionette"], "recorded on 'arm7', not 'marionette'"),
        (40, None, ["--puppet", "nobody"], "nobody"),
        (40, None, ["--iterations", "0"], "--iterations must be at least 1"),
    ],
)
def test_bad_takes_are_one_line_and_exit_2(tmp_path, capsys, rows, edit, flags, message):
    path = take(tmp_path, rows, edit=edit)
    out = tmp_path / "out.style"
    assert main(["style", "learn", path, "-o", str(out), *flags]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not out.exists()  # nothing written


def test_no_takes_and_a_missing_take_are_one_line(tmp_path, capsys):
    assert main(["style", "learn", "-o", str(tmp_path / "s.style")]) == 2
    assert "no recordings given" in capsys.readouterr().err
    assert main(["style", "learn", str(tmp_path / "none.csv"), "-o", str(tmp_path / "s")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_the_bundled_wave_style_fits_the_marionette():
    from puppet import load
    from puppet.style_cli import load_style

    style = load_style(MODELS / "marionette-wave.style", load("marionette"))
    assert len(style.latent_train) > 500
    pose, variance = style.predict(style.latent_train[100])
    assert np.all(np.isfinite(pose)) and variance > 0
