// The co-activation pipeline on real Myo recordings (deploy/data/myo-readings, MIT licence):
// does the envelope follow the rest/gesture labels, and is the normalised output independent of
// the signal's scale? These are forearm muscles, not biceps/triceps: the two most active
// channels of each gesture stand in for them.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "emg/calibration.hpp"
#include "emg/coactivation.hpp"
#include "emg/myo_readings.hpp"

namespace tonus::emg {
namespace {

const std::string kDir = std::string(TONUS_DATA_DIR) + "/myo-readings/right-10000-1/";
constexpr std::int64_t kPeriodNs = 5'000'000;  // 200 Hz
// Samples left out at both ends of each labelled block: 0.5 s. The subject follows a cue (a
// reaction time of a few hundred ms) and the envelope lags by the low-pass and the window
// (~0.2 s), so the first and last half second of a block belong to neither class.
constexpr std::size_t kMarginSamples = 100;
constexpr std::size_t kBlockSamples = 1000;  // 5 s: blocks of the rest-only file are cut to this

struct Block {
  bool active;
  double mean;  // block mean of the score over its valid samples inside the margins
};

// Label runs (chopped into 5 s blocks when longer, as in the rest-only file), each reduced to
// the mean of `score` over the samples that are valid and at least kMarginSamples from the ends.
std::vector<Block> Blocks(const std::vector<double>& score, const std::vector<bool>& valid,
                          const std::vector<int>& labels) {
  std::vector<Block> blocks;
  const std::size_t n = score.size();
  for (std::size_t begin = 0; begin < n;) {
    std::size_t end = begin;
    while (end < n && labels[end] == labels[begin]) ++end;
    for (std::size_t b = begin; b < end; b += kBlockSamples) {
      const std::size_t e = (end - b < kBlockSamples + kBlockSamples / 2) ? end : b + kBlockSamples;
      double sum = 0.0;
      std::size_t count = 0;
      for (std::size_t k = b + kMarginSamples; k + kMarginSamples < e; ++k)
        if (valid[k]) sum += score[k], ++count;
      if (count >= 200) blocks.push_back({labels[begin] != 0, sum / static_cast<double>(count)});
      if (e == end) break;
    }
    begin = end;
  }
  return blocks;
}

struct Calibration {
  CoactivationConfig config;
  ChannelValues mvc;
};

Calibration Calibrate(const MyoRecording& recording) {
  Calibration cal;
  const auto [a, b] = PickTwoMostActive(ActivationContrast(recording, cal.config.envelope));
  cal.mvc = ComputeMvc(recording.samples, cal.config.envelope);
  cal.config.biceps_channel = a;
  cal.config.triceps_channel = b;
  cal.config.mvc_biceps = cal.mvc[a];
  cal.config.mvc_triceps = cal.mvc[b];
  return cal;
}

// Score series of a recording: p from the streaming processor, and (label-free channel choice)
// the channel-sum of all eight MVC-normalised envelopes, sum_c E_c / MVC_c / 4 (so that, like
// p, all muscles at m of MVC give 2 m).
struct Scores {
  std::vector<double> p, channel_sum;
  std::vector<bool> valid;
};

Scores Score(const MyoRecording& recording, const Calibration& cal) {
  Scores s;
  CoactivationProcessor proc(cal.config);
  for (std::size_t i = 0; i < recording.samples.size(); ++i) {
    const CoactivationResult r =
        proc.Step(recording.samples[i], static_cast<std::int64_t>(i) * kPeriodNs);
    s.p.push_back(r.p);
    s.valid.push_back(r.valid);
  }
  const auto env = ComputeEnvelopes(recording.samples, cal.config.envelope);
  for (const auto& e : env) {
    double sum = 0.0;
    for (std::size_t c = 0; c < kMyoChannels; ++c) sum += e[c] / cal.mvc[c];
    s.channel_sum.push_back(sum / 4.0);
  }
  return s;
}

// Threshold between the classes of a calibration's blocks: geometric mean of the mean rest and
// mean active block score (envelope amplitudes are closer to log-normal than normal).
double Threshold(const std::vector<Block>& blocks) {
  double rest = 0, active = 0;
  int nr = 0, na = 0;
  for (const Block& b : blocks) (b.active ? (active += b.mean, ++na) : (rest += b.mean, ++nr));
  return std::sqrt(rest / nr * active / na);
}

struct Tally {
  int right = 0, total = 0;
  double worst_ratio = 1e9;  // min over evaluations of (lowest active block / highest rest block)
  void Add(const std::vector<Block>& blocks, double threshold) {
    double lo_active = 1e9, hi_rest = 0;
    for (const Block& b : blocks) {
      right += (b.mean > threshold) == b.active;
      ++total;
      if (b.active)
        lo_active = std::min(lo_active, b.mean);
      else
        hi_rest = std::max(hi_rest, b.mean);
    }
    if (hi_rest > 0 && lo_active < 1e9) worst_ratio = std::min(worst_ratio, lo_active / hi_rest);
  }
  double Fraction() const { return total ? static_cast<double>(right) / total : 0.0; }
};

// Two-fold, out of sample: for each gesture file, calibrate (channels, MVC, threshold) on one
// half and classify the 5 s blocks of the other half; then swap. The rest-only file 0.txt is
// classified with every calibration too (all its blocks should come out rest).
TEST(EmgRecordings, EnvelopeFollowsRestGestureLabels) {
  const MyoRecording rest_file = ReadMyoReadings(kDir + "0.txt");
  Tally p_gesture, p_rest_file, sum_gesture, sum_rest_file;
  for (int gesture = 1; gesture <= 7; ++gesture) {
    const MyoRecording rec = ReadMyoReadings(kDir + std::to_string(gesture) + ".txt");
    const std::size_t half = rec.samples.size() / 2;
    const MyoRecording halves[2] = {Slice(rec, 0, half), Slice(rec, half, rec.samples.size())};
    for (int fold = 0; fold < 2; ++fold) {
      const MyoRecording& cal_rec = halves[fold];
      const MyoRecording& eval_rec = halves[1 - fold];
      const Calibration cal = Calibrate(cal_rec);
      const Scores cal_s = Score(cal_rec, cal), eval_s = Score(eval_rec, cal),
                   rest_s = Score(rest_file, cal);
      const double p_threshold = Threshold(Blocks(cal_s.p, cal_s.valid, cal_rec.labels));
      const double sum_threshold =
          Threshold(Blocks(cal_s.channel_sum, cal_s.valid, cal_rec.labels));
      const auto eval_p = Blocks(eval_s.p, eval_s.valid, eval_rec.labels);
      p_gesture.Add(eval_p, p_threshold);
      p_rest_file.Add(Blocks(rest_s.p, rest_s.valid, rest_file.labels), p_threshold);
      sum_gesture.Add(Blocks(eval_s.channel_sum, eval_s.valid, eval_rec.labels), sum_threshold);
      sum_rest_file.Add(Blocks(rest_s.channel_sum, rest_s.valid, rest_file.labels), sum_threshold);
      std::printf(
          "gesture %d calib half %d: channels %d,%d  p threshold %.3f  eval blocks:", gesture, fold,
          cal.config.biceps_channel, cal.config.triceps_channel, p_threshold);
      for (const Block& b : eval_p) std::printf(" %s%.2f", b.active ? "A" : "r", b.mean);
      std::printf("\n");
    }
  }
  std::printf(
      "p (two most active channels): %d/%d gesture-file blocks right = %.3f; "
      "rest file %d/%d = %.3f; worst active/rest block ratio %.2f\n",
      p_gesture.right, p_gesture.total, p_gesture.Fraction(), p_rest_file.right, p_rest_file.total,
      p_rest_file.Fraction(), p_gesture.worst_ratio);
  std::printf(
      "channel sum (all 8):          %d/%d gesture-file blocks right = %.3f; "
      "rest file %d/%d = %.3f; worst active/rest block ratio %.2f\n",
      sum_gesture.right, sum_gesture.total, sum_gesture.Fraction(), sum_rest_file.right,
      sum_rest_file.total, sum_rest_file.Fraction(), sum_gesture.worst_ratio);
  EXPECT_EQ(p_gesture.total, 7 * 2 * 6);  // 7 files x 2 folds x six 5 s blocks per half
  // Floors: set just below what this pipeline measured (see docs/emg.md).
  EXPECT_GE(p_gesture.Fraction(), 0.98);    // measured 84/84
  EXPECT_GE(p_rest_file.Fraction(), 0.98);  // measured 168/168
  EXPECT_GE(sum_gesture.Fraction(), 0.8);   // measured 72/84 = 0.857
  EXPECT_GE(p_gesture.worst_ratio, 2.5);    // measured 2.83
}

struct ScaledRun {
  std::vector<CoactivationResult> results;
  ChannelValues mvc;
};

// Calibrates (MVC of every channel over its gesture samples) and runs the processor, in double.
ScaledRun RunScaled(const MyoRecording& rec, double scale, bool round_to_int8) {
  std::vector<ChannelValues> samples(rec.samples.size());
  for (std::size_t i = 0; i < rec.samples.size(); ++i)
    for (std::size_t c = 0; c < kMyoChannels; ++c) {
      const double v = scale * rec.samples[i][c];
      samples[i][c] = round_to_int8 ? std::clamp(std::round(v), -128.0, 127.0) : v;
    }
  ScaledRun run;
  CoactivationConfig config;
  config.biceps_channel = 7;  // the fist file's two most active channels
  config.triceps_channel = 0;
  // MVC = the mean envelope over the contraction (emg/calibration.hpp: a recording that is not
  // all contraction is cut to it first): here the gesture-labelled samples, filtered in place.
  const std::vector<ChannelValues> env = ComputeEnvelopes(samples, config.envelope);
  std::size_t active = 0;
  run.mvc = {};
  for (std::size_t i = 0; i < env.size(); ++i) {
    if (rec.labels[i] == 0) continue;
    ++active;
    for (std::size_t c = 0; c < kMyoChannels; ++c) run.mvc[c] += env[i][c];
  }
  for (double& v : run.mvc) v /= static_cast<double>(active);
  config.mvc_biceps = run.mvc[7];
  config.mvc_triceps = run.mvc[0];
  CoactivationProcessor proc(config);
  for (std::size_t i = 0; i < samples.size(); ++i)
    run.results.push_back(proc.Step(samples[i], static_cast<std::int64_t>(i) * kPeriodNs));
  return run;
}

struct Difference {
  double max_envelope = 0, max_p = 0, rms_p = 0;
};

Difference Compare(const ScaledRun& a, const ScaledRun& b) {
  Difference d;
  double sum_sq = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.results.size(); ++i) {
    const CoactivationResult &x = a.results[i], &y = b.results[i];
    EXPECT_EQ(x.valid, y.valid) << i;
    if (!x.valid || !y.valid) continue;
    d.max_envelope = std::max({d.max_envelope, std::abs(x.envelope_biceps - y.envelope_biceps),
                               std::abs(x.envelope_triceps - y.envelope_triceps)});
    d.max_p = std::max(d.max_p, std::abs(x.p - y.p));
    sum_sq += (x.p - y.p) * (x.p - y.p);
    ++n;
  }
  d.rms_p = std::sqrt(sum_sq / static_cast<double>(n));
  return d;
}

// The chain (high-pass, |.|, low-pass, divide by an MVC computed by the same chain) is
// positively homogeneous, so scaling the raw signal must leave E_B, E_T and p unchanged.
TEST(EmgRecordings, NormalisedOutputIsScaleInvariant) {
  const MyoRecording rec = ReadMyoReadings(kDir + "7.txt");
  const ScaledRun reference = RunScaled(rec, 1.0, false);
  for (double scale : {0.5, 3.0}) {
    const ScaledRun scaled = RunScaled(rec, scale, false);
    const Difference d = Compare(reference, scaled);
    // In double only round-off differs (p is O(1)).
    EXPECT_LT(d.max_envelope, 1e-12) << scale;
    EXPECT_LT(d.max_p, 1e-12) << scale;
    EXPECT_NEAR(scaled.mvc[7], scale * reference.mvc[7], 1e-12 * reference.mvc[7]);
  }
  // x0.5 rounded back to int8 counts: the rounding (quantisation noise of +-0.5 count on a
  // signal of a few counts at rest) changes the envelopes a little; measured max |dp| and RMS.
  const ScaledRun halved = RunScaled(rec, 0.5, true);
  const Difference d = Compare(reference, halved);
  double max_p = 0;
  for (const auto& r : reference.results)
    if (r.valid) max_p = std::max(max_p, r.p);
  std::printf("x0.5 rounded to int8: max |dE| %.4f, max |dp| %.4f, rms dp %.4f (max p %.2f)\n",
              d.max_envelope, d.max_p, d.rms_p, max_p);
  // Tolerances relative to the p range (the MVC, now the mean envelope of the gestures, sets
  // its scale): measured max |dp| 2.3 % and RMS 0.64 % of max p; limits 3 % and 1 %.
  EXPECT_LT(d.max_p, 0.03 * max_p);
  EXPECT_LT(d.rms_p, 0.01 * max_p);
  // Control: without re-calibrating the MVC, halving the signal halves p (so the test can fail).
  ScaledRun uncalibrated = RunScaled(rec, 0.5, false);
  {
    CoactivationConfig config;
    config.biceps_channel = 7;
    config.triceps_channel = 0;
    config.mvc_biceps = reference.mvc[7];
    config.mvc_triceps = reference.mvc[0];
    CoactivationProcessor proc(config);
    for (std::size_t i = 0; i < rec.samples.size(); ++i) {
      std::array<double, kMyoChannels> s;
      for (std::size_t c = 0; c < kMyoChannels; ++c) s[c] = 0.5 * rec.samples[i][c];
      uncalibrated.results[i] = proc.Step(s, static_cast<std::int64_t>(i) * kPeriodNs);
    }
  }
  EXPECT_GT(Compare(reference, uncalibrated).max_p, 0.2);
}

}  // namespace
}  // namespace tonus::emg
