"""rosbag2 bags with MCAP storage: writing (rosbags) and reading for analysis."""
