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
        Process exit code: 1 when the node failed (start-up included, and a thread of the node that shut the
        context down on an error it names in the node's ``failure`` attribute), 0 when it was stopped (Ctrl-C,
        SIGTERM, ``rclpy.shutdown``), also if rclpy raised something else once the context was shut down.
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
        if rclpy.ok():
            print(f"error: {error}", file=sys.stderr)
            code = 1
        else:
            # A signal had already shut the context down. Under load rclpy can then raise from an entity it
            # was still using (pybind11's "Unable to convert call argument ...") instead of
            # ExternalShutdownException: the node was stopping as asked, so this is a clean stop, said once.
            print(f"note: {type(error).__name__} raised while shutting down, ignored: {error}", file=sys.stderr)
    finally:
        failure = getattr(node, "failure", None)
        if failure:
            print(f"error: {failure}", file=sys.stderr)
            code = 1
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def ros_remap_rules(argv, node_name):
    """The name-remapping rules (``from:=to``) among the ``--ros-args`` of ``argv``, for a helper process.

    Rules of the node's own identity (``__ns``, ``__node``, ``__name``) are left out: the helper sets its
    own. A rule addressed to ``node_name`` (``node_name:from:=to``) is passed on without the prefix.
    """
    rules, in_ros_args, expect_rule = [], False, False
    for arg in argv:
        if arg == "--ros-args":
            in_ros_args = True
        elif arg == "--":
            in_ros_args = False
        elif in_ros_args and expect_rule:
            expect_rule = False
            rule = arg[len(node_name) + 1:] if arg.startswith(node_name + ":") else arg
            if ":=" in rule and ":" not in rule.split(":=")[0] and rule.split(":=")[0] not in (
                    "__ns", "__node", "__name"):
                rules.append(rule)
        elif in_ros_args and arg in ("-r", "--remap"):
            expect_rule = True
    return rules

