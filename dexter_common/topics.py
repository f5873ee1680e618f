"""Names and QoS of the suite's topics and services, in one place (relative names live in the arm's namespace)."""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

JOINT_STATES = "joint_states"
EE_POSE = "ee_pose"
#: The simulation's true link state (as Gazebo's ground-truth plugins publish it): no real Dexter has it.
GROUND_TRUTH_JOINT_STATES = "ground_truth/joint_states"
GROUND_TRUTH_EE_POSE = "ground_truth/ee_pose"
MOTION_REQUEST = "motion_request"
PLANNED_TRAJECTORY = "planned_trajectory"
JOINT_COMMAND = "joint_command"
MOTION_STATUS = "motion_status"
DIAGNOSTICS = "/diagnostics"
CLOCK = "/clock"
TF = "/tf"
TF_STATIC = "/tf_static"
ROBOT_DESCRIPTION = "robot_description"
#: The FollowJointTrajectory action, named as MoveIt expects a controller ``arm_controller`` with
#: ``action_ns: follow_joint_trajectory`` (config/moveit_controllers.yaml).
FOLLOW_JOINT_TRAJECTORY = "arm_controller/follow_joint_trajectory"

READ_ARM_Q = "read_arm_q"
READ_ARM_C = "read_arm_c"
MOVE_ARM_Q = "move_arm_q"
MOVE_ARM_C = "move_arm_c"
MOVE_ARM_C7 = "move_arm_c7"
STOP = "stop"
#: The Dexter moves as an action (dexter_interfaces/action/MoveArm), with feedback and cancel.
MOVE_ARM = "move_arm"

#: Simulation control (simulation_interfaces), named as Gazebo's ros_gz_sim names them, in the arm's namespace.
GET_SIMULATOR_FEATURES = "get_simulator_features"
RESET_SIMULATION = "reset_simulation"
GET_SIMULATION_STATE = "get_simulation_state"
SET_SIMULATION_STATE = "set_simulation_state"
STEP_SIMULATION = "step_simulation"
#: The SimulateSteps action: steps with feedback and cancel.
SIMULATE_STEPS = "simulate_steps"

#: The internal topics between driver, planner and controller: every message counts. Anyone on the domain
#: can publish on them, and a reader keeps only the newest ``depth`` samples not yet taken: with 10, a
#: burst of foreign commands evicted the controller's command before the servo loop took it (a flood of
#: eight joint_commands per round on a loaded machine: the lockstep waited its whole timeout for a
#: command that was gone). 1000 outlasts a flood of a second or two against a reader starved as long.
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
#: Services (server and clients). Keep-all history: a reliable writer then keeps every answer (and
#: request) until the other side has acknowledged it. The default keep-last 10 lets a burst of
#: answers to busy clients overwrite answers not yet acknowledged, and those requests never get a
#: response (seen with 2 clients reading flat out: 6 lost in 3,000).
SERVICE_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_ALL)
#: motion_status and the action feedback made from it: 50 per second of sim time for a followed trajectory,
#: hundreds per wall second in fast mode. A reliable keep-last writer overwrites what a stalled reader has
#: not acknowledged yet; 1000 covers a reader starved for a second or two of wall time (seen on a loaded
#: 2-core machine: a depth of 100 lost the first tenth of a goal's feedback).
STATUS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
#: Sensor-like streams (joint_states, ee_pose, /clock, /diagnostics): the newest sample matters.
STREAM_DEPTH = 10
#: /tf, as tf2's TransformBroadcaster and TransformListener use it.
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
#: /tf_static and robot_description: the latest message is kept for subscribers that join later.
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
