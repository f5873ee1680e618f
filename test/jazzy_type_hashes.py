"""RIHS01 type hashes of the standard interfaces as a real ROS 2 Jazzy peer has them.

Where the expected values come from:
- tf2_msgs/msg/TFMessage: the Jazzy value quoted in the project's issue on standard ROS
  interfaces.
- control_msgs: the generated C type support (``*__description.c``) of control_msgs built from
  the 5.x definitions (the jazzy branch; the feedback of 6.x has more fields), found in the
  public build tree github.com/saahu27/aprs, aprs_ws/build/control_msgs/rosidl_generator_c/.
  That tree was built against another distribution, but every type it references (Header,
  Duration, Time, JointTrajectory, MultiDOFJointTrajectory and their points, Transform, Twist,
  Vector3, Quaternion, UUID, ServiceEventInfo) has there the hash it has in the Jazzy wheels,
  so the control_msgs hashes are the Jazzy ones. No Jazzy binary of control_msgs was at hand to
  read them from directly.
"""

EXPECTED = {
    "tf2_msgs/msg/TFMessage":
        "e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087",
    "control_msgs/msg/JointTolerance":
        "c254f9cece0f3b733017b6990fd46d1326e25242d6b8844398c97d9a88e7d648",
    "control_msgs/msg/JointComponentTolerance":
        "739ea7566931944d33830fa10f1bf5e7a7fbdc3172bce7a7eaac642bd6e3ffa4",
    "control_msgs/action/FollowJointTrajectory":
        "738ebcb7a2d7cfa42f9f1001cc99ce3a4383d1cfe508015d9be8485e4b1c66f6",
    "control_msgs/action/FollowJointTrajectory_Goal":
        "8a9060704b269608f5a340934cc26e66869dd14bdac29e2e7fd9ec8b9882d205",
    "control_msgs/action/FollowJointTrajectory_Result":
        "8002e99ed2c14c6faa522f2a93c26d744c5982f254f9e98ff9c6f19789bdb220",
    "control_msgs/action/FollowJointTrajectory_Feedback":
        "3fd0aaecf71725121ae1ff7f01098a5e0da581e672be18a6b2c286cb43d96b49",
    "control_msgs/action/FollowJointTrajectory_FeedbackMessage":
        "80398fcb9674a79081a9906e2ccf0c804dd7cb15e22e362e606ee87186beab71",
    "control_msgs/action/FollowJointTrajectory_SendGoal":
        "b13789dddc325a7a962825c45e28c77d37237ec129dd0c34dc5994562938c57f",
    "control_msgs/action/FollowJointTrajectory_SendGoal_Request":
        "179c93691f1f6d1d115881ff88c3917b7cc6eac2ba4bf56766cc7c4389e19ef1",
    "control_msgs/action/FollowJointTrajectory_SendGoal_Response":
        "e6a48ba740ae254500129a877f0b071be8663a115da1a539b74599cc97921fbf",
    "control_msgs/action/FollowJointTrajectory_SendGoal_Event":
        "906dd566308db02673c73c654f69bdd84738589629c1bc2841ddb49059ed1c6f",
    "control_msgs/action/FollowJointTrajectory_GetResult":
        "e3ceb38e3e1867c8dc0f46014df26e90eb93422f27e9e97f936e07f94be4bc8b",
    "control_msgs/action/FollowJointTrajectory_GetResult_Request":
        "ecf7ea8463d3beec7084bca75216d0b01b87b6e1e4e09679bb26093041efcbe9",
    "control_msgs/action/FollowJointTrajectory_GetResult_Response":
        "08eefbaa146ce02ba45898d5e99160afd6c4c54a30d159aee0f2ca6035b1580f",
    "control_msgs/action/FollowJointTrajectory_GetResult_Event":
        "43161a489e52daaa5bbc2fa74f73f1804d099574fcf8f819170807d75472662a",
}
