# bridge_node (intentionnet_bridge), backend spot: the real robot through bosdyn-client.
# Credentials never go here: set BOSDYN_CLIENT_USERNAME / BOSDYN_CLIENT_PASSWORD, or pass
# credentials_file:=/path/to/file.yaml (username, password; chmod 600) on the command line.
/**:
  ros__parameters:
    backend: spot
    spot_hostname: 192.168.80.3     # the Spot's address on its payload port
    credentials_file: ''
    control_rate_hz: 20.0
    command_horizon_s: 0.6          # each velocity command expires this far ahead: no command, no motion
    watchdog_timeout_s: 0.25
    camera_source: realsense        # realsense (pyrealsense2, by serial) or topics (running camera drivers)
    camera_serials: ['', '', '']    # left, center, right D435i serial numbers
    camera_topics: [left/color/image_raw, center/color/image_raw, right/color/image_raw]
    camera_timeout_s: 1.0
    image_width: 640
    image_height: 480
    status_rate_hz: 1.0
