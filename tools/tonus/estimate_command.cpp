// tonus estimate: the stiffness of every row of a posture/co-activation trajectory (spec §4.2).
//   IN:  t,q1..q7,p [,fx,fy,fz] [,coc]      (s, rad, index, N, COC index)
//   OUT: t,kxx,kxy,kxz,kyx,kyy,kyz,kzx,kzy,kzz,c,valid   (N/m row-major, c = c(p), valid 0/1)

#include <algorithm>
#include <sstream>

#include "calibration/calibration_file.hpp"
#include "core/csv.hpp"
#include "stiffness/estimator.hpp"
#include "tools/tonus/command.hpp"

namespace tonus::cli {
namespace {

// p = (1/W) sum (E_B + E_T) of MVC-normalised envelopes: both muscles at MVC give 2. An index
// beyond 5 MVC per muscle is no physiological co-activation (a unit or normalisation error),
// and envelopes are rectified, so p < 0 is impossible (spec §2.5).
constexpr double kMaxPlausibleP = 10.0;
// COC = Emin/Emax (Emin+Emax)/2 100 (eq. 4.6): the same bound per muscle gives 0..1000.
constexpr double kMaxPlausibleCoc = 100.0 * kMaxPlausibleP / 2.0;

const std::vector<std::string>& KnownColumns() {
  static const std::vector<std::string> known = {"t",  "q1", "q2", "q3", "q4", "q5", "q6",
                                                 "q7", "p",  "fx", "fy", "fz", "coc"};
  return known;
}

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
  // A misspelt column ("COC", "P") would be ignored silently and change the numbers (the previous
  // method falls back to COC = 50 p): refuse every column the contract does not name.
  for (const std::string& name : in.header) {
    const auto& known = KnownColumns();
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw core::InputError(in.file, in.header_line, name,
                             "unknown column (expected t,q1..q7,p [,fx,fy,fz] [,coc]; names are "
                             "case-sensitive)");
  }

  std::ostringstream out;
  out << "t,kxx,kxy,kxz,kyx,kyy,kyz,kzx,kzy,kzz,c,valid\n";
  for (std::size_t row = 0; row < in.rows.size(); ++row) {
    const auto& values = in.rows[row];
    for (std::size_t col = 0; col < values.size(); ++col) in.RequireFinite(row, col);
    const std::size_t line = in.line_numbers[row];
    if (row > 0 && values[t_col] < in.rows[row - 1][t_col])
      throw core::InputError(in.file, line, "t",
                             "t = " + core::FormatDouble(values[t_col]) +
                                 " s goes backwards (previous row t = " +
                                 core::FormatDouble(in.rows[row - 1][t_col]) + " s)");
    if (!(values[p_col] >= 0.0 && values[p_col] <= kMaxPlausibleP))
      throw core::InputError(in.file, line, "p",
                             "p = " + core::FormatDouble(values[p_col]) + " is outside [0, " +
                                 core::FormatDouble(kMaxPlausibleP) +
                                 "] (p = 2 with both muscles at MVC)");
    if (coc_col && !(values[*coc_col] >= 0.0 && values[*coc_col] <= kMaxPlausibleCoc))
      throw core::InputError(in.file, line, "coc",
                             "coc = " + core::FormatDouble(values[*coc_col]) + " is outside [0, " +
                                 core::FormatDouble(kMaxPlausibleCoc) +
                                 "] (COC = 100 with both muscles at MVC)");
    stiffness::StiffnessInput input;
    for (int j = 0; j < 7; ++j) input.q[j] = values[q_col[j]];
    input.p = values[p_col];
    if (has_force) input.f0 = Eigen::Vector3d(values[*fx], values[*fy], values[*fz]);
    std::optional<double> coc;
    if (coc_col) coc = values[*coc_col];
    const stiffness::StiffnessEstimate& e = estimator.Estimate(input, coc);
    if (!e.valid)  // finite input is never rejected today; keep the contract if that changes
      throw core::InputError(in.file, line, "-", e.reason);
    out << core::FormatDouble(values[t_col]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out << ',' << core::FormatDouble(e.k(i, j));
    out << ',' << core::FormatDouble(e.c) << ','
        << (stiffness::StiffnessEstimator::Trusted(e) ? 1 : 0) << '\n';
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
      "Refused: unknown columns, t going backwards, p outside [0, 10], coc outside [0, 500].\n"
      "Bad input exits 1 naming file, line and field; OUT is written only when complete.");
  return [args] { return RunEstimate(*args); };
}

const bool kRegistered =
    RegisterCommand("estimate", "endpoint stiffness of a posture/co-activation trajectory", Setup);

}  // namespace
}  // namespace tonus::cli
