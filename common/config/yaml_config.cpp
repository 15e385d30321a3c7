#include "config/yaml_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/text_file.hpp"

namespace tonus::config {
namespace {

std::vector<std::string> SplitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream s(path);
  std::string part;
  while (std::getline(s, part, '.')) parts.push_back(part);
  return parts;
}

std::string Where(const std::string& name, const YAML::Node& node) {
  if (node && node.Mark().line >= 0) return name + ":" + std::to_string(node.Mark().line + 1);
  return name;
}

void CollectLeaves(const YAML::Node& node, const std::string& prefix,
                   std::vector<std::pair<std::string, YAML::Node>>* out) {
  if (node.IsMap()) {  // an empty mapping has no leaves (nothing to check)
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      CollectLeaves(kv.second, prefix.empty() ? key : prefix + "." + key, out);
    }
  } else {
    out->emplace_back(prefix, node);
  }
}

}  // namespace

ConfigReader::ConfigReader(std::unique_ptr<YAML::Node> root, std::string name)
    : root_(std::move(root)), name_(std::move(name)) {}
ConfigReader::~ConfigReader() = default;
ConfigReader::ConfigReader(ConfigReader&&) noexcept = default;

ConfigReader ConfigReader::FromText(const std::string& text, const std::string& name) {
  auto root = std::make_unique<YAML::Node>();
  try {
    *root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
  }
  if (root->IsNull()) *root = YAML::Node(YAML::NodeType::Map);
  if (!root->IsMap()) throw ConfigError(name + ": expected a mapping of configuration fields");
  return ConfigReader(std::move(root), name);
}

ConfigReader ConfigReader::FromFile(const std::string& path) {
  if (auto why = core::WhyUnreadable(path)) throw ConfigError(core::CannotOpenMessage(path, *why));
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return FromText(text.str(), path);
}

YAML::Node ConfigReader::Lookup(const std::string& path) const {
  // yaml-cpp: operator= on a Node assigns through the reference; reset() rebinds. A const
  // lookup never creates keys.
  YAML::Node node;
  node.reset(*root_);
  for (const auto& part : SplitPath(path)) {
    if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& parent = node;
    const YAML::Node child = parent[part];
    if (!child) return YAML::Node(YAML::NodeType::Undefined);
    node.reset(child);
  }
  return node;
}

bool ConfigReader::Has(const std::string& path) const { return static_cast<bool>(Lookup(path)); }

void ConfigReader::Fail(const std::string& path, const std::string& problem) const {
  throw ConfigError(Where(name_, Lookup(path)) + ": field '" + path + "': " + problem);
}

void ConfigReader::FailValidation(const std::string& why) const {
  Fail(why.substr(0, why.find(' ')), why);
}

void ConfigReader::Ignore(const std::string& path) { consumed_.insert(path); }

bool ConfigReader::Number(const std::string& path, double* value, bool required) {
  const YAML::Node node = Lookup(path);
  consumed_.insert(path);
  if (!node) {
    if (required) Fail(path, "missing");
    return false;
  }
  double v = 0.0;
  try {
    if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "not a scalar");
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    Fail(path, "expected a number, got '" + (node.IsScalar() ? node.Scalar() : "(not a scalar)") + "'");
  }
  if (!std::isfinite(v)) Fail(path, "value " + node.Scalar() + " is not finite");
  *value = v;
  return true;
}

bool ConfigReader::Integer(const std::string& path, int64_t* value, bool required) {
  double v = 0.0;
  if (!Number(path, &v, required)) return false;
  if (v != std::floor(v) || std::abs(v) > 9.0e15) Fail(path, "expected an integer, got " + Lookup(path).Scalar());
  *value = static_cast<int64_t>(v);
  return true;
}

bool ConfigReader::Integer(const std::string& path, int* value, bool required) {
  int64_t v = 0;
  if (!Integer(path, &v, required)) return false;
  if (v < INT32_MIN || v > INT32_MAX) Fail(path, "integer " + std::to_string(v) + " out of range");
  *value = static_cast<int>(v);
  return true;
}

bool ConfigReader::Bool(const std::string& path, bool* value, bool required) {
  const YAML::Node node = Lookup(path);
  consumed_.insert(path);
  if (!node) {
    if (required) Fail(path, "missing");
    return false;
  }
  try {
    *value = node.as<bool>();
  } catch (const YAML::Exception&) {
    Fail(path, "expected true or false, got '" + (node.IsScalar() ? node.Scalar() : "(not a scalar)") + "'");
  }
  return true;
}

bool ConfigReader::String(const std::string& path, std::string* value, bool required) {
  const YAML::Node node = Lookup(path);
  consumed_.insert(path);
  if (!node) {
    if (required) Fail(path, "missing");
    return false;
  }
  if (!node.IsScalar()) Fail(path, "expected text");
  *value = node.Scalar();
  return true;
}

bool ConfigReader::Choice(const std::string& path, const std::vector<std::string>& allowed,
                          std::string* value, bool required) {
  std::string v;
  if (!String(path, &v, required)) return false;
  for (const auto& a : allowed)
    if (a == v) {
      *value = v;
      return true;
    }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  Fail(path, "'" + v + "' is not one of " + list);
}

bool ConfigReader::NumberList(const std::string& path, std::size_t expected_size,
                              std::vector<double>* values, bool required) {
  const YAML::Node node = Lookup(path);
  consumed_.insert(path);
  if (!node) {
    if (required) Fail(path, "missing");
    return false;
  }
  if (!node.IsSequence()) Fail(path, "expected a list of " + std::to_string(expected_size) + " numbers");
  if (expected_size && node.size() != expected_size)
    Fail(path, "expected " + std::to_string(expected_size) + " numbers, got " + std::to_string(node.size()));
  values->clear();
  for (std::size_t i = 0; i < node.size(); ++i) {
    double v = 0.0;
    try {
      v = node[i].as<double>();
    } catch (const YAML::Exception&) {
      Fail(path, "element " + std::to_string(i) + " is not a number");
    }
    if (!std::isfinite(v)) Fail(path, "element " + std::to_string(i) + " is not finite");
    values->push_back(v);
  }
  return true;
}

void ConfigReader::Finish() const {
  std::vector<std::pair<std::string, YAML::Node>> leaves;
  CollectLeaves(*root_, "", &leaves);
  for (const auto& [path, node] : leaves) {
    bool used = false;
    for (const auto& c : consumed_)
      if (path == c || path.rfind(c + ".", 0) == 0) used = true;
    if (!used) throw ConfigError(Where(name_, node) + ": field '" + path + "': unknown field");
  }
}

}  // namespace tonus::config
