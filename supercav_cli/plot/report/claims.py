"""The paper's claims, each checked from the solved data: the numbers (metrics of a case)
and the verdicts. Every threshold that makes a qualitative statement checkable is here."""

import numpy as np
import yaml

from supercav_cli.config.loader import parse_stored_yaml
from supercav_cli.families import FAMILIES
from supercav_cli.plot import figures as F

ROLE_TITLE = {"dives": "Dives, free thrust (Fig. 7, 9, 10)",
              "dives_fixed": "Dives, fixed thrust (Fig. 8)",
              "alpha": "50 m dive, rate weight alpha (Fig. 11)",
              "turns": "Turns (Fig. 12-14)",
              "tracking": "Target tracking (Fig. 16-20)"}
AGREES, DIFFERS, NOT_RUN = "agrees", "DIFFERS", "not run"
COMPARISON = "dives-free-vs-fixed"  # figure prefix of the free vs fixed thrust durations
AGREES, DIFFERS, NOT_RUN = "agrees", "DIFFERS", "not run"

# thresholds of the qualitative claims (stated in the report next to each verdict)
SIGNIFICANT_ROLL_DEG = 10.0
SIGNIFICANT_PITCH_DEG = 2.0
THREE_D_DEPTH_M = 1.0
MUCH_LOWER = 0.75          # "much lower than the critical angle": peak alpha_p / critical
RATE_RIDE = 0.95           # a control "rides its rate bound": |rate| >= 95 % of the bound
SATURATED = 0.99           # thrust "saturates": >= 99 % of its maximum
EARLY_SHARE = 0.5          # share of the control variation in the first quarter of T
RETURN_TOL = 0.01          # controls back at trim: within 1 % of their range
RESIM_RELATIVE = 0.01      # re-simulated path within 1 % of the distance travelled


def role_title(role):
    if role in ROLE_TITLE:
        return ROLE_TITLE[role]
    fam = FAMILIES.get(role)
    title = fam.title if fam else role
    return f"{title[0].upper()}{title[1:]}s (not in the paper)"


# ------------------------------------------------------------------------ numbers

def _deg(x):
    return float(np.degrees(x))


def _case_summary(c):
    return c.get("summary") or {}


def peak_roll_deg(c):
    return _deg(np.max(np.abs(c["outputs"]["phi"])))


def pitch_excursion_deg(c):
    th = c["outputs"]["theta"]
    return _deg(np.max(np.abs(th - th[0])))


def depth_excursion_m(c):
    d = c["outputs"]["depth"]
    return float(np.max(np.abs(d - d[0])))


def max_h_p_mm(c):
    return float(np.max(c["outputs"]["h_p"]) * 1e3)


def alpha_ratio(c):
    o = c["outputs"]
    return float(np.max(np.abs(o["alpha_p"])) / o["alpha_p_critical"][0])


def path_length(c):
    s = c["states"]
    p = np.column_stack([s["x"], s["y"], s["z"]])
    return float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))


def control_rates(c, name):
    """|du/dt| as the transcription bounds it: between interval centres for constant
    controls, on each interval for linear ones."""
    t, u = F.control_line(c, name)
    if c.get("control_layout") != "linear":
        t = 0.5 * (t[:-1] + t[1:])  # the centres of the holds
        u = u[:-1]
    return np.abs(np.diff(u) / np.diff(t))


def early_variation_share(c, quarter=0.25):
    """Share of the total range-normalized control variation within the first quarter of T:
    (all controls together, {control: its own share})."""
    T = c["time"][-1]
    total = early = 0.0
    each = {}
    for name, u in c["controls"].items():
        lo, hi = c["bounds"].get(name, (None, None))
        if lo is None or hi is None or hi <= lo or name in c["fixed"]:
            continue
        t, u = F.control_line(c, name)
        if c.get("control_layout") != "linear":
            t, u = 0.5 * (t[:-1] + t[1:]), u[:-1]
        du = np.abs(np.diff(u)) / (hi - lo)
        e = du[0.5 * (t[:-1] + t[1:]) <= quarter * T].sum()
        total += du.sum()
        early += e
        each[name] = e / du.sum() if du.sum() > 0 else float("nan")
    return (early / total if total > 0 else float("nan")), each


def saturation_time_fraction(c, level=SATURATED):
    u = c["controls"]["thrust"]
    hi = c["bounds"]["thrust"][1]
    hit = np.nonzero(u >= level * hi)[0]
    return float(c["control_time"][hit[0]] / c["time"][-1]) if len(hit) else float("nan")


def no_contact_imposed(c):
    """(enabled, description) of the maneuver's no-contact constraint."""
    try:
        man = parse_stored_yaml(c["maneuver_config"]) or {}
    except yaml.YAMLError:
        return False, ""
    nc = man.get("no_contact") or {}
    if nc.get("kind", "clearance") == "clearance":
        text = f"h_p <= -{float(nc.get('margin') or 0.0) * 100:g} cm"
    else:
        text = f"alpha_p <= critical - {float(nc.get('margin_deg') or 0.0):g} deg"
    return bool(nc.get("enabled")), text


def depth_band_note(c):
    """A note naming the depth path constraint of the maneuver, if it has one."""
    try:
        man = parse_stored_yaml(c["maneuver_config"]) or {}
    except yaml.YAMLError:
        return ""
    for p in man.get("path") or []:
        if p.get("quantity") == "depth":
            return (f"the maneuver keeps the depth within [{p.get('min')}, {p.get('max')}] m "
                    "of the start (path constraint), which bounds the excursion")
    return ""


def riding_note(cs):
    """Whether h_p sits on the no-contact clearance (the constraint is active)."""
    try:
        nc = (parse_stored_yaml(cs[0]["maneuver_config"]) or {}).get("no_contact") or {}
    except yaml.YAMLError:
        return ""
    if not nc.get("enabled") or nc.get("kind", "clearance") != "clearance":
        return ""
    margin_mm = float(nc.get("margin") or 0.0) * 1e3
    hp = max(max_h_p_mm(c) for c in cs)
    if abs(hp + margin_mm) < 0.5:
        return (f"h_p reaches the no-contact clearance (max h_p = {hp:.2f} mm, constraint "
                f"-{margin_mm:g} mm): the constraint is active, alpha_p is held just below the "
                "critical angle")
    return ""


def trim_controls(config_yaml):
    """The trim the maneuvers start from, recomputed from the stored model config."""
    from supercav_cli import api
    from supercav_cli.config.loader import model_config_from_yaml
    from supercav_cli.config.physics import build_model

    cfg = model_config_from_yaml(config_yaml, "report[config]")
    model = build_model(cfg)
    tr = api.trim(cfg, model)
    return dict(zip(model.control_names, np.asarray(tr.controls, float)))


def _converged(cases):
    return all(c["converged"] for c in cases)


def _sorted(cases):
    return sorted(cases, key=lambda c: c["value"])


def _fmt_list(values, fmt="{:.3g}"):
    return ", ".join(fmt.format(v) for v in values)


def claim(cid, figure, paper, check, passed, value, note=""):
    verdict = NOT_RUN if passed is None else (AGREES if passed else DIFFERS)
    return {"id": cid, "figure": figure, "claim": paper, "check": check,
            "verdict": verdict, "value": value, "note": note}


# ------------------------------------------------------------------------ the claims

def check_claims(fam, trims):
    """fam: {role: sweep dict}; trims: {role: {control: trim value}}. Returns claim dicts,
    group by group in the order of CLAIM_GROUPS (the paper's figures, then every family)."""
    claims = []
    for group in CLAIM_GROUPS:
        claims += group(fam, trims)
    return claims


def dive_depth_claims(fam, trims):
    """Fig. 7: every free-thrust dive reaches its depth."""
    dives = fam.get("dives")
    if not dives:
        return [claim("dives-reach-depth", "Fig. 7", "Minimum-time dives to 5-50 m",
                      "", None, "free-thrust dive sweep not in this run")]
    cs = _sorted(dives["cases"])
    err = [_case_summary(c).get("final_depth_error_m", np.nan) for c in cs]
    ok = _converged(cs) and np.nanmax(err) < 0.01
    return [claim(
        "dives-reach-depth", "Fig. 7", "Minimum-time dives from trim to 5-50 m, ending "
        "in the initial trim state",
        "every case converged and max |final depth - requested| < 1 cm",
        ok, f"depths {_fmt_list([c['value'] for c in cs], '{:g}')} m; converged "
        f"{sum(c['converged'] for c in cs)}/{len(cs)}; max depth error "
        f"{np.nanmax(err):.2g} m; durations {_fmt_list([c['solver']['final_time'] for c in cs])} s")]


def free_vs_fixed_thrust_claims(fam, trims):
    """Fig. 8: the free-thrust dives are faster than those at 0.5 T_max."""
    dives, fixed = fam.get("dives"), fam.get("dives_fixed")
    if not (dives and fixed):
        return [claim("free-thrust-faster", "Fig. 8", "Free-thrust dives are faster",
                      "", None, "needs both the free and the fixed-thrust dive sweeps")]
    free_t = {c["value"]: c["solver"]["final_time"] for c in dives["cases"] if c["converged"]}
    fixed_t = {c["value"]: c["solver"]["final_time"] for c in fixed["cases"] if c["converged"]}
    common = sorted(set(free_t) & set(fixed_t))
    faster = [free_t[d] < fixed_t[d] for d in common]
    rows = "; ".join(f"{d:g} m: {free_t[d]:.3f} s vs {fixed_t[d]:.3f} s" for d in common)
    return [claim(
        "free-thrust-faster", "Fig. 8", "Controlling the thrust allows for faster dives "
        "(free thrust faster than T = 0.5 T_max at every depth)",
        "T_free < T_fixed at every depth solved in both families",
        bool(common) and all(faster),
        f"{sum(faster)}/{len(common)} depths faster with free thrust ({rows})")]


def dive_control_claims(fam, trims):
    """Fig. 9: the control histories of the dives (rates on their bounds, the maximum
    thrust, the controls back at trim). Nothing when the dives were not run (the depth
    claim says so)."""
    dives = fam.get("dives")
    if not dives:
        return []
    deep = _sorted(dives["cases"])[-1]
    return [_dive_rate_bound_claim(deep), _dive_max_thrust_claim(deep),
            _dive_controls_return_claim(dives["cases"], trims.get("dives") or {})]


def _dive_rate_bound_claim(deep):
    parts, ok = [], True
    for name in ("thrust", "cavitator"):
        bound = deep["rates"].get(name)
        if name in deep["fixed"] or not bound:
            continue
        r = control_rates(deep, name) / bound
        ok &= bool(r.max() >= RATE_RIDE)
        parts.append(f"{name}: peak |rate| {r.max():.0%} of its bound, "
                     f"{np.mean(r >= RATE_RIDE):.0%} of the steps at >= {RATE_RIDE:.0%}")
    return claim(
        "dive-rate-bounds", "Fig. 9", "Thrust and cavitator angle vary approximately "
        "linearly between their extremes because their rates reach the imposed bounds",
        f"deepest free dive ({deep['value']:g} m): peak |du/dt| >= {RATE_RIDE:.0%} of the "
        "rate bound for thrust and cavitator", ok, "; ".join(parts))


def _dive_max_thrust_claim(deep):
    t_max = deep["bounds"]["thrust"][1]
    peak = float(deep["controls"]["thrust"].max())
    return claim(
        "dive-max-thrust", "Fig. 9(a)", "The maximum thrust is required during part of "
        "the 50 m dive", f"deepest free dive ({deep['value']:g} m): peak thrust >= "
        f"{SATURATED:.0%} of T_max", peak >= SATURATED * t_max,
        f"peak thrust {peak / 1e3:.2f} kN of T_max = {t_max / 1e3:.1f} kN "
        f"({peak / t_max:.1%})")


def _dive_controls_return_claim(cases, trim_u):
    worst, where = 0.0, ""
    for c in cases:
        for name, u in c["controls"].items():
            lo, hi = c["bounds"].get(name, (None, None))
            if name not in trim_u or lo is None or hi <= lo:
                continue
            dev = abs(u[-1] - trim_u[name]) / (hi - lo)
            if dev >= worst:
                worst, where = dev, f"{name} of the {c['value']:g} m dive"
    rud = max((np.max(np.abs(c["controls"][n])) for c in cases
               for n in c["controls"] if n.startswith("rudder")), default=0.0)
    return claim(
        "dive-controls-return", "Fig. 9", "All controls return to their initial (trim) "
        "value at the end; the rudders remain zero throughout",
        f"|u(T) - u_trim| <= {RETURN_TOL:.0%} of the control range for every control of "
        "every dive, and max |rudder| < 0.01 deg",
        worst <= RETURN_TOL and _deg(rud) < 0.01,
        f"largest end deviation {worst:.2%} of the range ({where}); max |rudder| "
        f"{_deg(rud):.2g} deg",
        note="the rudders are held at trim by the shipped dive (dive.planar), so the "
             "second part holds by construction")


def rate_weight_claims(fam, trims):
    """Fig. 11: a larger rate weight alpha gives longer, farther dives."""
    alpha = fam.get("alpha")
    if not alpha:
        return [claim("alpha-longer", "Fig. 11", "Larger alpha gives longer dives", "",
                      None, "alpha sweep not in this run")]
    cs = _sorted(alpha["cases"])
    T = [c["solver"]["final_time"] for c in cs]
    X = [float(c["states"]["x"][-1]) for c in cs]
    ok = _converged(cs) and len(cs) > 1 and all(np.diff(T) > 0) and all(np.diff(X) > 0)
    return [claim(
        "alpha-longer", "Fig. 11", "A larger weight alpha on the control rates gives "
        "longer dives, needing a greater longitudinal distance",
        "T and the final horizontal distance strictly increase with alpha",
        ok, f"alpha {_fmt_list([c['value'] for c in cs], '{:g}')}: T "
        f"{_fmt_list(T, '{:.3f}')} s, distance {_fmt_list(X, '{:.1f}')} m")]


def turn_claims(fam, trims):
    """Fig. 12-14: the turns reach their heading, in three dimensions, with significant
    roll and pitch, and without contact."""
    turns = fam.get("turns")
    if not turns:
        return [claim("turns-3d", "Fig. 12-14", "Turns are three dimensional, no "
                      "contact", "", None, "turn sweep not in this run")]
    cs = _sorted(turns["cases"])
    return [_turns_reach_heading_claim(cs), _turns_3d_claim(cs), *_turns_attitude_claims(cs),
            *_contact_claims("turns", "Fig. 14", "turn", cs)]


def _turns_reach_heading_claim(cs):
    herr = [_case_summary(c).get("final_heading_error_deg", np.nan) for c in cs]
    return claim(
        "turns-reach-heading", "Fig. 12", "Minimum-time turns of 10-180 deg from trim to "
        "trim on the new heading", "every case converged, final heading error < 0.1 deg",
        _converged(cs) and np.nanmax(herr) < 0.1,
        f"{sum(c['converged'] for c in cs)}/{len(cs)} converged; headings "
        f"{cs[0]['value']:g}-{cs[-1]['value']:g} deg; max heading error "
        f"{np.nanmax(herr):.2g} deg; durations {min(c['solver']['final_time'] for c in cs):.3f}"
        f"-{max(c['solver']['final_time'] for c in cs):.3f} s")


def _turns_3d_claim(cs):
    dz = [depth_excursion_m(c) for c in cs]
    return claim(
        "turns-3d", "Fig. 12", "All turn trajectories are three dimensional, different "
        "from a level turn in the xy plane",
        f"every turn leaves its start depth by >= {THREE_D_DEPTH_M:g} m",
        all(d >= THREE_D_DEPTH_M for d in dz),
        f"depth excursion {min(dz):.2f}-{max(dz):.2f} m "
        f"({sum(d >= THREE_D_DEPTH_M for d in dz)}/{len(dz)} turns >= {THREE_D_DEPTH_M:g} m)",
        note=depth_band_note(cs[0]))


def _turns_attitude_claims(cs):
    roll = [peak_roll_deg(c) for c in cs]
    pitch = [pitch_excursion_deg(c) for c in cs]
    return [claim(
        "turns-roll", "Fig. 13", "Significant roll occurs during the turns",
        f"every turn: peak |roll| >= {SIGNIFICANT_ROLL_DEG:g} deg",
        all(r >= SIGNIFICANT_ROLL_DEG for r in roll),
        f"peak |roll| {min(roll):.1f}-{max(roll):.1f} deg "
        f"({sum(r >= SIGNIFICANT_ROLL_DEG for r in roll)}/{len(roll)} turns)"), claim(
        "turns-pitch", "Fig. 13", "Significant pitch occurs during the turns",
        f"every turn: peak change of pitch from trim >= {SIGNIFICANT_PITCH_DEG:g} deg",
        all(p >= SIGNIFICANT_PITCH_DEG for p in pitch),
        f"peak pitch change {min(pitch):.2f}-{max(pitch):.2f} deg "
        f"({sum(p >= SIGNIFICANT_PITCH_DEG for p in pitch)}/{len(pitch)} turns)")]


def tracking_claims(fam, trims):
    """Fig. 16-20: the intercepts reach the target sphere on three-dimensional paths, take
    longer for larger angles, saturate the thrust early, vary the controls early, and do
    not touch the cavity."""
    track = fam.get("tracking")
    if not track:
        return [claim("tracking-intercept", "Fig. 16-20", "Target intercepts", "",
                      None, "tracking sweep not in this run")]
    cs = _sorted(track["cases"])
    return [*_tracking_path_claims(cs), _tracking_thrust_claim(cs),
            _tracking_early_controls_claim(cs),
            *_contact_claims("tracking", "Fig. 20", "intercept", cs)]


def _tracking_path_claims(cs):
    """The intercept itself (Fig. 16) and its duration (Fig. 17)."""
    miss = [_case_summary(c).get("miss_distance_m", np.nan) for c in cs]
    radius = [_case_summary(c).get("target_radius_m", np.nan) for c in cs]
    dz = [depth_excursion_m(c) for c in cs]
    T = [c["solver"]["final_time"] for c in cs]
    return [claim(
        "tracking-intercept", "Fig. 16", "The vehicle enters the target sphere (4 m "
        "diameter) at the end of the maneuver, for relative angles 10-180 deg",
        "every case converged and miss distance <= target radius at T",
        _converged(cs) and all(m <= r + 1e-6 for m, r in zip(miss, radius)),
        f"{sum(c['converged'] for c in cs)}/{len(cs)} converged; miss distance "
        f"{np.nanmin(miss):.2f}-{np.nanmax(miss):.2f} m (radius {np.nanmax(radius):g} m)"), claim(
        "tracking-3d", "Fig. 16", "The optimal intercept trajectories are complex and "
        "three dimensional", f"every intercept leaves its start depth by >= "
        f"{THREE_D_DEPTH_M:g} m", all(d >= THREE_D_DEPTH_M for d in dz),
        f"depth excursion {min(dz):.2f}-{max(dz):.2f} m", note=depth_band_note(cs[0])), claim(
        "tracking-duration", "Fig. 17", "Maneuver duration versus initial relative angle "
        "(the figure rises with the angle; the text gives no numbers)",
        "T strictly increases with the angle", len(T) > 1 and all(np.diff(T) > 0),
        "; ".join(f"{c['value']:g} deg: {t:.2f} s" for c, t in zip(cs, T)))]


def _tracking_thrust_claim(cs):
    sat = [saturation_time_fraction(c) for c in cs]
    return claim(
        "tracking-thrust", "Fig. 18(a)", "The thrust increases rapidly and saturates at "
        "its maximum", f"every intercept reaches >= {SATURATED:.0%} of T_max, within the "
        "first half of the maneuver",
        all(np.isfinite(s) and s <= 0.5 for s in sat),
        "thrust reaches the maximum at t/T = " + _fmt_list(sat, "{:.2f}")
        + (" (nan: never)" if any(not np.isfinite(s) for s in sat) else ""))


def _tracking_early_controls_claim(cs):
    shares = [early_variation_share(c) for c in cs]
    share = [s for s, _ in shares]
    mid = len(cs) // 2
    each = ", ".join(f"{n} {v:.0%}" for n, v in shares[mid][1].items())
    return claim(
        "tracking-early-controls", "Fig. 18-19", "The controls vary rapidly in the initial "
        "part of the maneuver", f"share of the total (range-normalized) control variation "
        f"in the first quarter of T >= {EARLY_SHARE:.0%} for every intercept (uniform "
        "variation: 25%)", all(s >= EARLY_SHARE for s in share),
        "share in the first quarter: " + _fmt_list(share, "{:.0%}")
        + f"; per control, {cs[mid]['value']:g} deg: {each}")


def plans_fly_claims(fam, trims):
    """Spec section 10: every family's plans fly, the paper's families first."""
    roles = [*[r for r in ROLE_TITLE if r in fam], *[r for r in fam if r not in ROLE_TITLE]]
    return [plans_fly_claim(role, role_title(role), fam[role]["cases"])
            for role in roles if fam.get(role)]


def every_case_claims(fam, trims):
    """Over every case of every family: no contact, and the re-simulated path stays close
    to the optimized one (spec section 9). Nothing when no case was run."""
    every = [c for s in fam.values() for c in s["cases"]]
    if not every:
        return []
    hp = max(max_h_p_mm(c) for c in every)
    rel = [(c["verification"].get("max_position_error", np.nan) / max(path_length(c), 1e-9),
            c) for c in every]
    worst_rel, worst_c = max(rel, key=lambda x: x[0])
    att = max(c["verification"].get("max_attitude_error_deg", np.nan) for c in every)
    return [claim(
        "no-contact-everywhere", "Sec. 4", "No contact between the vehicle and the cavity",
        "max h_p < 0 over every node of every case of every family", hp < 0,
        f"max h_p = {hp:.2f} mm over {len(every)} cases",
        note=_imposed_note(every)), claim(
        "resimulation", "spec 9", "Re-integrating the dynamics with the optimal "
        "controls stays close to the optimized trajectory",
        f"max position error <= {RESIM_RELATIVE:.0%} of the distance travelled, every case",
        worst_rel <= RESIM_RELATIVE,
        f"worst {worst_rel:.2%} of the path ({worst_c['family']} {F.case_label(worst_c)}, "
        f"{worst_c['verification'].get('max_position_error', np.nan):.3g} m); largest "
        f"attitude error {att:.3g} deg")]


# the claim groups in the order the report lists them; each takes (fam, trims)
CLAIM_GROUPS = (dive_depth_claims, free_vs_fixed_thrust_claims, dive_control_claims,
                rate_weight_claims, turn_claims, tracking_claims, plans_fly_claims,
                every_case_claims)


def _worst(cases, key, source=None):
    values = [(source(c) if source else c["verification"]).get(key, np.nan) for c in cases]
    return float(np.nanmax(values)) if values else float("nan")


def plans_fly_claim(role, title, cases):
    """Every case of a family verified: flown with its stored controls within the
    tolerances, its end condition met; with the paper's scheme's plans flown beside it."""
    cs = _sorted(cases)
    ok = [bool(c["verification"].get("verified")) for c in cs]
    tol = cs[0]["verification"]
    value = (f"{sum(ok)}/{len(cs)} verified; worst flown error: position "
             f"{_worst(cs, 'max_position_error'):.3g} m (tolerance "
             f"{tol.get('tolerance_position', np.nan):g}), attitude "
             f"{_worst(cs, 'max_attitude_error_deg'):.3g} deg "
             f"({tol.get('tolerance_attitude_deg', np.nan):g}), body velocity "
             f"{_worst(cs, 'max_velocity_error'):.3g} m/s "
             f"({tol.get('tolerance_velocity', np.nan):g}), body rates "
             f"{_worst(cs, 'max_rate_error'):.3g} rad/s ({tol.get('tolerance_rate', np.nan):g})")
    ends = [c["verification"] for c in cs if "end_condition" in c["verification"]]
    if ends:
        value += (f"; flown {ends[0]['end_condition']} up to "
                  f"{max(e['end_condition_value'] for e in ends):.3g} "
                  f"{ends[0].get('end_condition_unit', '')} (allowed "
                  f"{ends[0]['end_condition_limit']:g})")
    paper = [c["continuation_solution"] for c in cs if c.get("continuation_solution")]
    note = ""
    if paper:
        flown = sum(bool(p["verification"].get("verified")) for p in paper)
        label = paper[0]["attrs"].get("transcription_label", "the continuation's scheme")
        note = (f"the same maneuvers planned with {label} on {paper[0]['attrs'].get('intervals')} "
                f"intervals (the paper's method): {flown}/{len(paper)} fly within the "
                f"tolerances; worst flown error position "
                f"{_worst(paper, 'max_position_error', lambda p: p['verification']):.3g} m, "
                f"attitude "
                f"{_worst(paper, 'max_attitude_error_deg', lambda p: p['verification']):.3g} "
                f"deg, body rates "
                f"{_worst(paper, 'max_rate_error', lambda p: p['verification']):.3g} rad/s")
    return claim(f"plans-fly-{role}", "spec 10", f"{title}: the plans fly (every result flown "
                 "with its stored controls stays within its tolerances and meets its end "
                 "condition)", "every case verified", all(ok) and bool(cs), value, note=note)


def _imposed_note(cases):
    imposed = [no_contact_imposed(c) for c in cases]
    if all(i for i, _ in imposed):
        kinds = sorted({t for _, t in imposed})
        return (f"imposed: the maneuvers constrain {' or '.join(kinds)} (no_contact), which "
                "the paper did not; the paper found no contact without it")
    if any(i for i, _ in imposed):
        return "imposed as a constraint (no_contact) in some of the maneuvers"
    return "not imposed: no no_contact constraint in these maneuvers"


def _contact_claims(role, figure, what, cs):
    hp = [max_h_p_mm(c) for c in cs]
    ratio = [alpha_ratio(c) for c in cs]
    out = [claim(
        f"{role}-no-contact", figure, f"The vehicle does not touch the cavity in any {what}",
        "max h_p < 0 (transom inside the cavity) at every node of every case", max(hp) < 0,
        f"max h_p = {max(hp):.2f} mm", note=_imposed_note(cs))]
    if role == "turns":
        out.append(claim(
            "turns-alpha-much-lower", figure, "alpha_p remains much lower than the critical "
            "(contact) angle in all turns",
            f"peak alpha_p / critical <= {MUCH_LOWER:g} for every turn",
            max(ratio) <= MUCH_LOWER,
            f"peak alpha_p / critical = {min(ratio):.2f}-{max(ratio):.2f}",
            note=riding_note(cs)))
    return out


