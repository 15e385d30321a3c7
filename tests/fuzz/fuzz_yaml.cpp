// libFuzzer target: every YAML reader of outside data. The first byte picks the reader; the rest
// is the document. Configs: the generic ConfigReader with every field kind the service loaders
// use (their ReadConfig functions are sequences of these calls over fixed paths), the
// calibration file, the damping table, the identified-impedance file, rosbag2 metadata.yaml
// (alone and as the bag directory's) and the offered-QoS string stored in bags. Errors must be
// std::exception; a crash, a sanitizer report, a leak or a hang is a bug.
#include <array>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "calibration/calibration_file.hpp"
#include "config/yaml_config.hpp"
#include "damping/table.hpp"
#include "fuzz_files.hpp"
#include "identification/imp_yaml.hpp"
#include "recording/bag.hpp"

using namespace tonus;

namespace {

// A plausible config struct's worth of reads (names like the shipped configs': nested paths,
// lists, choices), then Finish() for unknown keys.
void ReadGenericConfig(const std::string& text) {
  auto r = config::ConfigReader::FromText(text, "fuzz.yaml");
  double d = 0.0;
  int i = 0;
  int64_t l = 0;
  bool b = false;
  std::string s;
  std::array<double, 3> v3{};
  std::vector<double> list;
  r.Has("emg");
  r.Number("emg.envelope.sample_rate_hz", &d);
  r.Number("rate_hz", &d);
  r.Integer("emg.biceps_channel", &i);
  r.Integer("armband", &l);
  r.Bool("rest.from_window", &b);
  r.String("log.file", &s);
  r.Choice("mvc.mode", {"window", "fixed"}, &s);
  r.Numbers("bounds.min", &v3);
  r.NumberList("points", 0, &list);
  r.Ignore("other");
  r.Finish();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const uint8_t which = data[0];
  ++data;
  --size;
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto& dir = fuzz::FuzzDir::Get();
  try {
    switch (which % 7) {
      case 0:
        ReadGenericConfig(text);
        break;
      case 1:
        calibration::ParseCalibration(text, "fuzz.yaml");
        break;
      case 2:
        damping::ReadDampingTable(dir.Write("in.yaml", data, size));
        break;
      case 3:
        identification::ReadImpedanceYaml(dir.Write("in.yaml", data, size));
        break;
      case 4:
        recording::ReadBagMetadata(dir.Write("metadata.yaml", data, size));
        break;
      case 5:
        recording::ParseOfferedQos(text);
        break;
      case 6: {  // a bag directory: this metadata.yaml and (maybe) a storage file it names
        dir.Write("metadata.yaml", data, size);
        recording::BagReader reader(dir.path());
        recording::BagMessage m;
        for (int k = 0; k < 16 && reader.Next(&m); ++k) {
        }
        break;
      }
    }
  } catch (const std::exception&) {
    // Refused input.
  }
  return 0;
}
