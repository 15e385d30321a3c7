#include "calibration/calibration_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/csv.hpp"
#include "core/text_file.hpp"

namespace tonus::calibration {
namespace {

constexpr const char* kFormat = "tonus-calibration/1";

class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& field,
                         const std::string& problem) const {
    std::ostringstream s;
    s << name_;
    if (node && node.Mark().line >= 0) s << ":" << node.Mark().line + 1;
    s << ": field '" << field << "': " << problem;
    throw CalibrationError(s.str());
  }

  YAML::Node Require(const YAML::Node& parent, const std::string& key,
                     const std::string& path) const {
    const YAML::Node node = parent[key];
    if (!node) Fail(parent, path, "missing");
    return node;
  }

  double Number(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) Fail(node, field, "expected a number");
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      Fail(node, field, "expected a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) Fail(node, field, "value " + node.Scalar() + " is not finite");
    return value;
  }

  double RequireNumber(const YAML::Node& parent, const std::string& key,
                       const std::string& path) const {
    return Number(Require(parent, key, path), path);
  }

  // A misspelt key ("c_1", "upper_arm_lenght") would otherwise be ignored silently.
  void RejectUnknownKeys(const YAML::Node& map, const std::string& prefix,
                         const std::vector<std::string>& known) const {
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (std::find(known.begin(), known.end(), key) != known.end()) continue;
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      Fail(kv.first, prefix + key, "unknown key (known: " + list + ")");
    }
  }

  std::string OptionalString(const YAML::Node& parent, const std::string& key) const {
    const YAML::Node node = parent[key];
    if (!node) return "";
    if (!node.IsScalar()) Fail(node, key, "expected text");
    return node.Scalar();
  }

 private:
  std::string name_;
};

void EmitMatrix7(YAML::Emitter& out, const arm::JointMatrix& m) {
  out << YAML::BeginSeq;
  for (int i = 0; i < 7; ++i) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int j = 0; j < 7; ++j) out << m(i, j);
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
}

void ParseSubject(const Reader& r, const YAML::Node& node, CalibrationFile* cal) {
  if (!node.IsMap()) r.Fail(node, "subject", "expected a mapping");
  r.RejectUnknownKeys(node, "subject.", {"height", "body_mass", "measured"});
  SubjectRecord s;
  s.height = r.RequireNumber(node, "height", "subject.height");
  s.body_mass = r.RequireNumber(node, "body_mass", "subject.body_mass");
  // The same bounds as tonus subject init: a unit slip (cm, lb) is refused, not used.
  if (s.height < 1.0 || s.height > 2.5)
    r.Fail(node["height"], "subject.height",
           "value " + node["height"].Scalar() + " m is outside [1, 2.5] m");
  if (s.body_mass < 20.0 || s.body_mass > 250.0)
    r.Fail(node["body_mass"], "subject.body_mass",
           "value " + node["body_mass"].Scalar() + " kg is outside [20, 250] kg");
  if (const YAML::Node m = node["measured"]) {
    if (!m.IsSequence()) r.Fail(m, "subject.measured", "expected a list of arm field names");
    for (const auto& item : m) s.measured.push_back(item.Scalar());
  }
  cal->subject = s;
}

void ParseEmg(const Reader& r, const YAML::Node& node, CalibrationFile* cal) {
  if (!node.IsMap()) r.Fail(node, "emg", "expected a mapping");
  EmgCalibration e;
  auto channel = [&](const char* key) {
    const double v = r.RequireNumber(node, key, std::string("emg.") + key);
    if (v != std::floor(v)) r.Fail(node[key], std::string("emg.") + key, "expected an integer");
    return static_cast<int>(v);
  };
  e.biceps_channel = channel("biceps_channel");
  e.triceps_channel = channel("triceps_channel");
  e.mvc_biceps = r.RequireNumber(node, "mvc_biceps", "emg.mvc_biceps");
  e.mvc_triceps = r.RequireNumber(node, "mvc_triceps", "emg.mvc_triceps");
  e.rest_biceps = r.RequireNumber(node, "rest_biceps", "emg.rest_biceps");
  e.rest_triceps = r.RequireNumber(node, "rest_triceps", "emg.rest_triceps");
  // After the required keys, so a misspelt one reads "missing"; any other key is refused.
  r.RejectUnknownKeys(node, "emg.",
                      {"biceps_channel", "triceps_channel", "mvc_biceps", "mvc_triceps",
                       "rest_biceps", "rest_triceps", "recording", "quality"});
  e.recording = r.OptionalString(node, "recording");
  if (const YAML::Node q = node["quality"]) {
    YAML::Emitter out;
    out << q;
    e.quality_yaml = out.c_str();
  }
  std::string why;
  if (!e.IsValid(&why)) {
    const std::string field = why.substr(0, why.find(' '));
    r.Fail(node[field.substr(field.find('.') + 1)], field, why);
  }
  cal->emg = e;
}

}  // namespace

bool EmgCalibration::IsValid(std::string* why) const {
  std::ostringstream s;
  auto channel_ok = [](int c) { return c >= 0 && c < 8; };
  if (!channel_ok(biceps_channel))
    s << "emg.biceps_channel = " << biceps_channel << " must be in 0..7";
  else if (!channel_ok(triceps_channel))
    s << "emg.triceps_channel = " << triceps_channel << " must be in 0..7";
  else if (biceps_channel == triceps_channel)
    s << "emg.triceps_channel = " << triceps_channel << " must differ from emg.biceps_channel";
  else if (!(mvc_biceps > 0.0) || !std::isfinite(mvc_biceps))
    s << "emg.mvc_biceps = " << mvc_biceps << " counts must be finite and > 0";
  else if (!(mvc_triceps > 0.0) || !std::isfinite(mvc_triceps))
    s << "emg.mvc_triceps = " << mvc_triceps << " counts must be finite and > 0";
  else if (!(rest_biceps >= 0.0) || !(rest_biceps < mvc_biceps))
    s << "emg.rest_biceps = " << rest_biceps << " counts must be in [0, mvc_biceps = " << mvc_biceps
      << ")";
  else if (!(rest_triceps >= 0.0) || !(rest_triceps < mvc_triceps))
    s << "emg.rest_triceps = " << rest_triceps
      << " counts must be in [0, mvc_triceps = " << mvc_triceps << ")";
  if (s.str().empty()) return true;
  if (why) *why = s.str();
  return false;
}

CalibrationFile ParseCalibration(const std::string& yaml_text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw CalibrationError(name + ":" + std::to_string(e.mark.line + 1) +
                           ": YAML syntax: " + e.msg);
  }
  const Reader r(name);
  if (!root.IsMap()) r.Fail(root, "(root)", "expected a mapping of calibration fields");
  const std::string format = r.OptionalString(root, "format");
  if (!format.empty() && format != kFormat)
    r.Fail(root["format"], "format", "unsupported '" + format + "', expected '" + kFormat + "'");

  CalibrationFile cal;
  cal.label = r.OptionalString(root, "label");
  cal.source = r.OptionalString(root, "source");
  while (!cal.source.empty() && cal.source.back() == '\n') cal.source.pop_back();  // literal block
  const YAML::Node arm = r.Require(root, "arm", "arm");
  if (!arm.IsMap()) r.Fail(arm, "arm", "expected a mapping");
  auto& a = cal.model.arm;
  a.upper_arm_length = r.RequireNumber(arm, "upper_arm_length", "arm.upper_arm_length");
  a.forearm_length = r.RequireNumber(arm, "forearm_length", "arm.forearm_length");
  a.hand_length = r.RequireNumber(arm, "hand_length", "arm.hand_length");
  a.upper_arm_mass = r.RequireNumber(arm, "upper_arm_mass", "arm.upper_arm_mass");
  a.upper_arm_com = r.RequireNumber(arm, "upper_arm_com", "arm.upper_arm_com");
  a.forearm_mass = r.RequireNumber(arm, "forearm_mass", "arm.forearm_mass");
  a.forearm_com = r.RequireNumber(arm, "forearm_com", "arm.forearm_com");
  // After the required keys, so a misspelt one reads "missing"; any other key is refused.
  r.RejectUnknownKeys(arm, "arm.",
                      {"upper_arm_length", "forearm_length", "hand_length", "upper_arm_mass",
                       "upper_arm_com", "forearm_mass", "forearm_com"});
  std::string why;
  if (!a.IsValid(&why)) r.Fail(arm, why.substr(0, why.find(' ')), why);

  const std::string endpoint = r.OptionalString(root, "endpoint");
  if (endpoint.empty() || endpoint == "palm")
    cal.model.options.endpoint = arm::Endpoint::kPalm;
  else if (endpoint == "wrist")
    cal.model.options.endpoint = arm::Endpoint::kWrist;
  else
    r.Fail(root["endpoint"], "endpoint", "'" + endpoint + "' is not 'palm' or 'wrist'");

  const YAML::Node kbar = r.Require(root, "kbar_j", "kbar_j");
  if (!kbar.IsSequence() || kbar.size() != 7)
    r.Fail(kbar, "kbar_j",
           "expected 7 rows, got " + std::to_string(kbar.IsSequence() ? kbar.size() : 0));
  for (std::size_t i = 0; i < 7; ++i) {
    const std::string row_name = "kbar_j[" + std::to_string(i) + "]";
    if (!kbar[i].IsSequence() || kbar[i].size() != 7)
      r.Fail(kbar[i], row_name,
             "expected 7 values, got " + std::to_string(kbar[i].IsSequence() ? kbar[i].size() : 0));
    for (std::size_t j = 0; j < 7; ++j)
      cal.model.kbar_j(static_cast<int>(i), static_cast<int>(j)) =
          r.Number(kbar[i][j], row_name + "[" + std::to_string(j) + "]");
  }
  cal.model.size_index.c1 = r.RequireNumber(root, "c1", "c1");
  cal.model.size_index.c2 = r.RequireNumber(root, "c2", "c2");
  cal.model.size_index.p0 = r.RequireNumber(root, "p0", "p0");
  if (!cal.model.IsValid(&why)) {
    const std::string field = why.substr(0, why.find(' '));
    r.Fail(root[field.substr(0, field.find('['))], field, why);
  }

  if (const YAML::Node trials = root["trials"]) {
    if (!trials.IsSequence()) r.Fail(trials, "trials", "expected a list");
    for (std::size_t k = 0; k < trials.size(); ++k) {
      const std::string path = "trials[" + std::to_string(k) + "]";
      const YAML::Node t = trials[k];
      if (t.IsMap())
        r.RejectUnknownKeys(t, path + ".",
                            {"posture", "level", "p", "q", "reach_residual", "fit_residual"});
      TrialRecord rec;
      rec.posture = static_cast<int>(r.RequireNumber(t, "posture", path + ".posture"));
      rec.level = r.RequireNumber(t, "level", path + ".level");
      rec.p = r.RequireNumber(t, "p", path + ".p");
      const YAML::Node q = r.Require(t, "q", path + ".q");
      if (!q.IsSequence() || q.size() != 7) r.Fail(q, path + ".q", "expected 7 joint angles");
      for (std::size_t j = 0; j < 7; ++j)
        rec.q[static_cast<int>(j)] = r.Number(q[j], path + ".q[" + std::to_string(j) + "]");
      if (t["reach_residual"])
        rec.reach_residual = r.Number(t["reach_residual"], path + ".reach_residual");
      if (t["fit_residual"]) rec.fit_residual = r.Number(t["fit_residual"], path + ".fit_residual");
      cal.trials.push_back(rec);
    }
  }
  if (const YAML::Node subject = root["subject"]) ParseSubject(r, subject, &cal);
  if (const YAML::Node emg = root["emg"]) ParseEmg(r, emg, &cal);
  r.RejectUnknownKeys(root, "",
                      {"format", "label", "source", "arm", "endpoint", "kbar_j", "c1", "c2", "p0",
                       "trials", "fit", "subject", "emg"});
  if (const YAML::Node fit = root["fit"]) {
    YAML::Emitter out;
    out << fit;
    cal.fit_yaml = out.c_str();
  }
  return cal;
}

CalibrationFile LoadCalibration(const std::string& path) {
  if (auto why = core::WhyUnreadable(path))
    throw CalibrationError(core::CannotOpenMessage(path, *why));
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseCalibration(buffer.str(), path);
}

std::string EmitCalibration(const CalibrationFile& cal) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kFormat;
  out << YAML::Key << "label" << YAML::Value << cal.label;
  out << YAML::Key << "source" << YAML::Value << YAML::Literal << cal.source;
  const auto& a = cal.model.arm;
  out << YAML::Key << "arm" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "upper_arm_length" << YAML::Value << a.upper_arm_length;
  out << YAML::Key << "forearm_length" << YAML::Value << a.forearm_length;
  out << YAML::Key << "hand_length" << YAML::Value << a.hand_length;
  out << YAML::Key << "upper_arm_mass" << YAML::Value << a.upper_arm_mass;
  out << YAML::Key << "upper_arm_com" << YAML::Value << a.upper_arm_com;
  out << YAML::Key << "forearm_mass" << YAML::Value << a.forearm_mass;
  out << YAML::Key << "forearm_com" << YAML::Value << a.forearm_com;
  out << YAML::EndMap;
  out << YAML::Key << "endpoint" << YAML::Value
      << (cal.model.options.endpoint == arm::Endpoint::kPalm ? "palm" : "wrist");
  out << YAML::Key << "kbar_j" << YAML::Value;
  EmitMatrix7(out, cal.model.kbar_j);
  out << YAML::Key << "c1" << YAML::Value << cal.model.size_index.c1;
  out << YAML::Key << "c2" << YAML::Value << cal.model.size_index.c2;
  out << YAML::Key << "p0" << YAML::Value << cal.model.size_index.p0;
  if (!cal.trials.empty()) {
    out << YAML::Key << "trials" << YAML::Value << YAML::BeginSeq;
    for (const auto& t : cal.trials) {
      out << YAML::BeginMap;
      out << YAML::Key << "posture" << YAML::Value << t.posture;
      out << YAML::Key << "level" << YAML::Value << t.level;
      out << YAML::Key << "p" << YAML::Value << t.p;
      out << YAML::Key << "q" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (int j = 0; j < 7; ++j) out << t.q[j];
      out << YAML::EndSeq;
      out << YAML::Key << "reach_residual" << YAML::Value << t.reach_residual;
      out << YAML::Key << "fit_residual" << YAML::Value << t.fit_residual;
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  if (cal.subject) {
    out << YAML::Key << "subject" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "height" << YAML::Value << cal.subject->height;
    out << YAML::Key << "body_mass" << YAML::Value << cal.subject->body_mass;
    out << YAML::Key << "measured" << YAML::Value << YAML::Flow << cal.subject->measured;
    out << YAML::EndMap;
  }
  if (cal.emg) {
    const EmgCalibration& e = *cal.emg;
    out << YAML::Key << "emg" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "biceps_channel" << YAML::Value << e.biceps_channel;
    out << YAML::Key << "triceps_channel" << YAML::Value << e.triceps_channel;
    out << YAML::Key << "mvc_biceps" << YAML::Value << e.mvc_biceps;
    out << YAML::Key << "mvc_triceps" << YAML::Value << e.mvc_triceps;
    out << YAML::Key << "rest_biceps" << YAML::Value << e.rest_biceps;
    out << YAML::Key << "rest_triceps" << YAML::Value << e.rest_triceps;
    out << YAML::Key << "recording" << YAML::Value << e.recording;
    if (!e.quality_yaml.empty())
      out << YAML::Key << "quality" << YAML::Value << YAML::Load(e.quality_yaml);
    out << YAML::EndMap;
  }
  if (!cal.fit_yaml.empty()) out << YAML::Key << "fit" << YAML::Value << YAML::Load(cal.fit_yaml);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void SaveCalibration(const CalibrationFile& cal, const std::string& path) {
  core::WriteFileAtomically(path, EmitCalibration(cal));
}

}  // namespace tonus::calibration
