#include "damping/table.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/csv.hpp"
#include "core/text_file.hpp"

namespace tonus::damping {
namespace {

template <typename Matrix>
void EmitFlat(YAML::Emitter& out, const Matrix& a) {
  out << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j) out << a(i, j);
  out << YAML::EndSeq;
}

template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> ReadFlat(const YAML::Node& node, const std::string& where,
                                           const char* key) {
  const YAML::Node v = node[key];
  constexpr int n = Rows * Cols;
  if (!v || !v.IsSequence() || v.size() != n)
    throw std::runtime_error(where + ": key '" + key + "': expected a list of " +
                             std::to_string(n) + " numbers, got " +
                             (v ? std::to_string(v.size()) + " items" : "nothing"));
  Eigen::Matrix<double, Rows, Cols> m;
  for (int k = 0; k < n; ++k) {
    double x = 0;
    try {
      x = v[k].as<double>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(where + ": key '" + key + "' item " + std::to_string(k) +
                               ": not a number");
    }
    m(k / Cols, k % Cols) = x;
  }
  return m;
}

}  // namespace

const char* LevelName(int level) {
  switch (level) {
    case 0:
      return "low";
    case 1:
      return "mid";
    case 2:
      return "high";
  }
  return "invalid";
}

const char* LookupStatusText(LookupStatus status) {
  switch (status) {
    case LookupStatus::kOk:
      return "ok";
    case LookupStatus::kInvalidLevel:
      return "level not in 0..2";
    case LookupStatus::kNonFiniteQuery:
      return "query configuration is not finite";
    case LookupStatus::kNoEntries:
      return "no table entry at this level";
    case LookupStatus::kWrongSpace:
      return "query space does not match the lookup space";
  }
  return "?";
}

std::string NotPositiveDefinite(const Eigen::Matrix3d& a, const char* unit) {
  if (!a.allFinite()) return "is not finite";
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (a + a.transpose()));
  const double smallest = eig.eigenvalues()[0];
  if (smallest > 0.0) return "";
  const Eigen::Vector3d dir = eig.eigenvectors().col(0);
  std::ostringstream msg;
  msg << "is not positive definite: its symmetric part has eigenvalue "
      << core::FormatDouble(smallest) << " " << unit << " <= 0 along (" << dir.x() << ", "
      << dir.y() << ", " << dir.z() << ") (diagonal " << a(0, 0) << ", " << a(1, 1) << ", "
      << a(2, 2) << "): negative or zero inertia/damping is not a physical arm";
  return msg.str();
}

bool ValidateTable(const DampingTable& t, std::string* why) {
  std::ostringstream msg;
  const auto source = t.metadata.find("source");
  if (source == t.metadata.end() || source->second.empty()) {
    msg << "metadata.source is missing: the table must say where its numbers come from";
  } else if (const std::string m_problem = NotPositiveDefinite(t.m, "kg"); !m_problem.empty()) {
    msg << "M_H " << m_problem;
  } else {
    int count[kNumLevels] = {0, 0, 0};
    for (std::size_t e = 0; e < t.entries.size() && msg.tellp() == 0; ++e) {
      const DampingEntry& a = t.entries[e];
      if (a.level < 0 || a.level >= kNumLevels) {
        msg << "entries[" << e << "].level = " << a.level << " must be 0, 1 or 2";
      } else if (!a.hand_position_m.allFinite() || !a.q_rad.allFinite() || !a.d.allFinite() ||
                 !a.d_spread.allFinite()) {
        msg << "entries[" << e << "] has non-finite numbers";
      } else if (const std::string d_problem = NotPositiveDefinite(a.d, "N s/m");
                 !d_problem.empty()) {
        msg << "entries[" << e << "].D_H " << d_problem;
      } else if (a.n_trials < 1) {
        msg << "entries[" << e << "].n_trials = " << a.n_trials << " must be >= 1";
      } else {
        ++count[a.level];
        for (std::size_t o = 0; o < e; ++o) {
          const DampingEntry& b = t.entries[o];
          if (b.level == a.level && (b.hand_position_m - a.hand_position_m).norm() < 1e-9 &&
              (!a.has_q || !b.has_q || (a.q_rad - b.q_rad).norm() < 1e-9)) {
            msg << "entries[" << e << "] duplicates entries[" << o
                << "] (same configuration, level " << LevelName(a.level)
                << "): merge them with the builder";
            break;
          }
        }
      }
    }
    if (msg.tellp() == 0)
      for (int l = 0; l < kNumLevels; ++l)
        if (count[l] == 0) {
          msg << "no entry at level " << l << " (" << LevelName(l) << ")";
          break;
        }
    if (msg.tellp() == 0) return true;
  }
  if (why) *why = msg.str();
  return false;
}

std::string DampingTableYaml(const DampingTable& t) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "tonus-damping-table";
  out << YAML::Key << "version" << YAML::Value << 1;
  out << YAML::Key << "metadata" << YAML::Value << YAML::BeginMap;
  for (const auto& [key, value] : t.metadata) out << YAML::Key << key << YAML::Value << value;
  out << YAML::EndMap;
  out << YAML::Key << "units" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "M_H"
      << YAML::Value << "kg" << YAML::Key << "D_H" << YAML::Value << "N s/m" << YAML::Key
      << "hand_position_m" << YAML::Value << "m, base frame" << YAML::Key << "q_rad" << YAML::Value
      << "rad" << YAML::EndMap;
  out << YAML::Key << "M_H" << YAML::Value;
  EmitFlat(out, t.m);
  out << YAML::Key << "entries" << YAML::Value << YAML::BeginSeq;
  for (const auto& e : t.entries) {
    out << YAML::BeginMap;
    out << YAML::Key << "hand_position_m" << YAML::Value;
    EmitFlat(out, e.hand_position_m.transpose());
    if (e.has_q) {
      out << YAML::Key << "q_rad" << YAML::Value;
      EmitFlat(out, e.q_rad.transpose());
    }
    out << YAML::Key << "level" << YAML::Value << e.level;
    out << YAML::Key << "level_name" << YAML::Value << LevelName(e.level);
    out << YAML::Key << "D_H" << YAML::Value;
    EmitFlat(out, e.d);
    out << YAML::Key << "n_trials" << YAML::Value << e.n_trials;
    out << YAML::Key << "D_spread" << YAML::Value;
    EmitFlat(out, e.d_spread);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void WriteDampingTable(const std::string& path, const DampingTable& table) {
  std::string why;
  if (!ValidateTable(table, &why))
    throw std::runtime_error("refusing to write damping table '" + path + "': " + why);
  core::WriteFileAtomically(path, DampingTableYaml(table));
}

DampingTable ReadDampingTable(const std::string& path) {
  DampingTable t;
  try {
    const YAML::Node root = YAML::Load(core::ReadTextFile(path));
    if (!root["format"] || root["format"].as<std::string>() != "tonus-damping-table")
      throw std::runtime_error(path + ": key 'format': expected 'tonus-damping-table'");
    if (const YAML::Node md = root["metadata"]) {
      if (!md.IsMap()) throw std::runtime_error(path + ": key 'metadata': expected a map");
      for (const auto& kv : md) {
        // Nested metadata (e.g. generator settings written by hand) is kept as YAML text.
        t.metadata[kv.first.as<std::string>()] =
            kv.second.IsScalar() ? kv.second.as<std::string>() : YAML::Dump(kv.second);
      }
    }
    t.m = ReadFlat<3, 3>(root, path, "M_H");
    // Physical checks here too, so the message names the file line (validation below repeats
    // them for in-memory tables).
    const auto at_line = [&](const YAML::Node& node) {
      return path + ":" + std::to_string(node.Mark().line + 1);
    };
    if (const std::string problem = NotPositiveDefinite(t.m, "kg"); !problem.empty())
      throw std::runtime_error(at_line(root["M_H"]) + ": field 'M_H': " + problem);
    const YAML::Node entries = root["entries"];
    if (!entries || !entries.IsSequence())
      throw std::runtime_error(path + ": key 'entries': expected a list");
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const YAML::Node n = entries[i];
      const std::string where = path + ": entries[" + std::to_string(i) + "]";
      DampingEntry e;
      e.hand_position_m = ReadFlat<3, 1>(n, where, "hand_position_m");
      if (n["q_rad"]) {
        e.q_rad = ReadFlat<7, 1>(n, where, "q_rad");
        e.has_q = true;
      }
      if (!n["level"]) throw std::runtime_error(where + ": key 'level' missing");
      e.level = n["level"].as<int>();
      e.d = ReadFlat<3, 3>(n, where, "D_H");
      if (const std::string problem = NotPositiveDefinite(e.d, "N s/m"); !problem.empty())
        throw std::runtime_error(at_line(n["D_H"]) + ": field 'entries[" + std::to_string(i) +
                                 "].D_H': " + problem);
      e.n_trials = n["n_trials"] ? n["n_trials"].as<int>() : 1;
      if (n["D_spread"]) e.d_spread = ReadFlat<3, 3>(n, where, "D_spread");
      t.entries.push_back(e);
    }
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  std::string why;
  if (!ValidateTable(t, &why)) throw std::runtime_error(path + ": " + why);
  return t;
}

bool LookupOptions::IsValid(std::string* why) const {
  std::ostringstream msg;
  if (k < 1 || k > kMaxNeighbours) {
    msg << "lookup.k = " << k << " must be in 1.." << kMaxNeighbours;
  } else if (!(power > 0.0 && std::isfinite(power))) {
    msg << "lookup.power = " << power << " must be > 0";
  } else if (!(radius > 0.0 && std::isfinite(radius))) {
    msg << "lookup.radius = " << radius << " must be > 0";
  } else if (!(exact_distance >= 0.0 && exact_distance < radius)) {
    msg << "lookup.exact_distance = " << exact_distance << " must be in [0, radius = " << radius
        << ")";
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

DampingLookup::DampingLookup(DampingTable table, const LookupOptions& options)
    : table_(std::move(table)), options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  if (!ValidateTable(table_, &why)) throw std::invalid_argument("damping table: " + why);
  for (std::size_t e = 0; e < table_.entries.size(); ++e) {
    const DampingEntry& entry = table_.entries[e];
    if (options_.space == LookupSpace::kJoint && !entry.has_q)
      throw std::invalid_argument("damping table: entries[" + std::to_string(e) +
                                  "] has no q_rad, required by a joint-space lookup");
    by_level_[entry.level].push_back(static_cast<int>(e));
  }
}

namespace {
void Reset(const Eigen::Matrix3d& m, DampingLookupResult* out) {
  out->m = m;
  out->valid = false;
  out->extrapolated = false;
  out->exact = false;
  out->n_used = 0;
  out->nearest_distance = 0.0;
  out->d.setZero();
}
}  // namespace

template <typename Distance>
void DampingLookup::LookupImpl(int level, Distance distance, DampingLookupResult* out) const {
  const std::vector<int>& candidates = by_level_[level];
  if (candidates.empty()) {
    out->status = LookupStatus::kNoEntries;
    return;
  }
  // k nearest by insertion into fixed arrays (tables hold tens of entries: a scan is cheapest).
  const int k = std::min<int>(options_.k, static_cast<int>(candidates.size()));
  std::array<int, LookupOptions::kMaxNeighbours> index{};
  std::array<double, LookupOptions::kMaxNeighbours> dist{};
  int n = 0;
  for (int candidate : candidates) {
    const double dc = distance(table_.entries[candidate]);
    if (n == k && dc >= dist[k - 1]) continue;
    int pos = n < k ? n++ : k - 1;
    while (pos > 0 && dist[pos - 1] > dc) {
      dist[pos] = dist[pos - 1];
      index[pos] = index[pos - 1];
      --pos;
    }
    dist[pos] = dc;
    index[pos] = candidate;
  }
  out->status = LookupStatus::kOk;
  out->valid = true;
  out->nearest_distance = dist[0];
  if (dist[0] <= options_.exact_distance || dist[0] > options_.radius) {
    out->exact = dist[0] <= options_.exact_distance;
    out->extrapolated = !out->exact;
    out->n_used = 1;
    out->used[0] = index[0];
    out->weight[0] = 1.0;
    out->d = table_.entries[index[0]].d;
    return;
  }
  double total = 0.0;
  for (int i = 0; i < n; ++i) {
    out->weight[i] = 1.0 / std::pow(dist[i], options_.power);
    total += out->weight[i];
  }
  for (int i = 0; i < n; ++i) {
    out->weight[i] /= total;
    out->used[i] = index[i];
    out->d += out->weight[i] * table_.entries[index[i]].d;
  }
  out->n_used = n;
}

void DampingLookup::LookupHand(const Eigen::Vector3d& hand_position_m, int level,
                               DampingLookupResult* out) const {
  Reset(table_.m, out);
  if (options_.space != LookupSpace::kHandPosition) {
    out->status = LookupStatus::kWrongSpace;
    return;
  }
  if (level < 0 || level >= kNumLevels) {
    out->status = LookupStatus::kInvalidLevel;
    return;
  }
  if (!hand_position_m.allFinite()) {
    out->status = LookupStatus::kNonFiniteQuery;
    return;
  }
  LookupImpl(
      level, [&](const DampingEntry& e) { return (e.hand_position_m - hand_position_m).norm(); },
      out);
}

void DampingLookup::LookupJoints(const JointVector& q_rad, int level,
                                 DampingLookupResult* out) const {
  Reset(table_.m, out);
  if (options_.space != LookupSpace::kJoint) {
    out->status = LookupStatus::kWrongSpace;
    return;
  }
  if (level < 0 || level >= kNumLevels) {
    out->status = LookupStatus::kInvalidLevel;
    return;
  }
  if (!q_rad.allFinite()) {
    out->status = LookupStatus::kNonFiniteQuery;
    return;
  }
  LookupImpl(
      level, [&](const DampingEntry& e) { return (e.q_rad - q_rad).norm(); }, out);
}

}  // namespace tonus::damping
