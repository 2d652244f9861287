"""Map files: the native line map JSON and the ROS map_server grid."""
