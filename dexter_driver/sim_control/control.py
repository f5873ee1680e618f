"""Simulation control without ROS: playing, paused or stopped; steps and resets handed to the servo loop.

The states, result codes and reset scopes are those of the ROS standard ``simulation_interfaces``
(``SimulationState``, ``Result``, ``ResetSimulation``, ``SetSimulationState``); the values equal the
messages' constants, so the ROS adapter (:mod:`.server`) copies them across as they are.

Who owns what: the executor thread asks (:meth:`SimulationControl.set_state`, :meth:`~SimulationControl.step`,
:meth:`~SimulationControl.submit`); the servo loop thread acts. While the simulation plays and nothing is
queued, :attr:`SimulationControl.open` is True and the loop steps without taking the lock; otherwise it calls
:meth:`~SimulationControl.wait_turn` before every step, which runs the queued jobs (a reset: the loop thread
alone touches the servo core), grants the steps of a step request one by one and blocks while paused.

Choices where the standard leaves one (README, "Simulation control"):

- the driver starts PLAYING; a reset leaves the play state as it was (STOPPED stays STOPPED);
- pausing when STOPPED is an INCORRECT_TRANSITION (the comment of ``SetSimulationState``); a step while
  STOPPED is allowed and leaves the simulation PAUSED (it is no longer at its start);
- NO_WORLD and LOADING_WORLD cannot be set (there is no world loading): FEATURE_UNSUPPORTED;
- realtime mode cannot pause, step or restart its time (its stamps are wall time): those answer
  FEATURE_UNSUPPORTED and are not in the features list.
"""

import threading
from collections import deque
from dataclasses import dataclass, field
from enum import IntEnum

#: ResetSimulation scopes (bit field); SCOPE_DEFAULT (0) and SCOPE_ALL (255) reset everything.
SCOPE_DEFAULT, SCOPE_TIME, SCOPE_STATE, SCOPE_SPAWNED, SCOPE_ALL = 0, 1, 2, 4, 255
_KNOWN_SCOPE_BITS = SCOPE_TIME | SCOPE_STATE | SCOPE_SPAWNED


class SimState(IntEnum):
    """``simulation_interfaces/msg/SimulationState`` values."""

    STOPPED = 0
    PLAYING = 1
    PAUSED = 2
    QUITTING = 3
    NO_WORLD = 4
    LOADING_WORLD = 5


class Code(IntEnum):
    """``simulation_interfaces/msg/Result`` codes, and those ``SetSimulationState`` adds (above 100)."""

    FEATURE_UNSUPPORTED = 0
    OK = 1
    NOT_FOUND = 2
    INCORRECT_STATE = 3
    OPERATION_FAILED = 4
    ALREADY_IN_TARGET_STATE = 101
    STATE_TRANSITION_ERROR = 102
    INCORRECT_TRANSITION = 103


class Feature(IntEnum):
    """The ``simulation_interfaces/msg/SimulatorFeatures`` values this driver can offer."""

    SIMULATION_RESET = 20
    SIMULATION_RESET_TIME = 21
    SIMULATION_RESET_STATE = 22
    SIMULATION_RESET_SPAWNED = 23
    SIMULATION_STATE_GETTING = 24
    SIMULATION_STATE_SETTING = 25
    SIMULATION_STATE_PAUSE = 26
    STEP_SIMULATION_SINGLE = 31
    STEP_SIMULATION_MULTIPLE = 32
    STEP_SIMULATION_ACTION = 33


#: What realtime mode supports: its simulated time is the wall clock's, so it cannot pause, step or restart it.
REALTIME_FEATURES = (Feature.SIMULATION_RESET, Feature.SIMULATION_RESET_STATE, Feature.SIMULATION_RESET_SPAWNED,
                     Feature.SIMULATION_STATE_GETTING, Feature.SIMULATION_STATE_SETTING)
#: What fast mode supports: everything above, and pause, steps and time resets.
FAST_FEATURES = tuple(Feature)

REALTIME_REFUSAL = "realtime mode: simulated time follows the wall clock (its stamps are wall time)"


@dataclass(frozen=True)
class Answer:
    """The ``Result`` of one request: its code and, unless OK, what is wrong."""

    code: Code
    message: str = ""

    @property
    def ok(self):
        """True when the request was done."""
        return self.code is Code.OK


@dataclass(frozen=True)
class Reset:
    """What one reset does: restart the simulated time from 0, return the arm to its initial state."""

    time: bool
    state: bool


@dataclass(frozen=True)
class Transition:
    """The answer to a SetSimulationState request and what carrying it out takes."""

    answer: Answer
    #: The reset it includes (STATE_STOPPED), or None.
    reset: Reset = None
    #: The driver is to shut down once the answer is sent (STATE_QUITTING).
    quit: bool = False


@dataclass
class StepBatch:
    """One step request under way: ``steps`` control periods, ``completed`` so far (loop thread writes)."""

    steps: int
    completed: int = 0
    canceled: bool = False
    done: bool = False

    @property
    def remaining(self):
        """Steps still to run (0 once done or canceled)."""
        return 0 if self.done or self.canceled else self.steps - self.completed


@dataclass
class Job:
    """Work for the loop thread (a reset); ``done`` once it ran, ``error`` what it raised."""

    run: object
    done: bool = False
    error: BaseException = None
    result: object = field(default=None)


def reset_of(scope, fast):
    """``(Reset, Answer)`` of a ResetSimulation ``scope`` in fast (``fast``) or realtime mode.

    The Reset is None unless the answer is OK (then it may do nothing: SCOPE_SPAWNED alone, since
    nothing is ever spawned).
    """
    scope = int(scope)
    if scope in (SCOPE_DEFAULT, SCOPE_ALL):
        scope = _KNOWN_SCOPE_BITS
    unknown = scope & ~_KNOWN_SCOPE_BITS
    if unknown:
        return None, Answer(Code.OPERATION_FAILED,
                            f"scope {scope}: unknown scope bits {unknown:#x} (known: 1 SCOPE_TIME, 2 SCOPE_STATE, "
                            f"4 SCOPE_SPAWNED; 0 SCOPE_DEFAULT and 255 SCOPE_ALL reset everything)")
    reset = Reset(time=bool(scope & SCOPE_TIME), state=bool(scope & SCOPE_STATE))
    if reset.time and not fast:
        return None, Answer(Code.FEATURE_UNSUPPORTED, f"{REALTIME_REFUSAL}: SCOPE_TIME cannot restart it; "
                                                      "use SCOPE_STATE (2), or run the driver with mode:=fast")
    if not (reset.time or reset.state):
        return reset, Answer(Code.OK, "nothing was spawned: nothing to de-spawn")
    return reset, Answer(Code.OK)


class SimulationControl:
    """The simulation's play state, its step requests and the loop thread's queued jobs (thread-safe).

    Parameters
    ----------
    fast : bool
        Fast mode (pause, steps and time resets supported); realtime mode refuses them.
    max_steps : int
        Largest number of steps of one StepSimulation or SimulateSteps request.
    notify : callable
        Called (by the loop thread) after a job ran or a step completed: wakes the waiting requests.
    wake_loop : callable
        Wakes the loop thread where it waits for a motion (an idle pause): a job or steps are due.
    """

    def __init__(self, fast, max_steps, notify=lambda: None, wake_loop=lambda: None):
        self.fast = bool(fast)
        self.max_steps = int(max_steps)
        self.notify = notify
        self.wake_loop = wake_loop
        self._cv = threading.Condition()
        self._state = SimState.PLAYING
        self._jobs = deque()
        self._batch = None
        self._left = 0
        self._granted = False
        #: True while the loop may step without asking (playing, nothing queued); read without the lock.
        self.open = True

    @property
    def state(self):
        """The current :class:`SimState`."""
        with self._cv:
            return self._state

    @property
    def paused(self):
        """True while the simulation does not step on its own (PAUSED or STOPPED)."""
        with self._cv:
            return self._state in (SimState.PAUSED, SimState.STOPPED)

    @property
    def stepping(self):
        """True while a step request has steps left (the loop must step even when idle)."""
        return self._left > 0

    def features(self):
        """The features that work in this mode."""
        return FAST_FEATURES if self.fast else REALTIME_FEATURES

    # --- requests (executor thread) ------------------------------------------------

    def set_state(self, target):
        """Change to ``target`` (a SimulationState value); returns the :class:`Transition`.

        PLAYING and PAUSED take effect at once; STOPPED pauses, and its reset is the caller's to submit;
        QUITTING is the caller's to carry out.
        """
        try:
            target = SimState(int(target))
        except ValueError:
            return Transition(Answer(Code.OPERATION_FAILED, f"unknown simulation state {int(target)} (known: 0 "
                                                            "STOPPED, 1 PLAYING, 2 PAUSED, 3 QUITTING)"))
        with self._cv:
            current = self._state
            if current is SimState.QUITTING:
                return Transition(Answer(Code.INCORRECT_STATE, "the driver is quitting"))
            if target in (SimState.NO_WORLD, SimState.LOADING_WORLD):
                return Transition(Answer(Code.FEATURE_UNSUPPORTED, f"STATE_{target.name} cannot be set: the "
                                                                   "driver has one world, always loaded"))
            if target is current:
                return Transition(Answer(Code.ALREADY_IN_TARGET_STATE, f"already {current.name}"))
            if target is SimState.QUITTING:
                self._state = SimState.QUITTING
                self._stop_stepping_locked()
                self._update_open_locked()
                return Transition(Answer(Code.OK), quit=True)
            if not self.fast:
                return Transition(Answer(Code.FEATURE_UNSUPPORTED, f"{REALTIME_REFUSAL}: it cannot be "
                                                                   f"{target.name.lower()}"))
            if target is SimState.PAUSED and current is SimState.STOPPED:
                return Transition(Answer(Code.INCORRECT_TRANSITION, "STOPPED to PAUSED is an incorrect transition "
                                                                    "(SetSimulationState): play it, or step it"))
            if target is SimState.PLAYING:
                self._stop_stepping_locked()
            self._state = target
            self._update_open_locked()
        reset = Reset(time=True, state=True) if target is SimState.STOPPED else None
        return Transition(Answer(Code.OK), reset=reset)

    def step(self, steps):
        """Start a request of ``steps`` control periods; returns ``(StepBatch, Answer)`` (batch None if refused)."""
        steps = int(steps)
        if not self.fast:
            return None, Answer(Code.FEATURE_UNSUPPORTED, f"{REALTIME_REFUSAL}: it cannot be paused or stepped")
        if steps < 1:
            return None, Answer(Code.OPERATION_FAILED, f"steps {steps}: step at least 1 control period")
        if steps > self.max_steps:
            return None, Answer(Code.OPERATION_FAILED, f"steps {steps} is more than the maximum of {self.max_steps} "
                                                       "per request (the driver's max_sim_steps parameter)")
        with self._cv:
            if self._state not in (SimState.PAUSED, SimState.STOPPED):
                return None, Answer(Code.OPERATION_FAILED, f"the simulation is {self._state.name}: steps need "
                                                           "STATE_PAUSED (set_simulation_state 2 first)")
            if self._batch is not None:
                return None, Answer(Code.OPERATION_FAILED, f"another request of {self._batch.steps} steps is under "
                                                           f"way ({self._batch.remaining} left)")
            self._batch = StepBatch(steps)
            self._left = steps
            self._state = SimState.PAUSED
            self._cv.notify_all()
            batch = self._batch
        self.wake_loop()
        return batch, Answer(Code.OK)

    def cancel(self, batch):
        """Stop ``batch`` after the step under way (SimulateSteps cancel)."""
        with self._cv:
            if self._batch is batch and not batch.done:
                batch.canceled = True
                self._left = 0
                self._cv.notify_all()

    def submit(self, run):
        """Queue ``run()`` for the loop thread; returns its :class:`Job` (done once it ran)."""
        job = Job(run)
        with self._cv:
            self._jobs.append(job)
            self.open = False
            self._cv.notify_all()
        self.wake_loop()
        return job

    def _stop_stepping_locked(self):
        if self._batch is not None:
            self._batch.canceled = True
        self._left = 0
        self._cv.notify_all()

    def _update_open_locked(self):
        self.open = self._state is SimState.PLAYING and not self._jobs and self._batch is None

    # --- the loop thread ------------------------------------------------------------------

    def wait_turn(self, running):
        """Loop thread, before a step while :attr:`open` is False: count the step just run, run a queued job,
        wait while paused with no steps left. Returns True when a step may run now, False after a job or once
        ``running()`` is false (the loop paces again, then asks again)."""
        with self._cv:
            while True:
                self._count_step_locked()
                if self._jobs:
                    self._run_job_locked(self._jobs.popleft())
                    return False  # the next step is paced anew (an idle pause waits for a motion, as at start)
                if not running():
                    return False
                if self._state is SimState.PLAYING:
                    self._update_open_locked()
                    return True
                if self._left > 0:
                    self._left -= 1
                    self._granted = True
                    return True
                self._cv.wait(0.05)

    def wake(self):
        """Wake a waiting loop thread (shutdown)."""
        with self._cv:
            self._cv.notify_all()

    def _count_step_locked(self):
        """The step granted last has run (with its lockstep): count it; end the batch when it is complete."""
        batch = self._batch
        if batch is None:
            return
        if self._granted:
            self._granted = False
            batch.completed += 1
        if batch.canceled or batch.completed >= batch.steps:
            batch.done = True
            self._batch = None
            self._left = 0
            self._update_open_locked()
        self.notify()

    def _run_job_locked(self, job):
        self._cv.release()
        try:
            job.result = job.run()
        except Exception as error:  # noqa: BLE001 - handed back to the request that queued it
            job.error = error
        finally:
            self._cv.acquire()
        job.done = True
        self._update_open_locked()
        self.notify()


def initial_position(model, value):
    """The arm's position after a state reset, rad, from the ``initial_q`` parameter ``value``.

    Parameters
    ----------
    model : dexter_model.RobotModel
        The robot (joint count, user convention, limits).
    value : str or sequence of float
        ``home``, or one angle per joint in degrees of the move services' convention: numbers, or a string
        of them separated by commas.

    Raises
    ------
    ValueError
        Not ``home`` nor ``n`` numbers, or a joint outside its limits (the message names it).
    """
    if isinstance(value, str) and value.strip().lower() == "home":
        return model.home.copy()
    text = value if isinstance(value, str) else ", ".join(str(v) for v in value)
    try:
        q_deg = [float(v) for v in text.replace(",", " ").split()]
    except (TypeError, ValueError):
        raise ValueError(f"parameter initial_q = '{text}': give home or {model.n} angles in degrees") from None
    if len(q_deg) != model.n:
        raise ValueError(f"parameter initial_q = '{text}': {len(q_deg)} angles, the arm has {model.n} joints")
    q = model.from_user(q_deg)
    outside = [j for j in range(model.n) if not model.limits.lower[j] <= q[j] <= model.limits.upper[j]]
    if outside:
        raise ValueError(f"parameter initial_q = '{text}': J{outside[0] + 1} outside its joint limits")
    return q
