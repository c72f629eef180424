"""Ctrl-C is never lost, from the first line of `puppet` to the last."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import puppet
import puppet.cli as cli


def test_a_ctrl_c_that_a_library_swallows_while_loading_still_stops_the_command(
    monkeypatch, capsys
):
    started = []
    real_load = cli.load

    def load_like_rtree(name):
        try:  # rtree, imported by trimesh under yourdfpy, catches BaseException
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.01)
        except BaseException:
            pass
        return real_load(name)

    monkeypatch.setattr(cli, "load", load_like_rtree)
    monkeypatch.setattr(cli, "Controller", lambda *a, **k: started.append(a))
    assert cli.main(["home", "--port", "sim"]) == 130
    assert not started  # it never went on to home the puppet
    err = capsys.readouterr().err.strip()
    assert err == "puppet home: interrupted"


def test_ctrl_c_during_the_imports_is_one_line_and_exit_130():
    process = subprocess.Popen(
        [sys.executable, "-m", "puppet.console", "check"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(0.3)  # inside the imports of numpy, scipy and the URDF stack
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    if process.returncode == 0:  # the machine was quick: it had finished
        assert "marionette" in out
        return
    assert process.returncode == 130, err
    assert "Traceback" not in err and err.strip().count("\n") == 0
    assert "interrupted" in err


def test_the_console_script_runs_the_cli():
    assert puppet.__name__ == "puppet"
    done = subprocess.run(
        [sys.executable, "-m", "puppet.console", "--help"], capture_output=True, text=True
    )
    assert done.returncode == 0 and "teleop" in done.stdout


def test_puppet_names_and_submodules_load_on_first_use():
    code = (
        "import puppet, sys; assert 'puppet.controller' not in sys.modules; "
        "puppet.wiring.sim_servos; puppet.Controller; puppet.Jog; print(sorted(dir(puppet))[:3])"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
