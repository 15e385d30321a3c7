// End to end through Fast DDS (leased domains): tonus-myo-emulator --bled112 streams a
// synthesized session, tonus-myo --backend bled112 connects through the pseudo-terminal, and
// an in-process subscriber checks every sample the emulator sent (its --sent-log) against what
// arrived: same values (EMG exact, IMU as the Myo's int16 quantisation of the CSV text,
// computed here independently), stamps within one sample period of the emulated sensor time,
// seq and stamps strictly increasing (no duplicate, no reordering), and lost stretches (link
// drop, stall, malformed packet) visible as seq jumps of the right size. rt/tonus/myo/status
// is counted against the same samples: per armband, its last (exiting) status holds the
// numbers of samples that arrived and of the seq jumps, battery, RSSI and link state as the
// emulator set them, reconnects and connection failures as the faults caused them.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"
#include "replay/test_support.hpp"

namespace tonus {
namespace {

using namespace std::chrono_literals;
using replay::testing::Child;
using replay::testing::CsvRows;
using replay::testing::FindFile;
using replay::testing::TempDir;

const std::string kBin = TONUS_BIN_DIR;

dds::DdsConfig TestConfig(int domain) {
  dds::DdsConfig c;
  c.domain_id = domain;
  c.profiles_xml = TONUS_PROFILES_XML;
  c.participant_profile = dds::kParticipantShm;
  c.participant_name = "tonus_acquisition_test";
  return c;
}

struct Sent {
  std::string kind;
  int band = 0;
  std::size_t row = 0;
  uint64_t loop = 0;
  int64_t sensor_ns = 0;
  int64_t sent_ns = 0;  // when the emulator wrote it
};
std::vector<Sent> ReadSentLog(const std::string& path) {
  std::vector<Sent> out;
  for (const auto& r : CsvRows(path))
    out.push_back({r.at(0), std::stoi(r.at(1)), std::stoul(r.at(2)), std::stoull(r.at(3)),
                   std::stoll(r.at(4)), std::stoll(r.at(5))});
  return out;
}

double Q(double v, double scale) { return std::round(v * scale) / scale; }

class AcquisitionDds : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::make_unique<TempDir>(
        std::string("myo_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    session_ = *dir_ / "session";
    replay::testing::SynthesizeSmall(session_, 5);
    for (int b = 0; b < 2; ++b) {
      const std::string d = session_ + (b == 0 ? "/upper_arm" : "/forearm");
      emg_[b] = CsvRows(FindFile(d, "emg"));
      q_[b] = CsvRows(FindFile(d, "orientation"));
      a_[b] = CsvRows(FindFile(d, "accelerometer"));
      g_[b] = CsvRows(FindFile(d, "gyro"));
    }
  }

  // Runs emulator + tonus-myo, collects until the emulator exited and everything it sent
  // arrived (or 5 s after its exit), then stops tonus-myo with SIGINT.
  void RunSession(const std::vector<std::string>& emulator_extra,
                  const std::vector<std::string>& myo_extra) {
    const int domain = dds::TestDomain(0);
    dds::FastDdsTransport transport(TestConfig(domain));
    dds::EndpointOptions o;
    o.profile = dds::kProfileReplayLossless;
    o.overflow = dds::Overflow::kBackpressure;
    o.queue_capacity = 1024;
    auto emg_sub = transport.CreateSubscriber<msg::EmgSample>(o);
    auto imu_sub = transport.CreateSubscriber<msg::ImuSample>(o);
    dds::EndpointOptions so;  // tonus_myo_status, as tonus-myo publishes it
    so.queue_capacity = 1024;
    auto status_sub = transport.CreateSubscriber<msg::MyoStatus>(so);
    const std::string link = *dir_ / "dongle";
    std::vector<std::string> em = {kBin + "/tonus-myo-emulator",
                                   "--bled112",
                                   "--link",
                                   link,
                                   "--myo-upper",
                                   session_ + "/upper_arm",
                                   "--sent-log",
                                   *dir_ / "sent.csv",
                                   "--wait-timeout",
                                   "30"};
    em.insert(em.end(), emulator_extra.begin(), emulator_extra.end());
    Child emulator(em, *dir_ / "emu.out", *dir_ / "emu.err");
    std::vector<std::string> my = {
        kBin + "/tonus-myo",    "--backend",  "bled112",     "--port", link, "--domain",
        std::to_string(domain), "--lossless", "--log-level", "warn"};
    my.insert(my.end(), myo_extra.begin(), myo_extra.end());
    Child myo(my, *dir_ / "myo.out", *dir_ / "myo.err");
    ASSERT_TRUE(emulator.started() && myo.started());
    const auto drain = [&] {
      emg_sub->Drain([&](const msg::EmgSample& m) { emg.push_back(m); });
      imu_sub->Drain([&](const msg::ImuSample& m) { imu.push_back(m); });
      status_sub->Drain([&](const msg::MyoStatus& m) { status.push_back(m); });
    };
    const auto end = std::chrono::steady_clock::now() + 60s;
    std::chrono::steady_clock::time_point exited{};
    while (std::chrono::steady_clock::now() < end) {
      transport.activity().WaitFor(20ms);
      drain();
      if (!emulator.Poll()) continue;
      if (exited == std::chrono::steady_clock::time_point{}) {
        exited = std::chrono::steady_clock::now();
        sent = ReadSentLog(*dir_ / "sent.csv");
        // The burst model delays a notification by < 15 ms after its last sample; beyond
        // that the emulator itself was descheduled (a host loaded beyond its cores).
        for (const auto& x : sent)
          emulator_late_ms = std::max(emulator_late_ms,
                                      static_cast<double>(x.sent_ns - x.sensor_ns) * 1e-6 - 15.0);
      }
      if (emg.size() + imu.size() >= sent.size() || std::chrono::steady_clock::now() - exited > 5s)
        break;
    }
    myo.Signal(SIGINT);
    myo_code = myo.Wait(20s);
    // The exiting statuses were written before tonus-myo exited; reliable delivery may still
    // be under way: wait (bounded) until both armbands' last status is here.
    const auto status_end = std::chrono::steady_clock::now() + 5s;
    while (std::chrono::steady_clock::now() < status_end && LastStatus(0) == nullptr) {
      transport.activity().WaitFor(20ms);
      drain();
    }
    drain();
    emulator_code = emulator.exit_code();
    emulator_err = emulator.err();
    myo_out = myo.out();
    myo_err = myo.err();
  }

  // Checks one armband's stream against the sent log; returns the seq jumps (lost samples as
  // tonus-myo counted them) and *true_lost = samples lost between the first and last sent.
  template <class Msg>
  void Check(const std::string& kind, int band, const std::vector<Msg>& got, int64_t period_ns,
             std::size_t rows, uint64_t* seq_jumps, uint64_t* true_lost) {
    std::vector<Sent> want;
    for (const auto& s : sent)
      if (s.kind == kind && s.band == band) want.push_back(s);
    std::vector<Msg> mine;
    for (const auto& m : got)
      if (m.armband == band) mine.push_back(m);
    ASSERT_FALSE(want.empty()) << kind << " band " << band;
    ASSERT_EQ(mine.size(), want.size())
        << kind << " band " << band << ": every sent sample arrives";
    *seq_jumps = 0;
    *true_lost = 0;
    std::size_t outside = 0;
    double worst = 0;
    for (std::size_t i = 0; i < mine.size(); ++i) {
      const Msg& m = mine[i];
      const Sent& s = want[i];
      ASSERT_EQ(m.stamp_ns, m.source_stamp_ns);
      const double err = std::abs(static_cast<double>(m.stamp_ns - s.sensor_ns));
      if (err >= static_cast<double>(period_ns)) ++outside;
      worst = std::max(worst, err);
      ExpectValues(m, band, s.row);
      if (i == 0) continue;
      ASSERT_GT(m.seq, mine[i - 1].seq) << kind << " band " << band << " sample " << i;
      ASSERT_GT(m.stamp_ns, mine[i - 1].stamp_ns) << kind << " band " << band << " sample " << i;
      *seq_jumps += m.seq - mine[i - 1].seq - 1;
      const uint64_t ti = s.loop * rows + s.row, tp = want[i - 1].loop * rows + want[i - 1].row;
      *true_lost += ti - tp - 1;
    }
    // Stamps within one sample period of the emulated sensor time. On a host loaded far beyond
    // its cores (builds beside the test) the reader itself can be late by more than the hold
    // for a whole stretch; up to 1 % of the samples may then be off by more than a period,
    // none by more than 100 ms (docs/acquisition.md, "Limits").
    // When the emulator itself ran late (its sent_ns beyond the burst model), the sensor
    // time it logged is not what a sensor would have done: stamps are then only reported.
    if (Overloaded()) {
      std::printf(
          "%s band %d: emulator late by up to %.1f ms (host overloaded): %zu of %zu "
          "stamps off by a period or more, worst %.1f ms (not checked)\n",
          kind.c_str(), band, emulator_late_ms, outside, mine.size(), worst * 1e-6);
      return;
    }
    EXPECT_LE(outside, mine.size() / 100)
        << kind << " band " << band << ": " << outside << " of " << mine.size()
        << " stamps off by a period or more (worst " << worst * 1e-6 << " ms)";
    EXPECT_LT(worst, 100e6) << kind << " band " << band;
  }
  // The last status of `band` (the one sent on exit), nullptr when it did not arrive.
  const msg::MyoStatus* LastStatus(int band) const {
    for (auto it = status.rbegin(); it != status.rend(); ++it)
      if (it->armband == band && it->exiting) return &*it;
    return nullptr;
  }
  // Per armband: seq 0, 1, 2, ... without repeats, one exiting status last, its counts equal
  // to what arrived on the data topics.
  void CheckStatus(int band, const std::string& address, int battery, int rssi) {
    std::vector<msg::MyoStatus> mine;
    for (const auto& m : status)
      if (m.armband == band) mine.push_back(m);
    ASSERT_GE(mine.size(), 2u) << "band " << band << ": a status each second and one on exit";
    for (std::size_t i = 0; i < mine.size(); ++i) {
      ASSERT_EQ(mine[i].seq, i) << "band " << band;
      ASSERT_EQ(mine[i].exiting, i + 1 == mine.size()) << "band " << band << " status " << i;
      EXPECT_EQ(mine[i].address.View(), address);
      EXPECT_EQ(mine[i].stamp_ns, mine[i].source_stamp_ns);
      if (i > 0) {
        EXPECT_GE(mine[i].emg_samples, mine[i - 1].emg_samples);
        EXPECT_GE(mine[i].stamp_ns, mine[i - 1].stamp_ns);
      }
    }
    const msg::MyoStatus& last = mine.back();
    uint64_t n_emg = 0, n_imu = 0, emg_jumps = 0, imu_jumps = 0;
    const msg::EmgSample* pe = nullptr;
    for (const auto& m : emg) {
      if (m.armband != band) continue;
      if (pe != nullptr) emg_jumps += m.seq - pe->seq - 1;
      pe = &m;
      ++n_emg;
    }
    const msg::ImuSample* pi = nullptr;
    for (const auto& m : imu) {
      if (m.armband != band) continue;
      if (pi != nullptr) imu_jumps += m.seq - pi->seq - 1;
      pi = &m;
      ++n_imu;
    }
    EXPECT_EQ(last.emg_samples, n_emg) << "band " << band;
    EXPECT_EQ(last.imu_samples, n_imu) << "band " << band;
    EXPECT_EQ(last.emg_missing, emg_jumps) << "band " << band;
    EXPECT_EQ(last.imu_missing, imu_jumps) << "band " << band;
    EXPECT_EQ(last.battery, battery) << "band " << band;
    if (n_emg > 0) {
      EXPECT_EQ(last.rssi, rssi) << "band " << band;  // read once a second while streaming
      // The exiting status says down (the emulator had gone, or tonus-myo disconnected): one
      // before it said streaming.
      bool streaming = false;
      for (const auto& m : mine)
        streaming = streaming || m.link == static_cast<uint8_t>(msg::MyoLink::kStreaming);
      EXPECT_TRUE(streaming) << "band " << band;
      EXPECT_NEAR(last.emg_rate_hz, 200.0, 1.0) << "band " << band;
      EXPECT_NEAR(last.imu_rate_hz, 50.0, 0.5) << "band " << band;
    }
  }

  void ExpectValues(const msg::EmgSample& m, int band, std::size_t row) {
    for (int c = 0; c < 8; ++c)
      ASSERT_EQ(m.emg[c], std::stoi(emg_[band].at(row).at(c + 1))) << "row " << row;
  }
  void ExpectValues(const msg::ImuSample& m, int band, std::size_t row) {
    for (int k = 0; k < 4; ++k)
      ASSERT_NEAR(m.orientation[k], Q(std::stod(q_[band].at(row).at(k + 1)), 16384), 1e-12);
    for (int k = 0; k < 3; ++k) {
      ASSERT_NEAR(m.accel[k], Q(std::stod(a_[band].at(row).at(k + 1)), 2048) * 9.80665, 1e-9);
      ASSERT_NEAR(m.gyro[k], Q(std::stod(g_[band].at(row).at(k + 1)), 16) * M_PI / 180, 1e-9);
    }
  }

  std::unique_ptr<TempDir> dir_;
  std::string session_;
  std::vector<std::vector<std::string>> emg_[2], q_[2], a_[2], g_[2];
  std::vector<msg::EmgSample> emg;
  std::vector<msg::ImuSample> imu;
  std::vector<msg::MyoStatus> status;
  std::vector<Sent> sent;
  int myo_code = -1, emulator_code = -1;
  double emulator_late_ms = 0;  // worst emulator lateness beyond its burst model
  bool Overloaded() const { return emulator_late_ms > 5.0; }
  std::string emulator_err, myo_out, myo_err;
};

TEST_F(AcquisitionDds, OneArmbandTwoLoopsAndItsCsv) {
  RunSession({"--loops", "2"}, {"--forearm", "none", "--csv", *dir_ / "csv"});
  ASSERT_EQ(emulator_code, 0) << emulator_err;
  ASSERT_EQ(myo_code, 0) << myo_err;
  uint64_t jumps = 0, lost = 0;
  Check("emg", 0, emg, 5'000'000, emg_[0].size() / 2 * 2, &jumps, &lost);
  EXPECT_EQ(lost, 0u);
  if (!Overloaded()) {  // a long host stall looks like a loss
    EXPECT_EQ(jumps, 0u);
  }
  Check("imu", 0, imu, 20'000'000, q_[0].size(), &jumps, &lost);
  if (!Overloaded()) {
    EXPECT_EQ(jumps, lost);
  }
  // --csv holds exactly what was published (stamps rounded to whole us by the CSV format).
  const auto rows = CsvRows(FindFile(*dir_ / "csv/upper_arm", "emg"));
  ASSERT_EQ(rows.size(), emg.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(std::stoll(rows[i][0]), (emg[i].stamp_ns + 500) / 1000) << i;
    for (int c = 0; c < 8; ++c) ASSERT_EQ(std::stoi(rows[i][c + 1]), emg[i].emg[c]);
  }
  EXPECT_EQ(CsvRows(FindFile(*dir_ / "csv/upper_arm", "orientation")).size(), imu.size());
  CheckStatus(0, "C0:FF:EE:00:00:01", 87, -52);
  for (const auto& m : status) EXPECT_EQ(m.armband, 0) << "no forearm configured";
  ASSERT_NE(LastStatus(0), nullptr);
  EXPECT_EQ(LastStatus(0)->reconnects, 0u);
  EXPECT_EQ(LastStatus(0)->malformed, 0u);
}

TEST_F(AcquisitionDds, TwoArmbandsThroughDropStallMalformedAndGarbage) {
  RunSession({"--myo-forearm", session_ + "/forearm", "--faults",
              "malformed@0.6:upper,garbage@0.9,drop@1.2+0.6:forearm,stall@2.0+0.3:upper"},
             {});
  ASSERT_EQ(emulator_code, 0) << emulator_err;
  ASSERT_EQ(myo_code, 0) << myo_err;
  uint64_t jumps = 0, lost = 0;
  // Upper arm: the malformed notification (2 samples) and the 0.3 s stall (60 samples).
  Check("emg", 0, emg, 5'000'000, emg_[0].size() / 2 * 2, &jumps, &lost);
  EXPECT_GE(lost, 62u);
  if (!Overloaded()) {
    EXPECT_NEAR(static_cast<double>(jumps), static_cast<double>(lost), 4.0);
  }
  Check("imu", 0, imu, 20'000'000, q_[0].size(), &jumps, &lost);
  if (!Overloaded()) {
    EXPECT_NEAR(static_cast<double>(jumps), static_cast<double>(lost), 1.0);
  }
  // Forearm: the link drop (0.6 s + reconnection).
  Check("emg", 1, emg, 5'000'000, emg_[1].size() / 2 * 2, &jumps, &lost);
  EXPECT_GE(lost, 120u);
  if (!Overloaded()) {
    EXPECT_NEAR(static_cast<double>(jumps), static_cast<double>(lost), 4.0);
  }
  Check("imu", 1, imu, 20'000'000, q_[1].size(), &jumps, &lost);
  if (!Overloaded()) {
    EXPECT_NEAR(static_cast<double>(jumps), static_cast<double>(lost), 1.0);
  }
  // The status topic reports the faults: the malformed packet, the stall as a gap, the
  // forearm's reconnection.
  CheckStatus(0, "C0:FF:EE:00:00:01", 87, -52);
  CheckStatus(1, "C0:FF:EE:00:00:02", 64, -61);
  ASSERT_NE(LastStatus(0), nullptr);
  ASSERT_NE(LastStatus(1), nullptr);
  EXPECT_EQ(LastStatus(0)->malformed, 1u);
  EXPECT_EQ(LastStatus(0)->reconnects, 0u);
  EXPECT_GE(LastStatus(0)->gaps, 1u);
  EXPECT_EQ(LastStatus(1)->malformed, 0u);
  EXPECT_EQ(LastStatus(1)->reconnects, 1u);
  // The forearm was seen down (or reconnecting) in between.
  bool forearm_was_down = false;
  for (const auto& m : status)
    if (m.armband == 1 && m.seq > 0 && !m.exiting &&
        m.link != static_cast<uint8_t>(msg::MyoLink::kStreaming))
      forearm_was_down = true;
  // Reported, not asserted: with a status each second a 0.6 s drop may fall between two.
  std::printf("forearm seen down in a status: %s\n", forearm_was_down ? "yes" : "no");
}

// A device at the forearm's address whose GATT table is not a Myo's (another base UUID):
// tonus-myo refuses it, retries with backoff, reports it down with its failed attempts, and
// the upper arm streams on unaffected.
TEST_F(AcquisitionDds, WrongUuidsAreRefusedAndReported) {
  RunSession({"--myo-forearm", session_ + "/forearm", "--faults", "wronguuid:forearm"}, {});
  ASSERT_EQ(emulator_code, 0) << emulator_err;
  ASSERT_EQ(myo_code, 0) << myo_err;
  uint64_t jumps = 0, lost = 0;
  Check("emg", 0, emg, 5'000'000, emg_[0].size() / 2 * 2, &jumps, &lost);
  EXPECT_EQ(lost, 0u);
  for (const auto& s : sent) EXPECT_EQ(s.band, 0) << "the forearm never streams";
  for (const auto& m : emg) ASSERT_EQ(m.armband, 0);
  for (const auto& m : imu) ASSERT_EQ(m.armband, 0);
  CheckStatus(0, "C0:FF:EE:00:00:01", 87, -52);
  CheckStatus(1, "C0:FF:EE:00:00:02", -1, 0);
  const msg::MyoStatus* fore = LastStatus(1);
  ASSERT_NE(fore, nullptr);
  EXPECT_NE(fore->link, static_cast<uint8_t>(msg::MyoLink::kStreaming));
  EXPECT_GE(fore->connect_failures, 2u) << "refused, then retried with backoff";
  EXPECT_EQ(fore->emg_samples, 0u);
  EXPECT_EQ(LastStatus(0)->connect_failures, 0u);
}

TEST_F(AcquisitionDds, BadInputsExitOneNamingTheValue) {
  Child bad_addr(
      {kBin + "/tonus-myo", "--port", *dir_ / "nothing", "--upper", "C0:FF:EE", "--duration", "1"},
      *dir_ / "a.out", *dir_ / "a.err");
  EXPECT_EQ(bad_addr.Wait(20s), 1);
  EXPECT_NE(bad_addr.err().find("C0:FF:EE"), std::string::npos) << bad_addr.err();
  Child bad_fault({kBin + "/tonus-myo-emulator", "--bled112", "--link", *dir_ / "l", "--myo-upper",
                   session_ + "/upper_arm", "--faults", "explode@1"},
                  *dir_ / "b.out", *dir_ / "b.err");
  EXPECT_EQ(bad_fault.Wait(20s), 1);
  EXPECT_NE(bad_fault.err().find("explode"), std::string::npos) << bad_fault.err();
  std::ofstream(*dir_ / "m.yaml") << "bled112:\n  rssi_period_s: -2\n";
  Child bad_rssi({kBin + "/tonus-myo", "--port", *dir_ / "nothing", "--config", *dir_ / "m.yaml"},
                 *dir_ / "c.out", *dir_ / "c.err");
  EXPECT_EQ(bad_rssi.Wait(20s), 1);
  EXPECT_NE(bad_rssi.err().find("rssi_period_s = -2"), std::string::npos) << bad_rssi.err();
}

}  // namespace
}  // namespace tonus
