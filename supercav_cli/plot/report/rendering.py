"""The report's figures (which ones per family, drawn to files) and report.md."""

from pathlib import Path

import numpy as np

from supercav_cli import __version__
from supercav_cli.families import FAMILIES
from supercav_cli.plot import figures as F
from supercav_cli.results.plot_data import read_result
from supercav_cli.plot.render import save_figures
from supercav_cli.plot.report.claims import (AGREES, COMPARISON, DIFFERS, NOT_RUN, _case_summary,
                                             _sorted, alpha_ratio, max_h_p_mm, role_title)
from supercav_cli.plot.report.flying import CLEARANCE

# ------------------------------------------------------------------------ figures

def representative(cases, k=3):
    cs = _sorted(cases)
    if len(cs) <= k:
        return cs
    idx = sorted(set(np.linspace(0, len(cs) - 1, k).round().astype(int)))
    return [cs[i] for i in idx]


SELECTED = ("controls", "euler", "alpha_p")


def _with_selection(data):
    fam = FAMILIES.get(data["family"])
    return fam is not None and fam.view == "3d" and len(data["cases"]) > 3


def family_figure_names(data):
    return (list(F.MANEUVER_FIGURES) + ["summary"]
            + ([f"selected-{n}" for n in SELECTED] if _with_selection(data) else []))


def family_figures(data):
    """The figures of a family, plus representative cases of a large turn/track family
    (the paper shows three representative turns and intercepts in Fig. 13, 14, 18-20)."""
    figs = F.figures_for(data)
    if _with_selection(data):
        sel = representative(data["cases"])
        for name in SELECTED:
            figs[f"selected-{name}"] = F.MANEUVER_FIGURES[name](sel)
    return figs


def _up_to_date(paths, source):
    """Every path exists and is newer than the source file."""
    t = Path(source).stat().st_mtime
    return all(Path(p).exists() and Path(p).stat().st_mtime >= t for p in paths)


def draw_family(h5_path, figdir, stem, data=None):
    """Write the family figures of one sweep file as PNG; returns their file names. Runs in
    the report's process or in a worker process (hence paths, not objects)."""
    data = data if data is not None else read_result(Path(h5_path))
    figs = family_figures(data)
    return [p.name for p in save_figures(figs, Path(figdir), stem, "png", overwrite=True)]



# ------------------------------------------------------------------------ markdown

def _cell(text):
    """Text for a Markdown table cell (a bare | would end the cell)."""
    return str(text).replace("|", "\\|")


def _img(name, alt):
    return f"![{alt}](figures/{name})"


def _family_table(sweeps, data, runs, timings):
    lines = ["| sweep | family | cases converged | duration T [s] | iterations | solve time "
             "[s] | case wall time sum [s] | sweep wall time [s] | max position error [m] | "
             "max attitude error [deg] |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for stem, _, _, _ in sweeps:
        d = data[stem]
        s = d["summary"]
        cases = d["cases"]
        conv = int(np.sum(s["converged"] > 0.5)) if s else sum(c["converged"] for c in cases)
        dur = s["duration_s"] if s else np.array([c["solver"]["final_time"] for c in cases])
        it = int(np.sum(s["iterations_total"])) if s else 0
        solve = float(np.sum(s["solve_time_s"])) if s else float("nan")
        casewall = sum(float(c["solver"].get("total_wall_time", np.nan)) for c in cases)
        pos = float(np.max(s["max_position_error_m"])) if s else float("nan")
        att = max(float(c["verification"].get("max_attitude_error_deg", np.nan)) for c in cases)
        wall = runs.get(stem)
        earlier = timings.get(stem) or {}
        if wall is not None:
            wall_txt = f"{wall:.1f} ({earlier.get('workers', '?')} workers)"
        elif "wall_time_s" in earlier:
            wall_txt = (f"{earlier['wall_time_s']:.1f} ({earlier.get('workers', '?')} workers, "
                        f"earlier run; reused)")
        else:
            wall_txt = "reused (--resume)"
        lines.append(f"| {stem} | {d['family']} ({d['parameter']}) | {conv}/{d['cases_total']} "
                     f"| {np.min(dur):.3f}-{np.max(dur):.3f} | {it} | {solve:.1f} | "
                     f"{casewall:.1f} | {wall_txt} | {pos:.3g} | {att:.3g} |")
    return lines


def _case_table(d):
    unit = d["unit"] if d["unit"] not in ("", "1") else "-"
    lines = [f"| case | {d['parameter']} [{unit}] | converged | flies | T [s] | mesh | "
             "iterations | solve time [s] | flown position / attitude / rate error [m, deg, "
             "rad/s] | paper's scheme: T [s] | its flown position / attitude / rate error | "
             "peak alpha_p / critical | max h_p [mm] |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for c in _sorted(d["cases"]):
        sm = _case_summary(c)
        v = c["verification"]
        mesh = sm.get("mesh") or {}
        p = c.get("continuation_solution")
        paper_t = f"{p['attrs'].get('final_time', np.nan):.4f}" if p else "-"
        paper_e = (f"{p['verification'].get('max_position_error', np.nan):.3g} / "
                   f"{p['verification'].get('max_attitude_error_deg', np.nan):.3g} / "
                   f"{p['verification'].get('max_rate_error', np.nan):.3g}") if p else "-"
        lines.append(
            f"| {c['name']} | {c['value']:g} | {'yes' if c['converged'] else '**no**'} | "
            f"{'yes' if v.get('verified') else '**no**'} | "
            f"{c['solver'].get('final_time', np.nan):.4f} | {mesh.get('intervals', '')} | "
            f"{sm.get('iterations_total', '')} | {sm.get('solve_time_s', np.nan):.2f} | "
            f"{v.get('max_position_error', np.nan):.3g} / "
            f"{v.get('max_attitude_error_deg', np.nan):.3g} / "
            f"{v.get('max_rate_error', np.nan):.3g} | {paper_t} | {paper_e} | "
            f"{alpha_ratio(c):.2f} | {max_h_p_mm(c):.1f} |")
    return lines


FIGURE_CAPTION = {
    "trajectory": "trajectories (depth positive down)",
    "controls": "control histories, dashed: actuator bounds",
    "velocities": "body velocities and rates",
    "euler": "Euler angles (3-2-1) and depth",
    "alpha_p": "alpha_p with its critical value, transom immersion h_p",
    "immersions": "fin immersions",
    "summary": "durations, solve times and re-simulation errors across the family",
    "flown": "the plans flown with their stored controls: path and flown errors",
    "selected-controls": "controls of representative cases",
    "selected-euler": "Euler angles of representative cases",
    "selected-alpha_p": "alpha_p of representative cases",
}
CLAIM_FIGURES = {
    "dives-reach-depth": [("dives", "trajectory")],
    "free-thrust-faster": [(COMPARISON, "durations")],
    "dive-rate-bounds": [("dives", "controls")],
    "dive-max-thrust": [("dives", "controls")],
    "dive-controls-return": [("dives", "controls")],
    "alpha-longer": [("alpha", "trajectory")],
    "turns-reach-heading": [("turns", "trajectory")],
    "turns-3d": [("turns", "trajectory")],
    "turns-roll": [("turns", "selected-euler"), ("turns", "euler")],
    "turns-pitch": [("turns", "selected-euler"), ("turns", "euler")],
    "turns-no-contact": [("turns", "selected-alpha_p"), ("turns", "alpha_p")],
    "turns-alpha-much-lower": [("turns", "selected-alpha_p"), ("turns", "alpha_p")],
    "tracking-intercept": [("tracking", "trajectory")],
    "tracking-3d": [("tracking", "trajectory")],
    "tracking-duration": [("tracking", "summary")],
    "tracking-thrust": [("tracking", "selected-controls"), ("tracking", "controls")],
    "tracking-early-controls": [("tracking", "selected-controls"), ("tracking", "controls")],
    "tracking-no-contact": [("tracking", "selected-alpha_p"), ("tracking", "alpha_p")],
    "plans-fly-dives": [("dives", "flown")],
    "plans-fly-dives_fixed": [("dives_fixed", "flown")],
    "plans-fly-alpha": [("alpha", "flown")],
    "plans-fly-turns": [("turns", "flown")],
    "plans-fly-tracking": [("tracking", "flown")],
}


def _claim_image(cid, role_stem, figures):
    shown = CLAIM_FIGURES.get(cid) or ([(cid.removeprefix("plans-fly-"), "flown")]
                                       if cid.startswith("plans-fly-") else [])
    for role, name in shown:
        stem = role_stem.get(role, role)
        for fname in figures.get(stem, []):
            if fname.rsplit(".", 1)[0] == f"{stem}-{name}":
                return fname
    return None


PAPER_ROLE = {"dive": "dives", "turn": "turns", "track": "tracking"}


def _physics_row(case):
    s = case.get("summary") or {}
    clear = "{:.1f} / {:.1f}".format(1e3 * s.get("min_transom_clearance_m", float("nan")),
                                     1e3 * s.get("min_transom_clearance_delayed_m",
                                                 float("nan")))
    sig = s.get("sigma_range")
    return {"T": s.get("duration_s", float("nan")), "verified": bool(s.get("verified")),
            "clearance": clear,
            "ventilation": (f"{s['peak_ventilation_m3_s']:.3g}"
                            if "peak_ventilation_m3_s" in s else "-"),
            "planing": f"{s.get('peak_planing_force_N', float('nan')):.0f}",
            "sigma": f"{sig[0]:.4f}-{sig[1]:.4f}" if sig else "0.02 (fixed)",
            "pos": s.get("verification", {}).get("max_position_error", float("nan"))}


def _physics_section(sweeps, data, fam):
    """The cavity-physics variants beside the paper's case of the same value."""
    variants = [(stem, sweep) for stem, _, sweep, role in sweeps if role == "physics"]
    if not variants:
        return []
    L = ["## Beyond the paper: cavity physics", "",
         "Each variant (docs/cavity-physics.md) beside the paper's setting for the same "
         "case: sigma fixed at 0.02, quasi-steady cavity, no contact allowed. Transom clearance: "
         "the smallest over the plan, with the cavity the plan was solved with (quasi-steady, "
         "or the delayed one of a `memory: delayed` model) / with the delayed (Logvinovich) "
         "cavity of the plan's own past by the exact closest-point evaluation "
         "(model/memory.py); negative means contact. Planing force: its peak magnitude.", "",
         "| variant | case | model | T [s] | verified | flown position error [m] | "
         "transom clearance [mm] | sigma | peak ventilation [m^3/s] | peak planing force [N] |",
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for stem, sweep in variants:
        paper = fam.get(PAPER_ROLE.get(sweep.family))
        for case in data[stem]["cases"]:
            label = f"{sweep.family} {case['value']:g} {case['unit']}"
            rows = [(stem, _physics_row(case))]
            match = [c for c in (paper or {}).get("cases", [])
                     if abs(c["value"] - case["value"]) < 1e-9]
            if match:
                rows.insert(0, ("paper", _physics_row(match[0])))
            for model, r in rows:
                L.append(f"| {stem} | {label} | {model} | {r['T']:.4f} | "
                         f"{'yes' if r['verified'] else '**no**'} | {r['pos']:.3g} | "
                         f"{r['clearance']} | {r['sigma']} | {r['ventilation']} | "
                         f"{r['planing']} |")
    return L + [""]


def _fly_section(flown, scenario):
    """The report's plans flown in a perturbed world (plot/report/flying.py)."""
    if not flown:
        return []
    runs = next(iter(flown[0].summaries.values()))["runs"]
    L = [f"## Beyond the paper: the plans flown in `{scenario}`", "",
         f"The case nearest the 50 m dive, the 90 deg turn and the 90 deg intercept of the "
         f"sweeps above, each flown {runs} times in `{scenario}` (`supercav fly`, "
         f"docs/fly.md): every run draws its truth model (fin force, cavitator drag, mass, "
         f"inertia, CG, cavity pressure, thrust), current, start errors and sensor biases "
         f"from (seed, run), with the actuators' lag, dead time and saturation and the "
         f"sensors' noise (the scenario's `actuators.lead`: the stored controls commanded "
         f"ahead of the lag, so that the actuators take the plan's positions). The "
         f"controllers: `open-loop` (the stored controls), `lqr` (a "
         f"time-varying LQR about the plan) and `lqr-water` (the same LQR fed the velocity "
         f"relative to the water, the current estimated by a Kalman filter). Every plan and "
         f"controller flies the same worlds. A minimum-time "
         f"plan rides its actuators' limits, which leaves a tracker no authority; each "
         f"maneuver is therefore also planned *with margin* (thrust 30 of 33 kN, every rate "
         f"at 80 %, cavitator and fins within +-8 of +-10 deg; plot/report/flying.py MARGIN) "
         f"with the transom at least {CLEARANCE * 1000:g} mm off the cavity wall (the shipped "
         f"maneuvers keep 10 mm, which the trackers eat; CLEARANCE) and flown the same way. "
         f"Success: the family's end condition on the flight in the truth model (95 % "
         f"interval: Wilson's). Clearance: the smallest transom clearance with the truth "
         f"model's cavity (< 0: in the wall). Saturated: the longest time a "
         f"run's commands spent beyond an actuator's limits.", "",
         "| plan | planned | T [s] | controller | success | 95 % interval | end value mean / "
         "95th pct / worst | worst clearance [mm] | saturated [s] | file |",
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for f in flown:
        for controller, s in f.summaries.items():
            L.append(f"| {f.label} | {f.planned} | {f.duration:.4f} | {controller} | "
                     f"{s['successes']} / {s['runs']} | {100 * s['wilson_low']:.1f}-"
                     f"{100 * s['wilson_high']:.1f} % | {s['end_condition']}: "
                     f"{s['mean_miss']:.3g} / {s['p95_miss']:.3g} / {s['worst_miss']:.3g} "
                     f"{s['end_unit']} | {1e3 * s['worst_clearance']:.1f} | "
                     f"{s['saturation_time_max']:.2f} | `fly/{f.fly_file.name}` |")
    L += [""]
    for f in flown:
        for name in f.figures:
            what = name.rsplit("-", 1)[-1].split(".")[0]
            L += [f"{f.label}, {f.planned}: {what}", "", _img(name, f"{f.label} {what}"), ""]
    return L


def _design_section(design):
    """The section of a design result (supercav design): the objective, every variable
    baseline against optimal with its bounds and slopes, each leg's duration, the Monte
    Carlo odds of both vehicles, the design figures. ``design``: (path, data, figures)."""
    if design is None:
        return []
    path, d, names = design
    v, legs = d["variable_table"], d["leg_table"]
    j0, j1 = d["objective"]
    L = [f"## Beyond the paper: the vehicle designed with its maneuvers (`{Path(path).name}`)",
         "", f"`supercav design` (docs/design.md): the objective J from {j0:.4f} to "
         f"{j1:.4f} ({100 * (j1 / j0 - 1):+.2f} %)"
         + (f"; held by: {d['active']}" if d["active"] else "") + ".", "",
         "| variable | baseline | optimal | min | max | dJ/dd | dJ*/d(min) | dJ*/d(max) |",
         "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for i, key in enumerate(d["variables"]):
        L.append(f"| `{key}` | {v['baseline'][i]:.6g} | {v['optimal'][i]:.6g} | "
                 f"{v['min'][i]:.6g} | {v['max'][i]:.6g} | {v['gradient'][i]:.3g} | "
                 f"{v['sensitivity_min'][i]:.3g} | {v['sensitivity_max'][i]:.3g} |")
    L += ["", "| leg | weight | T baseline [s] | T optimal [s] |", "| --- | --- | --- | --- |"]
    for i, leg in enumerate(d["leg_names"]):
        L.append(f"| {leg} | {legs['weight'][i]:g} | {legs['duration_baseline'][i]:.4f} | "
                 f"{legs['duration_optimal'][i]:.4f} |")
    mc = d.get("monte_carlo")
    if mc:
        t, a = mc["table"], mc["attrs"]
        L += ["", f"Flown {a.get('runs')} times in `{a.get('scenario')}` with "
              f"`{a.get('controller')}` (seed {a.get('seed')}):", "",
              "| leg | success, baseline | success, optimal |", "| --- | --- | --- |"]
        for i, leg in enumerate(d["leg_names"]):
            L.append(f"| {leg} | {100 * t['success_rate_baseline'][i]:.0f} % "
                     f"({100 * t['wilson_low_baseline'][i]:.0f}-"
                     f"{100 * t['wilson_high_baseline'][i]:.0f} %) | "
                     f"{100 * t['success_rate_optimal'][i]:.0f} % "
                     f"({100 * t['wilson_low_optimal'][i]:.0f}-"
                     f"{100 * t['wilson_high_optimal'][i]:.0f} %) |")
    L += [""]
    for name in names:
        what = name.rsplit("-", 1)[-1].split(".")[0]
        L += [f"design: {what}", "", _img(name, f"design {what}"), ""]
    return L


def render_markdown(sweeps, data, fam, runs, figures, claims, wall, command_line,
                    timings=None, flown=(), fly_scenario="", design=None):
    role_stem = {role: stem for stem, _, _, role in reversed(sweeps)}
    role_stem[COMPARISON] = COMPARISON
    n_agree = sum(c["verdict"] == AGREES for c in claims)
    n_diff = sum(c["verdict"] == DIFFERS for c in claims)
    n_not = sum(c["verdict"] == NOT_RUN for c in claims)
    L = ["# supercav: reproduction of the numerical section of Ruzzene et al. (2008)", "",
         f"Generated by supercav {__version__} (`{command_line or 'supercav report'}`), "
         f"wall time of this run {wall:.1f} s. Reference: Ruzzene, Kamada, Bottasso & Scorcelletti, "
         "\"Trajectory Optimization Strategies for Supercavitating Underwater Vehicles\", "
         "*J. Vibration and Control* 14(5):611-644, 2008, section 4 (Figures 7-20).", "",
         "Every verdict below is computed from the HDF5 files in this folder; the check and "
         "the numbers that decide it are printed with it. `agrees` means the computed check "
         "holds, `DIFFERS` that it does not (the result differs from the paper's claim), "
         "`not run` that the sweep it needs was not part of this run. Thresholds that make a "
         "qualitative statement of the paper (\"significant\", \"much lower\") checkable are "
         "choices of this report and are given with each check.", "",
         f"**Summary: {n_agree} claims agree, {n_diff} differ, {n_not} not run.**", "",
         "## Claims", "",
         "| # | figure | paper's statement | verdict | computed |",
         "| --- | --- | --- | --- | --- |"]
    for k, c in enumerate(claims, 1):
        verdict = f"**{c['verdict']}**" if c["verdict"] == DIFFERS else c["verdict"]
        L.append(f"| {k} | {c['figure']} | {_cell(c['claim'])} | {verdict} | "
                 f"{_cell(c['value'])} |")
    L += [""]
    differs = [c for c in claims if c["verdict"] == DIFFERS]
    if differs:
        L += ["### Where the results differ from the paper", ""]
        for c in differs:
            L.append(f"- **{c['claim']}** ({c['figure']}): check `{c['check']}` fails: "
                     f"{c['value']}." + (f" Note: {c['note']}." if c["note"] else ""))
        L += [""]
    imposed = [c for c in claims if c["note"].startswith("imposed")]
    if imposed:
        L += ["### Claims that hold by construction", "",
              "The shipped maneuvers add constraints the paper did not have; a claim that "
              "agrees only because of one of them is not an independent reproduction:", ""]
        for c in imposed:
            L.append(f"- {c['claim']} ({c['figure']}): {c['note']}.")
        L += [""]
    L += ["## Each claim beside its figure", ""]
    for k, c in enumerate(claims, 1):
        L += [f"### {k}. {c['claim']} ({c['figure']})", "",
              f"- check: {c['check'] or '-'}",
              f"- verdict: **{c['verdict']}**",
              f"- computed: {c['value']}"]
        if c["note"]:
            L.append(f"- note: {c['note']}")
        img = _claim_image(c["id"], role_stem, figures)
        L += ["", _img(img, c["claim"]) if img else "", ""]
    L += _physics_section(sweeps, data, fam)
    L += _fly_section(list(flown), fly_scenario)
    L += _design_section(design)
    L += ["## Families: durations, convergence, solve times, verification", "",
          "Solve time: IPOPT time of all continuation steps (from `/summary`); case wall time "
          "sum: `solver@total_wall_time` of every case (trim, NLP build, solves, "
          "re-simulation; cases of different chains run in parallel); sweep wall time: "
          "measured by this run; position and attitude errors: the plan flown (CVODES) with its "
          "stored controls (`/verification`).", ""]
    L += _family_table(sweeps, data, runs, timings or {})
    L += [""]
    for stem, path, sweep, role in sweeps:
        d = data[stem]
        L += [f"## {stem}: {role_title(role)}", "",
              f"Sweep file `{path.name}`: {sweep.description or d['family']} "
              f"({d['cases_done']}/{d['cases_total']} cases in `{stem}.h5`).", ""]
        L += _case_table(d)
        L += [""]
        for fname in figures.get(stem, []):
            key = fname.rsplit(".", 1)[0][len(stem) + 1:]
            L += [f"{stem}: {FIGURE_CAPTION.get(key, key)}", "", _img(fname, f"{stem} {key}"),
                  ""]
    if COMPARISON in figures:
        L += ["## Free vs fixed thrust (Fig. 8)", "",
              _img(figures[COMPARISON][0], "durations, free vs fixed thrust"), ""]
    return "\n".join(L) + "\n"
