#pragma once
// Files compiled into tonus-viz (embed_assets.cmake writes the table at build time): the IDL of
// every topic (idl/*.idl, the Foxglove channel schemas) and the dashboard page (web/*). So an
// installed tonus-viz serves them with no file beside it.

#include <string_view>

namespace tonus::viz_service {

// The embedded file named `name` ("ArmStiffness.idl", "index.html", ...); empty when none.
std::string_view EmbeddedFile(std::string_view name);

}  // namespace tonus::viz_service
