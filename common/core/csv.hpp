#pragma once
// Reading and writing numeric CSV tables with errors that name file, line and field.
//
// Files may start with '#' comment lines; the first non-comment line is the header. Every data
// row must have exactly as many fields as the header. Numbers are parsed strictly (the whole
// field must be a number); "nan"/"inf" are accepted by the parser so callers can reject them
// with their own, more specific message (see RequireFinite).

#include <cstddef>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace tonus::core {

// Thrown for malformed input; what() reads "<file>:<line>: field '<name>': <problem>", without
// ":<line>" when line is 0 (the file as a whole, e.g. "<file>: cannot open (No such file or
// directory)") and without "field ...: " when field is empty (a whole row or file); "-" is
// printed as empty too (older callers use it), field() returns it as given.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, std::size_t line, const std::string& field,
             const std::string& problem);
  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  std::size_t line_;
  std::string field_;
};

struct CsvTable {
  std::string file;                       // path it was read from (for messages)
  std::vector<std::string> header;        // column names in file order
  std::vector<std::vector<double>> rows;  // rows[i][j]: row i, column j
  std::vector<std::size_t> line_numbers;  // 1-based file line of each row
  std::vector<std::string> comments;      // leading '#' lines without the '#'

  // Column index by name, or nullopt.
  std::optional<std::size_t> Find(const std::string& name) const;
  // Column index by name; throws InputError (line 1 = header line) when missing.
  std::size_t Require(const std::string& name) const;
  // Throws InputError naming row and column when rows[row][col] is not finite.
  void RequireFinite(std::size_t row, std::size_t col) const;
  std::size_t header_line = 0;  // 1-based line of the header
};

// Reads a numeric CSV; throws InputError on I/O or format problems.
// `required` columns must be present in the header (any order, extra columns allowed).
CsvTable ReadCsv(const std::string& path, const std::vector<std::string>& required = {});

// Parses one header-less numeric line (as used by some recording formats); throws InputError.
std::vector<double> ParseNumericFields(const std::string& line, const std::string& file,
                                       std::size_t line_number);

// Writes a file atomically: content goes to "<path>.tmp-<pid>" and is renamed over `path` only
// when complete, so a failed run never leaves a partial file in place of a good one.
void WriteFileAtomically(const std::string& path, const std::string& content);

// Formats a double with enough digits to round-trip (%.17g), "nan"/"inf" spelled out.
std::string FormatDouble(double value);

}  // namespace tonus::core
