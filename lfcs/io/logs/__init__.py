"""Log readers: CARMEN, JSON lines, ROS 1/2 bags, scan text."""
