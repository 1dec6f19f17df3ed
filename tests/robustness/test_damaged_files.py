"""Damaged result files and hostile input files (issue 12), made here from one good file.

Every damaged file given to `verify`, `plot` or `rerun` must be refused the usual way: exit
code 2, one line 'supercav: error: FILE: ...', no traceback, nothing written, and no NLP or
flight started for it. Every hostile config (a YAML bomb, a recursive alias, a device, a FIFO, a
huge or binary file) is refused before it is expanded or read whole."""

import functools
import os
import shutil
import stat

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from supercav_cli.cli import app
from supercav_cli.model.states import STATE

from helpers.cli import forbid_solves, small_dive


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    d = tmp_path_factory.mktemp("good")
    small_dive(d, "good.h5")
    res = CliRunner().invoke(app, ["trim", "-o", str(d / "trim.h5"), "-q"])
    assert res.exit_code == 0, res.output
    return d


def _delete(path):
    def damage(h5):
        del h5[path]
    return damage


def _truncate(path, keep=-3):
    def damage(h5):
        data, attrs = h5[path][()], dict(h5[path].attrs)
        del h5[path]
        h5[path] = data[:keep]
        for k, v in attrs.items():
            if k not in ("DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME"):
                h5[path].attrs[k] = v
    return damage


def _set(path, index, value):
    def damage(h5):
        data = h5[path][()]
        data[index] = value
        h5[path][...] = data
    return damage


def _attr(name, value=None):
    def damage(h5):
        if value is None:
            del h5.attrs[name]
        else:
            h5.attrs[name] = value
    return damage


DAMAGES = {
    **{f"no states/{q}": _delete(f"states/{q}") for q in STATE.names},
    **{f"no controls/{c}": _delete(f"controls/{c}")
       for c in ("thrust", "cavitator", "elevator", "rudder_2", "rudder_4")},
    "no time": _delete("time"),
    "no control_time": _delete("controls/control_time"),
    "no states group": _delete("states"),
    "no controls group": _delete("controls"),
    "short states/z": _truncate("states/z"),
    "short controls/thrust": _truncate("controls/thrust"),
    "short control_time": _truncate("controls/control_time"),
    "NaN in states/u": _set("states/u", 3, np.nan),
    "Inf in controls/thrust": _set("controls/thrust", 2, np.inf),
    "time not increasing": _set("time", 4, 0.0),
    "no config": _attr("config"),
    "no kind": _attr("kind"),
    "unknown kind": _attr("kind", "somersault"),
    "no maneuver_config": _attr("maneuver_config"),
    "config not YAML": _attr("config", "vehicle: [unclosed"),
    "config invalid": _attr("config", "vehicle: 3\nenvironment: 4\n"),
    "maneuver_config invalid": _attr("maneuver_config", "family: dive\ngrid: 7\n"),
    "maneuver_config other family": _attr("maneuver_config", "family: nosuch\n"),
}


def refused(args, tmp_path, expect=None):
    before = sorted(p.name for p in tmp_path.iterdir())
    with pytest.MonkeyPatch.context() as mp:  # reading and checking a file, never a solve
        forbid_solves(mp)
        res = CliRunner().invoke(app, [str(a) for a in args])
    assert res.exception is None or isinstance(res.exception, SystemExit), \
        repr(res.exception)
    assert res.exit_code == 2, (res.exit_code, res.output)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("supercav: error: "), res.stderr
    assert "Traceback" not in res.output
    if expect:
        assert expect in lines[0], lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written
    return lines[0]


# what a figure can still draw (values as gaps or odd lines; without the configs it draws no
# actuator bounds) but a flight cannot use
DRAWABLE = {"NaN in states/u", "Inf in controls/thrust", "time not increasing",
            "config not YAML", "no config", "no maneuver_config", "maneuver_config invalid",
            "maneuver_config other family"}
# what `rerun` reads: only the stored configs, not the plan
CONFIG_DAMAGES = {d for d in DAMAGES if d.startswith(("no config", "no kind", "unknown",
                                                       "no maneuver", "config", "maneuver"))}
CASES = [(d, c) for d in sorted(DAMAGES) for c in ("verify", "plot", "rerun")
         if not (c == "plot" and d in DRAWABLE) and not (c == "rerun" and
                                                          d not in CONFIG_DAMAGES)]


def damaged(good, tmp_path, damage):
    path = tmp_path / "bad.h5"
    shutil.copy(good / "good.h5", path)
    with h5py.File(path, "a") as h5:
        DAMAGES[damage](h5)
    return path


@pytest.mark.parametrize("damage,command", CASES, ids=[f"{d}-{c}" for d, c in CASES])
def test_damaged_file_is_refused(good, tmp_path, damage, command):
    path = damaged(good, tmp_path, damage)
    args = {"verify": ["verify", path], "plot": ["plot", path, "-o", tmp_path],
            "rerun": ["rerun", path, "-o", tmp_path / "r.h5"]}[command]
    msg = refused(args, tmp_path)
    assert str(path) in msg


# one of each kind is drawn (7 figures take ~2 s); verify refuses every one of them, and plot
# says so in verify's words, as a warning, with exit code 5 (cli.py `plot`)
@pytest.mark.parametrize("damage", ["NaN in states/u", "no config", "maneuver_config invalid"])
def test_odd_values_or_configs_are_drawn_with_verify_s_refusal(good, tmp_path, damage):
    path = damaged(good, tmp_path, damage)
    res = CliRunner().invoke(app, ["plot", str(path), "-o", str(tmp_path / "f"), "-q"])
    assert res.exit_code == 5, res.output
    assert len(list((tmp_path / "f").glob("bad-*.png"))) == 7
    error = refused(["verify", path], tmp_path)
    assert res.stderr.strip().splitlines() == [
        error.replace("supercav: error: ", "supercav: warning: ", 1)]


def _flip_every(b, k):
    return bytes(x ^ 0xFF if i % k == 0 and i > 512 else x for i, x in enumerate(b))


BYTE_DAMAGES = {
    "empty": lambda b: b"",
    "first half": lambda b: b[:len(b) // 2],
    "first 100 bytes": lambda b: b[:100],
    "text": lambda b: b"just some text\n",
    "flipped superblock": lambda b: b[:8] + bytes(x ^ 0xFF for x in b[8:64]) + b[64:],
    **{f"flipped bytes every {k}": functools.partial(_flip_every, k=k)
       for k in (997, 4099, 16411)},
}


@pytest.mark.parametrize("command", ["verify", "plot", "rerun"])
@pytest.mark.parametrize("damage", sorted(BYTE_DAMAGES))
def test_corrupt_bytes_are_refused(good, tmp_path, damage, command):
    path = tmp_path / "bad.h5"
    path.write_bytes(BYTE_DAMAGES[damage]((good / "good.h5").read_bytes()))
    args = {"verify": ["verify", path], "plot": ["plot", path, "-o", tmp_path],
            "rerun": ["rerun", path, "-o", tmp_path / "r.h5"]}[command]
    before = sorted(p.name for p in tmp_path.iterdir())
    res = CliRunner().invoke(app, [str(a) for a in args])
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert "Traceback" not in res.output
    if res.exit_code == 0:  # damage in bytes HDF5 never reads (padding): the file is fine
        assert command != "rerun" or (tmp_path / "r.h5").exists()
        return
    assert res.exit_code in (2, 5), res.output  # refused, or flown and not verified
    assert len(res.stderr.strip().splitlines()) == 1, res.stderr
    if command == "plot" and res.exit_code == 5:  # drawn, with verify's verdict as a warning
        assert res.stderr.startswith("supercav: warning: "), res.stderr
        return
    assert sorted(p.name for p in tmp_path.iterdir()) == before


NOT_RESULTS = [(k, c) for k in ("a folder", "a FIFO", "a trim file", "missing")
               for c in ("verify", "plot", "rerun") if (k, c) != ("a trim file", "rerun")]


@pytest.mark.parametrize("kind,command", NOT_RESULTS, ids=[f"{k}-{c}" for k, c in NOT_RESULTS])
def test_not_a_result_file(good, tmp_path, kind, command):
    path = tmp_path / "x.h5"
    if kind == "a folder":
        path.mkdir()
    elif kind == "a FIFO":
        os.mkfifo(path)
    elif kind == "a trim file":
        shutil.copy(good / "trim.h5", path)
    args = {"verify": ["verify", path], "plot": ["plot", path, "-o", tmp_path / "f"],
            "rerun": ["rerun", path, "-o", tmp_path / "r.h5"]}[command]
    refused(args, tmp_path)
    if kind == "a FIFO":
        assert stat.S_ISFIFO(os.stat(path).st_mode)


# ------------------------------------------------------------------------- hostile configs
def bomb(levels=9):
    lines = ["family: dive", "a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]"
              for i in range(1, levels + 1)]
    return "\n".join(lines) + "\n"


HOSTILE = {
    "billion laughs": (bomb(), "expand to more than"),
    "small bomb": (bomb(5), "expand to more than"),
    "recursive alias": ("family: dive\na: &a [1, *a]\n", "refers to itself"),
    "huge file": ("family: dive\n" + "# " + "x" * 1_100_000 + "\n", "at most 1 MB"),
    "binary": ("\x00\x01\x02\xff" * 10, None),
    "deep nesting": ("family: dive\na: " + "[" * 2000 + "]" * 2000 + "\n", None),
    "tab indentation": ("family: dive\ngrid:\n\tintervals: 3\n", "YAML syntax error"),
    "a list": ("- 1\n- 2\n", "expected a mapping"),
}


@pytest.mark.parametrize("option", ["-m", "-c"])
@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_config_is_refused_before_it_is_read_whole(tmp_path, name, option):
    text, expect = HOSTILE[name]
    path = tmp_path / "hostile.yaml"
    path.write_bytes(text.encode("utf-8", "surrogateescape")
                     if isinstance(text, str) else text)
    refused(["dive", option, path, "-o", tmp_path / "out.h5"], tmp_path, expect)


@pytest.mark.parametrize("target", ["/dev/zero", "/dev/null", "fifo"])
@pytest.mark.parametrize("option", ["-m", "-c"])
def test_device_or_fifo_config_is_refused(tmp_path, target, option):
    if target == "fifo":
        target = tmp_path / "fifo"
        os.mkfifo(target)
    msg = refused(["dive", option, target, "-o", tmp_path / "out.h5"], tmp_path)
    assert "not a regular file" in msg
