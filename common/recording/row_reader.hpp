#pragma once
// Lenient line-by-line CSV reading behind every reader of this library (internal header).
// core::ReadCsv throws at the first bad row; recordings need the opposite policy (records.hpp):
// skip the row, note file/line/field/problem, go on. Header problems are file-level (no row of
// the file can be read) and always throw core::InputError.

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "recording/records.hpp"

namespace tonus::recording::detail {

class RowReader {
 public:
  // Opens `path` and reads its header (leading '#' lines and blank lines skipped); every name in
  // `columns` must be in it (any order, extra columns ignored). Throws core::InputError.
  RowReader(const std::string& path, const std::vector<std::string>& columns,
            const ReadOptions& options, ReadReport* report);

  // Advances to the next data row that has the header's field count; a row with another count
  // is reported (skipped) and passed over. Returns false at end of file.
  bool Next();

  std::size_t line() const { return line_number_; }
  const std::string& file() const { return path_; }

  // Parse column `index` (position in the constructor's `columns`). On failure the row is
  // reported as skipped (or InputError thrown in strict mode) and false is returned.
  bool Int64(std::size_t index, int64_t* value);
  bool Double(std::size_t index, double* value);  // finite values only

  // Reports the current row as skipped because of `column` (strict: throws).
  void Skip(const std::string& column, const std::string& problem);
  // Reports a problem of the current row that does not drop it (strict: throws).
  void Warn(const std::string& column, const std::string& problem);
  // Counts a kept row.
  void Keep() { ++report_->rows_kept; }

  const std::string& column_name(std::size_t index) const { return columns_[index]; }

 private:
  void Add(RowIssue issue);

  std::string path_;
  std::vector<std::string> columns_;
  std::vector<std::size_t> column_index_;  // field position of each requested column
  std::size_t header_fields_ = 0;
  const ReadOptions& options_;
  ReadReport* report_;
  std::ifstream in_;
  std::string line_;
  std::vector<std::string> fields_;
  std::size_t line_number_ = 0;
};

// Splits at commas into `fields` (trimmed of spaces, tabs and CR); reuses the vector's storage.
void SplitCsvLine(const std::string& line, std::vector<std::string>* fields);

}  // namespace tonus::recording::detail
