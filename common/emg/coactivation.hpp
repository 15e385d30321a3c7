#pragma once
// Muscle co-activation from the upper-arm Myo (spec §2.5, thesis eq. 3.20 and eq. 4.6).
//
// Per sample (200 Hz): for the biceps and triceps channels, envelope e (envelope.hpp) with the
// muscle's rest floor r removed in quadrature and normalised by its MVC value M (both envelope
// units, NormaliseEnvelope) -> E_B, E_T (fraction of MVC, 0 at rest). Then over the last W_s
//   p   = (1/W_s) sum_{k=0}^{W_s-1} (E_B(t-k) + E_T(t-k))        (both at m of MVC -> p = 2 m)
//   COC = EMGmin / EMGmax * (EMGmin + EMGmax) / 2 * 100           (eq. 4.6, 0 when both are 0)
// with EMGmin/EMGmax the smaller/larger of the means of E_B and E_T over the last W_coc samples
// (a longer window, and the noise bias of min/max removed: CocIndexNoiseCorrected; the plain
// index over 0.2 s means read ~12 % low), and a low/mid/high level from p with hysteresis.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "emg/envelope.hpp"
#include "emg/myo_readings.hpp"

namespace tonus::emg {

// Eq. 4.6 on two normalised envelopes (negative inputs are treated as 0). COC = 0 when both are
// 0 (no activity means no co-contraction; the limit of the formula along min = 0 is 0 too).
double CocIndex(double e_biceps, double e_triceps);

// Eq. 4.6 on two window means a, b (negative treated as 0) with the noise bias of min/max
// removed: the half-difference d = |a - b|/2 of two noisy means is inflated by their noise
// (E[d^2] = d_true^2 + var_of_difference / 4), so with s = (a + b)/2 and
// d = sqrt(max(d^2 - var_of_difference/4, 0)): COC = (s - d)/(s + d) * s * 100. With
// var_of_difference = 0 this is CocIndex(a, b). Both at m with noise -> ~100 m (the plain index
// reads 100 m (1 - 2 E|noise|): ~5 % low over 1 s windows of real EMG at m = 0.3).
double CocIndexNoiseCorrected(double a, double b, double var_of_difference);

// Fraction of MVC of one envelope value: sqrt(max(e^2 - r^2, 0) / (M^2 - r^2)), e the envelope,
// r the rest floor, M the MVC value (envelope units, 0 <= r < M). The floor (amplifier noise,
// tonic activity) is uncorrelated with the contraction's signal, so their powers add: removing it
// in quadrature gives 0 at rest and m at m of MVC; subtracting it linearly would read 20 % low at
// m = 0.3 for a floor of 8 % MVC. With r = 0 this is e / M.
double NormaliseEnvelope(double envelope, double rest, double mvc);

// Values match the `level` field of idl/Coactivation.idl (0 low, 1 mid, 2 high); kUnknown (not
// valid) is never published as a level, `valid` = false says it.
enum class ActivationLevel : std::uint8_t { kLow = 0, kMid = 1, kHigh = 2, kUnknown = 255 };
const char* ToString(ActivationLevel level);

struct LevelConfig {
  // Index p (dimensionless, 2 = both muscles at MVC). Boundary low|mid: 0.3 = both muscles at
  // 15 % MVC, midway between relaxed guiding (p ~ 0 with the rest floor removed) and the lowest
  // deliberate co-contraction level (the thesis' 25 %, the synthesiser's 30 % MVC: p 0.5-0.6).
  // (0.5 put the boundary just below a 30 % level: its fluctuation read "low" 12-54 % of it.)
  double low_mid_p = 0.3;
  // Boundary mid|high: 1.0 = both muscles at 50 % MVC (the thesis' levels are 0/25/50/75 %).
  double mid_high_p = 1.0;
  // Full width of the dead band centred on each boundary: the level rises when p >= boundary +
  // hysteresis_p / 2 and falls when p < boundary - hysteresis_p / 2. 0.1 = +-2.5 % MVC per muscle,
  // several times the residual ripple of p after the 3 Hz low-pass and the window.
  double hysteresis_p = 0.1;

  bool IsValid(std::string* why) const;  // bands must not overlap, all finite, >= 0
};

// Level with hysteresis; the first Update() after construction/Reset() picks the level that
// contains p without hysteresis. No allocation.
class LevelClassifier {
 public:
  explicit LevelClassifier(const LevelConfig& config);  // throws when !config.IsValid()
  ActivationLevel Update(double p);
  void Reset() { level_ = ActivationLevel::kUnknown; }
  ActivationLevel level() const { return level_; }

 private:
  LevelConfig config_;
  ActivationLevel level_ = ActivationLevel::kUnknown;
};

// Moving window over the last W_s pairs (E_B, E_T); storage allocated once at construction.
class CoactivationWindow {
 public:
  explicit CoactivationWindow(int window_samples);  // throws unless window_samples >= 1
  void Push(double e_biceps, double e_triceps);
  void Reset();
  bool full() const { return count_ >= size(); }
  int size() const { return static_cast<int>(biceps_.size()); }
  int count() const { return count_; }  // samples pushed since Reset (saturates at size())
  // Means over the samples held (the full window once full()).
  double MeanBiceps() const;
  double MeanTriceps() const;
  double P() const { return MeanBiceps() + MeanTriceps(); }  // eq. 3.20 when full()
  // Mean of (E_B - E_T)^2 over the samples held (for the noise of the difference of the means).
  double MeanSquaredDifference() const;

 private:
  std::vector<double> biceps_;
  std::vector<double> triceps_;
  int next_ = 0;
  int count_ = 0;
};

struct CoactivationConfig {
  EnvelopeConfig envelope;  // filters (Hz); see envelope.hpp for the defaults' reasons
  // 0-based Myo channels: the data's answer, not a geometric guess (issue 14, docs/emg.md): 7
  // (emg8) and 0 (emg1) are the two channels of highest fist-vs-rest contrast in the shipped
  // recording (14.3 and 8.3; the next is 2.1), which the synthesiser, so the bundled session,
  // assigns to biceps and triceps. A subject's own come from `tonus mvc` into the calibration
  // file's emg:, which the coactivation service then uses (the one place they are set).
  int biceps_channel = 7;
  int triceps_channel = 0;
  // Envelope value at MVC, in envelope units (int8 counts) of the respective channel, from a
  // calibration recording (ComputeMvc). The defaults (30 counts) are of the order of a strongly
  // contracted forearm muscle in the bundled Myo recordings; they only make an uncalibrated
  // processor give p of a plausible size, they are no substitute for a calibration.
  double mvc_biceps = 30.0;
  double mvc_triceps = 30.0;
  // Envelope at rest (envelope units, counts), from a rest recording (ComputeRestLevel); removed
  // in quadrature (NormaliseEnvelope) so a relaxed arm reads p = 0. 0 = no floor removed.
  double rest_biceps = 0.0;
  double rest_triceps = 0.0;
  // Samples (at sample_rate_hz) in the eq. 3.20 window. 40 = 0.2 s: averages out the envelope's
  // residual ripple while adding only 0.1 s of delay on top of the low-pass.
  int window_samples = 40;
  // Samples in the window of the COC means (eq. 4.6). 200 = 1 s: the min/max of two 0.2 s means
  // of real EMG is ~12 % low (COC 87.8 for 100 at MVC); over 1 s the bias is within 3 %. Costs
  // COC (previous method only) 0.4 s more delay than p. Until full, the samples held are used.
  int coc_window_samples = 200;
  // s. After a (re)start the outputs are not valid for settle_s (the 3 Hz low-pass needs
  // ~0.3 s to reach 2 % of its final value) plus the window.
  double settle_s = 0.5;
  // s. A stamp step larger than this is a gap: the filters assume uniform sampling, so they are
  // restarted. 0.05 s = 10 sample periods, tolerant of the Myo's BLE packet jitter.
  double max_gap_s = 0.05;
  LevelConfig level;

  // Message names the field and value, e.g. "emg.mvc_biceps = 0 must be finite and > 0".
  bool IsValid(std::string* why) const;
};

enum class CoactivationStatus : std::uint8_t {
  kOk = 0,
  kSettling,           // filters settling after a (re)start; envelopes given, p/COC not valid
  kWindowNotFull,      // fewer than window_samples settled samples yet; p/COC not valid
  kGap,                // stamp jump > max_gap_s: filters restarted with this sample
  kNonFiniteInput,     // NaN/inf in the sample: filters restarted, sample dropped
  kStampNotIncreasing  // stamp <= previous one: sample ignored, state unchanged
};
const char* ToString(CoactivationStatus status);

struct CoactivationResult {
  std::int64_t stamp_ns = 0;      // stamp of the sample this derives from
  double p = 0.0;                 // eq. 3.20 index (2 = both at MVC); NaN if !valid
  double coc = 0.0;               // eq. 4.6 index (100 = both at MVC); NaN if !valid
  double envelope_biceps = 0.0;   // E_B(t), fraction of MVC; NaN when not computed
  double envelope_triceps = 0.0;  // E_T(t), fraction of MVC; NaN when not computed
  ActivationLevel level = ActivationLevel::kUnknown;  // kUnknown if !valid
  bool valid = false;                                 // status == kOk
  CoactivationStatus status = CoactivationStatus::kSettling;
  const char* reason = "settling";  // ToString(status), static storage
};

// The streaming processor behind the coactivation service, the offline tools and the tests.
// Step() does not allocate and never throws.
class CoactivationProcessor {
 public:
  // Throws std::invalid_argument with the IsValid() message when the config is invalid.
  explicit CoactivationProcessor(const CoactivationConfig& config);

  // One Myo sample (all 8 channels, int8 counts) with its stamp (ns, sensor time).
  CoactivationResult Step(const RawEmgSample& raw, std::int64_t stamp_ns);
  // Same in double (counts); non-finite values in any channel give kNonFiniteInput.
  CoactivationResult Step(const std::array<double, kMyoChannels>& sample, std::int64_t stamp_ns);

  void Reset();  // back to the state after construction
  const CoactivationConfig& config() const { return config_; }

 private:
  void Restart();

  CoactivationConfig config_;
  EnvelopeFilter biceps_filter_;
  EnvelopeFilter triceps_filter_;
  CoactivationWindow window_;
  CoactivationWindow coc_window_;
  LevelClassifier classifier_;
  std::int64_t max_gap_ns_;
  int settle_samples_;
  std::int64_t last_stamp_ns_ = 0;
  bool have_stamp_ = false;
  long samples_since_start_ = 0;
};

}  // namespace tonus::emg
