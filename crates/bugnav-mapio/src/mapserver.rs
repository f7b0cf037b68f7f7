//! ROS map_server maps: to be written.
