#include "damping/builder.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/csv.hpp"

namespace tonus::damping {
namespace {

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

std::string Trial(const IdentifiedTrial& t, std::size_t i) {
  return "trial " + std::to_string(i) + (t.label.empty() ? "" : " '" + t.label + "'");
}

}  // namespace

bool BuildOptions::IsValid(std::string* why) const {
  if (same_cell_distance >= 0.0 && std::isfinite(same_cell_distance)) return true;
  if (why)
    *why = "build.same_cell_distance = " + core::FormatDouble(same_cell_distance) + " must be >= 0";
  return false;
}

BuildResult BuildDampingTable(const std::vector<IdentifiedTrial>& trials,
                              const std::map<std::string, std::string>& metadata,
                              const BuildOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  if (trials.empty()) throw std::invalid_argument("damping builder: no trials");
  // Group trials into cells (same level, configuration within same_cell_distance).
  std::vector<std::vector<std::size_t>> cells;
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const IdentifiedTrial& t = trials[i];
    if (t.level < 0 || t.level >= kNumLevels)
      throw std::invalid_argument("damping builder: " + Trial(t, i) +
                                  ": level = " + std::to_string(t.level) + " must be 0, 1 or 2");
    if (!t.result.damping.allFinite() || !t.result.inertia.allFinite() ||
        !t.hand_position_m.allFinite() || (t.has_q && !t.q_rad.allFinite()))
      throw std::invalid_argument("damping builder: " + Trial(t, i) + " has non-finite numbers");
    bool placed = false;
    for (auto& cell : cells) {
      const IdentifiedTrial& first = trials[cell.front()];
      if (first.level != t.level) continue;
      if ((first.hand_position_m - t.hand_position_m).norm() > options.same_cell_distance) continue;
      if (first.has_q && t.has_q && (first.q_rad - t.q_rad).norm() > options.same_cell_distance)
        continue;
      cell.push_back(i);
      placed = true;
      break;
    }
    if (!placed) cells.push_back({i});
  }

  BuildResult out;
  out.table.metadata = metadata;
  BuildSummary& sum = out.summary;
  sum.n_trials = static_cast<int>(trials.size());
  sum.n_cells = static_cast<int>(cells.size());
  Eigen::Matrix3d m_sum = Eigen::Matrix3d::Zero(), m_sq = Eigen::Matrix3d::Zero();
  for (const auto& t : trials) {
    m_sum += t.result.inertia;
    m_sq += t.result.inertia.cwiseAbs2();
  }
  const double nt = static_cast<double>(trials.size());
  out.table.m = m_sum / nt;
  if (trials.size() > 1)
    sum.m_spread = ((m_sq - nt * out.table.m.cwiseAbs2()) / (nt - 1.0)).cwiseMax(0.0).cwiseSqrt();

  for (const auto& cell : cells) {
    DampingEntry e;
    const IdentifiedTrial& first = trials[cell.front()];
    e.level = first.level;
    e.has_q = true;
    Eigen::Matrix3d d_sum = Eigen::Matrix3d::Zero(), d_sq = Eigen::Matrix3d::Zero();
    Eigen::Vector3d p_sum = Eigen::Vector3d::Zero();
    JointVector q_sum = JointVector::Zero();
    for (std::size_t i : cell) {
      const IdentifiedTrial& t = trials[i];
      d_sum += t.result.damping;
      d_sq += t.result.damping.cwiseAbs2();
      p_sum += t.hand_position_m;
      q_sum += t.q_rad;
      e.has_q = e.has_q && t.has_q;  // q only when every repeat has it
    }
    const double n = static_cast<double>(cell.size());
    e.n_trials = static_cast<int>(cell.size());
    e.d = d_sum / n;
    e.hand_position_m = p_sum / n;
    e.q_rad = e.has_q ? JointVector(q_sum / n) : JointVector::Zero();
    if (cell.size() > 1) {
      e.d_spread = ((d_sq - n * e.d.cwiseAbs2()) / (n - 1.0)).cwiseMax(0.0).cwiseSqrt();
      CellSpread spread;
      spread.entry = static_cast<int>(out.table.entries.size());
      spread.n_trials = e.n_trials;
      spread.max_std = e.d_spread.maxCoeff();
      spread.relative_std = spread.max_std / std::max(1e-12, e.d.cwiseAbs().maxCoeff());
      sum.spreads.push_back(spread);
    }
    const double sym_norm = (e.d + e.d.transpose()).norm();
    if (sym_norm > 0.0)
      sum.max_asymmetry = std::max(sum.max_asymmetry, (e.d - e.d.transpose()).norm() / sym_norm);
    if (options.symmetrize) e.d = 0.5 * (e.d + e.d.transpose());
    for (int a = 0; a < 3; ++a)
      if (e.d(a, a) <= 0.0)
        sum.warnings.push_back("entry at " + Vec(e.hand_position_m) + " level " +
                               LevelName(e.level) + ": D_H(" + std::to_string(a) + "," +
                               std::to_string(a) + ") = " + core::FormatDouble(e.d(a, a)) +
                               " N s/m is not positive");
    out.table.entries.push_back(e);
  }
  for (const auto& t : trials)
    for (const auto& w : t.result.summary.warnings)
      sum.warnings.push_back((t.label.empty() ? std::string("trial") : t.label) + ": " + w);
  if (!ValidateTable(out.table, &why)) throw std::invalid_argument("damping builder: " + why);
  return out;
}

std::vector<Eigen::Vector3d> DefaultTableOptions::DefaultPositions() {
  std::vector<Eigen::Vector3d> p;
  for (double y : {0.2, 0.3, 0.4})
    for (double x : {-0.1, 0.0, 0.1, 0.2}) p.emplace_back(x, y, 0.0);
  return p;
}

bool DefaultTableOptions::IsValid(std::string* why) const {
  std::ostringstream msg;
  std::string inner;
  if (positions.empty()) {
    msg << "default_table.positions is empty";
  } else if (!m.allFinite() || m.determinant() <= 0.0) {
    msg << "default_table.m must be finite with positive determinant";
  } else if (!(d_low.minCoeff() > 0.0) || !(k_low.minCoeff() > 0.0)) {
    msg << "default_table.d_low and k_low must be > 0";
  } else if (!(level_factor[0] > 0.0 && level_factor[1] > 0.0 && level_factor[2] > 0.0)) {
    msg << "default_table.level_factor must be > 0";
  } else if (!synthetic.IsValid(&inner)) {
    msg << "default_table." << inner;
  } else if (!identify.IsValid(&inner)) {
    msg << "default_table." << inner;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

void SyntheticArmImpedance(const DefaultTableOptions& o, const Eigen::Vector3d& p, int level,
                           Eigen::Matrix3d* m, Eigen::Matrix3d* d, Eigen::Matrix3d* k) {
  // Principal axes: along the shoulder-to-hand direction in the horizontal plane, across it,
  // vertical (endpoint impedance ellipses of the arm are elongated along the arm).
  const double theta = std::atan2(p.y(), p.x());
  const double reach = std::hypot(p.x(), p.y());
  Eigen::Matrix3d r;
  r << std::cos(theta), -std::sin(theta), 0.0, std::sin(theta), std::cos(theta), 0.0, 0.0, 0.0, 1.0;
  const double reach_factor = 1.0 + o.reach_gain * (reach - 0.3);
  *m = o.m;
  *d = r * (o.d_low * o.level_factor[level] * reach_factor).asDiagonal() * r.transpose();
  *k = r * (o.k_low * o.k_level_factor[level] * reach_factor).asDiagonal() * r.transpose();
}

BuildResult BuildDefaultDampingTable(const DefaultTableOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  std::vector<IdentifiedTrial> trials;
  for (std::size_t i = 0; i < o.positions.size(); ++i)
    for (int level = 0; level < kNumLevels; ++level) {
      Eigen::Matrix3d m, d, k;
      SyntheticArmImpedance(o, o.positions[i], level, &m, &d, &k);
      identification::SyntheticOptions so = o.synthetic;
      so.offset_m = o.positions[i];
      so.seed = o.synthetic.seed + 100 * i + static_cast<std::uint64_t>(level);
      IdentifiedTrial t;
      t.hand_position_m = o.positions[i];
      t.level = level;
      t.label = "synthetic P" + std::to_string(i) + " " + LevelName(level);
      t.result = identification::Identify(
          identification::GeneratePerturbation(m, d, k, so).recording, o.identify);
      t.result.frf = {};  // not needed in the table; keeps the build result small
      trials.push_back(std::move(t));
    }
  std::ostringstream gen, truth, ident, positions;
  positions << "hand positions [m, base frame]:";
  for (const auto& p : o.positions) positions << " " << Vec(p);
  const auto& s = o.synthetic;
  gen << "random-phase multisine per axis, flat " << s.f_min_hz << "-" << s.f_max_hz << " Hz, "
      << s.rms_displacement_m * 1e3 << " mm RMS, " << s.duration_s << " s at " << s.sample_rate_hz
      << " Hz, force noise " << s.force_noise_rel * 100 << " % of RMS force, position noise "
      << s.position_noise_rel * 100 << " %, seed " << s.seed << " + 100 * position index + level";
  truth << "M = [" << o.m.row(0) << "; " << o.m.row(1) << "; " << o.m.row(2) << "] kg; D = R diag("
        << o.d_low.transpose() << ") R^T N s/m at low level, R = "
        << "rotation to the shoulder-to-hand direction; level factors " << o.level_factor[0] << "/"
        << o.level_factor[1] << "/" << o.level_factor[2] << "; reach factor 1 + " << o.reach_gain
        << " (r - 0.3 m); K = R diag(" << o.k_low.transpose() << ") R^T N/m, level factors "
        << o.k_level_factor[0] << "/" << o.k_level_factor[1] << "/" << o.k_level_factor[2];
  ident << "Welch Hann " << o.identify.welch.segment_length_s << " s segments, "
        << o.identify.welch.overlap * 100 << " % overlap; fit " << o.identify.band_low_hz << "-"
        << o.identify.band_high_hz << " Hz (from bin " << o.identify.min_bin
        << "), coherence-weighted LS";
  const std::map<std::string, std::string> metadata = {
      {"source", "synthetic, literature-typical, not measured"},
      {"produced_by",
       "tonus damping::BuildDefaultDampingTable: generator -> identification::Identify per cell"},
      {"generator", gen.str()},
      {"true_impedance", truth.str()},
      {"identification", ident.str()},
      {"literature_range", "endpoint mass 0.5-2 kg, damping 5-50 N s/m (spec 2.8)"},
      {"positions", positions.str()},
  };
  return BuildDampingTable(trials, metadata);
}

BuildResult WriteDefaultDampingTable(const std::string& path, const DefaultTableOptions& options) {
  BuildResult result = BuildDefaultDampingTable(options);
  WriteDampingTable(path, result.table);
  return result;
}

}  // namespace tonus::damping
