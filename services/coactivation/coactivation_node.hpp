#pragma once
// tonus-coactivation node: myo/emg (upper-arm armband) -> arm/coactivation through
// emg::CoactivationProcessor, one message per EMG sample (200 Hz), stamps = the sample's.
//
// MVC (the envelope value at maximum voluntary contraction that normalises each muscle):
//  - fixed:  emg.mvc_biceps / emg.mvc_triceps from the config; processing starts at once.
//  - window: the interval [mvc.start_s, mvc.end_s] after the first EMG sample is the MVC phase of
//            the session (the synthesiser's: 3..5 s). Every sample is buffered until the first one
//            at or after mvc.end_s; then emg::ComputeMvc runs on [start_s - lead_s, end_s) (the
//            lead warms the filters up and is skipped by ComputeMvc), and the processor runs over
//            the whole buffer from the first sample, so no sample is lost. Before that nothing is
//            published (publishing invalid messages first would give two messages per stamp).
//            If ComputeMvc fails (a dead pod) every sample is published with valid = false.
// Invalid samples (settling, window not full, gaps, non-finite input) are published with
// valid = false, p = coc = 0 and level 0 (the library's NaN / kUnknown are not put on the wire);
// envelopes are published whenever the library computed them (0 otherwise).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/yaml_config.hpp"
#include "dds/transport.hpp"
#include "emg/calibration.hpp"
#include "emg/coactivation.hpp"
#include "messages/messages.hpp"
#include "services/common/service.hpp"

namespace tonus::coactivation_service {

enum class MvcMode { kFixed, kWindow };

struct CoactivationNodeConfig {
  // The library's config; the channels are those of the bundled recording's synthesiser
  // (session.yaml: biceps 7 = emg8, triceps 0 = emg1), not the library's 3/7.
  emg::CoactivationConfig processor = DefaultProcessor();
  MvcMode mvc_mode = MvcMode::kWindow;
  double mvc_start_s = 3.0;  // s after the first EMG sample: MVC phase begins (synthesiser:
                             // 3 s calibration hold first)
  double mvc_end_s = 5.0;    // s after the first EMG sample: MVC phase ends (2 s of MVC)
  double mvc_lead_s = 1.0;   // s before mvc_start_s fed to ComputeMvc to settle the filters
                             // (its skip_s); clipped at the first sample
  double mvc_edge_s = 0.25;  // s at the start of the MVC phase also left out: the envelope's
                             // rise (3 Hz low-pass, ~0.1 s to 90 %) is not yet the contraction
  // The MVC is emg::ComputeMvc's (the mean envelope over the window: one definition for library
  // and service, emg/calibration.hpp). Rest floor (window mode): the mean envelope over
  // [rest_start_s, rest_end_s) after the first sample (emg::ComputeRestLevel; the synthesiser's
  // calibration hold at rest, 0..3 s; the filters run from the first sample, so rest_start_s is
  // their settling), removed in quadrature (emg::NormaliseEnvelope) so a relaxed arm reads p = 0,
  // the calibration's p0. rest_from_window = false: emg.rest_biceps/triceps from the config.
  bool rest_from_window = true;
  double rest_start_s = 1.0;    // s after the first EMG sample
  double rest_end_s = 3.0;      // s after the first EMG sample, <= mvc.start_s
  double rest_quantile = 0.95;  // envelope quantile taken as the floor (emg::ComputeRestLevel)
  int armband = 0;              // EmgSample::armband processed (0 upper arm); others ignored
  bool IsValid(std::string* why) const;  // names the field (YAML path) and value

  static emg::CoactivationConfig DefaultProcessor() {
    emg::CoactivationConfig c;
    c.biceps_channel = 7;
    c.triceps_channel = 0;
    return c;
  }
};

struct CoactivationNodeCounters {
  uint64_t received = 0;                                  // EMG samples taken (all armbands)
  uint64_t ignored_armband = 0;                           // ... of another armband
  uint64_t published = 0;                                 // coactivation messages published
  uint64_t published_valid = 0;                           // ... with valid = true
  uint64_t publish_failures = 0;                          // DDS refused
  uint64_t gaps = 0, non_finite = 0, not_increasing = 0;  // library statuses seen
};

class CoactivationNode {
 public:
  // Throws std::invalid_argument when the config is invalid.
  CoactivationNode(const CoactivationNodeConfig& config, dds::Transport& transport,
                   const dds::EndpointOptions& endpoint);

  // Worker loop until shutdown. Returns 0.
  // Worker loop until shutdown; returns 0. `counts` (may be null): inputs = EMG samples taken,
  // outputs = published, invalid = published with valid = false, failures = writes refused.
  int Run(service::ShutdownFlag shutdown, service::NodeCounts* counts = nullptr);
  // Takes every queued EMG sample and publishes what follows. Returns messages published.
  std::size_t ProcessPending();

  // One sample (what ProcessPending does per sample; tests may call it directly).
  void OnSample(const msg::EmgSample& sample);

  bool mvc_known() const { return processor_.has_value(); }
  bool mvc_failed() const { return mvc_failed_; }
  // The MVC in use (envelope units, counts): biceps, triceps. Valid once mvc_known().
  double mvc_biceps() const { return config_.processor.mvc_biceps; }
  double mvc_triceps() const { return config_.processor.mvc_triceps; }
  const CoactivationNodeCounters& counters() const { return counters_; }

 private:
  void Finalize();  // MVC window complete: compute MVC, process the buffer
  void Process(const msg::EmgSample& sample);
  void PublishInvalid(const msg::EmgSample& sample);
  void Publish(const msg::Coactivation& m);

  CoactivationNodeConfig config_;
  dds::Transport& transport_;
  std::unique_ptr<dds::Subscriber<msg::EmgSample>> subscriber_;
  std::unique_ptr<dds::Publisher<msg::Coactivation>> publisher_;
  std::optional<emg::CoactivationProcessor> processor_;
  bool mvc_failed_ = false;
  bool have_first_ = false;
  int64_t first_stamp_ns_ = 0;
  std::vector<msg::EmgSample> buffer_;  // window mode: samples until the MVC is known
  CoactivationNodeCounters counters_;
  std::size_t published_this_call_ = 0;
  int64_t last_warn_steady_ns_ = 0;
};

// The message for one library result (the conversion the node publishes; exposed for tests).
msg::Coactivation ToMessage(const emg::CoactivationResult& result, const msg::EmgSample& sample);

// The service's YAML (every field optional: defaults of CoactivationNodeConfig; unknown keys, bad
// values and an invalid result throw config::ConfigError naming the field). Calls r.Finish().
CoactivationNodeConfig ReadConfig(config::ConfigReader& r);

}  // namespace tonus::coactivation_service
