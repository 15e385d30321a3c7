#include "messages/cell.hpp"

#include <algorithm>
#include <stdexcept>

namespace tonus::msg {
namespace {
bool IsLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }
constexpr std::string_view kRt = "rt/";
constexpr std::string_view kTonus = "tonus/";
}  // namespace

std::string CheckCellId(std::string_view cell) {
  if (cell.empty()) return "";
  const std::string quoted = "'" + std::string(cell) + "'";
  const std::string rule =
      ": a cell id is a ROS 2 name token (letters, digits and '_', not starting with a digit, "
      "no '__')";
  if (cell.size() > kMaxCellIdLength)
    return "cell id " + quoted + " is longer than " + std::to_string(kMaxCellIdLength) +
           " characters";
  if (IsDigit(cell.front())) return "cell id " + quoted + " starts with a digit" + rule;
  for (char c : cell)
    if (!IsLetter(c) && !IsDigit(c) && c != '_')
      return "cell id " + quoted + " contains '" + std::string(1, c) + "'" + rule;
  if (cell.find("__") != std::string_view::npos)
    return "cell id " + quoted + " contains '__'" + rule;
  return "";
}

std::string CellTopic(std::string_view cell, std::string_view topic) {
  if (cell.empty() || topic.substr(0, kRt.size()) != kRt) return std::string(topic);
  return std::string(kRt) + std::string(cell) + "/" + std::string(topic.substr(kRt.size()));
}

std::string CellOfTopic(std::string_view topic) {
  if (topic.substr(0, kRt.size()) != kRt) return "";
  const std::string_view rest = topic.substr(kRt.size());
  const std::size_t slash = rest.find('/');
  if (slash == std::string_view::npos || slash == 0) return "";
  const std::string_view cell = rest.substr(0, slash);
  // "rt/tonus/myo/emg" is the default cell; "rt/tonus/tonus/myo/emg" is the cell "tonus".
  if (rest.substr(slash + 1, kTonus.size()) != kTonus) return "";
  if (!CheckCellId(cell).empty()) return "";
  return std::string(cell);
}

std::string BaseTopic(std::string_view topic) {
  const std::string cell = CellOfTopic(topic);
  if (cell.empty()) return std::string(topic);
  return std::string(kRt) + std::string(topic.substr(kRt.size() + cell.size() + 1));
}

std::vector<std::string> ParseCellList(std::string_view text) {
  std::vector<std::string> cells;
  std::size_t i = 0;
  while (i <= text.size()) {
    std::size_t j = text.find(',', i);
    if (j == std::string_view::npos) j = text.size();
    const std::string cell(text.substr(i, j - i));
    if (cell.empty())
      throw std::invalid_argument("cell list '" + std::string(text) + "' has an empty entry");
    if (const std::string why = CheckCellId(cell); !why.empty()) throw std::invalid_argument(why);
    if (std::find(cells.begin(), cells.end(), cell) != cells.end())
      throw std::invalid_argument("cell list '" + std::string(text) + "' names '" + cell +
                                  "' twice");
    cells.push_back(cell);
    i = j + 1;
  }
  return cells;
}

}  // namespace tonus::msg
