# tonus-viz settings of tests/viz/viz_test.cpp. The client that never reads is offered every
# frame of the run (~27 500: every sample of the session on 15 channels), far more than its
# queue and a 4 KB socket buffer hold, so it must drop. The reading clients need ~100 frames/s:
# 8192 queued frames are 80 s of slack for a client starved of CPU on a loaded machine (a run
# with 256 lost ~100 frames of the Node client at load average 20), so they lose nothing.
viz:
  client_queue_frames: 8192
  send_buffer_bytes: 4096
