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

// The one definition of MVC normalisation (library, service and tools alike): the MVC value of
// a channel is the MEAN envelope over an MVC recording (the subject contracting maximally
// throughout, after skip_s). "Both muscles at a fraction m of MVC" then means a mean envelope of
// m times that, and p averaged over the MVC contraction itself is 2 (spec §2.5) by construction.
// (A quantile is not used: on a window that is all contraction the 0.99 quantile sits on the
// envelope's ripple peaks, p at MVC 0.76 on the bundled session, and the median sits below the
// mean of a skewed envelope, p at MVC 2.64.) A recording that is not all contraction is cut to
// its contraction first (the service's mvc window; the label of a labelled recording).
struct MvcConfig {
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

// Each channel's rest floor (envelope units, >= 0) over a rest recording (the subject relaxed,
// after window.skip_s): the `quantile` of its envelope, i.e. the level a relaxed muscle stays
// below that fraction of the time (noise floor + tonic activity + their fluctuation).
// CoactivationConfig::rest_* removes it, so that a relaxed arm reads p ~ 0 (= the calibration's
// p0) rather than the floor (0.15-0.17 on the bundled session); the mean would leave the upper
// half of the fluctuation (p 0.05 at rest). Same length rule as ComputeMvc; 0 is allowed.
ChannelValues ComputeRestLevel(const std::vector<RawEmgSample>& samples,
                               const EnvelopeConfig& envelope, const MvcConfig& window = {},
                               double quantile = 0.95);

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
