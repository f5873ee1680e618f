"""Entry-point helper: one place that owns init, spin and shutdown of a node (Jazzy style)."""

import sys

from .ros_env import ensure_localhost_discovery


def run_node(node_factory, args=None, executor_factory=None):
    """Create a node, spin it until shutdown, and clean up.

    Parameters
    ----------
    node_factory : callable
        Returns the node; called after ``rclpy.init``.
    args : list of str, optional
        Command-line arguments (default ``sys.argv``).
    executor_factory : callable, optional
        Returns the executor to spin (default single-threaded).

    Returns
    -------
    int
        Process exit code.
    """
    ensure_localhost_discovery()
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    rclpy.init(args=sys.argv if args is None else args)
    node = None
    code = 0
    try:
        node = node_factory()
        executor = (executor_factory or SingleThreadedExecutor)()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception as error:  # noqa: BLE001 - report any start-up failure clearly, then exit non-zero
        print(f"error: {error}", file=sys.stderr)
        code = 1
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code
