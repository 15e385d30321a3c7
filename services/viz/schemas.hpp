#pragma once
// JSON Schemas advertised with the derived JSON channels. Foxglove recognises the foxglove.*
// schema names and draws them (3D panel, Log panel); the schema text describes the fields that
// tonus-viz sends (written for Tonus after Foxglove's published message definitions: field
// names and meanings are theirs, the text is ours, and it lists only what Tonus fills).

#include <string>

namespace tonus::viz_service {

std::string SceneUpdateSchema();
std::string FrameTransformsSchema();
std::string LogSchema();
std::string DashboardSchema();

}  // namespace tonus::viz_service
