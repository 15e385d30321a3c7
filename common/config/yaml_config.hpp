#pragma once
// Reading service configuration from YAML with errors that name the file, the line and the
// dotted field path, e.g. "stiffness.yaml:7: field 'estimator.method': 'fast' is not one of
// proposed, previous". Unknown keys are errors too (a typo must not silently keep a default).
//
// Pattern: a config struct with defaults, filled field by field:
//   ConfigReader r = ConfigReader::FromFile(path);
//   r.Number("emg.lowpass_hz", &config.envelope.lowpass_hz);   // optional: keeps the default
//   r.Finish();                                                 // throws on unknown keys

#include <array>
#include <cstdint>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace tonus::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ConfigReader {
 public:
  static ConfigReader FromFile(const std::string& path);
  static ConfigReader FromText(const std::string& text, const std::string& name);
  ~ConfigReader();
  ConfigReader(ConfigReader&&) noexcept;

  bool Has(const std::string& path) const;
  // Each reads the field if present (leaving `value` untouched otherwise) and returns whether it
  // was present; with required = true a missing field is an error.
  bool Number(const std::string& path, double* value, bool required = false);
  bool Integer(const std::string& path, int64_t* value, bool required = false);
  bool Integer(const std::string& path, int* value, bool required = false);
  bool Bool(const std::string& path, bool* value, bool required = false);
  bool String(const std::string& path, std::string* value, bool required = false);
  bool Choice(const std::string& path, const std::vector<std::string>& allowed,
              std::string* value, bool required = false);
  template <std::size_t N>
  bool Numbers(const std::string& path, std::array<double, N>* values, bool required = false) {
    std::vector<double> v;
    if (!NumberList(path, N, &v, required)) return false;
    for (std::size_t i = 0; i < N; ++i) (*values)[i] = v[i];
    return true;
  }
  bool NumberList(const std::string& path, std::size_t expected_size, std::vector<double>* values,
                  bool required = false);

  // Throws ConfigError naming the field (and value) with `problem`, e.g. from IsValid().
  [[noreturn]] void Fail(const std::string& path, const std::string& problem) const;
  // Runs config.IsValid(&why) and, when it fails, throws ConfigError for the field its message
  // starts with (the IsValid convention: "field = value problem"), with the file and, when the
  // field is in the file, its line.
  template <class Config>
  void Validate(const Config& config) const {
    std::string why;
    if (!config.IsValid(&why)) FailValidation(why);
  }
  [[noreturn]] void FailValidation(const std::string& why) const;
  // Marks a subtree as consumed by someone else (e.g. a nested reader).
  void Ignore(const std::string& path);
  // Throws ConfigError on the first key that no call above consumed.
  void Finish() const;
  const std::string& name() const { return name_; }

 private:
  ConfigReader(std::unique_ptr<YAML::Node> root, std::string name);
  YAML::Node Lookup(const std::string& path) const;
  std::unique_ptr<YAML::Node> root_;
  std::string name_;
  std::set<std::string> consumed_;
};

}  // namespace tonus::config
