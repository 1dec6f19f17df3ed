"""The run layer: the staged solve of a maneuver family (trim, continuation, target solve,
refinement until the plan flies, flight check) and the delayed-cavity fallbacks.

- ``staged``: ``run_family`` / ``run_maneuver``, one ``ManeuverRun`` per value, the trim;
- ``family_solver``: ``FamilySolver``, the family's NLPs built once (what a build depends on:
  ``ocp_signature``, ``build_key``) and the solves on them;
- ``strategies``: the delayed-cavity route of a target solve and its ``FALLBACKS``, in the
  order they are tried;
- ``values``: the maneuver-file number a run sets (``with_value``, ``swept_parameter``);
- ``sizes``: the NLPs a run would solve, not solved (--dry-run).

It sits below the library facade (``supercav_cli.api``) and the result files, above the
config loader, the families and the solver (docs/architecture.md).
"""
