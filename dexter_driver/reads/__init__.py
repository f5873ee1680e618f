"""The read services: the read-server process, its supervisor, the shared-memory encoder reading they share with the servo loop, and the filling of read_arm_q / read_arm_c answers."""
