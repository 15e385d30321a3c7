#include "services/viz/schemas.hpp"

#include <nlohmann/json.hpp>

namespace tonus::viz_service {

using nlohmann::json;

namespace {

json Object(const std::string& title, json properties) {
  return {{"title", title}, {"type", "object"}, {"properties", std::move(properties)}};
}
json Number() { return {{"type", "number"}}; }
json Text() { return {{"type", "string"}}; }
json ArrayOf(json items) { return {{"type", "array"}, {"items", std::move(items)}}; }
json Time() {
  return Object("time", {{"sec", {{"type", "integer"}}}, {"nsec", {{"type", "integer"}}}});
}
json Vector3() {
  return Object("foxglove.Vector3", {{"x", Number()}, {"y", Number()}, {"z", Number()}});
}
json Point3() {
  return Object("foxglove.Point3", {{"x", Number()}, {"y", Number()}, {"z", Number()}});
}
json Quaternion() {
  return Object("foxglove.Quaternion",
                {{"x", Number()}, {"y", Number()}, {"z", Number()}, {"w", Number()}});
}
json Colour() {
  return Object("foxglove.Color",
                {{"r", Number()}, {"g", Number()}, {"b", Number()}, {"a", Number()}});
}
json Pose() {
  return Object("foxglove.Pose", {{"position", Vector3()}, {"orientation", Quaternion()}});
}

}  // namespace

std::string SceneUpdateSchema() {
  const json sphere = Object("foxglove.SpherePrimitive",
                             {{"pose", Pose()}, {"size", Vector3()}, {"color", Colour()}});
  const json line = Object("foxglove.LinePrimitive", {{"type", {{"type", "integer"}}},
                                                      {"pose", Pose()},
                                                      {"thickness", Number()},
                                                      {"scale_invariant", {{"type", "boolean"}}},
                                                      {"points", ArrayOf(Point3())},
                                                      {"color", Colour()},
                                                      {"colors", ArrayOf(Colour())},
                                                      {"indices", ArrayOf({{"type", "integer"}})}});
  const json text = Object("foxglove.TextPrimitive", {{"pose", Pose()},
                                                      {"billboard", {{"type", "boolean"}}},
                                                      {"font_size", Number()},
                                                      {"scale_invariant", {{"type", "boolean"}}},
                                                      {"color", Colour()},
                                                      {"text", Text()}});
  const json entity = Object("foxglove.SceneEntity", {{"timestamp", Time()},
                                                      {"frame_id", Text()},
                                                      {"id", Text()},
                                                      {"lifetime", Time()},
                                                      {"frame_locked", {{"type", "boolean"}}},
                                                      {"spheres", ArrayOf(sphere)},
                                                      {"lines", ArrayOf(line)},
                                                      {"texts", ArrayOf(text)}});
  const json deletion =
      Object("foxglove.SceneEntityDeletion",
             {{"timestamp", Time()}, {"type", {{"type", "integer"}}}, {"id", Text()}});
  return Object("foxglove.SceneUpdate",
                {{"deletions", ArrayOf(deletion)}, {"entities", ArrayOf(entity)}})
      .dump();
}

std::string FrameTransformsSchema() {
  const json tf = Object("foxglove.FrameTransform", {{"timestamp", Time()},
                                                     {"parent_frame_id", Text()},
                                                     {"child_frame_id", Text()},
                                                     {"translation", Vector3()},
                                                     {"rotation", Quaternion()}});
  return Object("foxglove.FrameTransforms", {{"transforms", ArrayOf(tf)}}).dump();
}

std::string LogSchema() {
  return Object("foxglove.Log",
                {{"timestamp", Time()},
                 {"level",
                  {{"type", "integer"},
                   {"description", "1 debug, 2 info, 3 warning, 4 error, 5 fatal"}}},
                 {"message", Text()},
                 {"name", Text()},
                 {"file", Text()},
                 {"line", {{"type", "integer"}}}})
      .dump();
}

std::string DashboardSchema() {
  const json matrix = ArrayOf(Number());
  const json armband = Object("tonus.viz.Armband", {{"armband", {{"type", "integer"}}},
                                                    {"link", Text()},
                                                    {"emg_hz", Number()},
                                                    {"imu_hz", Number()},
                                                    {"battery", Number()},
                                                    {"rssi", Number()}});
  return Object(
             "tonus.viz.Dashboard",
             {{"stamp_ns",
               {{"type", "string"}, {"description", "ArmStiffness.stamp_ns (int64 ns as text)"}}},
              {"t_s", {{"type", "number"}, {"description", "s since the first stiffness seen"}}},
              {"p", Number()},
              {"k", matrix},
              {"valid", {{"type", "boolean"}}},
              {"ellipse",
               Object("tonus.viz.Ellipse",
                      {{"major", Number()}, {"minor", Number()}, {"angle_rad", Number()}})},
              {"skeleton", ArrayOf(ArrayOf(Number()))},
              {"d_d", matrix},
              {"mode", {{"type", "integer"}}},
              {"reason", Text()},
              {"armbands", ArrayOf(armband)},
              {"dropped", {{"type", "integer"}}}})
      .dump();
}

}  // namespace tonus::viz_service
