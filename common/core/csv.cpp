#include "core/csv.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/text_file.hpp"

namespace tonus::core {
namespace {

std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream stream(line);
  while (std::getline(stream, field, ',')) fields.push_back(Trim(field));
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

bool ParseDouble(const std::string& text, double* value) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return false;
  // ERANGE: overflow (+-HUGE_VAL) is out of range; underflow gives a subnormal or zero, which is
  // the exact value a writer's "%.17g" of a subnormal meant (the monitor writes such values).
  if (errno == ERANGE && !std::isfinite(v)) return false;
  *value = v;
  return true;
}

}  // namespace

namespace {

// "<file>[:<line>]: [field '<name>': ]<problem>": no line 0 (the file as a whole) and no field
// when there is none to name ("" or the legacy "-").
std::string FormatInputError(const std::string& file, std::size_t line, const std::string& field,
                             const std::string& problem) {
  std::string text = file;
  if (line > 0) text += ":" + std::to_string(line);
  text += ": ";
  if (!field.empty() && field != "-") text += "field '" + field + "': ";
  return text + problem;
}

}  // namespace

InputError::InputError(const std::string& file, std::size_t line, const std::string& field,
                       const std::string& problem)
    : std::runtime_error(FormatInputError(file, line, field, problem)),
      file_(file),
      line_(line),
      field_(field) {}

std::optional<std::size_t> CsvTable::Find(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  return std::nullopt;
}

std::size_t CsvTable::Require(const std::string& name) const {
  if (auto index = Find(name)) return *index;
  throw InputError(file, header_line, name, "missing column (header has " +
                                                std::to_string(header.size()) + " columns)");
}

void CsvTable::RequireFinite(std::size_t row, std::size_t col) const {
  if (!std::isfinite(rows.at(row).at(col)))
    throw InputError(file, line_numbers.at(row), header.at(col),
                     "value " + FormatDouble(rows[row][col]) + " is not finite");
}

std::vector<double> ParseNumericFields(const std::string& line, const std::string& file,
                                       std::size_t line_number) {
  const auto fields = SplitFields(line);
  std::vector<double> values(fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i)
    if (!ParseDouble(fields[i], &values[i]))
      throw InputError(file, line_number, "#" + std::to_string(i + 1),
                       "'" + fields[i] + "' is not a number");
  return values;
}

CsvTable ReadCsv(const std::string& path, const std::vector<std::string>& required) {
  std::ifstream in = OpenForReading(path);
  CsvTable table;
  table.file = path;
  std::string line;
  std::size_t line_number = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string trimmed = Trim(line);
    if (trimmed.empty()) continue;
    if (trimmed[0] == '#') {
      if (!have_header) table.comments.push_back(Trim(trimmed.substr(1)));
      continue;
    }
    if (!have_header) {
      table.header = SplitFields(trimmed);
      table.header_line = line_number;
      have_header = true;
      for (std::size_t i = 0; i < table.header.size(); ++i) {
        if (table.header[i].empty())
          throw InputError(path, line_number, "#" + std::to_string(i + 1), "empty column name");
        for (std::size_t j = 0; j < i; ++j)
          if (table.header[j] == table.header[i])
            throw InputError(path, line_number, table.header[i], "duplicate column name");
      }
      continue;
    }
    const auto fields = SplitFields(trimmed);
    if (fields.size() < table.header.size())
      throw InputError(path, line_number, table.header[fields.size()],
                       "missing: the row has " + std::to_string(fields.size()) +
                           " fields, the header (line " + std::to_string(table.header_line) +
                           ") has " + std::to_string(table.header.size()) + " columns");
    if (fields.size() > table.header.size())
      throw InputError(path, line_number, "",
                       "the row has " + std::to_string(fields.size()) +
                           " fields, the header (line " + std::to_string(table.header_line) +
                           ") names only " + std::to_string(table.header.size()) + " columns");
    std::vector<double> row(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i)
      if (!ParseDouble(fields[i], &row[i]))
        throw InputError(path, line_number, table.header[i], "'" + fields[i] + "' is not a number");
    table.rows.push_back(std::move(row));
    table.line_numbers.push_back(line_number);
  }
  if (!have_header) throw InputError(path, 0, "", "no header line (only comments or blank lines)");
  for (const auto& name : required) table.Require(name);
  return table;
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + tmp + "'");
    out << content;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw std::runtime_error("write to '" + tmp + "' failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "'");
  }
}

std::string FormatDouble(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace tonus::core
