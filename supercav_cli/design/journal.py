"""The design evaluations of a run, kept as they are made, so that an interrupted run can be
resumed (`supercav design --resume`).

Every design the optimizer evaluates (a trim and a warm re-solve of every leg, seconds each)
is appended to ``<output stem>.journal.jsonl`` beside the output as one JSON line: the
variables' values, the objective, the trim's figures that the constraints read, each leg's
duration and the failure in words. The first line names the run's inputs by a hash of the
design file's settings, the model config and every leg's maneuver config; a journal is
used only by a run of the same inputs. Lines are flushed and synced as they are written, so
an interruption loses at most the line being written (a torn last line is ignored).

A resumed run solves the baseline again (its plans are written to the output and start the
optimizer's solves), then the optimizer replays: SLSQP is deterministic, and every design it
asks for that the journal holds is answered from it, with the numbers of the first run
(JSON keeps a float's every digit), until it asks for one the journal does not hold. From
there it solves as a fresh run does, its warm starts from the last design it solved itself
(the baseline at first) instead of the interrupted run's last one: the same optimum to the
solvers' tolerances, not bit for bit. The journal is removed once the result is written.
"""

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from supercav_cli.errors import ConfigError

VERSION = 1


def journal_path(output):
    """The journal beside the output ``output`` (``d.h5`` -> ``d.journal.jsonl``)."""
    output = Path(output)
    return output.with_name(f"{output.stem}.journal.jsonl")


def inputs_key(mission):
    """A hash of everything an evaluation depends on: the design file's settings, the model
    config and each leg's maneuver config."""
    from supercav_cli.config.loader import dump_config

    parts = [dump_config(mission.design), dump_config(mission.base_cfg)]
    parts += [f"{leg.name} {leg.weight!r}\n{dump_config(leg.maneuver_config)}"
              for leg in mission.legs]
    return hashlib.sha256("\n---\n".join(parts).encode()).hexdigest()


class Journal:
    """The journal file ``path`` of the run whose inputs hash to ``key``."""

    def __init__(self, path, key):
        self.path, self.key = Path(path), key

    def start(self):
        """A new journal (an old one is replaced): the header line."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"journal": "supercav design", "version": VERSION,
                                   "inputs": self.key}) + "\n")
        os.replace(tmp, self.path)

    def open(self, resume):
        """The evaluations to replay ([dict]): with ``resume`` those of the journal there
        (a journal of other inputs is refused in one line); otherwise, or when there is
        none, [] and a new journal."""
        if not resume or not self.path.exists():
            self.start()
            return []
        lines = self.path.read_text().splitlines()
        try:
            header = json.loads(lines[0]) if lines else {}
        except ValueError:
            header = {}
        if header.get("inputs") != self.key or header.get("version") != VERSION:
            raise ConfigError(f"{self.path}: the journal of a run of another design (its "
                              f"design file, model config or maneuvers differ); allowed: "
                              f"--resume with the inputs that made it, or a run without "
                              f"--resume, which starts afresh")
        kept = []
        for line in lines[1:]:
            try:
                kept.append(json.loads(line))
            except ValueError:  # the torn last line of an interrupted write
                break
        return kept

    def add(self, ev):
        """Append the evaluation ``ev`` (design/mission.Evaluation) and sync it to disk."""
        row = {"values": [float(v) for v in ev.values], "objective": float(ev.objective),
               "failure": ev.failure,
               "trim_figures": {k: float(v) for k, v in ev.trim_figures.items()},
               "legs": [{"name": leg.name, "duration": float(leg.duration),
                         "verified": bool(leg.verified), "failure": leg.failure}
                        for leg in ev.legs]}
        with open(self.path, "a") as f:
            f.write(json.dumps(row) + "\n")
            f.flush()
            os.fsync(f.fileno())

    def remove(self):
        self.path.unlink(missing_ok=True)


def kept_evaluation(row):
    """A kept evaluation as the optimizer reads it (design/mission.Evaluation without the
    vehicle, the trim and the plans)."""
    from supercav_cli.design.mission import Evaluation, LegResult

    legs = [LegResult(leg["name"], leg["duration"], None, leg["verified"], leg["failure"])
            for leg in row["legs"]]
    return Evaluation(np.array(row["values"], float), legs=legs,
                      trim_figures=dict(row["trim_figures"]), objective=row["objective"],
                      failure=row["failure"])
