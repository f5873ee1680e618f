"""The three Dexter nodes started from their console scripts, for end-to-end tests."""

from ros_harness import NodeProcess


class Suite:
    """Driver, planner and controller as subprocesses (fast mode)."""

    def __init__(self, driver_params=None, planner=True, controller=True, controller_params=None):
        params = {"mode": "fast"}
        params.update(driver_params or {})
        self.nodes = {"driver": NodeProcess("dexter_driver", params)}
        if planner:
            self.nodes["planner"] = NodeProcess("dexter_planner")
        if controller:
            self.nodes["controller"] = NodeProcess("dexter_controller", controller_params)

    def output(self):
        return "\n".join(f"--- {name}\n{node.output()}" for name, node in self.nodes.items())

    def stop(self):
        """Stop every node; returns {name: exit code}."""
        return {name: node.stop() for name, node in self.nodes.items()}
