// Cells: several operator/robot pipelines on one DDS domain, each isolated by a cell id that is
// a ROS 2 namespace in front of every Tonus topic (docs/dds.md, "Cells"). No cell = today's
// names: "rt/tonus/arm/stiffness"; cell "cell2" = "rt/cell2/tonus/arm/stiffness", which ROS 2
// tools show as "/cell2/tonus/arm/stiffness".
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace tonus::msg {

// Longest cell id: the status events carry topic names in a 95-character string, and the
// longest Tonus topic ("rt/tonus/controller/admittance", 30) plus "/<cell>" must fit.
inline constexpr std::size_t kMaxCellIdLength = 48;

// "" when `cell` is a valid cell id: a ROS 2 name token (letters, digits and '_', not starting
// with a digit, no "__", at most kMaxCellIdLength characters); else the error naming the value.
// The empty id is the default cell (no namespace) and is valid.
std::string CheckCellId(std::string_view cell);

// `topic` in `cell`'s namespace: "rt/<cell>/<rest>" for a ROS 2 style "rt/<rest>" name, the
// name unchanged when `cell` is empty or the name is not ROS 2 style.
std::string CellTopic(std::string_view cell, std::string_view topic);

// The default-cell name of a Tonus topic in any cell: "rt/<cell>/tonus/<rest>" ->
// "rt/tonus/<rest>"; any other name is returned unchanged.
std::string BaseTopic(std::string_view topic);

// The cell of a Tonus topic name ("cell2" for "rt/cell2/tonus/arm/stiffness", "" for a
// default-cell or non-Tonus name).
std::string CellOfTopic(std::string_view topic);

// "a,b,c" -> {"a","b","c"}, each checked by CheckCellId and non-empty, no repeats; throws
// std::invalid_argument naming the offending entry.
std::vector<std::string> ParseCellList(std::string_view text);

}  // namespace tonus::msg
