#pragma once
// Calibration helpers (offline, allocate freely): envelopes of a whole recording, each channel's
// MVC envelope value, and which channels to use for biceps/triceps.

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

#include "emg/envelope.hpp"
#include "emg/myo_readings.hpp"

namespace tonus::emg {

using ChannelValues = std::array<double, kMyoChannels>;

// Envelope (input units, >= 0) of every channel of every sample, each channel filtered from the
// recording's first sample on (EnvelopeFilter). Throws when !config.IsValid().
std::vector<ChannelValues> ComputeEnvelopes(const std::vector<RawEmgSample>& samples,
                                            const EnvelopeConfig& config);
std::vector<ChannelValues> ComputeEnvelopes(const std::vector<ChannelValues>& samples,
                                            const EnvelopeConfig& config);

// q-quantile (0 <= q <= 1) of `values` by the "lower" rule: the element of rank floor(q (n-1))
// (0-based) in ascending order. Throws when empty or q outside [0, 1].
double Quantile(std::vector<double> values, double q);

struct MvcConfig {
  // Quantile of the envelope taken as the MVC value. The maximum would be set by a single
  // artefact (a cable tug, a pod slipping); the 0.99 quantile is the level exceeded during 1 %
  // of the recording, i.e. still the contraction plateau as long as the subject contracts
  // maximally for more than ~1 % of it (an MVC trial of 3 s in 30 s is 10 %).
  double quantile = 0.99;
  // s. Start of the recording left out: the 3 Hz low-pass and the high-pass settle in < 0.5 s.
  double skip_s = 1.0;
  bool IsValid(std::string* why) const;
};

// Each channel's MVC envelope value (envelope units) from a calibration recording in which the
// muscles contract maximally. Throws std::invalid_argument when the recording is shorter than
// skip_s + 1 s, or std::runtime_error naming the channel when its value is not > 0 (dead pod).
ChannelValues ComputeMvc(const std::vector<RawEmgSample>& samples, const EnvelopeConfig& envelope,
                         const MvcConfig& mvc = {});
ChannelValues ComputeMvc(const std::vector<ChannelValues>& samples, const EnvelopeConfig& envelope,
                         const MvcConfig& mvc = {});

struct ContrastConfig {
  // s. Samples closer than this to a label change are left out: the subject reacts to the cue
  // and the envelope lags (low-pass ~75 ms), so the edges of a block belong to neither class.
  double margin_s = 0.5;
  // s. Start of the recording left out (filter settling).
  double skip_s = 1.0;
  bool IsValid(std::string* why) const;
};

// Activation contrast of each channel in a labelled calibration recording: mean envelope over
// the active samples (label != 0) divided by the mean over the rest samples (label == 0). A
// ratio, so independent of the channel's gain. Throws when either class has no sample left.
ChannelValues ActivationContrast(const MyoRecording& recording, const EnvelopeConfig& envelope,
                                 const ContrastConfig& contrast = {});

// The two channels with the largest contrast, largest first (ties: lower index first).
std::pair<int, int> PickTwoMostActive(const ChannelValues& contrast);

// From a biceps calibration (elbow flexion against resistance) and a triceps calibration
// (extension): biceps = the channel of largest contrast in the flexion recording, triceps = the
// channel of largest contrast in the extension recording among the others. One recording alone
// cannot tell which of its two most active channels is which muscle.
std::pair<int, int> PickBicepsTriceps(const ChannelValues& flexion_contrast,
                                      const ChannelValues& extension_contrast);

}  // namespace tonus::emg
