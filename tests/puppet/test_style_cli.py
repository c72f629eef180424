"""`puppet style learn`: a style from takes, and every bad input one line with exit 2."""

from __future__ import annotations

import numpy as np
import pytest

import ik
from puppet.app.cli import main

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
    from puppet.app.style_cli import load_style

    style = load_style(MODELS / "marionette-wave.style", load("marionette"))
    assert len(style.latent_train) > 500
    pose, variance = style.predict(style.latent_train[100])
    assert np.all(np.isfinite(pose)) and variance > 0


def test_teleop_with_a_style_toggles_it_with_s_in_a_real_terminal():
    """`puppet teleop --style marionette-wave --ui keyboard` in a pty: the status shows
    the style on, with its latent point once a drag moves the puppet; s turns it off
    and on again; q quits with exit 0."""
    import contextlib
    import os
    import pty
    import re
    import sys
    import time

    from .test_teleop_keyboard import read_screen

    argv = ["-m", "puppet.app.cli", "teleop", "--style", "marionette-wave", "--ui", "keyboard",
            "--port", "sim"]  # fmt: skip
    pid, master = pty.fork()
    if pid == 0:
        os.execv(sys.executable, [sys.executable, *argv])
    try:

        def until(pattern: str, keys: bytes = b"", seconds: float = 60) -> str:
            if keys:
                os.write(master, keys)
            screen, deadline = "", time.monotonic() + seconds
            while not re.search(pattern, screen):
                assert time.monotonic() < deadline, (pattern, screen[-2000:])
                screen += read_screen(master, 0.2)
            return screen

        until("Hz")
        until(r"style: on   latent \([+-]\d\.\d\d, [+-]\d\.\d\d\)   log likelihood", b"iiii")
        until("style: off", b"s")
        until(r"style: on   latent", b"s")
        os.write(master, b"q")
        _, status = os.waitpid(pid, 0)
        assert os.WEXITSTATUS(status) == 0
    finally:
        with contextlib.suppress(OSError):
            os.close(master)


def test_a_bad_style_for_teleop_is_one_line_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.style"
    bad.write_text("no")
    assert main(["teleop", "--style", str(bad), "--port", "sim"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a style file" in err[0]
    assert main(["teleop", "arm7", "--style", "marionette-wave", "--port", "sim"]) == 2
    assert "is not in 'arm7'" in capsys.readouterr().err


def test_a_description_names_its_style(tmp_path):
    import puppet

    from .conftest import marionette_text, write_description

    path = write_description(tmp_path, 'style = "marionette-wave"\n' + marionette_text())
    assert puppet.load(path).style.name == "marionette-wave.style"
    path = write_description(tmp_path, 'style = "nowhere.style"\n' + marionette_text())
    with pytest.raises(puppet.DescriptionError, match="style: .*no such style file"):
        puppet.load(path)
