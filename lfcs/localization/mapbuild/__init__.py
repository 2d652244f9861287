"""Line maps from logs with known poses, and pairing a log's scans with poses."""
