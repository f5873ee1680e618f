"""Motions and actions: the motion book, running a move (request, acceptance, end, stop), the Dexter move services' goal checks, and the move_arm and FollowJointTrajectory action servers."""
