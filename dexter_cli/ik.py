"""``dexter ik x y z phi theta psi [--elbow E] [--j0 J]``: inverse kinematics in Dexter units.

Tasks (as the driver's services):

- ``--elbow E``            pose + elbow angle on the 8 joints (``move_arm_c``);
- ``--elbow E --j0 J``     pose + elbow angle with J0 fixed to ``J`` (``move_arm_c7``);
- neither                  pose only on the 8 joints.

``--q0 J0 .. J7`` (degrees, after the pose) starts the solve there (warm
start); without it the solver picks the start (its seed library).

Prints the joint solution J0..J7 in degrees on one line, or with ``--json``
one object ``{"success", "q", "position_residual_mm",
"orientation_residual_deg", "elbow_residual_deg", "iterations", "time_ms",
"reason"}`` (``q`` in degrees, ``null`` when the solve failed; values that do
not exist, such as the elbow residual of a pose-only task, are ``null``).

``--stdin`` reads JSON lines ``{"p": [x, y, z, phi, theta, psi], "elbow": e,
"j0": j}`` (``elbow`` and ``j0`` optional) and prints one JSON result per
line. Each line is solved on its own (cold: the solver's seed library), so
unrelated poses cost what a single solve costs; ``--chain`` warm-starts each
solve from the previous line's solution instead, for the points of a path
(close poses). A line that cannot be used gives ``{"success": false, "line":
n, "error": "..."}``.

Exit codes: 0 solved; 1 understood but not solvable (unreachable pose, joint
limits, ...); 2 bad input (with ``--stdin``: any bad line).
"""

import json
import math
import sys
import time

from .common import finite_float, load_model, parse_numbers


_SOLVERS = {}  # config name -> IKSolver (building one takes ~0.1 s: its seed library)


def _solver(model, config):
    from dexter_planner.ik import IKSolver

    if config not in _SOLVERS:
        _SOLVERS[config] = IKSolver(model)
    return _SOLVERS[config]


def add_parser(sub):
    """Register the ``ik`` sub-command."""
    parser = sub.add_parser(
        "ik",
        help="joint angles (deg) of a pose [x y z phi theta psi] (mm, deg) and elbow angle (deg)",
        description="Inverse kinematics: end-effector pose [x y z] mm, Z-Y-Z Euler [phi theta psi] deg, "
        "optional elbow angle and fixed J0 in deg -> joint angles J0..J7 in degrees.",
        epilog="exit codes: 0 solved; 1 no solution (the reason on stderr, or in the JSON); 2 bad input",
    )
    parser.add_argument("p", nargs="*", metavar="P", help="pose x y z (mm) phi theta psi (deg)")
    parser.add_argument("--elbow", type=finite_float, metavar="E", help="elbow angle, deg (default: pose only)")
    parser.add_argument("--j0", type=finite_float, metavar="J", help="keep J0 at this value, deg (move_arm_c7)")
    parser.add_argument("--q0", nargs="+", metavar="Q",
                        help="start configuration J0..J7, deg (warm start; put it after the pose)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--stdin", action="store_true",
                        help="read JSON lines {\"p\": [...], \"elbow\": e, \"j0\": j}, each solved on its own")
    parser.add_argument("--chain", action="store_true",
                        help="with --stdin: warm-start each line from the previous solution (points of a path)")
    parser.set_defaults(run=run, subparser=parser)


def _number_or_none(value):
    value = float(value)
    return value if math.isfinite(value) else None


def _result_object(model, solution, elapsed):
    return {
        "success": bool(solution.success),
        "q": [float(v) for v in model.to_user(solution.q)] if solution.success else None,
        "position_residual_mm": _number_or_none(solution.position_residual_mm),
        "orientation_residual_deg": _number_or_none(solution.orientation_residual_deg),
        "elbow_residual_deg": _number_or_none(solution.elbow_residual_deg),
        "iterations": int(solution.iterations),
        "time_ms": elapsed * 1000.0,
        "reason": solution.reason,
    }


def _j0_error(model, j0_deg):
    """Message when a J0 value (deg) is outside the J0 limits, else None."""
    lo, hi = math.degrees(model.limits.lower[0]), math.degrees(model.limits.upper[0])
    if not lo <= j0_deg <= hi:
        return f"j0 = {j0_deg:g} deg is outside the {model.joint_names[0]} limits [{lo:.1f}, {hi:.1f}] deg"
    return None


def _solve(solver, model, p, elbow, j0, q0):
    start = time.perf_counter()
    solution = solver.solve_pose(p, elbow_deg=elbow, j0_deg=j0, q0_deg=q0)
    return solution, time.perf_counter() - start


def run(args, parser):
    """Solve one pose (or a stream of them); returns the exit code."""
    sub = args.subparser
    model = load_model(sub, args.config)
    if model.elbow_frames is None:
        sub.error(f"configuration '{args.config}' defines no elbow: the IK needs one")
    if args.stdin:
        if args.p or args.elbow is not None or args.j0 is not None:
            sub.error("--stdin reads the poses from standard input: give no pose, --elbow or --j0")
        return _run_stdin(model, _solver(model, args.config), chain=args.chain)
    if args.chain:
        sub.error("--chain is for --stdin (it warm-starts each line from the one before)")
    p = parse_numbers(sub, args.p, 6, "ik pose")
    q0 = parse_numbers(sub, args.q0, model.n, "--q0") if args.q0 is not None else None
    if args.j0 is not None:
        message = _j0_error(model, args.j0)
        if message:
            sub.error(message)
    solution, elapsed = _solve(_solver(model, args.config), model, p, args.elbow, args.j0, q0)
    if args.json:
        print(json.dumps(_result_object(model, solution, elapsed), allow_nan=False))
    elif solution.success:
        print(" ".join(f"{v:.6f}" for v in model.to_user(solution.q)))
    if not solution.success:
        print(f"dexter ik: no solution: {solution.reason}", file=sys.stderr)
        return 1
    return 0


def _parse_line(model, text):
    """(p, elbow, j0) of one ``--stdin`` line, or raise ValueError with the reason."""
    try:
        item = json.loads(text)
    except json.JSONDecodeError as error:
        raise ValueError(f"not JSON: {error.msg}") from None
    if not isinstance(item, dict):
        raise ValueError('expected an object {"p": [x, y, z, phi, theta, psi], "elbow": e, "j0": j}')
    unknown = sorted(set(item) - {"p", "elbow", "j0"})
    if unknown:
        raise ValueError(f"unknown key(s) {', '.join(unknown)}")
    p = item.get("p")
    if not isinstance(p, list) or len(p) != 6:
        raise ValueError(f'"p" needs exactly 6 numbers, got {len(p) if isinstance(p, list) else type(p).__name__}')

    def number(value, what):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{what}: {json.dumps(value)} is not a number")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{what}: not a finite number")
        return value

    p = [number(v, f'"p"[{i}]') for i, v in enumerate(p)]
    elbow = item.get("elbow")
    elbow = None if elbow is None else number(elbow, '"elbow"')
    j0 = item.get("j0")
    j0 = None if j0 is None else number(j0, '"j0"')
    if j0 is not None:
        message = _j0_error(model, j0)
        if message:
            raise ValueError(message)
    return p, elbow, j0


def _run_stdin(model, solver, chain=False):
    code = 0
    q_prev = None
    for number, text in enumerate(sys.stdin, start=1):
        if not text.strip():
            continue
        try:
            p, elbow, j0 = _parse_line(model, text)
        except ValueError as error:
            print(json.dumps({"success": False, "line": number, "error": str(error)}), flush=True)
            code = 2
            continue
        solution, elapsed = _solve(solver, model, p, elbow, j0, q_prev)
        out = _result_object(model, solution, elapsed)
        print(json.dumps(out, allow_nan=False), flush=True)
        if not solution.success:
            code = code or 1
        elif chain:
            q_prev = out["q"]
    return code
