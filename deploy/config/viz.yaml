# tonus-viz (services/viz, docs/viz.md). Every field optional: these are the defaults. Units in
# the comments. --port and --http-port on the command line win over viz.port / viz.http_port.
viz:
  address: 0.0.0.0          # listening address of both ports (127.0.0.1: this host only)
  port: 8765                # Foxglove WebSocket (subprotocol foxglove.websocket.v1)
  http_port: 8080           # the dashboard page (also accepts the WebSocket); = port: one port
  client_queue_frames: 2048 # frames queued per client; a full queue drops its oldest (counted)
  send_buffer_bytes: 0      # bytes, SO_SNDBUF of each client socket; 0 = the OS default
  dds_queue: 8192           # samples between the DDS readers and the worker (drop oldest)
  stiffness_scale: 0.0003   # m of ellipsoid diameter per N/m of K_C eigenvalue (1000 N/m: 0.3 m)
  damping_scale: 0.002      # m of ellipsoid diameter per N s/m of D_d eigenvalue (100: 0.2 m)
  p_relaxed: 0.0            # p (fraction of MVC) drawn blue ...
  p_stiff: 1.0              # ... and p drawn red (linear blend between)
  link_timeout_s: 1.0       # s without EMG/IMU before an armband shows "silent"
  frame_id: tonus_base      # the base frame of the scene (shoulder centre, z up, x right, y forward)
  world_frame_id: world     # its parent in foxglove.FrameTransforms
  base_in_world: [0, 0, 0]  # m, shoulder centre in the world frame
  transforms_period_s: 1.0  # s between foxglove.FrameTransforms messages
  report_period_s: 10.0     # s between log lines with counts, drops and latency (when drops grew)
