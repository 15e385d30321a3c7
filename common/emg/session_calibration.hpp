#pragma once
// The EMG part of a subject's calibration session (issue 14, `tonus mvc`, docs/subject.md): from
// one upper-arm recording that starts with a rest hold and then a maximal co-contraction, pick
// the biceps/triceps channels, compute their MVC and rest floor exactly as the coactivation
// service's window mode does (same windows, same library functions: offline = live), and report
// the quality: contrast, saturation, dead channels.
//
// Windows are seconds after the recording's first sample (the coactivation service's mvc.* and
// rest.* keys, same defaults: the synthesiser's 3 s rest hold, then 2 s of MVC).

#include <cstdint>
#include <string>
#include <vector>

#include "emg/calibration.hpp"
#include "emg/envelope.hpp"

namespace tonus::emg {

struct SessionCalibrationOptions {
  EnvelopeConfig envelope;      // the coactivation service's emg.envelope
  double rest_start_s = 1.0;    // s: rest floor window [rest_start_s, rest_end_s)
  double rest_end_s = 3.0;      // s, <= mvc_start_s
  double rest_quantile = 0.95;  // rest floor = this quantile of the envelope (ComputeRestLevel)
  double mvc_start_s = 3.0;     // s: MVC window [mvc_start_s + mvc_edge_s, mvc_end_s)
  double mvc_end_s = 5.0;       // s
  double mvc_lead_s = 1.0;      // s before mvc_start_s run through the filters (settling)
  double mvc_edge_s = 0.25;     // s: the envelope's rise, left out
  int biceps_channel = -1;      // 0-based; -1: picked (highest contrast)
  int triceps_channel = -1;     // 0-based; -1: picked (second highest)
  // Quality thresholds (reported, and warned when crossed):
  double dead_std_counts = 1.0;  // raw standard deviation over the recording below: dead pod
  double min_contrast = 3.0;     // MVC / rest mean envelope of a chosen channel below: poor
  double max_saturation = 0.01;  // fraction of MVC samples at -128 or 127 above: saturated
  double min_pick_margin = 1.2;  // 2nd chosen contrast / best unchosen below: ambiguous pick
  bool IsValid(std::string* why) const;  // names the field and value
};

struct SessionCalibration {
  int biceps_channel = -1, triceps_channel = -1;
  ChannelValues mvc{};         // counts, mean envelope over the MVC window (emg::ComputeMvc's)
  ChannelValues rest{};        // counts, rest floor (emg::ComputeRestLevel)
  ChannelValues rest_mean{};   // counts, mean envelope over the rest window
  ChannelValues contrast{};    // mvc / rest_mean (0 for a dead channel)
  ChannelValues saturation{};  // fraction of the MVC window's raw samples at -128 or 127
  ChannelValues raw_std{};     // counts, raw standard deviation over the whole recording
  std::vector<int> dead;       // channels with raw_std < dead_std_counts
  double pick_margin = 0.0;    // contrast of the 2nd chosen / best unchosen channel
  std::size_t rest_samples = 0, mvc_samples = 0;
  std::vector<std::string> warnings;  // quality thresholds crossed, in words
};

// `stamps_ns` and `samples` of one armband, time ordered, same length. Throws
// std::invalid_argument for bad options, too short a recording (naming the window and its
// length) or a chosen channel that is dead (MVC not > 0).
SessionCalibration CalibrateSession(const std::vector<std::int64_t>& stamps_ns,
                                    const std::vector<RawEmgSample>& samples,
                                    const SessionCalibrationOptions& options);

}  // namespace tonus::emg
