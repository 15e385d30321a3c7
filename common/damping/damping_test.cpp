// Tests of the damping lookup table: lookup semantics against independent formulas, YAML round
// trip, the builder's averaging, and the synthetic default table against its known truth.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "damping/builder.hpp"
#include "damping/table.hpp"

namespace tonus::damping {
namespace {

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "damping_" + std::to_string(::getpid()) + "_" + name;
}

Eigen::Matrix3d SomeD(double scale, double coupling) {
  Eigen::Matrix3d d;
  d << 10.0 * scale, coupling, 0.0, coupling, 7.0 * scale, 0.5, 0.0, 0.5, 9.0 * scale;
  return d;
}

// Three hand positions x three levels, each D distinct.
DampingTable SmallTable() {
  DampingTable t;
  t.metadata["source"] = "unit test";
  t.m = Eigen::Vector3d(1.0, 1.2, 1.5).asDiagonal();
  const Eigen::Vector3d p[3] = {{0.0, 0.2, 0.0}, {0.1, 0.2, 0.0}, {0.0, 0.3, 0.0}};
  for (int level = 0; level < 3; ++level)
    for (int i = 0; i < 3; ++i) {
      DampingEntry e;
      e.hand_position_m = p[i];
      e.has_q = true;
      e.q_rad = JointVector::Constant(0.1 * i + 0.01 * level);
      e.q_rad[0] = 0.3 * i;
      e.level = level;
      e.d = SomeD(1.0 + level + 0.1 * i, 1.0 + i);
      t.entries.push_back(e);
    }
  return t;
}

TEST(DampingLookup, ExactlyAtAnEntryReturnsIt) {
  const DampingTable t = SmallTable();
  const DampingLookup lookup(t, LookupOptions{});
  DampingLookupResult r;
  for (const auto& e : t.entries) {
    lookup.LookupHand(e.hand_position_m, e.level, &r);
    ASSERT_TRUE(r.valid) << LookupStatusText(r.status);
    EXPECT_TRUE(r.exact);
    EXPECT_FALSE(r.extrapolated);
    EXPECT_EQ((r.d - e.d).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((r.m - t.m).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(DampingLookup, BetweenEntriesIsTheInverseDistanceConvexCombination) {
  const DampingTable t = SmallTable();
  LookupOptions o;
  o.k = 2;
  const DampingLookup two(t, o);
  DampingLookupResult r;
  // Midpoint of entries 0 and 1 (level 0): equal weights.
  two.LookupHand(Eigen::Vector3d(0.05, 0.2, 0.0), 0, &r);
  ASSERT_TRUE(r.valid);
  EXPECT_FALSE(r.exact);
  EXPECT_FALSE(r.extrapolated);
  EXPECT_EQ(r.n_used, 2);
  EXPECT_LT((r.d - 0.5 * (t.entries[0].d + t.entries[1].d)).cwiseAbs().maxCoeff(), 1e-12);
  // k = 3 at an off-centre point: compare with the IDW formula written out here.
  const DampingLookup three(t, LookupOptions{});
  const Eigen::Vector3d q(0.03, 0.23, 0.01);
  three.LookupHand(q, 1, &r);
  ASSERT_TRUE(r.valid);
  Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
  double total = 0.0;
  for (int i = 3; i < 6; ++i) {
    const double w = 1.0 / std::pow((t.entries[i].hand_position_m - q).norm(), 2.0);
    expected += w * t.entries[i].d;
    total += w;
  }
  expected /= total;
  EXPECT_LT((r.d - expected).cwiseAbs().maxCoeff(), 1e-12);
  double wsum = 0.0;
  for (int i = 0; i < r.n_used; ++i) {
    EXPECT_GE(r.weight[i], 0.0);
    wsum += r.weight[i];
  }
  EXPECT_NEAR(wsum, 1.0, 1e-15);
  // Each entry of a convex combination lies between the extremes of the blended entries.
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      double lo = 1e9, hi = -1e9;
      for (int i = 3; i < 6; ++i) {
        lo = std::min(lo, t.entries[i].d(a, b));
        hi = std::max(hi, t.entries[i].d(a, b));
      }
      EXPECT_GE(r.d(a, b), lo - 1e-12);
      EXPECT_LE(r.d(a, b), hi + 1e-12);
    }
}

TEST(DampingLookup, OutsideTheCalibratedRegionGivesNearestFlagged) {
  const DampingTable t = SmallTable();
  const DampingLookup lookup(t, LookupOptions{});  // radius 0.1 m
  DampingLookupResult r;
  lookup.LookupHand(Eigen::Vector3d(0.0, 0.6, 0.0), 2, &r);  // 0.3 m beyond entry (0, 0.3, 0)
  ASSERT_TRUE(r.valid);
  EXPECT_TRUE(r.extrapolated);
  EXPECT_EQ(r.n_used, 1);
  EXPECT_EQ(r.used[0], 8);  // level 2, position index 2
  EXPECT_EQ((r.d - t.entries[8].d).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NEAR(r.nearest_distance, 0.3, 1e-12);
  // Just inside the radius: blended, not flagged.
  lookup.LookupHand(Eigen::Vector3d(0.0, 0.39, 0.0), 2, &r);
  EXPECT_FALSE(r.extrapolated);
  EXPECT_GT(r.n_used, 1);
}

TEST(DampingLookup, BadQueriesReturnStatusWithoutThrowing) {
  const DampingLookup lookup(SmallTable(), LookupOptions{});
  DampingLookupResult r;
  lookup.LookupHand(Eigen::Vector3d(0.0, 0.2, 0.0), 3, &r);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.status, LookupStatus::kInvalidLevel);
  lookup.LookupHand(Eigen::Vector3d(NAN, 0.2, 0.0), 0, &r);
  EXPECT_EQ(r.status, LookupStatus::kNonFiniteQuery);
  lookup.LookupJoints(JointVector::Zero(), 0, &r);
  EXPECT_EQ(r.status, LookupStatus::kWrongSpace);
  EXPECT_EQ(r.d.cwiseAbs().maxCoeff(), 0.0);
}

TEST(DampingLookup, JointSpaceUsesJointDistance) {
  DampingTable t = SmallTable();
  LookupOptions o;
  o.space = LookupSpace::kJoint;
  o.radius = 0.5;
  const DampingLookup lookup(t, o);
  DampingLookupResult r;
  lookup.LookupJoints(t.entries[4].q_rad, 1, &r);
  ASSERT_TRUE(r.valid);
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.used[0], 4);
  t.entries[2].has_q = false;
  EXPECT_THROW(DampingLookup(t, o), std::invalid_argument);
}

TEST(DampingLookup, OptionsAndTableValidation) {
  LookupOptions o;
  std::string why;
  o.k = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("lookup.k = 0"), std::string::npos) << why;
  DampingTable t = SmallTable();
  t.metadata.clear();
  EXPECT_FALSE(ValidateTable(t, &why));
  EXPECT_NE(why.find("source"), std::string::npos);
  t = SmallTable();
  t.entries.push_back(t.entries[0]);
  EXPECT_FALSE(ValidateTable(t, &why));
  EXPECT_NE(why.find("duplicates"), std::string::npos) << why;
  t = SmallTable();
  t.entries.resize(6);  // no high level
  EXPECT_THROW(DampingLookup(t, LookupOptions{}), std::invalid_argument);
}

TEST(DampingTableYaml, RoundTripIsExact) {
  DampingTable t = SmallTable();
  t.entries[1].has_q = false;
  t.entries[2].n_trials = 3;
  t.entries[2].d_spread = Eigen::Matrix3d::Constant(0.25);
  t.metadata["generator"] = "a: b, with punctuation: #1";
  const std::string path = TempPath("table.yaml");
  WriteDampingTable(path, t);
  const DampingTable back = ReadDampingTable(path);
  EXPECT_EQ(back.metadata, t.metadata);
  EXPECT_EQ((back.m - t.m).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_EQ(back.entries.size(), t.entries.size());
  for (std::size_t i = 0; i < t.entries.size(); ++i) {
    const auto &a = t.entries[i], &b = back.entries[i];
    EXPECT_EQ(a.level, b.level);
    EXPECT_EQ(a.has_q, b.has_q);
    EXPECT_EQ(a.n_trials, b.n_trials);
    EXPECT_EQ((a.hand_position_m - b.hand_position_m).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((a.d - b.d).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((a.d_spread - b.d_spread).cwiseAbs().maxCoeff(), 0.0);
    if (a.has_q) {
      EXPECT_EQ((a.q_rad - b.q_rad).cwiseAbs().maxCoeff(), 0.0);
    }
  }
  // A malformed file is refused with the entry named.
  const std::string bad = TempPath("bad.yaml");
  std::ofstream(bad)
      << "format: tonus-damping-table\nmetadata: {source: x}\nM_H: [1,0,0,0,1,0,0,0,1]\n"
         "entries:\n  - {hand_position_m: [0, 0.2], level: 0, D_H: [1,0,0,0,1,0,0,0,1]}\n";
  try {
    ReadDampingTable(bad);
    FAIL() << "expected runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("entries[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("hand_position_m"), std::string::npos) << e.what();
  }
}

TEST(DampingBuilder, AveragesRepeatedTrialsAndReportsSpread) {
  std::vector<IdentifiedTrial> trials;
  const Eigen::Vector3d p0(0.0, 0.3, 0.0), p1(0.1, 0.3, 0.0);
  const double offsets[3] = {-1.0, 0.5, 2.0};  // repeats of cell (p0, low): D = base + o I
  for (double o : offsets) {
    IdentifiedTrial t;
    t.hand_position_m = p0 + Eigen::Vector3d(0.001 * o, 0.0, 0.0);  // within 1 cm: same cell
    t.level = 0;
    t.result.damping = SomeD(1.0, 1.0) + o * Eigen::Matrix3d::Identity();
    t.result.inertia = (1.0 + 0.01 * o) * Eigen::Matrix3d::Identity();
    trials.push_back(t);
  }
  for (int level = 0; level < 3; ++level) {
    IdentifiedTrial t;
    t.hand_position_m = p1;
    t.level = level;
    t.result.damping = SomeD(1.0 + level, 0.0);
    t.result.inertia = Eigen::Matrix3d::Identity();
    trials.push_back(t);
  }
  for (int level = 1; level < 3; ++level) {
    IdentifiedTrial t;
    t.hand_position_m = p0;
    t.level = level;
    t.result.damping = SomeD(2.0 + level, 0.0);
    t.result.inertia = Eigen::Matrix3d::Identity();
    trials.push_back(t);
  }
  const BuildResult b = BuildDampingTable(trials, {{"source", "unit test"}});
  EXPECT_EQ(b.summary.n_trials, 8);
  EXPECT_EQ(b.summary.n_cells, 6);
  const DampingEntry& cell = b.table.entries[0];
  EXPECT_EQ(cell.n_trials, 3);
  const double mean_o = (offsets[0] + offsets[1] + offsets[2]) / 3.0;
  EXPECT_LT(
      (cell.d - (SomeD(1.0, 1.0) + mean_o * Eigen::Matrix3d::Identity())).cwiseAbs().maxCoeff(),
      1e-12);
  double var = 0.0;
  for (double o : offsets) var += (o - mean_o) * (o - mean_o);
  const double std_o = std::sqrt(var / 2.0);  // sample std (n - 1)
  EXPECT_NEAR(cell.d_spread(0, 0), std_o, 1e-12);
  EXPECT_NEAR(cell.d_spread(0, 1), 0.0, 1e-6);
  ASSERT_EQ(b.summary.spreads.size(), 1u);
  EXPECT_NEAR(b.summary.spreads[0].max_std, std_o, 1e-12);
  // M_H: mean of all 8 trials' inertia.
  EXPECT_NEAR(b.table.m(0, 0), 1.0 + 0.01 * (offsets[0] + offsets[1] + offsets[2]) / 8.0, 1e-12);
  // Duplicates merged: the table validates and looks up.
  const DampingLookup lookup(b.table, LookupOptions{});
  DampingLookupResult r;
  lookup.LookupHand(cell.hand_position_m, 0, &r);
  EXPECT_TRUE(r.exact);
  // A level with no trial is refused.
  trials.resize(3);
  EXPECT_THROW(BuildDampingTable(trials, {{"source", "unit test"}}), std::invalid_argument);
}

// The default table is the project's own identification run on synthetic data: every entry
// must be close to the synthetic truth, damping must rise with level and stay in the literature
// range. Measured max entry error / largest entry: 2.3 % with 30 s trials (this test), 1.3 %
// with the shipped 60 s trials.
TEST(DefaultTable, IdentifiedFromSyntheticTruthAndLabelled) {
  DefaultTableOptions o;
  o.synthetic.duration_s = 30.0;  // shorter than the shipped 60 s to keep the test fast
  const BuildResult b = BuildDefaultDampingTable(o);
  EXPECT_EQ(b.table.metadata.at("source"), "synthetic, literature-typical, not measured");
  ASSERT_EQ(b.table.entries.size(), 36u);
  double worst = 0.0;
  for (const auto& e : b.table.entries) {
    Eigen::Matrix3d m, d, k;
    SyntheticArmImpedance(o, e.hand_position_m, e.level, &m, &d, &k);
    worst = std::max(worst, (e.d - d).cwiseAbs().maxCoeff() / d.cwiseAbs().maxCoeff());
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(e.d(a, a), 5.0);
      EXPECT_LT(e.d(a, a), 50.0);
    }
  }
  std::printf("default table (30 s trials): worst D error %.3f %% of largest entry\n", 100 * worst);
  EXPECT_LT(worst, 0.05);
  EXPECT_LT((b.table.m - o.m).cwiseAbs().maxCoeff() / o.m.cwiseAbs().maxCoeff(), 0.01);
  // Rising with level at every position.
  const DampingLookup lookup(b.table, LookupOptions{});
  DampingLookupResult r[3];
  for (const auto& p : o.positions) {
    for (int level = 0; level < 3; ++level) lookup.LookupHand(p, level, &r[level]);
    EXPECT_LT(r[0].d.trace(), r[1].d.trace());
    EXPECT_LT(r[1].d.trace(), r[2].d.trace());
  }
  const std::string path = TempPath("default.yaml");
  WriteDampingTable(path, b.table);
  const DampingTable back = ReadDampingTable(path);
  EXPECT_EQ(back.metadata.at("source"), "synthetic, literature-typical, not measured");
  EXPECT_EQ(back.entries.size(), 36u);
}

}  // namespace
}  // namespace tonus::damping

namespace tonus::damping {
namespace {

// A live service must never render negative damping or inertia (issue 13): the check is the
// symmetric part's smallest eigenvalue, compared here against an independent quadratic form.
TEST(DampingPhysics, NegativeDampingOrInertiaIsRefusedEverywhere) {
  Eigen::Matrix3d indefinite;  // positive diagonal, but x = (1, -1, 0)/sqrt2 gives x^T D x < 0
  indefinite << 10.0, 12.0, 0.0, 12.0, 10.0, 0.0, 0.0, 0.0, 5.0;
  const Eigen::Vector3d x = Eigen::Vector3d(1.0, -1.0, 0.0).normalized();
  ASSERT_LT(x.dot(indefinite * x), 0.0);
  EXPECT_NE(NotPositiveDefinite(indefinite, "N s/m"), "");
  EXPECT_EQ(NotPositiveDefinite(SomeD(1.0, 1.0), "N s/m"), "");

  DampingTable negative_d = SmallTable();
  negative_d.entries[4].d(1, 1) = -62930.0;
  std::string why;
  EXPECT_FALSE(ValidateTable(negative_d, &why));
  EXPECT_NE(why.find("entries[4].D_H"), std::string::npos) << why;
  EXPECT_NE(why.find("-62930"), std::string::npos) << why;
  EXPECT_THROW(WriteDampingTable(TempPath("neg.yaml"), negative_d), std::runtime_error);
  EXPECT_THROW(DampingLookup(negative_d, LookupOptions{}), std::invalid_argument);
  DampingTable negative_m = SmallTable();
  negative_m.m(0, 0) = -29.0;
  EXPECT_FALSE(ValidateTable(negative_m, &why));
  EXPECT_NE(why.find("M_H"), std::string::npos) << why;

  // From a file: file:line:field and the value.
  const std::string good = TempPath("good.yaml");
  WriteDampingTable(good, SmallTable());
  std::ifstream in(good);
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::size_t first_d = yaml.find("D_H: [");
  ASSERT_NE(first_d, std::string::npos);
  yaml.replace(first_d + 6, yaml.find(',', first_d) - first_d - 6, "-62930");
  const std::size_t line = 1 + std::count(yaml.begin(), yaml.begin() + first_d, '\n');
  const std::string bad = TempPath("negative_d.yaml");
  std::ofstream(bad) << yaml;
  try {
    ReadDampingTable(bad);
    FAIL() << "negative damping loaded";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(bad + ":" + std::to_string(line) + ": field 'entries[0].D_H'"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("-62930"), std::string::npos) << what;
  }
  // The shipped table passes.
  EXPECT_NO_THROW(
      ReadDampingTable(std::string(TONUS_SOURCE_DIR) + "/deploy/config/damping_table.yaml"));
}

}  // namespace
}  // namespace tonus::damping
