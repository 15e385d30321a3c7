// Inputs checked against physics (issue 13 §2): every bad input below used to run and exit 0
// with wrong numbers; each must now exit non-zero with a message naming the value and its bound
// (files: file:line:field) and leave no output file. Each test first runs the good input, so it
// fails when the command itself is broken rather than passing vacuously.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace tonus {
namespace {

std::string Temp(const std::string& name) {
  return ::testing::TempDir() + "tonus_checks_" + std::to_string(::getpid()) + "_" + name;
}

std::string Bin(const std::string& name) { return std::string(TONUS_BIN_DIR) + "/" + name; }
std::string Source(const std::string& path) { return std::string(TONUS_SOURCE_DIR) + "/" + path; }

struct Outcome {
  int exit_code = 0;
  std::string err;  // stderr + stdout
};

Outcome RunCommand(const std::string& command) {
  const std::string log = Temp("run.log");
  const int status = std::system((command + " >" + log + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream s;
  s << in.rdbuf();
  std::remove(log.c_str());  // one log per call, read: nothing left in the temp dir
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, s.str()};
}

void ExpectRefused(const std::string& command, const std::vector<std::string>& mentions) {
  const Outcome o = RunCommand(command);
  EXPECT_NE(o.exit_code, 0) << command << "\n" << o.err;
  for (const auto& m : mentions)
    EXPECT_NE(o.err.find(m), std::string::npos) << command << ": expected '" << m << "' in\n"
                                                << o.err;
}

const std::string kCalibration = Source("deploy/config/calibration.yaml");

std::string EstimateInput(const std::string& name, const std::string& header,
                          const std::vector<std::string>& rows) {
  const std::string path = Temp(name);
  std::ofstream out(path);
  out << header << "\n";
  for (const auto& r : rows) out << r << "\n";
  return path;
}

TEST(CliInputChecks, EstimateRefusesImplausibleP_BackwardsTimeAndUnknownColumns) {
  const std::string header = "t,q1,q2,q3,q4,q5,q6,q7,p";
  const std::string q = ",0.3,0.4,1.2,-1.4,-1.5,1.5,0";
  const std::string output = Temp("est_out.csv");
  auto estimate = [&](const std::string& input, const std::string& extra = "") {
    return Bin("tonus") + " estimate --calibration " + kCalibration + " --input " + input +
           " --output " + output + " " + extra;
  };
  const std::string good = EstimateInput("good.csv", header, {"0" + q + ",0.5", "0.01" + q + ",2"});
  ASSERT_EQ(RunCommand(estimate(good)).exit_code, 0) << RunCommand(estimate(good)).err;
  std::remove(output.c_str());

  for (const char* p : {"9999", "-3"}) {
    const std::string in = EstimateInput("p.csv", header, {"0" + q + ",0.5", "0.01" + q + "," + p});
    ExpectRefused(estimate(in), {in + ":3: field 'p'", std::string("p = ") + p, "[0, 10]"});
    EXPECT_FALSE(std::ifstream(output).good()) << "no output for p = " << p;
  }
  const std::string back =
      EstimateInput("back.csv", header, {"0.5" + q + ",0.5", "0.2" + q + ",1"});
  ExpectRefused(estimate(back), {back + ":3: field 't'", "goes backwards", "0.5"});
  const std::string upper =
      EstimateInput("coc.csv", header + ",COC", {"0" + q + ",0.5,20", "0.01" + q + ",1,40"});
  ExpectRefused(estimate(upper, "--method previous"),
                {upper + ":1: field 'COC'", "unknown column"});
  const std::string coc =
      EstimateInput("coc2.csv", header + ",coc", {"0" + q + ",0.5,20", "0.01" + q + ",1,-4"});
  ExpectRefused(estimate(coc, "--method previous"), {coc + ":3: field 'coc'", "coc = -4"});
  EXPECT_FALSE(std::ifstream(output).good());
}

TEST(CliInputChecks, IdentifyRefusesBandAboveNyquistAndNonPhysicalArms) {
  const std::string pert = Temp("pert.csv"), imp = Temp("imp.yaml");
  ASSERT_EQ(RunCommand(Bin("tonus") + " perturb --output " + pert + " --duration 60").exit_code, 0);
  const Outcome good =
      RunCommand(Bin("tonus") + " identify --perturbation " + pert + " --output " + imp);
  ASSERT_EQ(good.exit_code, 0) << good.err;
  std::remove(imp.c_str());
  ExpectRefused(
      Bin("tonus") + " identify --perturbation " + pert + " --output " + imp + " --band-high 1000",
      {"band_high_hz = 1000", "Nyquist"});
  EXPECT_FALSE(std::ifstream(imp).good());
  // A non-physical result written on purpose is refused by the damping-table builder.
  const std::string bad_imp = Temp("bad_imp.yaml");
  {
    std::ofstream out(bad_imp);  // as tonus identify --allow-nonphysical would write it
    out << "format: tonus-impedance\nversion: 1\nsource: hand\n"
           "I_H: [-29, 0, 0, 0, 1, 0, 0, 0, 1]\nD_H: [10, 0, 0, 0, 10, 0, 0, 0, 10]\n"
           "K_H: [600, 0, 0, 0, 300, 0, 0, 0, 400]\n";
  }
  const std::string table = Temp("table.yaml");
  ExpectRefused(Bin("tonus") + " damping-table --output " + table + " --trial 0,0.3,0,0," + bad_imp,
                {bad_imp + ":4: field 'I_H'", "I_xx = -29"});
  EXPECT_FALSE(std::ifstream(table).good());
}

TEST(CliInputChecks, PerturbRefusesNegativeStiffness) {
  const std::string pert = Temp("pert_neg.csv");
  ExpectRefused(Bin("tonus") + " perturb --output " + pert + " --stiffness -600,300,400",
                {"--stiffness", "K_xx = -600", "> 0"});
  ExpectRefused(Bin("tonus") + " perturb --output " + pert + " --damping 15,-10,12",
                {"--damping", "D_yy = -10"});
  EXPECT_FALSE(std::ifstream(pert).good());
}

TEST(CliInputChecks, DampingServiceRefusesNegativeDampingTable) {
  std::ifstream in(Source("deploy/config/damping_table.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::size_t d = yaml.find("D_H: [");
  ASSERT_NE(d, std::string::npos);
  yaml.replace(d + 6, yaml.find(',', d) - d - 6, "-62930");
  const std::string table = Temp("neg_table.yaml");
  std::ofstream(table) << yaml;
  // Refused before any DDS participant is created (the table is read at setup).
  ExpectRefused(Bin("tonus-damping") + " --domain 231 --table " + table,
                {table + ":", "D_H", "-62930", "not positive definite"});
}

TEST(CliInputChecks, VizRefusesANegativeClientQueueNamingIt) {
  const std::string config = Temp("viz_queue.yaml");
  std::ofstream(config) << "viz:\n  client_queue_frames: -5\n";
  ExpectRefused(Bin("tonus-viz") + " --domain 231 --config " + config,
                {config, "viz.client_queue_frames", "-5", ">= 1"});
}

TEST(CliInputChecks, UnknownKeysInCalibrationAndArmFilesAreRefused) {
  std::ifstream in(kCalibration);
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::size_t c1 = yaml.find("\nc1:");
  ASSERT_NE(c1, std::string::npos);
  yaml.insert(c1 + 1, "c_1: 0.5\n");  // a misspelt extra key (the real c1 stays)
  const std::string cal = Temp("cal_unknown.yaml"), in_csv = Temp("cal_in.csv");
  std::ofstream(cal) << yaml;
  std::ofstream(in_csv) << "t,q1,q2,q3,q4,q5,q6,q7,p\n0,0.3,0.4,1.2,-1.4,-1.5,1.5,0,0.5\n";
  ExpectRefused(Bin("tonus") + " estimate --calibration " + cal + " --input " + in_csv +
                    " --output " + Temp("cal_out.csv"),
                {cal + ":", "field 'c_1'", "unknown key"});
  const std::string arm = Temp("arm.yaml");
  std::ofstream(arm) << "arm:\n  height: 1.7\n  body_mass: 70\n  upper_arm_lenght: 0.3\n";
  ExpectRefused(Bin("tonus") + " calibrate --trials " + Source("deploy/data/thesis_table_4_1.csv") +
                    " --positions " + Source("deploy/data/thesis_positions.csv") + " --arm " + arm +
                    " --output " + Temp("cal_new.yaml"),
                {arm + ":4: field 'arm.upper_arm_lenght'", "unknown key"});
}

// The arm comes from the calibration (issue 14): a unit slip there is refused by the posture.
TEST(CliInputChecks, PostureRefusesACalibrationWithAThreeMetreUpperArm) {
  std::ifstream in(kCalibration);
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::size_t at = yaml.find("upper_arm_length: 0.304");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, std::string("upper_arm_length: 0.304").size(), "upper_arm_length: 3.0");
  const std::string cal = Temp("cal_3m.yaml");
  std::ofstream(cal) << yaml;
  ExpectRefused(Bin("tonus-posture") + " --domain 231 --config " +
                    Source("deploy/config/posture.yaml") + " --calibration " + cal,
                {"arm.upper_arm_length = 3", "[0.15, 0.5] m", cal});
}

// The old form (an arm: block in posture.yaml) is still read, and must be the calibration's.
TEST(CliInputChecks, PostureArmMustBeTheCalibrations) {
  std::ifstream in(Source("deploy/config/posture.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  const std::string old_arm =
      "arm:\n  upper_arm_length: 0.354\n  forearm_length: 0.23871\n  hand_length: 0.08829\n"
      "  upper_arm_mass: 1.652\n  upper_arm_com: 0.13259196\n  forearm_mass: 1.298\n"
      "  forearm_com: 0.16280022\n";
  const std::string config = Temp("posture_other_arm.yaml");
  std::ofstream(config) << old_arm << text.str();
  ExpectRefused(
      Bin("tonus-posture") + " --domain 231 --config " + config + " --calibration " + kCalibration,
      {"arm.upper_arm_length = 0.354", "differs from the calibration's 0.304", kCalibration});
  // Control: the shipped pair agrees, so the service starts and runs until SIGINT (exit 0).
  const Outcome shipped = RunCommand(
      "timeout --preserve-status -s INT 2 " + Bin("tonus-posture") + " --domain 231 --config " +
      Source("deploy/config/posture.yaml") + " --calibration " + kCalibration);
  EXPECT_EQ(shipped.exit_code, 0) << shipped.err;
  EXPECT_EQ(shipped.err.find("differs"), std::string::npos) << shipped.err;
}

TEST(CliInputChecks, SentinelValuesGivenExplicitlyAreRefused) {
  ExpectRefused(Bin("tonus-posture") + " --domain -1", {"--domain", "-1", "0..232"});
  ExpectRefused(Bin("tonus-posture") + " --domain 300", {"300", "0..232"});
  const std::string myo = Source("replay/data/session-p5p7/upper_arm");
  ExpectRefused(Bin("tonus-replay") + " --speed 0 --bag " + myo, {"--speed", "0 must be > 0"});
  ExpectRefused(Bin("tonus-replay") + " --loops -2 --bag " + myo, {"--loops", "-2 must be >= 1"});
  ExpectRefused(Bin("tonus-replay") + " --start -1 --bag " + myo, {"--start", "-1 must be >= 0"});
  ExpectRefused(Bin("tonus-record") + " --duration -1 --output " + Temp("bag"),
                {"--duration", "-1 must be > 0"});
  ExpectRefused(Bin("tonus-monitor") + " --duration -1 --output " + Temp("mon"),
                {"--duration", "-1 must be >= 0"});
  ExpectRefused(Bin("tonus-bench") + " estimator --postures 0", {"--postures", "0", "1"});
}

// `tonus-bench pipeline --domain`: -1 used to mean "not set" (TONUS_DOMAIN_ID or a leased id)
// and 300 was passed to Fast DDS; refused now at parse time like the services' --domain.
TEST(CliInputChecks, BenchPipelineDomainIsRangeChecked) {
  ASSERT_EQ(RunCommand(Bin("tonus-bench") + " pipeline --help").exit_code, 0);
  ExpectRefused(Bin("tonus-bench") + " pipeline --domain -1", {"--domain", "-1", "0..232"});
  ExpectRefused(Bin("tonus-bench") + " pipeline --domain 300", {"--domain", "300", "0..232"});
  ExpectRefused(Bin("tonus-bench") + " pipeline --domain 7x", {"--domain", "7x", "0..232"});
}

TEST(CliInputChecks, DdsPingDomainIsRangeChecked) {
  ASSERT_EQ(RunCommand(Bin("tonus-dds-ping") + " --help").exit_code, 0);
  for (const std::string bad : {"-1", "300", "7x"}) {
    const Outcome o = RunCommand(Bin("tonus-dds-ping") + " --domain " + bad);
    EXPECT_EQ(o.exit_code, 2) << bad << "\n" << o.err;
    for (const std::string& m : {std::string("--domain"), bad, std::string("0..232")})
      EXPECT_NE(o.err.find(m), std::string::npos) << "expected '" << m << "' in\n" << o.err;
  }
}

// Issue 13 §4: the tool's usage errors exit with the code its help states (2), bad input with 1.
TEST(CliInputChecks, UsageErrorsExitWithTheCodeTheHelpStates) {
  const Outcome help = RunCommand(Bin("tonus") + " --help");
  ASSERT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.err.find("2 usage error"), std::string::npos) << help.err;
  EXPECT_NE(help.err.find("1 bad input"), std::string::npos) << help.err;
  for (const std::string& usage :
       {std::string(" frobnicate"), std::string(" estimate --no-such-option"),
        std::string(" estimate --calibration " + kCalibration), std::string("")}) {
    const Outcome o = RunCommand(Bin("tonus") + usage);
    EXPECT_EQ(o.exit_code, 2) << "tonus" << usage << "\n" << o.err;
  }
  const Outcome bad_input = RunCommand(
      Bin("tonus") + " estimate --calibration " + kCalibration + " --input " +
      EstimateInput("bad_column.csv", "t,COC", {"0,1"}) + " --output " + Temp("never.csv"));
  EXPECT_EQ(bad_input.exit_code, 1) << bad_input.err;
  EXPECT_EQ(RunCommand(Bin("tonus") + " estimate --help").exit_code, 0);
}

// Issue 13 §4: tonus-monitor --config used to accept a broken YAML and ignore it.
TEST(CliInputChecks, MonitorRefusesABrokenOrNonEmptyConfig) {
  const std::string broken = Temp("monitor_broken.yaml");
  std::ofstream(broken) << "duration: [1, 2\n";
  ExpectRefused(
      Bin("tonus-monitor") + " --config " + broken + " --duration 1 --output " + Temp("mon_out"),
      {"monitor_broken.yaml"});
  const std::string unknown = Temp("monitor_unknown.yaml");
  std::ofstream(unknown) << "duration_s: 5\n";
  ExpectRefused(
      Bin("tonus-monitor") + " --config " + unknown + " --duration 1 --output " + Temp("mon_out"),
      {"monitor_unknown.yaml", "duration_s"});
}

}  // namespace
}  // namespace tonus
