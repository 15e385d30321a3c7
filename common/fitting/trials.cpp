#include "fitting/trials.hpp"

#include <cmath>
#include <sstream>

#include "core/csv.hpp"

namespace tonus::fitting {
namespace {

const char* const kPlanar[] = {"kxx", "kxy", "kyx", "kyy"};
const char* const kFull[] = {"kxx", "kxy", "kxz", "kyx", "kyy", "kyz", "kzx", "kzy", "kzz"};

int IntegerField(const core::CsvTable& t, std::size_t row, std::size_t col, int min_value) {
  const double v = t.rows[row][col];
  if (v != std::floor(v) || v < min_value || v > 1e6)
    throw core::InputError(t.file, t.line_numbers[row], t.header[col],
                           "value " + core::FormatDouble(v) + " must be an integer >= " +
                               std::to_string(min_value));
  return static_cast<int>(v);
}

}  // namespace

TrialTable ReadTrials(const std::string& path) {
  const core::CsvTable t = core::ReadCsv(path, {"posture", "level", "kxx", "kxy", "kyx", "kyy"});
  TrialTable out;
  out.file = path;
  out.comments = t.comments;
  const bool any_z = t.Find("kxz") || t.Find("kyz") || t.Find("kzx") || t.Find("kzy") ||
                     t.Find("kzz");
  if (any_z) {
    for (const char* name : kFull) t.Require(name);  // all nine or an error naming the missing one
    out.dims = 3;
  }
  std::size_t k_col[9];
  if (out.dims == 3)
    for (int i = 0; i < 9; ++i) k_col[i] = t.Require(kFull[i]);
  else
    for (int i = 0; i < 4; ++i) k_col[i] = t.Require(kPlanar[i]);
  std::size_t q_col[7];
  int q_found = 0;
  for (int j = 0; j < 7; ++j)
    if (auto c = t.Find("q" + std::to_string(j + 1))) {
      q_col[j] = *c;
      ++q_found;
    }
  if (q_found != 0 && q_found != 7) {
    for (int j = 0; j < 7; ++j) t.Require("q" + std::to_string(j + 1));
  }
  out.has_q = q_found == 7;
  const auto p_col = t.Find("p");
  const auto coc_col = t.Find("coc");
  const auto used_col = t.Find("used_in_thesis");
  out.has_p = p_col.has_value();
  out.has_coc = coc_col.has_value();
  out.has_used = used_col.has_value();
  const std::size_t posture_col = t.Require("posture"), level_col = t.Require("level");

  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    for (std::size_t c = 0; c < t.rows[r].size(); ++c) t.RequireFinite(r, c);
    TrialRow row;
    row.line = t.line_numbers[r];
    row.posture = IntegerField(t, r, posture_col, 0);
    row.level = t.rows[r][level_col];
    if (row.level < 0.0 || row.level > 1.0)
      throw core::InputError(t.file, row.line, "level",
                             "value " + core::FormatDouble(row.level) +
                                 " must be a fraction of maximum activity in [0, 1]");
    if (out.dims == 3) {
      for (int i = 0; i < 9; ++i) row.k(i / 3, i % 3) = t.rows[r][k_col[i]];
    } else {
      for (int i = 0; i < 4; ++i) row.k(i / 2, i % 2) = t.rows[r][k_col[i]];
    }
    row.p = p_col ? t.rows[r][*p_col] : PFromLevel(row.level);
    if (row.p < 0.0)
      throw core::InputError(t.file, row.line, "p",
                             "value " + core::FormatDouble(row.p) + " must be >= 0");
    row.coc = coc_col ? t.rows[r][*coc_col] : CocFromLevel(row.level);
    if (out.has_q) {
      row.has_q = true;
      for (int j = 0; j < 7; ++j) row.q[j] = t.rows[r][q_col[j]];
    }
    if (used_col) row.used_in_thesis = IntegerField(t, r, *used_col, 0) != 0;
    for (const TrialRow& other : out.rows)
      if (other.posture == row.posture && other.level == row.level)
        throw core::InputError(t.file, row.line, "level",
                               "posture " + std::to_string(row.posture) + " level " +
                                   core::FormatDouble(row.level) + " repeats line " +
                                   std::to_string(other.line));
    out.rows.push_back(row);
  }
  if (out.rows.empty()) throw core::InputError(t.file, t.header_line, "-", "no trial rows");
  return out;
}

PositionTable ReadPositions(const std::string& path) {
  const core::CsvTable t = core::ReadCsv(path, {"posture", "x", "y"});
  PositionTable out;
  out.file = path;
  const std::size_t pc = t.Require("posture"), xc = t.Require("x"), yc = t.Require("y");
  const auto zc = t.Find("z");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    for (std::size_t c = 0; c < t.rows[r].size(); ++c) t.RequireFinite(r, c);
    const int posture = IntegerField(t, r, pc, 0);
    if (out.hand.count(posture))
      throw core::InputError(t.file, t.line_numbers[r], "posture",
                             "posture " + std::to_string(posture) + " repeats line " +
                                 std::to_string(out.line[posture]));
    out.hand[posture] = Eigen::Vector3d(t.rows[r][xc], t.rows[r][yc], zc ? t.rows[r][*zc] : 0.0);
    out.line[posture] = t.line_numbers[r];
  }
  return out;
}

PositionTable ThesisLayout() {
  PositionTable out;
  out.file = "(built-in thesis layout)";
  for (int k = 0; k < 12; ++k) {
    out.hand[k] = Eigen::Vector3d(-0.1 * (k % 4 + 1), 0.2 + 0.1 * (k / 4), 0.0);
    out.line[k] = 0;
  }
  return out;
}

std::vector<std::vector<std::size_t>> FindDuplicateMeasurements(const TrialTable& table) {
  std::vector<std::vector<std::size_t>> groups;
  std::vector<bool> grouped(table.rows.size(), false);
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    if (grouped[i]) continue;
    std::vector<std::size_t> group{i};
    for (std::size_t j = i + 1; j < table.rows.size(); ++j)
      if (!grouped[j] && table.rows[j].k == table.rows[i].k) {
        group.push_back(j);
        grouped[j] = true;
      }
    if (group.size() > 1) groups.push_back(group);
  }
  return groups;
}

}  // namespace tonus::fitting
