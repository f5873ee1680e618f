"""The driver's read-service process: ``read_arm_q`` and ``read_arm_c`` from shared memory.

The driver starts it (``read_server:=process``, the default) so that reading
the arm never competes with the 1 kHz servo loop for the driver's GIL: this
process holds no simulation, only the latest encoder reading, which the servo
loop writes every step (:mod:`dexter_driver.reads.state_share`). It serves both
services from one wait set built once, without an executor: a request costs a
take, an FK for ``read_arm_c``, and a send.

It is an internal helper, not a node to start by hand::

    python -m dexter_driver.reads.read_server --state-fd FD --parent-pid PID --ros-args -r __ns:=/dexter -p config:=...

It exits when the driver exits (parent-death signal, checked again at
start-up), on SIGINT / SIGTERM, and when the servo loop reports it stopped
(then answering ``success: false`` first until the driver ends it).
"""

import argparse
import ctypes
import os
import signal
import sys

from dexter_common import topics
from dexter_common.ros_env import ensure_localhost_discovery

from .readings import fill_read_arm_c, fill_read_arm_q, fill_unavailable

#: Node name of the helper (the services keep the driver's names).
NODE_NAME = "dexter_driver_read"
#: Wall ns between checks for shutdown while no request arrives.
POLL_NS = 100_000_000
_PR_SET_PDEATHSIG = 1


def _die_with_parent(parent_pid):
    """Ask Linux to SIGTERM this process when the driver dies; exit now if it already has."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):
        pass  # no prctl: the driver still terminates this process on a clean exit
    if os.getppid() != parent_pid:
        raise SystemExit(0)


class ReadServer:
    """Two services on one node, served by a hand-built wait loop.

    Parameters
    ----------
    node : rclpy.node.Node
        The helper's node.
    reader : dexter_driver.reads.state_share.StateReader
        Shared encoder reading.
    model : dexter_model.RobotModel
        Robot model (units, FK, elbow angle).
    """

    def __init__(self, node, reader, model):
        from dexter_common.rcl_wait import EntityWaitSet
        from dexter_interfaces.srv import ReadArmC, ReadArmQ

        self.node = node
        self.reader = reader
        self.model = model
        self._fills = {}
        for srv_type, name, fill in ((ReadArmQ, topics.READ_ARM_Q, fill_read_arm_q),
                                     (ReadArmC, topics.READ_ARM_C, fill_read_arm_c)):
            service = node.create_service(srv_type, name, lambda request, response: response,
                                          qos_profile=topics.SERVICE_QOS)
            self._fills[service] = fill
        self._wait_set = EntityWaitSet(node.context, services=list(self._fills))
        self.answered = 0
        #: Answers the middleware refused to send (the requester may have gone).
        self.failed_sends = 0

    def answer(self, service, fill):
        """Take and answer every pending request of ``service``."""
        from dexter_common.rcl_wait import take_request

        while True:
            taken = take_request(service)
            if taken is None:
                return
            response = service.srv_type.Response()
            reading = self.reader.read()
            if reading is None:
                fill_unavailable(response, "servo loop stopped: the driver is shutting down or failed (see its log)")
            else:
                fill(self.model, reading[0], reading[1], response)
            try:
                service.send_response(response, taken[1])
            except Exception as error:  # noqa: BLE001 - rclpy's RCLError: a client gone, a full writer
                # One lost answer must not take the server (and every request in flight) down.
                self.failed_sends += 1
                print(f"read server: answer not sent ({error}); {self.failed_sends} so far", file=sys.stderr,
                      flush=True)
                continue
            self.answered += 1

    def spin(self):
        """Serve until the context shuts down."""
        context = self.node.context
        while context.ok():
            for service in self._wait_set.wait(POLL_NS):
                self.answer(service, self._fills[service])


def main(argv=None):
    """Entry of ``python -m dexter_driver.reads.read_server`` (started by the driver)."""
    argv = sys.argv if argv is None else argv
    ensure_localhost_discovery()
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.utilities import remove_ros_args

    parser = argparse.ArgumentParser(prog="dexter_driver.reads.read_server", description=__doc__.split("\n\n")[0])
    parser.add_argument("--state-fd", type=int, required=True, help="inherited descriptor of the shared state")
    parser.add_argument("--parent-pid", type=int, required=True, help="pid of the driver")
    args = parser.parse_args(remove_ros_args(argv)[1:])
    _die_with_parent(args.parent_pid)

    from dexter_common.parameters import declare_config
    from dexter_model import RobotModel

    from .state_share import StateReader

    rclpy.init(args=argv)
    node = None
    try:
        node = rclpy.create_node(NODE_NAME, start_parameter_services=False)
        model = RobotModel.from_yaml(declare_config(node))
        server = ReadServer(node, StateReader(args.state_fd, model.n), model)
        server.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
