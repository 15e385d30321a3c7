// tonus estimate: the stiffness of every row of a posture/co-activation trajectory (spec §4.2).
//   IN:  t,q1..q7,p [,fx,fy,fz] [,coc]      (s, rad, index, N, COC index)
//   OUT: t,kxx,kxy,kxz,kyx,kyy,kyz,kzx,kzy,kzz,c,valid   (N/m row-major, c = c(p), valid 0/1)

#include <sstream>

#include "calibration/calibration_file.hpp"
#include "core/csv.hpp"
#include "stiffness/estimator.hpp"
#include "tools/tonus/command.hpp"

namespace tonus::cli {
namespace {

struct EstimateArgs {
  std::string calibration;
  std::string input;
  std::string output;
  std::string method = "proposed";
  std::string previous_table;
};

int RunEstimate(const EstimateArgs& args) {
  const calibration::CalibrationFile cal = calibration::LoadCalibration(args.calibration);
  const stiffness::Method method = stiffness::ParseMethod(args.method);
  const stiffness::PreviousMethodCoefficients previous =
      args.previous_table.empty()
          ? stiffness::PreviousMethodCoefficients::Thesis()
          : stiffness::PreviousMethodCoefficients::FromCsv(args.previous_table);
  stiffness::StiffnessEstimator estimator(cal.model, method, previous);

  const core::CsvTable in =
      core::ReadCsv(args.input, {"t", "q1", "q2", "q3", "q4", "q5", "q6", "q7", "p"});
  std::size_t q_col[7];
  for (int j = 0; j < 7; ++j) q_col[j] = in.Require("q" + std::to_string(j + 1));
  const std::size_t t_col = in.Require("t"), p_col = in.Require("p");
  const auto fx = in.Find("fx"), fy = in.Find("fy"), fz = in.Find("fz");
  const bool has_force = fx || fy || fz;
  if (has_force && !(fx && fy && fz))
    throw core::InputError(in.file, in.header_line, fx ? (fy ? "fz" : "fy") : "fx",
                           "fx, fy, fz must be given together");
  const auto coc_col = in.Find("coc");

  std::ostringstream out;
  out << "t,kxx,kxy,kxz,kyx,kyy,kyz,kzx,kzy,kzz,c,valid\n";
  for (std::size_t row = 0; row < in.rows.size(); ++row) {
    const auto& values = in.rows[row];
    for (std::size_t col = 0; col < values.size(); ++col) in.RequireFinite(row, col);
    stiffness::StiffnessInput input;
    for (int j = 0; j < 7; ++j) input.q[j] = values[q_col[j]];
    input.p = values[p_col];
    if (has_force) input.f0 = Eigen::Vector3d(values[*fx], values[*fy], values[*fz]);
    std::optional<double> coc;
    if (coc_col) coc = values[*coc_col];
    const stiffness::StiffnessEstimate& e = estimator.Estimate(input, coc);
    if (!e.valid)  // finite input is never rejected today; keep the contract if that changes
      throw core::InputError(in.file, in.line_numbers[row], "-", e.reason);
    out << core::FormatDouble(values[t_col]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out << ',' << core::FormatDouble(e.k(i, j));
    out << ',' << core::FormatDouble(e.c) << ',' << (stiffness::StiffnessEstimator::Trusted(e) ? 1 : 0)
        << '\n';
  }
  core::WriteFileAtomically(args.output, out.str());
  return 0;
}

CommandRunner Setup(CLI::App* app) {
  auto args = std::make_shared<EstimateArgs>();
  app->add_option("--calibration", args->calibration, "calibration YAML (tonus calibrate output)")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--input", args->input,
                  "CSV with header t,q1..q7,p [,fx,fy,fz] [,coc]: s, rad, index, N, COC")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--output", args->output,
                  "CSV t,kxx,kxy,kxz,kyx,kyy,kyz,kzx,kzy,kzz,c,valid (N/m, row-major)")
      ->required();
  app->add_option("--method", args->method,
                  "proposed (eq. 3.12) or previous (eqs. 4.19-4.21; COC column or 50 p)")
      ->check(CLI::IsMember({"proposed", "previous"}))
      ->capture_default_str();
  app->add_option("--previous-table", args->previous_table,
                  "coefficients of the previous method (default: thesis Table 4.2)")
      ->check(CLI::ExistingFile);
  app->footer(
      "valid = 0 marks a near-singular posture (damped pseudo-inverse, bounded numbers).\n"
      "Bad input exits 1 naming file, line and field; OUT is written only when complete.");
  return [args] { return RunEstimate(*args); };
}

const bool kRegistered = RegisterCommand(
    "estimate", "endpoint stiffness of a posture/co-activation trajectory", Setup);

}  // namespace
}  // namespace tonus::cli
