// tonus-viz: every Tonus topic over the Foxglove WebSocket protocol (forwarded as received),
// derived scene / transforms / log / dashboard channels, and a dashboard page over HTTP
// (docs/viz.md).

#include <spdlog/spdlog.h>

#include "config/yaml_config.hpp"
#include "dds/fastdds_transport.hpp"
#include "services/common/service.hpp"
#include "services/viz/viz_node.hpp"

int main(int argc, char** argv) {
  using namespace tonus;
  int port = 8765, http_port = 8080;
  std::string ports_file;
  bool port_set = false, http_set = false;
  return service::RunService(
      argc, argv, "viz",
      "Live view: every Tonus topic as a Foxglove WebSocket channel (cdr, omgidl schema, bytes "
      "as received), the arm, its stiffness ellipsoid and the robot's damping as a "
      "foxglove.SceneUpdate, and a dashboard page at http://HOST:HTTP_PORT/.",
      [&](CLI::App& app) {
        app.add_option("--port", port, "Foxglove WebSocket port (0: any free port)")
            ->check(CLI::Range(0, 65535))
            ->capture_default_str()
            ->each([&](const std::string&) { port_set = true; });
        app.add_option("--http-port", http_port,
                       "dashboard page port (it accepts the WebSocket too); the same as --port "
                       "serves both on one port")
            ->check(CLI::Range(0, 65535))
            ->capture_default_str()
            ->each([&](const std::string&) { http_set = true; });
        app.add_option("--ports-file", ports_file,
                       "write the bound ports here (YAML ws_port, http_port) once listening");
      },
      [&](const service::ServiceContext& ctx) {
        viz_service::VizNodeConfig config;
        auto reader = ctx.OpenConfig();
        auto& v = config.view;
        auto& s = config.server;
        reader.Number("viz.stiffness_scale", &v.stiffness_scale);
        reader.Number("viz.damping_scale", &v.damping_scale);
        reader.Number("viz.p_relaxed", &v.p_relaxed);
        reader.Number("viz.p_stiff", &v.p_stiff);
        reader.Number("viz.link_timeout_s", &v.link_timeout_s);
        reader.String("viz.frame_id", &v.frame_id);
        reader.String("viz.world_frame_id", &v.world_frame_id);
        reader.Numbers("viz.base_in_world", &v.base_in_world);
        reader.String("viz.address", &s.address);
        reader.Integer("viz.port", &s.ws_port);
        reader.Integer("viz.http_port", &s.http_port);
        int64_t queue_frames = static_cast<int64_t>(s.client_queue_frames);
        if (reader.Integer("viz.client_queue_frames", &queue_frames)) {
          // Refused here, naming the value: clamped to 0 it reached IsValid as "= 0".
          if (queue_frames < 1)
            reader.Fail("viz.client_queue_frames",
                        std::to_string(queue_frames) + " frames must be >= 1");
          s.client_queue_frames = static_cast<std::size_t>(queue_frames);
        }
        reader.Integer("viz.send_buffer_bytes", &s.send_buffer_bytes);
        int64_t dds_queue = static_cast<int64_t>(config.dds_queue);
        reader.Integer("viz.dds_queue", &dds_queue);
        config.dds_queue = dds_queue > 0 ? static_cast<std::size_t>(dds_queue) : 0;
        reader.Number("viz.transforms_period_s", &config.transforms_period_s);
        reader.Number("viz.report_period_s", &config.report_period_s);
        reader.Finish();
        if (port_set || !reader.Has("viz.port")) s.ws_port = port;  // flags over the file
        if (http_set || !reader.Has("viz.http_port")) s.http_port = http_port;
        reader.Validate(config);
        // The first transport carries this process' typed status writer (rt/tonus/status); the
        // raw readers need a participant without typed endpoints (dds/raw_subscriber.hpp).
        auto status_transport = ctx.MakeTransport();
        auto transport = ctx.MakeTransport();
        auto* fast = dynamic_cast<dds::FastDdsTransport*>(transport.get());
        if (fast == nullptr) throw std::runtime_error("tonus-viz needs the Fast DDS transport");
        viz_service::VizNode node(config, *fast,
                                  ctx.flags().lossless ? dds::kProfileReplayLossless : "");
        return node.Run(ctx.shutdown(), &ctx.node_counts(), ports_file);
      });
}
