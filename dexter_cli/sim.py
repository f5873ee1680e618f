"""``dexter reset``, ``pause``, ``play``, ``step`` and ``sim``: simulation control through the standard
``simulation_interfaces`` services the driver serves in the arm's namespace (as Gazebo's ``ros_gz_sim``).

Exit codes: 0 done, or already in the state asked for; 1 the driver refused (the result's name and its
error message are printed: e.g. a step while playing, a feature the driver's mode does not offer); 2 bad
input (a step count below 1); 3 the suite is not running; 130 interrupted (a step's goal is canceled).
"""

import json
import sys

from .common import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, json_option, open_session

#: Wall seconds to wait for the answer of a call that does not step (reset, state, features).
CALL_TIMEOUT_S = 10.0
#: Wall seconds allowed per servo period stepped, beyond :data:`CALL_TIMEOUT_S` (a lockstepped period takes
#: well under a millisecond of wall time; a loaded machine gets ten times that).
STEP_WALL_S = 0.01
#: The largest ``uint64`` (the ``steps`` field).
MAX_UINT64 = 2 ** 64 - 1


def result_names():
    """``Result.result`` code -> name: the common ``RESULT_*`` codes and SetSimulationState's own (101-103)."""
    from simulation_interfaces.msg import Result
    from simulation_interfaces.srv import SetSimulationState

    names = {getattr(Result, n): n for n in dir(Result) if n.startswith("RESULT_")}
    extra = SetSimulationState.Response
    names.update({getattr(extra, n): n for n in ("ALREADY_IN_TARGET_STATE", "STATE_TRANSITION_ERROR",
                                                 "INCORRECT_TRANSITION")})
    return names


def state_names():
    """``SimulationState.state`` code -> lower-case name without the prefix (``paused``, ``playing``, ...)."""
    from simulation_interfaces.msg import SimulationState

    return {getattr(SimulationState, n): n[len("STATE_"):].lower() for n in dir(SimulationState)
            if n.startswith("STATE_")}


def feature_names():
    """``SimulatorFeatures`` code -> name (``SIMULATION_RESET``, ``STEP_SIMULATION_ACTION``, ...)."""
    from simulation_interfaces.msg import SimulatorFeatures

    return {getattr(SimulatorFeatures, n): n for n in dir(SimulatorFeatures)
            if n.isupper() and n != "SLOT_TYPES" and isinstance(getattr(SimulatorFeatures, n), int)}


def done(code):
    """True when a ``Result`` code means the request holds now: OK, or already in the target state."""
    from simulation_interfaces.msg import Result
    from simulation_interfaces.srv import SetSimulationState

    return code in (Result.RESULT_OK, SetSimulationState.Response.ALREADY_IN_TARGET_STATE)


def exit_code(code):
    """Exit code of a ``Result`` code: 0 when :func:`done`, else 1 (the driver understood and refused)."""
    return EXIT_OK if done(code) else EXIT_FAILED


def result_json(result, **fields):
    """A ``Result`` as a JSON-ready dict (``success``, ``result``, ``result_code``, ``message``) plus ``fields``."""
    code = int(result.result)
    return {"success": done(code), "result": result_names().get(code, str(code)), "result_code": code,
            "message": result.error_message, **fields}


def reset_scope(args):
    """The ``ResetSimulation`` scope of ``dexter reset`` arguments: state, time, or both (SCOPE_ALL)."""
    from simulation_interfaces.srv import ResetSimulation

    Request = ResetSimulation.Request
    scope = (Request.SCOPE_STATE if args.state else 0) | (Request.SCOPE_TIME if args.time else 0)
    return scope or Request.SCOPE_ALL


def scope_text(scope):
    """What a reset scope covers, in words."""
    from simulation_interfaces.srv import ResetSimulation

    Request = ResetSimulation.Request
    parts = [word for bit, word in ((Request.SCOPE_STATE, "state"), (Request.SCOPE_TIME, "time"))
             if scope & bit]
    return "state and time" if scope in (Request.SCOPE_ALL, Request.SCOPE_DEFAULT) else " and ".join(parts)


def step_count(text):
    """argparse type of ``dexter step N``: a whole number of servo periods, 1 .. 2**64 - 1."""
    import argparse

    try:
        steps = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number of steps") from None
    if not 1 <= steps <= MAX_UINT64:
        raise argparse.ArgumentTypeError(f"{text} steps outside [1, 2**64 - 1]: a step is one 1 ms servo period")
    return steps


def add_parsers(sub, ros):
    """Register ``reset``, ``pause``, ``play``, ``step`` and ``sim``."""
    parents = [ros, json_option()]
    epilog = "exit codes: 0 done (or already so); 1 refused (reason printed); 2 bad input; 3 suite not running"
    reset = sub.add_parser("reset", parents=parents, epilog=epilog,
                           help="reset the simulation: arm and time as at start (reset_simulation)",
                           description="Reset the simulation (simulation_interfaces ResetSimulation). Without an "
                           "option: everything (SCOPE_ALL), as if the suite had just been started. A running "
                           "motion ends first; its caller gets a failure naming the reset.")
    reset.add_argument("--state", action="store_true",
                       help="only the arm's state (SCOPE_STATE): back at rest at the driver's initial_q")
    reset.add_argument("--time", action="store_true", help="only the simulated time (SCOPE_TIME): /clock from 0")
    reset.set_defaults(run=run_reset, subparser=reset)
    for name, state, what in (("pause", "STATE_PAUSED", "stop stepping: simulated time and the arm stand still"),
                              ("play", "STATE_PLAYING", "step on again after a pause")):
        parser = sub.add_parser(name, parents=parents, epilog=epilog, help=f"{what} (set_simulation_state)",
                                description=f"Set the simulation state to {state}: {what}.")
        parser.set_defaults(run=run_set_state, subparser=parser, state=state)
    step = sub.add_parser("step", parents=parents, epilog=epilog,
                          help="while paused, advance N servo periods of 1 ms (simulate_steps)",
                          description="While the simulation is paused, advance exactly N servo periods (1 ms "
                          "of simulated time each; the controller answers in lockstep as when playing), then "
                          "stay paused: the simulate_steps action, its progress drawn on a terminal. Ctrl-C "
                          "cancels the goal: the driver stops stepping (exit 130).")
    step.add_argument("steps", type=step_count, metavar="N", help="servo periods to step, >= 1")
    step.set_defaults(run=run_step, subparser=step)
    sim = sub.add_parser("sim", parents=parents, epilog=epilog,
                         help="simulation state and the features the driver offers in its mode",
                         description="Print the simulation state (get_simulation_state) and the simulation "
                         "features the driver offers in its current mode (get_simulator_features). JSON: "
                         '{"state": "playing", "state_code": 1, "features": [...], "feature_codes": [...], ...}.')
    sim.set_defaults(run=run_sim, subparser=sim)


def _report(args, result, text, **fields):
    """Print the outcome of a call (JSON, or ``text`` / the refusal on stderr); returns the exit code."""
    if args.json:
        print(json.dumps(result_json(result, **fields)))
    elif done(result.result):
        already = result_names().get(result.result) == "ALREADY_IN_TARGET_STATE"
        print(f"already {text}" if already else text)
    else:
        name = result_names().get(result.result, str(result.result))
        print(f"dexter: {args.command} refused ({name}): {result.error_message}", file=sys.stderr)
    return exit_code(result.result)


def run_reset(args, parser, session=None):
    """Reset the simulation; returns the exit code."""
    from simulation_interfaces.srv import ResetSimulation

    from dexter_common.topics import RESET_SIMULATION

    scope = reset_scope(args)
    with open_session(args, session) as s:
        # A reset may be sent again when its answer is lost: the second one leaves the same fresh state.
        response = s.call(ResetSimulation, RESET_SIMULATION, ResetSimulation.Request(scope=scope),
                          timeout=CALL_TIMEOUT_S, repeatable=True)
    return _report(args, response.result, f"reset: {scope_text(scope)}", scope=scope)


def run_set_state(args, parser, session=None):
    """Pause or play; returns the exit code."""
    from simulation_interfaces.msg import SimulationState
    from simulation_interfaces.srv import SetSimulationState

    from dexter_common.topics import SET_SIMULATION_STATE

    state = getattr(SimulationState, args.state)
    request = SetSimulationState.Request(state=SimulationState(state=state))
    with open_session(args, session) as s:
        # Setting the state it is in already answers ALREADY_IN_TARGET_STATE: a repeat is harmless.
        response = s.call(SetSimulationState, SET_SIMULATION_STATE, request, timeout=CALL_TIMEOUT_S,
                          repeatable=True)
    return _report(args, response.result, state_names()[state], state=state_names()[state])


def step_line(completed, remaining, width=20):
    """The progress line of ``dexter step`` from the action's feedback."""
    total = completed + remaining
    filled = int(round(width * completed / total)) if total else width
    return f"step [{'#' * filled}{'-' * (width - filled)}] {completed} of {total} servo periods"


def simulate_steps(session, steps, stream=None):
    """Run the ``simulate_steps`` action for ``steps`` servo periods, its feedback as a progress line on a
    terminal; Ctrl-C cancels the goal (the driver stops stepping). Returns ``(Result, interrupted)``."""
    from rclpy.action import ActionClient
    from simulation_interfaces.action import SimulateSteps

    from dexter_common.topics import SIMULATE_STEPS

    from .progress import ProgressLine
    from .session import CallFailed, wait_future

    name = session.name(SIMULATE_STEPS)
    action = ActionClient(session.node, SimulateSteps, name)
    session.discover(lambda timeout: action.wait_for_server(timeout_sec=timeout), f"action {name}")
    progress = ProgressLine(stream if stream is not None else sys.stdout)

    def on_feedback(message):
        progress.show(step_line(message.feedback.completed_steps, message.feedback.remaining_steps))

    # Never sent twice: a repeat would step twice as far.
    sent = session.in_spin_thread(lambda: action.send_goal_async(SimulateSteps.Goal(steps=steps),
                                                                 feedback_callback=on_feedback))
    if not wait_future(sent, CALL_TIMEOUT_S) or not sent.result().accepted:
        raise CallFailed(f"{name} did not accept the goal within {CALL_TIMEOUT_S:g} s")
    handle = sent.result()
    result = session.in_spin_thread(handle.get_result_async)
    interrupted = False
    try:
        wait_future(result, CALL_TIMEOUT_S + STEP_WALL_S * steps)
    except KeyboardInterrupt:
        interrupted = True
        wait_future(session.in_spin_thread(handle.cancel_goal_async), CALL_TIMEOUT_S)
        wait_future(result, CALL_TIMEOUT_S)
    progress.clear()
    if not result.done():
        raise CallFailed(f"no result from {name}")
    return result.result().result.result, interrupted


def run_step(args, parser, session=None):
    """Step N servo periods; returns the exit code."""
    with open_session(args, session) as s:
        result, interrupted = simulate_steps(s, args.steps)
    if interrupted:
        print(f"dexter: interrupted; {result.error_message}", file=sys.stderr)
        return EXIT_INTERRUPTED
    return _report(args, result, f"stepped {args.steps} servo periods ({args.steps} ms of sim time)",
                   steps=args.steps)


def simulation_summary(state_response, features_response):
    """The JSON-ready dict of ``dexter sim``: state, features (names and codes), custom info, result."""
    codes = sorted(int(f) for f in features_response.features.features)
    names = feature_names()
    state = int(state_response.state.state)
    return result_json(state_response.result, state=state_names().get(state, str(state)), state_code=state,
                       features=[names.get(c, str(c)) for c in codes], feature_codes=codes,
                       custom_info=features_response.features.custom_info)


def run_sim(args, parser, session=None):
    """Print the simulation state and the features; returns the exit code."""
    from simulation_interfaces.srv import GetSimulationState, GetSimulatorFeatures

    from dexter_common.topics import GET_SIMULATION_STATE, GET_SIMULATOR_FEATURES

    with open_session(args, session) as s:
        features = s.call(GetSimulatorFeatures, GET_SIMULATOR_FEATURES, timeout=CALL_TIMEOUT_S, repeatable=True)
        state = s.call(GetSimulationState, GET_SIMULATION_STATE, timeout=CALL_TIMEOUT_S, repeatable=True)
    summary = simulation_summary(state, features)
    if args.json:
        print(json.dumps(summary))
    elif not summary["success"]:
        print(f"dexter: get_simulation_state refused ({summary['result']}): {summary['message']}", file=sys.stderr)
    else:
        print(f"state {summary['state']}")
        print("features " + " ".join(summary["features"]))
        if summary["custom_info"]:
            print(summary["custom_info"])
    return exit_code(state.result.result)
