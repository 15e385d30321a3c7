#include "recording/row_reader.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/csv.hpp"
#include "core/text_file.hpp"

namespace tonus::recording {

std::string RowIssue::ToString() const {
  return file + ":" + std::to_string(line) + ": field '" + field + "': " + problem +
         (row_skipped ? " (row skipped)" : " (row kept)");
}

void ReadReport::Merge(const ReadReport& other) {
  issues.insert(issues.end(), other.issues.begin(), other.issues.end());
  rows_read += other.rows_read;
  rows_kept += other.rows_kept;
  rows_skipped += other.rows_skipped;
  non_monotonic += other.non_monotonic;
  issues_dropped += other.issues_dropped;
  notes.insert(notes.end(), other.notes.begin(), other.notes.end());
}

std::string ReadReport::Summary() const {
  std::ostringstream out;
  out << rows_read << " rows read, " << rows_kept << " kept, " << rows_skipped << " skipped, "
      << non_monotonic << " with non-monotonic stamps";
  if (issues_dropped > 0) out << " (" << issues_dropped << " further issues not listed)";
  out << "\n";
  for (const auto& note : notes) out << "note: " << note << "\n";
  for (const auto& issue : issues) out << issue.ToString() << "\n";
  return out.str();
}

bool ReadOptions::IsValid(std::string* why) const {
  std::ostringstream msg;
  if (imu_join_tolerance_us < 0)
    msg << "imu_join_tolerance_us = " << imu_join_tolerance_us << " must be >= 0";
  if (msg.str().empty()) return true;
  if (why) *why = msg.str();
  return false;
}

namespace detail {

void SplitCsvLine(const std::string& line, std::vector<std::string>* fields) {
  std::size_t count = 0;
  std::size_t begin = 0;
  while (true) {
    std::size_t end = line.find(',', begin);
    const std::size_t stop = end == std::string::npos ? line.size() : end;
    std::size_t a = begin, b = stop;
    while (a < b && (line[a] == ' ' || line[a] == '\t' || line[a] == '\r')) ++a;
    while (b > a && (line[b - 1] == ' ' || line[b - 1] == '\t' || line[b - 1] == '\r')) --b;
    if (count < fields->size())
      (*fields)[count].assign(line, a, b - a);
    else
      fields->emplace_back(line, a, b - a);
    ++count;
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  fields->resize(count);
}

namespace {
bool IsBlankOrComment(const std::string& line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first == std::string::npos || line[first] == '#';
}
}  // namespace

RowReader::RowReader(const std::string& path, const std::vector<std::string>& columns,
                     const ReadOptions& options, ReadReport* report)
    : path_(path), columns_(columns), options_(options), report_(report), in_(path) {
  core::RequireReadable(path);
  while (std::getline(in_, line_)) {
    ++line_number_;
    if (IsBlankOrComment(line_)) continue;
    SplitCsvLine(line_, &fields_);
    header_fields_ = fields_.size();
    for (const auto& name : columns_) {
      std::size_t found = header_fields_;
      for (std::size_t i = 0; i < header_fields_; ++i)
        if (fields_[i] == name) found = i;
      if (found == header_fields_)
        throw core::InputError(path, line_number_, name,
                               "missing column in header '" + line_ + "'");
      column_index_.push_back(found);
    }
    return;
  }
  throw core::InputError(path, line_number_, "", "no header line (empty file)");
}

bool RowReader::Next() {
  while (std::getline(in_, line_)) {
    ++line_number_;
    if (IsBlankOrComment(line_)) continue;
    ++report_->rows_read;
    SplitCsvLine(line_, &fields_);
    if (fields_.size() != header_fields_) {
      Skip("", "row has " + std::to_string(fields_.size()) + " fields, header has " +
                   std::to_string(header_fields_));
      continue;
    }
    return true;
  }
  return false;
}

bool RowReader::Int64(std::size_t index, int64_t* value) {
  const std::string& text = fields_[column_index_[index]];
  const auto result = std::from_chars(text.data(), text.data() + text.size(), *value);
  if (text.empty() || result.ec != std::errc() || result.ptr != text.data() + text.size()) {
    Skip(columns_[index], "'" + text + "' is not an integer");
    return false;
  }
  return true;
}

bool RowReader::Double(std::size_t index, double* value) {
  const std::string& text = fields_[column_index_[index]];
  char* end = nullptr;
  errno = 0;
  const double v = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    Skip(columns_[index], "'" + text + "' is not a number");
    return false;
  }
  if (!std::isfinite(v)) {
    Skip(columns_[index], "value '" + text + "' is not finite");
    return false;
  }
  *value = v;
  return true;
}

void RowReader::Add(RowIssue issue) {
  if (options_.strict) throw core::InputError(issue.file, issue.line, issue.field, issue.problem);
  if (report_->issues.size() < options_.max_issues_kept)
    report_->issues.push_back(std::move(issue));
  else
    ++report_->issues_dropped;
}

void RowReader::Skip(const std::string& column, const std::string& problem) {
  ++report_->rows_skipped;
  Add(RowIssue{path_, line_number_, column, problem, true});
}

void RowReader::Warn(const std::string& column, const std::string& problem) {
  Add(RowIssue{path_, line_number_, column, problem, false});
}

}  // namespace detail
}  // namespace tonus::recording
