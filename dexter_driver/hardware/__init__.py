"""Hardware emulation below the servo loop: transmissions (motors, cables, gears), coupling, friction. No rclpy."""
