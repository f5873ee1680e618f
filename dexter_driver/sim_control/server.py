"""The simulation-control services and action of the driver (``simulation_interfaces``), named as Gazebo's
``ros_gz_sim`` names them, in the arm's namespace: ``get_simulator_features``, ``reset_simulation``,
``get_simulation_state``, ``set_simulation_state``, ``step_simulation`` and the action ``simulate_steps``.

A thin adapter: what is allowed and what each request answers is
:class:`~dexter_driver.sim_control.control.SimulationControl`'s; a reset and every step run in the servo
loop thread, handed over through it. The requests that wait for the loop thread are coroutines awaiting
a guard condition the loop thread triggers, so the executor thread stays free for the motion statuses a
stepped motion needs.

A reset first ends the running motion as the ``stop`` service does, with a message saying "reset": its
move service answers ``success: false``, its ``move_arm`` or FollowJointTrajectory goal ends aborted.
"""

from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.task import Future
from simulation_interfaces.action import SimulateSteps
from simulation_interfaces.srv import (GetSimulationState, GetSimulatorFeatures, ResetSimulation, SetSimulationState,
                                       StepSimulation)

from dexter_common import topics

from .control import Answer, Code, reset_of

#: How the motion a reset ends is reported to its caller.
RESET_MESSAGE = "ended by a reset of the simulation (reset_simulation); the arm is back at its initial position"
#: Wall s between a STATE_QUITTING answer and the driver's shutdown (the answer must reach the caller first).
QUIT_DELAY_S = 0.3


def fill_result(result, answer):
    """Copy an :class:`~.control.Answer` into a ``simulation_interfaces/msg/Result``; returns it."""
    result.result = int(answer.code)
    result.error_message = answer.message
    return result


class SimControlServer:
    """The six simulation-control interfaces on the driver node.

    Parameters
    ----------
    node : rclpy.node.Node
        The driver node (namespace of the interfaces, executor, shutdown).
    control : dexter_driver.sim_control.control.SimulationControl
        Play state and step requests; its ``notify`` is set here (the guard condition's trigger).
    loop : dexter_driver.servo.servo_loop.ServoLoop
        Runs the resets (:meth:`~dexter_driver.servo.servo_loop.ServoLoop.restart`) in its thread.
    moves : dexter_driver.motions.moves.MoveRunner
        Ends the running motion before a reset.
    initial_q : numpy.ndarray
        Where a state reset puts the arm, rad.
    callback_group : rclpy.callback_groups.CallbackGroup
        The driver's reentrant group.
    """

    def __init__(self, node, control, loop, moves, initial_q, callback_group):
        self.node, self.control, self.loop, self.moves = node, control, loop, moves
        self.initial_q = initial_q
        #: Futures of the coroutines waiting for the loop thread; completed at each trigger of the guard.
        self._waiting = []
        #: Step batches of SimulateSteps goals with feedback to publish: (batch, goal handle, steps reported).
        self._feedback = []
        self._guard = node.create_guard_condition(self._woken, callback_group=callback_group)
        control.notify = self._guard.trigger
        qos, group = topics.SERVICE_QOS, callback_group
        node.create_service(GetSimulatorFeatures, topics.GET_SIMULATOR_FEATURES, self._features, qos_profile=qos,
                            callback_group=group)
        node.create_service(GetSimulationState, topics.GET_SIMULATION_STATE, self._get_state, qos_profile=qos,
                            callback_group=group)
        node.create_service(SetSimulationState, topics.SET_SIMULATION_STATE, self._set_state, qos_profile=qos,
                            callback_group=group)
        node.create_service(ResetSimulation, topics.RESET_SIMULATION, self._reset_service, qos_profile=qos,
                            callback_group=group)
        node.create_service(StepSimulation, topics.STEP_SIMULATION, self._step_service, qos_profile=qos,
                            callback_group=group)
        self._action = ActionServer(node, SimulateSteps, topics.SIMULATE_STEPS, execute_callback=self._simulate,
                                    goal_callback=lambda _: GoalResponse.ACCEPT, cancel_callback=self._cancel,
                                    callback_group=group)
        self._quit_timer = None
        #: goal uuid (bytes) -> its StepBatch, while it runs.
        self._batches = {}

    def destroy(self):
        """Destroy the action server (the services go with the node)."""
        self._action.destroy()

    # --- waiting for the loop thread -------------------------------------------------------

    def _woken(self):
        """The loop thread ran a job or a step: resume the waiting requests, publish step feedback."""
        waiting, self._waiting = self._waiting, []
        for future in waiting:
            future.set_result(True)
        for entry in self._feedback:
            batch, handle, reported = entry
            completed = batch.completed  # read once: the loop thread counts on meanwhile
            if completed != reported and handle.is_active:
                entry[2] = completed
                remaining = 0 if batch.canceled else batch.steps - completed
                handle.publish_feedback(SimulateSteps.Feedback(completed_steps=completed, remaining_steps=remaining))

    async def _until(self, done):
        """Return once ``done()`` is true (checked at every wake-up by the loop thread)."""
        while not done():
            future = Future()
            self._waiting.append(future)
            await future

    # --- features and state -----------------------------------------------------------------

    def _features(self, request, response):
        response.features.features = [int(f) for f in self.control.features()]
        response.features.custom_info = (
            "Dexter driver, mode " + ("fast" if self.control.fast else "realtime") + f"; one step is one control "
            f"period ({1000.0 * self.loop.core.period:g} ms); at most {self.control.max_steps} steps per request")
        return response

    def _get_state(self, request, response):
        response.state.state = int(self.control.state)
        fill_result(response.result, Answer(Code.OK))
        return response

    async def _set_state(self, request, response):
        transition = self.control.set_state(request.state.state)
        answer = transition.answer
        if answer.ok and transition.reset is not None:
            answer = await self._reset(transition.reset)
        if transition.quit:
            self._quit_timer = self.node.create_timer(QUIT_DELAY_S, self._quit)
        fill_result(response.result, answer)
        return response

    def _quit(self):
        """STATE_QUITTING: stop the driver cleanly (its process exits 0)."""
        self._quit_timer.cancel()
        self.node.get_logger().info("simulation state QUITTING: shutting the driver down")
        self.node.context.try_shutdown()

    # --- reset --------------------------------------------------------------------------------

    async def _reset_service(self, request, response):
        reset, answer = reset_of(request.scope, self.control.fast)
        if answer.ok and (reset.time or reset.state):
            answer = await self._reset(reset)
        fill_result(response.result, answer)
        return response

    async def _reset(self, reset):
        """End the running motion, then have the loop thread carry out ``reset``; returns the Answer."""
        self.moves.stop(RESET_MESSAGE)
        job = self.control.submit(lambda: self.loop.restart(reset, self.initial_q))
        await self._until(lambda: job.done)
        if job.error is not None:
            return Answer(Code.OPERATION_FAILED, f"reset failed: {job.error}")
        return Answer(Code.OK)

    # --- steps --------------------------------------------------------------------------------

    async def _step_service(self, request, response):
        batch, answer = self.control.step(request.steps)
        if batch is not None:
            await self._until(lambda: batch.done)
            answer = self._ended(batch)
        fill_result(response.result, answer)
        return response

    def _cancel(self, handle):
        batch = self._batches.get(bytes(handle.goal_id.uuid))
        if batch is not None:
            self.control.cancel(batch)
        return CancelResponse.ACCEPT

    async def _simulate(self, handle):
        result = SimulateSteps.Result()
        batch, answer = self.control.step(handle.request.steps)
        if batch is None:
            handle.abort()
            fill_result(result.result, answer)
            return result
        key = bytes(handle.goal_id.uuid)
        self._batches[key] = batch
        entry = [batch, handle, 0]
        self._feedback.append(entry)
        try:
            await self._until(lambda: batch.done)
        finally:
            self._feedback.remove(entry)
            self._batches.pop(key, None)
        if batch.canceled and handle.is_cancel_requested:
            handle.canceled()
            answer = Answer(Code.OK, f"canceled after {batch.completed} of {batch.steps} steps")
        else:
            answer = self._ended(batch)
            if answer.ok:
                handle.succeed()
            else:
                handle.abort()
        fill_result(result.result, answer)
        return result

    def _ended(self, batch):
        """The Answer of a step request that has ended: OK when every step ran."""
        if batch.completed < batch.steps:
            return Answer(Code.OPERATION_FAILED, f"stopped after {batch.completed} of {batch.steps} steps: the "
                                                 f"simulation was set {self.control.state.name}")
        return Answer(Code.OK)
