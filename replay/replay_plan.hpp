#pragma once
// What a replay sends and when, independent of DDS: the window of the recording (--start/--end),
// the loops (--loop / --loops) with their stamp shift, and each sample's due time relative to the
// start of the replay. The node (replay_node.hpp) only paces and publishes what this says.
//
// Window: samples with first + start_s <= stamp < first + end_s (first = the recording's first
// stamp; end_s < 0 = to the end).
// Loop period T (the stamp shift per loop, so stamps keep increasing):
//   end_s given:  T = end_s - start_s (every stamp of the window is < window start + T);
//   otherwise:    T = last stamp in the window - window start + dt, dt = the mean sample
//                 interval of the (topic, armband) with the most samples in the window (EMG:
//                 5 ms), so loop k+1 starts one sample period after loop k ended (1 ms when no
//                 stream has 2 samples).
// Loop k publishes every message with stamp_ns and source_stamp_ns + k T and, for EMG and IMU
// samples, seq + k n (n = samples of that armband on that topic in the window), so the per-armband
// counter continues without a gap.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "replay/recording_source.hpp"

namespace tonus::replay {

struct ReplayConfig {
  double speed = 1.0;        // recording seconds per wall-clock second in real-time mode [1],
                             // > 0 (2 = twice as fast)
  bool max_speed = false;    // true: as fast as the subscribers take it (lossless endpoints),
                             // speed ignored
  double start_s = 0.0;      // s after the recording's first stamp where the window starts, >= 0
  double end_s = -1.0;       // s after the first stamp where it ends (exclusive); < 0 = the end
  int loops = 1;             // passes over the window [count]; 0 = until SIGINT/SIGTERM
  int wait_subscribers = 0;  // matched readers every topic needs before the first sample
                             // [count]; 0 = do not wait
  double wait_timeout_s = 30.0;  // s to wait for them; then exit 1 naming the topics, > 0
  double settle_s = 0.3;         // s after matching before the first sample: our writer matched
                                 // a reader, the reader may not have matched us yet, >= 0
  double ack_timeout_s = 60.0;   // s to wait at the end until the readers acknowledged every
                                 // sample (reliable profiles), > 0
  bool restamp = false;  // true: every stamp moved by (wall clock at the first sample - window
                         // start), so in real time a sample's stamp is when it was sent: end-to-
                         // end latency can then be measured from source_stamp_ns (tonus-bench)

  bool IsValid(std::string* why) const;
};

class ReplayPlan {
 public:
  // Throws std::invalid_argument (config.IsValid message).
  ReplayPlan(const Recording& recording, const ReplayConfig& config);

  struct Step {
    std::size_t entry = 0;  // index into recording.entries()
    int64_t loop = 0;       // 0-based pass
    int64_t shift_ns = 0;   // ns added to stamp_ns and source_stamp_ns (= loop * period)
    int64_t offset_ns = 0;  // ns of recording time since the window start (shifted stamp -
                            // window start): due at offset / speed after the replay started
  };
  // The k-th sample of the whole replay (k = 0, 1, ...); false past the last loop or when the
  // window is empty.
  bool At(uint64_t k, Step* step) const;

  std::size_t size() const { return end_ - begin_; }  // samples per loop
  // Samples of the whole replay; 0 with loops = 0 (unbounded) or an empty window.
  uint64_t total() const;
  int64_t window_start_ns() const { return window_start_ns_; }
  int64_t window_end_ns() const { return window_end_ns_; }  // exclusive (INT64_MAX: the end)
  int64_t period_ns() const { return period_ns_; }
  // Samples of `stream` in the window (per loop).
  std::size_t InWindow(uint32_t stream) const { return per_stream_[stream]; }
  // seq offset of loop `loop` for an EMG/IMU sample of `armband` on `stream`.
  uint32_t SeqShift(uint32_t stream, uint8_t armband, int64_t loop) const {
    return static_cast<uint32_t>(static_cast<uint64_t>(loop) * per_armband_[stream][armband]);
  }

 private:
  const Recording& recording_;
  ReplayConfig config_;
  std::size_t begin_ = 0, end_ = 0;  // window as entry indices [begin_, end_)
  int64_t window_start_ns_ = 0, window_end_ns_ = 0, period_ns_ = 0;
  std::vector<std::size_t> per_stream_;
  std::vector<std::array<uint32_t, 256>> per_armband_;
};

}  // namespace tonus::replay
