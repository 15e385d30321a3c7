# tonus-viz settings of tests/viz/viz_test.cpp: small per-client queue and socket buffer, so the
# client that never reads fills them within the 23.5 s replay (docs/viz.md).
viz:
  client_queue_frames: 256
  send_buffer_bytes: 4096
