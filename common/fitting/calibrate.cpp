#include "fitting/calibrate.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <set>
#include <sstream>
#include <stdexcept>

#include "arm/planar_ik.hpp"
#include "core/csv.hpp"

namespace tonus::fitting {
namespace {

using Predictor = std::function<Eigen::Matrix3d(const FitTrial&)>;
using Trainer = std::function<Predictor(const std::vector<FitTrial>&)>;

std::string Num(double v, int precision = 4) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

std::vector<int> ParseIntList(const std::string& text, const std::string& what) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      const int v = std::stoi(item, &used);
      if (used != item.size() || v < 0) throw std::invalid_argument(item);
      out.push_back(v);
    } catch (const std::exception&) {
      throw std::invalid_argument(what + " '" + text + "': '" + item +
                                  "' is not a non-negative integer");
    }
  }
  return out;
}

// The Table-4.4/4.11/4.17 estimator trained on `trials` (the thesis' procedure).
struct ThesisFit {
  KbarFit kbar;
  std::vector<LevelGain> gains;
  SizeIndexFit size_index;
};

ThesisFit FitThesis(const std::vector<FitTrial>& trials, bool fit_p0) {
  ThesisFit fit;
  std::map<double, std::vector<FitTrial>> by_level;
  for (const auto& t : trials) by_level[t.level].push_back(t);
  const auto& minimum = by_level.begin()->second;
  fit.kbar = FitKbarJointSpace(minimum);
  double p0 = 0.0;
  for (const auto& t : minimum) p0 += t.p / static_cast<double>(minimum.size());
  std::vector<double> p, c;
  for (auto it = std::next(by_level.begin()); it != by_level.end(); ++it) {
    fit.gains.push_back(FitLevelGain(fit.kbar.kbar, it->second));
    p.push_back(fit.gains.back().p);
    c.push_back(fit.gains.back().c);
  }
  if (p.empty()) {
    fit.size_index.params.p0 = p0;
    fit.size_index.warnings.push_back("only one level: c(p) cannot be fitted, c1 = c2 = 0");
  } else {
    SizeIndexFitOptions o;
    o.fit_p0 = fit_p0;
    fit.size_index = FitSizeIndex(p, c, p0, o);
  }
  return fit;
}

stiffness::ProposedModel ModelWith(const stiffness::ProposedModel& base, const arm::JointMatrix& kbar,
                                   const stiffness::SizeIndexParameters& size_index) {
  stiffness::ProposedModel m = base;
  m.kbar_j = kbar;
  m.size_index = size_index;
  return m;
}

SizeIndexFit FitGains(const std::vector<LevelGain>& gains, bool fit_p0) {
  std::vector<double> p, c;
  for (std::size_t k = 1; k < gains.size(); ++k) {
    p.push_back(gains[k].p);
    c.push_back(gains[k].c);
  }
  SizeIndexFit fit;
  fit.params.p0 = gains.front().p;
  if (p.empty()) return fit;
  SizeIndexFitOptions o;
  o.fit_p0 = fit_p0;
  return FitSizeIndex(p, c, gains.front().p, o);
}

void Score(const std::vector<FitTrial>& trials, const Trainer& train, bool lopo,
           EstimatorScore* score) {
  auto error = [](const std::vector<FitTrial>& test, const Predictor& predict, double* e2,
                  double* n2) {
    for (const auto& t : test) {
      *e2 += std::pow(BlockNorm(predict(t) - t.k, t.dims), 2);
      *n2 += std::pow(BlockNorm(t.k, t.dims), 2);
    }
  };
  double e2 = 0, n2 = 0;
  error(trials, train(trials), &e2, &n2);
  score->in_sample = std::sqrt(e2 / n2);
  if (!lopo) return;
  std::set<int> postures;
  for (const auto& t : trials) postures.insert(t.posture);
  if (postures.size() < 2) return;
  double te2 = 0, tn2 = 0;
  for (int held : postures) {
    std::vector<FitTrial> train_set, test_set;
    for (const auto& t : trials) (t.posture == held ? test_set : train_set).push_back(t);
    double pe2 = 0, pn2 = 0;
    error(test_set, train(train_set), &pe2, &pn2);
    score->lopo_per_posture[held] = std::sqrt(pe2 / pn2);
    te2 += pe2;
    tn2 += pn2;
  }
  score->lopo = std::sqrt(te2 / tn2);
}

void EmitSummary(YAML::Emitter& y, const SolveSummary& s) {
  y << YAML::BeginMap << YAML::Key << "problem" << YAML::Value << s.problem;
  y << YAML::Key << "termination" << YAML::Value << s.termination;
  y << YAML::Key << "iterations" << YAML::Value << s.iterations;
  y << YAML::Key << "initial_cost" << YAML::Value << s.initial_cost;
  y << YAML::Key << "final_cost" << YAML::Value << s.final_cost;
  y << YAML::Key << "usable" << YAML::Value << s.usable << YAML::EndMap;
}

void EmitGains(YAML::Emitter& y, const std::vector<LevelGain>& gains, const char* residual_name) {
  y << YAML::BeginSeq;
  for (const auto& g : gains) {
    y << YAML::Flow << YAML::BeginMap << YAML::Key << "level" << YAML::Value << g.level;
    y << YAML::Key << "p" << YAML::Value << g.p << YAML::Key << "coc" << YAML::Value << g.coc;
    y << YAML::Key << "c" << YAML::Value << g.c << YAML::Key << "at_bound" << YAML::Value
      << g.at_bound;
    y << YAML::Key << residual_name << YAML::Value << g.relative_residual << YAML::EndMap;
  }
  y << YAML::EndSeq;
}

void EmitSizeIndex(YAML::Emitter& y, const SizeIndexFit& f) {
  y << YAML::BeginMap << YAML::Key << "c1" << YAML::Value << f.params.c1;
  y << YAML::Key << "c2" << YAML::Value << f.params.c2 << YAML::Key << "p0" << YAML::Value
    << f.params.p0;
  y << YAML::Key << "rms" << YAML::Value << f.rms;
  y << YAML::Key << "warnings" << YAML::Value << YAML::BeginSeq;
  for (const auto& w : f.warnings) y << w;
  y << YAML::EndSeq << YAML::Key << "solve" << YAML::Value;
  EmitSummary(y, f.summary);
  y << YAML::EndMap;
}

}  // namespace

DuplicatePolicy ParseDuplicatePolicy(const std::string& name) {
  if (name == "keep") return DuplicatePolicy::kKeep;
  if (name == "drop") return DuplicatePolicy::kDrop;
  if (name == "error") return DuplicatePolicy::kError;
  throw std::invalid_argument("duplicates policy '" + name + "' is not keep, drop or error");
}

bool CalibrateOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (postures != "thesis" && postures != "all") {
    try {
      if (ParseIntList(postures, "postures").empty()) return fail("postures = '' is empty");
    } catch (const std::exception& e) {
      return fail(e.what());
    }
  }
  if (!(cartesian_ridge >= 0.0) || !std::isfinite(cartesian_ridge))
    return fail("cartesian_ridge = " + Num(cartesian_ridge) + " must be finite and >= 0");
  return true;
}

CalibrationResult Calibrate(const CalibrateInputs& in, const CalibrateOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("calibrate options: " + why);
  if (!in.arm.IsValid(&why)) throw std::invalid_argument("arm: " + why);
  const TrialTable& table = in.trials;
  CalibrationReport report;
  stiffness::ProposedModel base;
  base.arm = in.arm;
  base.options.endpoint = options.endpoint;

  // --- Selection.
  std::vector<bool> selected(table.rows.size(), true);
  std::set<int> listed;
  if (options.postures != "thesis" && options.postures != "all")
    for (int p : ParseIntList(options.postures, "postures")) listed.insert(p);
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const TrialRow& row = table.rows[r];
    std::string reason;
    if (options.postures == "thesis" && !row.used_in_thesis)
      reason = "used_in_thesis = 0 (the thesis judged posture " + std::to_string(row.posture) +
               " unreliable)";
    else if (!listed.empty() && !listed.count(row.posture))
      reason = "posture not in --postures " + options.postures;
    else if (std::count(options.exclude_postures.begin(), options.exclude_postures.end(),
                        row.posture))
      reason = "posture excluded by option";
    else if (std::count(options.exclude_lines.begin(), options.exclude_lines.end(), row.line))
      reason = "line excluded by option";
    if (!reason.empty()) {
      selected[r] = false;
      report.excluded.push_back(table.Where(row) + ": " + reason);
    }
  }
  for (int p : listed) {
    bool found = false;
    for (const auto& row : table.rows) found |= row.posture == p;
    if (!found)
      throw std::invalid_argument("--postures lists posture " + std::to_string(p) +
                                  " which " + table.file + " does not contain");
  }

  // --- Exact duplicates (the thesis table repeats matrices at different postures).
  for (const auto& group : FindDuplicateMeasurements(table)) {
    std::ostringstream s;
    bool any_selected = false;
    s << "identical stiffness matrices (kxx = " << table.rows[group[0]].k(0, 0) << ") at";
    for (std::size_t r : group) {
      s << " " << table.Where(table.rows[r]) << " (posture " << table.rows[r].posture << ", level "
        << table.rows[r].level << (selected[r] ? "" : ", not selected") << ")";
      any_selected |= selected[r];
    }
    s << ": a copy in the source table, at most one of them is that posture's measurement";
    if (!any_selected) {
      report.warnings.push_back(s.str() + "; none selected");
      continue;
    }
    if (options.duplicates == DuplicatePolicy::kError)
      throw std::runtime_error(s.str() + " (--duplicates error)");
    if (options.duplicates == DuplicatePolicy::kDrop) {
      for (std::size_t r : group)
        if (selected[r]) {
          selected[r] = false;
          report.excluded.push_back(table.Where(table.rows[r]) + ": duplicate measurement dropped");
        }
      report.warnings.push_back(s.str() + "; all dropped (--duplicates drop)");
    } else {
      report.warnings.push_back(s.str() + "; kept as printed (--duplicates keep, the thesis used them)");
    }
  }

  // --- Levels: every selected posture must have been measured at every level.
  std::set<double> levels;
  std::set<int> postures;
  for (std::size_t r = 0; r < table.rows.size(); ++r)
    if (selected[r]) {
      levels.insert(table.rows[r].level);
      postures.insert(table.rows[r].posture);
    }
  if (postures.empty()) throw std::runtime_error(table.file + ": no trial rows selected");
  for (int posture : postures)
    for (double level : levels) {
      bool in_file = false, kept = false;
      std::size_t first_line = 0;
      for (std::size_t r = 0; r < table.rows.size(); ++r) {
        const auto& row = table.rows[r];
        if (row.posture != posture) continue;
        if (!first_line) first_line = row.line;
        if (row.level == level) {
          in_file = true;
          kept |= selected[r];
        }
      }
      if (!in_file)
        throw core::InputError(table.file, first_line, "level",
                               "posture " + std::to_string(posture) + " has no row at level " +
                                   Num(level) + " (other selected postures do); exclude it");
      if (!kept)
        report.warnings.push_back(table.file + ":" + std::to_string(first_line) + ": posture " +
                                  std::to_string(posture) + " lacks level " + Num(level) +
                                  " after exclusions");
    }

  // --- Postures: measured q or planar IK; singular postures refused.
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    if (!selected[r]) continue;
    const TrialRow& row = table.rows[r];
    FitTrial t;
    t.posture = row.posture;
    t.level = row.level;
    t.p = row.p;
    t.coc = row.coc;
    t.dims = table.dims;
    t.k = row.k;
    double reach = 0.0;
    if (row.has_q) {
      t.q = row.q;
    } else {
      if (!in.positions)
        throw core::InputError(table.file, row.line, "posture",
                               "no q1..q7 columns and no positions file to solve the posture");
      const auto it = in.positions->hand.find(row.posture);
      if (it == in.positions->hand.end())
        throw core::InputError(table.file, row.line, "posture",
                               "posture " + std::to_string(row.posture) + " is not in " +
                                   in.positions->file);
      if (std::abs(it->second.z()) > 1e-9)
        throw core::InputError(in.positions->file, in.positions->line.at(row.posture), "z",
                               "z = " + Num(it->second.z()) +
                                   " m: the planar IK needs the hand at shoulder height (z = 0); "
                                   "give measured q1..q7 for other postures");
      const arm::PlanarIkResult ik = arm::SolvePlanarIk(in.arm, it->second.head<2>(), options.endpoint);
      if (!ik.reachable)
        throw core::InputError(table.file, row.line, "posture",
                               "posture " + std::to_string(row.posture) + " unreachable: " + ik.reason);
      t.q = ik.q;
      reach = ik.reach_residual;
    }
    PreparePosture(base, &t);
    if (t.manipulability < base.options.min_manipulability)
      throw core::InputError(table.file, row.line, "posture",
                             "posture " + std::to_string(row.posture) +
                                 " is singular: manipulability " + Num(t.manipulability) +
                                 " m^3 below the estimator's threshold " +
                                 Num(base.options.min_manipulability) + " m^3; exclude it");
    const Eigen::MatrixXd kb = row.k.topLeftCorner(t.dims, t.dims);
    report.antisymmetry.push_back(0.5 * (kb - kb.transpose()).norm() / kb.norm());
    if (options.symmetrise) {
      const Eigen::MatrixXd s = 0.5 * (kb + kb.transpose());
      t.k.topLeftCorner(t.dims, t.dims) = s;
    }
    report.trials.push_back(t);
    report.trial_lines.push_back(row.line);
    report.reach_residuals.push_back(reach);
  }

  // --- (a) The thesis' estimator: eq. 4.4 -> 4.11 -> 4.17.
  const ThesisFit thesis = FitThesis(report.trials, options.fit_p0);
  report.kbar = thesis.kbar;
  report.gains = thesis.gains;
  report.size_index = thesis.size_index;
  const stiffness::ProposedModel model = ModelWith(base, thesis.kbar.kbar, thesis.size_index.params);
  for (const auto& t : report.trials)
    report.fit_residuals.push_back(BlockNorm(PredictProposed(model, t) - t.k, t.dims) /
                                   BlockNorm(t.k, t.dims));

  // --- (c) Cartesian alternative.
  CartesianFitOptions copt;
  copt.ridge = options.cartesian_ridge;
  report.cartesian = FitCartesian(report.trials, thesis.kbar.kbar, copt);
  report.cartesian_size_index = FitGains(report.cartesian.gains, options.fit_p0);

  // --- Scores.
  const bool fit_p0 = options.fit_p0;
  auto thesis_trainer = [base, fit_p0](const std::vector<FitTrial>& train) -> Predictor {
    const ThesisFit f = FitThesis(train, fit_p0);
    const auto m = ModelWith(base, f.kbar.kbar, f.size_index.params);
    return [m](const FitTrial& t) { return PredictProposed(m, t); };
  };
  auto cartesian_trainer = [base, fit_p0, copt](bool psd) {
    CartesianFitOptions o = copt;
    o.psd = psd;
    return [base, fit_p0, o](const std::vector<FitTrial>& train) -> Predictor {
      const ThesisFit seed = FitThesis(train, fit_p0);
      const CartesianFit f = FitCartesian(train, seed.kbar.kbar, o);
      const auto m = ModelWith(base, f.kbar, FitGains(f.gains, fit_p0).params);
      return [m](const FitTrial& t) { return PredictProposed(m, t); };
    };
  };
  auto previous_trainer = [](bool quadratic) {
    return [quadratic](const std::vector<FitTrial>& train) -> Predictor {
      const auto c = FitPrevious(train, quadratic);
      return [c](const FitTrial& t) { return PredictPrevious(c, t); };
    };
  };
  const auto table42 = stiffness::PreviousMethodCoefficients::Thesis();
  auto table42_trainer = [table42](const std::vector<FitTrial>&) -> Predictor {
    return [table42](const FitTrial& t) { return PredictPrevious(table42, t); };
  };
  struct Candidate {
    const char* name;
    const char* description;
    Trainer train;
  } candidates[] = {
      {"thesis", "proposed model, eq. 4.4 + 4.11 + 4.17 (the default)", thesis_trainer},
      {"cartesian-psd", "proposed model, Kbar = L L^T (symmetric PSD) and c(m) fitted to the "
                        "Cartesian prediction, ridge on Kbar, then eq. 4.17",
       cartesian_trainer(true)},
      {"cartesian-general", "proposed model, general Kbar (diag >= 0) and c(m) fitted to the "
                            "Cartesian prediction, ridge on Kbar, then eq. 4.17",
       cartesian_trainer(false)},
      {"previous-table-4.2", "previous method with the thesis' Table 4.2 (not refitted)",
       table42_trainer},
      {"previous-quadratic", "previous method refitted, full quadratic + m COC (7 per axis; "
                             "minimum-norm LS when underdetermined)",
       previous_trainer(true)},
      {"previous-linear", "previous method refitted, p00 + p10 x + p01 y + m COC (4 per axis)",
       previous_trainer(false)},
  };
  for (const auto& c : candidates) {
    EstimatorScore s;
    s.name = c.name;
    s.description = c.description;
    Score(report.trials, c.train, options.lopo, &s);
    report.scores.push_back(s);
  }

  // --- The calibration file.
  CalibrationResult result;
  result.report = report;
  calibration::CalibrationFile& file = result.file;
  file.label = in.label.empty() ? "tonus calibrate of " + table.file : in.label;
  file.model = model;
  std::ostringstream src;
  src << "arm: " << in.arm_source << ".\n"
      << "trials: " << table.file << " (" << report.trials.size() << " rows of "
      << table.rows.size() << "; selection '" << options.postures << "'"
      << (options.symmetrise ? ", symmetrised (K + K^T)/2" : ", matrices as printed") << ", "
      << (table.dims == 2 ? "planar 2x2" : "3x3") << ").\n"
      << "postures: "
      << (table.has_q ? "measured q1..q7 of the trials file"
                      : "planar IK (spec §2.9: arm horizontal at shoulder height, wrist straight, "
                        "elbow outside) of the hand positions in " +
                            (in.positions ? in.positions->file : std::string("?")) +
                            " (the thesis' layout is an assumption: docs/calibration.md)")
      << ".\n"
      << "p: " << (table.has_p ? "the trials file's p column" : "p = 2 level (both muscles at "
                                                                "level m of MVC, spec §2.5)")
      << "; COC: " << (table.has_coc ? "the coc column" : "COC = 100 level (= 50 p)") << ".\n"
      << "kbar_j: eq. 4.4 (Ceres, diag >= 0) over the " << levels.size()
      << " levels' minimum (" << Num(*levels.begin()) << ") trials, J = "
      << (table.dims == 2 ? "x, y rows" : "all rows") << " of the "
      << (options.endpoint == arm::Endpoint::kPalm ? "palm" : "wrist")
      << " position Jacobian, G(q) of the arm above with f0 = 0.\n"
      << "c1, c2, p0: eq. 4.17 (Ceres, c1, c2 >= 0"
      << (options.fit_p0 ? ", p0 fitted" : ", p0 = p of the minimum level")
      << ") on the per-level gains of eq. 4.11 (c >= 1).\n"
      << "trials[].fit_residual: in-sample ||K_pred - K_meas||_F / ||K_meas||_F of this "
         "calibration; fit: the report of tonus calibrate (solves, gains, LOPO scores).";
  file.source = src.str();
  for (std::size_t i = 0; i < report.trials.size(); ++i) {
    calibration::TrialRecord rec;
    rec.posture = report.trials[i].posture;
    rec.level = report.trials[i].level;
    rec.p = report.trials[i].p;
    rec.q = report.trials[i].q;
    rec.reach_residual = report.reach_residuals[i];
    rec.fit_residual = report.fit_residuals[i];
    file.trials.push_back(rec);
  }

  YAML::Emitter y;
  y.SetDoublePrecision(8);
  y << YAML::BeginMap;
  y << YAML::Key << "options" << YAML::Value << YAML::Flow << YAML::BeginMap;
  y << YAML::Key << "postures" << YAML::Value << options.postures;
  y << YAML::Key << "duplicates" << YAML::Value
    << (options.duplicates == DuplicatePolicy::kKeep
            ? "keep"
            : options.duplicates == DuplicatePolicy::kDrop ? "drop" : "error");
  y << YAML::Key << "symmetrise" << YAML::Value << options.symmetrise;
  y << YAML::Key << "fit_p0" << YAML::Value << options.fit_p0;
  y << YAML::Key << "cartesian_ridge" << YAML::Value << options.cartesian_ridge << YAML::EndMap;
  if (in.positions) {
    y << YAML::Key << "positions" << YAML::Value << YAML::BeginMap;
    for (const auto& [posture, hand] : in.positions->hand)
      y << YAML::Key << posture << YAML::Value << YAML::Flow << YAML::BeginSeq << hand.x()
        << hand.y() << hand.z() << YAML::EndSeq;
    y << YAML::EndMap;
  }
  y << YAML::Key << "warnings" << YAML::Value << YAML::BeginSeq;
  for (const auto& w : report.warnings) y << w;
  for (const auto& w : report.size_index.warnings) y << w;
  y << YAML::EndSeq;
  y << YAML::Key << "excluded" << YAML::Value << YAML::BeginSeq;
  for (const auto& e : report.excluded) y << e;
  y << YAML::EndSeq;
  double a2 = 0;
  for (double a : report.antisymmetry) a2 += a * a;
  y << YAML::Key << "antisymmetry_rms" << YAML::Value
    << std::sqrt(a2 / static_cast<double>(std::max<std::size_t>(1, report.antisymmetry.size())));
  y << YAML::Key << "kbar_j" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "relative_residual" << YAML::Value << report.kbar.relative_residual;
  y << YAML::Key << "diag_at_bound" << YAML::Value << report.kbar.active_bounds;
  y << YAML::Key << "solve" << YAML::Value;
  EmitSummary(y, report.kbar.summary);
  y << YAML::EndMap;
  y << YAML::Key << "level_gains" << YAML::Value;
  EmitGains(y, report.gains, "joint_relative_residual");
  y << YAML::Key << "level_gain_solves" << YAML::Value << YAML::BeginSeq;
  for (const auto& g : report.gains) EmitSummary(y, g.summary);
  y << YAML::EndSeq;
  y << YAML::Key << "size_index" << YAML::Value;
  EmitSizeIndex(y, report.size_index);
  y << YAML::Key << "cartesian_alternative" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "level_gains" << YAML::Value;
  EmitGains(y, report.cartesian.gains, "cartesian_relative_residual");
  y << YAML::Key << "size_index" << YAML::Value;
  EmitSizeIndex(y, report.cartesian_size_index);
  y << YAML::Key << "solve" << YAML::Value;
  EmitSummary(y, report.cartesian.summary);
  y << YAML::Key << "kbar_j" << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < 7; ++i) {
    y << YAML::Flow << YAML::BeginSeq;
    for (int j = 0; j < 7; ++j) y << report.cartesian.kbar(i, j);
    y << YAML::EndSeq;
  }
  y << YAML::EndSeq << YAML::EndMap;
  y << YAML::Key << "quality" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : report.scores) {
    y << YAML::BeginMap << YAML::Key << "estimator" << YAML::Value << s.name;
    y << YAML::Key << "description" << YAML::Value << s.description;
    y << YAML::Key << "in_sample" << YAML::Value << s.in_sample;
    if (std::isfinite(s.lopo)) {
      y << YAML::Key << "lopo" << YAML::Value << s.lopo;
      y << YAML::Key << "lopo_per_posture" << YAML::Value << YAML::Flow << YAML::BeginMap;
      for (const auto& [p, e] : s.lopo_per_posture) y << YAML::Key << p << YAML::Value << e;
      y << YAML::EndMap;
    }
    y << YAML::EndMap;
  }
  y << YAML::EndSeq;
  y << YAML::EndMap;
  file.fit_yaml = y.c_str();
  result.report = report;
  return result;
}

std::string CalibrationReport::ScoreTable() const {
  std::ostringstream s;
  std::set<int> postures;
  for (const auto& t : trials) postures.insert(t.posture);
  s << "| estimator | in-sample | LOPO |";
  for (int p : postures) s << " P" << p << " |";
  s << "\n| --- | --- | --- |";
  for (std::size_t i = 0; i < postures.size(); ++i) s << " --- |";
  s << "\n";
  s << std::fixed << std::setprecision(3);
  for (const auto& sc : scores) {
    s << "| " << sc.name << " | " << sc.in_sample << " | " << sc.lopo << " |";
    for (int p : postures) {
      const auto it = sc.lopo_per_posture.find(p);
      if (it == sc.lopo_per_posture.end())
        s << " - |";
      else
        s << " " << it->second << " |";
    }
    s << "\n";
  }
  return s.str();
}

std::string CalibrationReport::Text() const {
  std::ostringstream s;
  s << std::setprecision(5);
  for (const auto& w : warnings) s << "warning: " << w << "\n";
  for (const auto& w : size_index.warnings) s << "warning: " << w << "\n";
  s << "trials: " << trials.size() << " fitted, " << excluded.size() << " excluded\n";
  for (std::size_t i = 0; i < trials.size(); ++i) {
    s << "  line " << trial_lines[i] << " P" << trials[i].posture << " level " << trials[i].level
      << " hand (" << trials[i].hand.x() << ", " << trials[i].hand.y() << ") q = ["
      << trials[i].q.transpose() << "] reach residual " << reach_residuals[i] << " m, fit error "
      << fit_residuals[i] << "\n";
  }
  auto solve = [&s](const SolveSummary& x) {
    s << "  " << x.problem << ": " << x.termination << ", " << x.iterations << " iterations, cost "
      << x.initial_cost << " -> " << x.final_cost << "\n";
  };
  s << "solves:\n";
  solve(kbar.summary);
  for (const auto& g : gains) solve(g.summary);
  solve(size_index.summary);
  solve(cartesian.summary);
  solve(cartesian_size_index.summary);
  s << "eq. 4.4 relative residual " << kbar.relative_residual << "; gains:";
  for (const auto& g : gains) s << " c(" << g.level << ") = " << g.c << " (res " << g.relative_residual << ")";
  s << "\nc1 = " << size_index.params.c1 << ", c2 = " << size_index.params.c2
    << ", p0 = " << size_index.params.p0 << " (rms " << size_index.rms << ")\n";
  s << ScoreTable();
  return s.str();
}

}  // namespace tonus::fitting
