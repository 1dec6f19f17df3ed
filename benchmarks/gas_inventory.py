"""Issue 31's question for the gas inventory (model/gas.py): is a plan made with the algebraic
ventilated cavity still usable in a world whose cavity gas takes time to fill?

Solves a shipped maneuver with the ventilated cavity (configs/ventilated.yaml; `--family
dive` with `--depth`, default 50 m, or `turn` or `track` at their shipped values) as the
command line does, flies its stored controls with the same integrator in the plan's own
model (the algebraic cavity), with sigma a state of the gas balance, and with the vehicle's
mass falling by the gas blown too, and prints sigma along them, the filling time constant
at the start and at the end, the gas in the cavity and blown, and how far each flight ends
from the plan.

    python benchmarks/gas_inventory.py [--family dive] [--depth 50] [--plan FILE.h5]
"""

import argparse
import sys
import time

import numpy as np


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--family", default="dive", choices=("dive", "turn", "track", "climb"))
    ap.add_argument("--depth", type=float, default=50.0, help="of a dive")
    ap.add_argument("--plan", help="a stored ventilated maneuver file instead of solving one")
    ap.add_argument("--supply", type=float, default=30.0,
                    help="kg of gas carried (the vehicle's mass falls by the gas blown)")
    args = ap.parse_args(argv)

    from supercav_cli import api, results
    from supercav_cli.model.gas import GasInventory
    from supercav_cli.model.states import STATE
    from supercav_cli.solve.verify import Simulator, fly

    began = time.perf_counter()
    if args.plan:
        stored = results.load_stored_run(args.plan)
        cfg = stored.cfg
        model = api.build_model(cfg)
        trajectory = results.stored_trajectory(args.plan, model)
    else:
        cfg, model = api.load_model("ventilated.yaml")
        overrides = {"dive.depth": (args.depth, "--depth")} if args.family == "dive" else None
        mcfg, source = api.load_maneuver(args.family, overrides=overrides, cfg=cfg)
        run = api.run_maneuver(cfg, model, mcfg, source)
        print(f"plan: {'verified' if run.verified else 'NOT verified'}, T = "
              f"{run.solution.t_final:.4f} s ({time.perf_counter() - began:.1f} s)")
        trajectory = run.solution.trajectory
    gas = GasInventory(model)
    states = np.asarray(trajectory.states, float)
    controls = trajectory.controls_at(trajectory.s)
    plan_sigma = np.array(model.sigma_function.map(len(states))(states.T, controls.T)
                          .full()).ravel()
    algebraic = fly(trajectory, Simulator(model.dynamics, 1e-9))
    inventory = fly(trajectory, Simulator(gas.dynamics, 1e-9), extra=plan_sigma[0])
    flown_sigma = inventory[:, -1]
    carried = GasInventory(model, supply=args.supply)
    with_mass = fly(trajectory, Simulator(carried.dynamics, 1e-9),
                    extra=carried.start(states[0], controls[0]))
    z, pos = STATE.index("z"), STATE.slices("position")
    tau0 = float(gas.time_constant(states[0], plan_sigma[0]))
    tau1 = float(gas.time_constant(states[-1], plan_sigma[-1]))
    mass0 = float(gas.mass(states[0], plan_sigma[0]))
    mass1 = float(gas.mass(states[-1], plan_sigma[-1]))
    print(f"filling time constant: {tau0:.2f} s at the start, {tau1:.2f} s at the end depth; "
          f"gas in the cavity {mass0:.2f} kg -> {mass1:.2f} kg")
    print(f"sigma, plan (algebraic): {plan_sigma.min():.5f} .. {plan_sigma.max():.5f}, end "
          f"{plan_sigma[-1]:.5f}")
    print(f"sigma, gas inventory:    {flown_sigma.min():.5f} .. {flown_sigma.max():.5f}, end "
          f"{flown_sigma[-1]:.5f}; largest difference {np.abs(flown_sigma - plan_sigma).max():.5f}")
    print(f"gas blown over the maneuver: {with_mass[-1, -1]:.2f} kg of the {args.supply:g} kg "
          f"carried ({100 * with_mass[-1, -1] / model.mass:.1f} % of the vehicle's "
          f"{model.mass:g} kg)")
    for name, flown in (("algebraic world", algebraic), ("gas-inventory world", inventory),
                        ("gas-inventory world, mass falling", with_mass)):
        miss = np.linalg.norm(flown[-1, pos] - states[-1, pos])
        print(f"flown in the {name}: end position {miss:.3f} m from the plan's, depth error "
              f"{-(flown[-1, z] - states[-1, z]):+.3f} m")
    print(f"({time.perf_counter() - began:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
