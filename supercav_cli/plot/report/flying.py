"""The report's fly section: the paper's 50 m dive, 90 deg turn and 90 deg intercept, as the
report's own sweeps solved them, flown in a dispersed world (`supercav fly`'s study,
docs/fly.md) open loop, with the LQR tracker and with the LQR against the water
(``lqr-water``); and the same maneuvers planned with an actuator margin and 20 mm off the
cavity wall, as a plan meant to be tracked is (docs/fly.md, "Findings").

Each plan is taken from its sweep's output (the case nearest the paper's value, verified),
written as a maneuver file of its own (``fly/<sweep>-<case>.h5``); its margin plan is solved
from the same sweep's files with MARGIN on top (``fly/<sweep>-<case>-margin.h5``). Each is
flown ``runs`` times with one seed (every controller and both plans fly the same worlds) and
stored as a fly file beside it (``...-fly.h5``), which `supercav plot` draws.
"""

from dataclasses import dataclass, field
from pathlib import Path

# the plans of the section: (the paper's role, the value flown: its case nearest this)
PLANS = (("dives", 50.0), ("turns", 90.0), ("tracking", 90.0))
CONTROLLERS = ("open-loop", "lqr", "lqr-water")
DEFAULT_SCENARIO = "dispersed.yaml"
FIGURE_KEYS = ("fan", "miss")  # the fly figures the report shows
# the actuator margin of a plan meant to be tracked (maneuver-file keys): thrust 30 of 33 kN,
# every rate at 80 %, cavitator and fins within +-8 of +-10 deg (docs/fly.md, "Findings")
_FIN_MARGIN = {"min_deg": -8.0, "max_deg": 8.0, "rate_deg": 48.0}
MARGIN = {"actuators.thrust": {"min": 0.0, "max": 30000.0, "rate": 16000.0},
          "actuators.cavitator": {"min_deg": -8.0, "max_deg": 8.0, "rate_deg": 16.0},
          "actuators.elevator": _FIN_MARGIN, "actuators.rudder_2": _FIN_MARGIN,
          "actuators.rudder_4": _FIN_MARGIN}
# and the transom 20 mm off the wall (no_contact.margin, m) instead of the shipped maneuvers'
# 10 mm, which the trackers eat in dispersed worlds: with it lqr-water meets the 90 deg turn
# in 198 of 200 dispersed runs against 187 (docs/fly.md, "Findings")
CLEARANCE = 0.02


@dataclass
class FlownPlan:
    label: str  # e.g. "dive 50 m"
    planned: str  # "as shipped" (the sweep's case) or "with margin" (MARGIN)
    stem: str  # the sweep it comes from
    case: str
    value: float
    plan_file: Path
    fly_file: Path
    duration: float  # s, the plan's T
    summaries: dict  # {controller: fly.study.summary}
    wall_time: float  # s, the study
    figures: list = field(default_factory=list)  # file names in the report's figures/


def chosen_case(d, value):
    """The verified case of the sweep dict ``d`` nearest ``value`` (None: none verified)."""
    cases = [c for c in d["cases"] if c.get("summary", {}).get("verified")]
    return min(cases, key=lambda c: abs(c["value"] - value), default=None)


def margin_plan(sweep, sweep_path, value, path, command_line, seed=None):
    """Solve the maneuver of ``sweep`` at ``value`` with the actuator margin (MARGIN on top of
    the sweep's own settings, a clearance constraint raised to CLEARANCE) into the maneuver
    file ``path``; the ManeuverRun (written only when it converged and flies). ``seed``:
    (sweep output, case name) of the plan at ``value`` without the margin, the start of the
    solve (one continuation step in the limits instead of the family's continuation from its
    first guess: measured on the 90 deg intercept, 5 s against 325 s, whose first step from
    the first guess stalled)."""
    from supercav_cli import api
    from supercav_cli.results.maneuver import write_maneuver
    from supercav_cli.results.sweep import read_solution
    from supercav_cli.sweep.runner import sweep_configs

    cfg, model, mcfg, source = sweep_configs(sweep, sweep_path)
    for key, limits in MARGIN.items():
        if key.split(".")[1] in cfg.control_names():
            mcfg = api.with_value(mcfg, key, limits, "the report's margin plan")
    nc = mcfg.no_contact
    if nc.enabled and nc.kind == "clearance" and nc.margin < CLEARANCE:
        mcfg = api.with_value(mcfg, "no_contact.margin", CLEARANCE, "the report's margin plan")
    mcfg = api.with_value(mcfg, sweep.swept().key, value, source)
    start = read_solution(*seed, model) if seed is not None else None
    runs = api.run_family(cfg, model, mcfg, source, [mcfg.section_value()],
                          seed=None if start is None else (value, start))
    run = runs[0]
    if run.verified:
        write_maneuver(path, cfg, model, run, command_line, overwrite=True)
    return run


def fly_plans(fam, sweeps, outdir, figdir, runs, sc, scenario_name, workers=1, seed=0,
              command_line="", say=None, margin=True):
    """[FlownPlan] of the section's plans whose sweeps ran (``fam``: {role: sweep dict},
    ``sweeps``: the report's [(stem, path, SweepFile, role)]), flown in the Scenario ``sc``
    (its file ``scenario_name``), their figures drawn into ``figdir`` (None: no figures);
    ``margin``: each also planned with MARGIN; ``runs`` 0: none."""
    say = say or (lambda m: None)
    if runs <= 0:
        return []
    from supercav_cli.config.loader import dump_config
    from supercav_cli.plot.render import make_dir
    from supercav_cli.results.sweep import write_case_as_maneuver

    scenario_yaml = dump_config(sc, width=80)
    folder = Path(outdir) / "fly"
    first = {role: (stem, path, sweep) for stem, path, sweep, role in reversed(sweeps)}
    out = []
    for role, value in PLANS:
        if role not in fam:
            continue
        case = chosen_case(fam[role], value)
        if case is None:
            say(f"fly: no verified {role} case to fly")
            continue
        make_dir(folder)
        stem, sweep_path, sweep = first[role]
        label = f"{fam[role]['family']} {case['value']:g} {case['unit']}"
        plan_file = folder / f"{stem}-{case['name']}.h5"
        write_case_as_maneuver(Path(outdir) / f"{stem}.h5", case["name"], plan_file,
                               command_line, overwrite=True)
        plans = [("as shipped", plan_file)]
        if margin:
            margin_file = folder / f"{stem}-{case['name']}-margin.h5"
            say(f"fly: {label} planned with the actuator margin")
            run = margin_plan(sweep, sweep_path, case["value"], margin_file, command_line,
                              seed=(Path(outdir) / f"{stem}.h5", case["name"]))
            if run.verified:
                plans.append(("with margin", margin_file))
            else:
                say(f"fly: the margin plan of {label} "
                    f"{'does not fly' if run.converged else 'did not converge'}; not flown")
        for planned, path in plans:
            say(f"fly: {label} ({planned}), {runs} runs of {scenario_name}")
            out.append(_fly_one(path, label, planned, stem, case, sc, scenario_yaml, runs,
                                seed, workers, figdir, command_line))
    return out


def _fly_one(plan_file, label, planned, stem, case, sc, scenario_yaml, runs, seed, workers,
             figdir, command_line):
    """Fly one plan file's study, write its fly file and its figures into ``figdir`` (none
    when it is None): its FlownPlan."""
    import time

    from supercav_cli.fly.errors import ERROR_NAMES
    from supercav_cli.fly.study import load_plan, run_study, stored_gains, summary
    from supercav_cli.plot.render import plot_file
    from supercav_cli.results import fly as fly_file

    start = time.perf_counter()
    flown = run_study(plan_file, scenario_yaml, list(CONTROLLERS), runs, seed, workers)
    wall = time.perf_counter() - start
    summaries = {c: summary(rs) for c, rs in flown.items()}
    plan = load_plan(plan_file)
    fly_path = plan_file.with_name(f"{plan_file.stem}-fly.h5")
    fly_file.write_study(fly_path, plan_file, plan, scenario_yaml, seed, flown, summaries,
                         command_line, True, stored_gains(plan, sc, CONTROLLERS),
                         ERROR_NAMES)
    names = []
    if figdir is not None:
        paths, _ = plot_file(fly_path, figdir, overwrite=True)
        names = [p.name for p in paths if any(p.stem.endswith(k) for k in FIGURE_KEYS)]
    return FlownPlan(label, planned, stem, case["name"], float(case["value"]), plan_file,
                     fly_path, plan.t_final, summaries, wall, names)
