// `tonus estimate` on a small fixture against values computed independently here: G(q) by
// central differences of the potential energy (not the library's analytic G), J by central
// differences of the forward kinematics, and a plain pseudo-inverse.

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "arm/kinematics.hpp"
#include "core/csv.hpp"

namespace tonus {
namespace {

using arm::JointVector;

const arm::ArmParameters kArm = arm::ArmParameters::ThesisSubject();

std::string Temp(const std::string& name) {
  return ::testing::TempDir() + "tonus_cli_" + std::to_string(::getpid()) + "_" + name;
}

double Potential(const JointVector& q) {
  arm::ArmFrames f;
  arm::ForwardKinematics(kArm, q, &f);
  const Eigen::Vector3d upper = f.origin[2] + kArm.upper_arm_com * (f.elbow() - f.origin[2]).normalized();
  const Eigen::Vector3d fore = f.elbow() + kArm.forearm_com * (f.wrist() - f.elbow()).normalized();
  return 9.81 * (kArm.upper_arm_mass * upper.z() + kArm.forearm_mass * fore.z());
}

Eigen::Vector3d Palm(const JointVector& q) {
  arm::ArmFrames f;
  arm::ForwardKinematics(kArm, q, &f);
  return f.palm();
}

double Manipulability(const JointVector& q) {
  const double h = 1e-6;
  Eigen::Matrix<double, 3, 7> j;
  for (int k = 0; k < 7; ++k) {
    JointVector d = JointVector::Zero();
    d[k] = h;
    j.col(k) = (Palm(q + d) - Palm(q - d)) / (2 * h);
  }
  return std::sqrt((j * j.transpose()).determinant());
}

// K_C = J+^T [c Kbar - G] J+ with G = -Hessian(V) + d(J^T f0)/dq, both by central differences.
Eigen::Matrix3d Oracle(const JointVector& q, double c, const arm::JointMatrix& kbar,
                       const Eigen::Vector3d& f0) {
  const double h = 1e-4;
  Eigen::Matrix<double, 3, 7> j;
  for (int k = 0; k < 7; ++k) {
    JointVector d = JointVector::Zero();
    d[k] = h;
    j.col(k) = (Palm(q + d) - Palm(q - d)) / (2 * h);
  }
  auto jt_f0 = [&](const JointVector& x) {
    Eigen::Matrix<double, 3, 7> jx;
    for (int k = 0; k < 7; ++k) {
      JointVector d = JointVector::Zero();
      d[k] = h;
      jx.col(k) = (Palm(x + d) - Palm(x - d)) / (2 * h);
    }
    return Eigen::Matrix<double, 7, 1>(jx.transpose() * f0);
  };
  arm::JointMatrix g;
  for (int a = 0; a < 7; ++a)
    for (int b = 0; b < 7; ++b) {
      JointVector da = JointVector::Zero(), db = JointVector::Zero();
      da[a] = h;
      db[b] = h;
      const double hess = (Potential(q + da + db) - Potential(q + da - db) - Potential(q - da + db) +
                           Potential(q - da - db)) / (4 * h * h);
      g(a, b) = -hess;
    }
  for (int b = 0; b < 7; ++b) {
    JointVector db = JointVector::Zero();
    db[b] = h;
    g.col(b) += (jt_f0(q + db) - jt_f0(q - db)) / (2 * h);
  }
  const Eigen::Matrix<double, 7, 3> pinv = j.transpose() * (j * j.transpose()).inverse();
  return pinv.transpose() * (c * kbar - g) * pinv;
}

struct Fixture {
  std::string calibration = Temp("cal.yaml");
  std::string input = Temp("in.csv");
  std::string output = Temp("out.csv");
  arm::JointMatrix kbar;
  double c1 = 0.8, c2 = 3.0, p0 = 0.1;
  std::vector<JointVector> q;
  std::vector<double> p;
  std::vector<Eigen::Vector3d> f0;

  Fixture() {
    std::mt19937_64 rng(77);
    std::uniform_real_distribution<double> u(-1, 1);
    arm::JointMatrix a;
    for (int i = 0; i < 49; ++i) a(i) = u(rng);
    kbar = 4.0 * a * a.transpose() + 2.0 * arm::JointMatrix::Identity();
    std::ofstream cal(calibration);
    cal.precision(17);
    cal << "label: cli fixture\narm:\n  upper_arm_length: " << kArm.upper_arm_length
        << "\n  forearm_length: " << kArm.forearm_length << "\n  hand_length: " << kArm.hand_length
        << "\n  upper_arm_mass: " << kArm.upper_arm_mass << "\n  upper_arm_com: " << kArm.upper_arm_com
        << "\n  forearm_mass: " << kArm.forearm_mass << "\n  forearm_com: " << kArm.forearm_com
        << "\nkbar_j:\n";
    for (int i = 0; i < 7; ++i) {
      cal << "  - [";
      for (int k = 0; k < 7; ++k) cal << (k ? ", " : "") << kbar(i, k);
      cal << "]\n";
    }
    cal << "c1: " << c1 << "\nc2: " << c2 << "\np0: " << p0 << "\n";
    std::ofstream in(input);
    in.precision(17);
    in << "t,q1,q2,q3,q4,q5,q6,q7,p,fx,fy,fz\n";
    for (int row = 0; row < 6; ++row) {
      // Well away from singular postures (manipulability > 0.02 m^3, twice the estimator's
      // damping threshold), where the plain pseudo-inverse of the oracle applies.
      JointVector qi;
      do {
        qi = arm::InitialConfiguration();
        for (int k = 0; k < 7; ++k) qi[k] += 0.6 * u(rng);
      } while (Manipulability(qi) < 0.02);
      const double pi = 0.3 * row;
      const Eigen::Vector3d fi = row % 2 ? Eigen::Vector3d(3 * u(rng), 3 * u(rng), 3 * u(rng))
                                         : Eigen::Vector3d::Zero();
      q.push_back(qi);
      p.push_back(pi);
      f0.push_back(fi);
      in << 0.01 * row;
      for (int k = 0; k < 7; ++k) in << ',' << qi[k];
      in << ',' << pi << ',' << fi.x() << ',' << fi.y() << ',' << fi.z() << '\n';
    }
  }
  int Run(const std::string& extra = "") const {
    const std::string cmd = std::string(TONUS_BIN_DIR) + "/tonus estimate --calibration " +
                            calibration + " --input " + input + " --output " + output + " " +
                            extra + " 2>" + output + ".err";
    return std::system(cmd.c_str());
  }
  std::string Stderr() const {
    std::ifstream e(output + ".err");
    std::stringstream s;
    s << e.rdbuf();
    return s.str();
  }
};

TEST(CliEstimate, MatchesIndependentComputation) {
  Fixture fx;
  ASSERT_EQ(fx.Run(), 0) << fx.Stderr();
  const core::CsvTable out = core::ReadCsv(fx.output);
  const std::vector<std::string> header = {"t",   "kxx", "kxy", "kxz", "kyx", "kyy",
                                           "kyz", "kzx", "kzy", "kzz", "c",   "valid"};
  EXPECT_EQ(out.header, header);
  ASSERT_EQ(out.rows.size(), fx.q.size());
  for (std::size_t row = 0; row < out.rows.size(); ++row) {
    const double x = fx.c2 * (fx.p[row] - fx.p0);
    const double c = fx.p[row] > fx.p0 ? 1 + fx.c1 * (1 - std::exp(-x)) / (1 + std::exp(-x)) : 1.0;
    EXPECT_NEAR(out.rows[row][10], c, 1e-12);
    const Eigen::Matrix3d expected = Oracle(fx.q[row], c, fx.kbar, fx.f0[row]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(out.rows[row][1 + 3 * i + j], expected(i, j), 1e-4 * expected.norm())
            << "row " << row << " k" << "xyz"[i] << "xyz"[j];
    EXPECT_EQ(out.rows[row][11], 1.0);
    EXPECT_DOUBLE_EQ(out.rows[row][0], 0.01 * static_cast<double>(row));
  }
}

TEST(CliEstimate, PreviousMethodIsDiagonalPlanar) {
  Fixture fx;
  ASSERT_EQ(fx.Run("--method previous"), 0) << fx.Stderr();
  const core::CsvTable out = core::ReadCsv(fx.output);
  for (std::size_t row = 0; row < out.rows.size(); ++row) {
    const Eigen::Vector3d palm = Palm(fx.q[row]);
    const double x = palm.x(), y = palm.y(), coc = 50 * fx.p[row];
    const double kxx = 5381.0 + 11860.0 * x - 10600.0 * y + 5195.0 * x * x - 21640.0 * x * y -
                       5539.0 * y * y + 10.2912 * coc;
    const double kyy = 4497.0 + 13570.0 * x - 10110.0 * y + 12260.0 * x * x - 23800.0 * x * y +
                       6562.0 * y * y + 19.809 * coc;
    EXPECT_NEAR(out.rows[row][1], kxx, 1e-9 * std::abs(kxx));
    EXPECT_NEAR(out.rows[row][5], kyy, 1e-9 * std::abs(kyy));
    EXPECT_EQ(out.rows[row][2], 0.0);
    EXPECT_EQ(out.rows[row][9], 0.0);
  }
}

TEST(CliEstimate, BadInputNamesFileLineFieldAndWritesNothing) {
  Fixture fx;
  {
    std::ifstream in(fx.input);
    std::stringstream s;
    s << in.rdbuf();
    std::string text = s.str();
    // Corrupt q4 of the third data row (file line 4).
    std::size_t line_start = 0;
    for (int l = 0; l < 3; ++l) line_start = text.find('\n', line_start) + 1;
    std::size_t field_start = line_start;
    for (int f = 0; f < 4; ++f) field_start = text.find(',', field_start) + 1;
    text.replace(field_start, text.find(',', field_start) - field_start, "nan");
    std::ofstream(fx.input) << text;
  }
  std::remove(fx.output.c_str());
  EXPECT_NE(fx.Run(), 0);
  const std::string err = fx.Stderr();
  EXPECT_NE(err.find(fx.input + ":4"), std::string::npos) << err;
  EXPECT_NE(err.find("q4"), std::string::npos) << err;
  EXPECT_FALSE(std::ifstream(fx.output).good()) << "no partial output";
}

TEST(CliEstimate, MissingColumnAndBadCalibrationAreReported) {
  Fixture fx;
  std::ofstream(fx.input) << "t,q1,q2,q3,q4,q5,q6,p\n0,1,2,3,4,5,6,0\n";
  EXPECT_NE(fx.Run(), 0);
  EXPECT_NE(fx.Stderr().find("q7"), std::string::npos) << fx.Stderr();
  Fixture bad;
  {
    std::ifstream in(bad.calibration);
    std::stringstream text;
    text << in.rdbuf();
    std::string yaml = text.str();
    yaml.replace(yaml.find("c2: 3"), 5, "c2: -3");
    std::ofstream(bad.calibration) << yaml;
  }
  EXPECT_NE(bad.Run(), 0);
  EXPECT_NE(bad.Stderr().find("cal.yaml"), std::string::npos) << bad.Stderr();
  EXPECT_NE(bad.Stderr().find("'c2'"), std::string::npos) << bad.Stderr();
}

}  // namespace
}  // namespace tonus
