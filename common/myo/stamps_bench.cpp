// Prints the stamp reconstruction's accuracy and jitter under the emulator's burst pattern
// (burst_model.hpp defaults: 7.5 ms connection interval, 10 % lost events, at most 1 in a row;
// 0..0.2 ms host scheduling delay), for EMG (200 Hz, 2 samples per notification) and IMU
// (50 Hz, 1 per notification), seeds 1..5, with and without a 300 ppm sensor clock error.
//   build/bin/myo_stamp_bench
#include <cstdio>

#include "myo/stamp_sim.hpp"

int main() {
  using namespace tonus::myo;
  std::printf("%-4s %6s %4s %10s %10s %10s %12s %12s %10s\n", "kind", "ppm", "seed", "mean_ms",
              "rmsdev_ms", "max_ms", "spacing_us", "arrival_us", "rate_hz");
  for (int kind = 0; kind < 2; ++kind) {
    for (double ppm : {0.0, 300.0}) {
      for (uint64_t seed = 1; seed <= 5; ++seed) {
        sim::Scenario sc;
        sc.seconds = 60;
        sc.clock_ppm = ppm;
        sc.burst.seed = seed;
        if (kind == 0) {
        } else {
          sc.rate_hz = 50;
          sc.per_notification = 1;
          sc.stamps.window = 1000;
          sc.stamps.min_fit_points = 100;
        }
        const auto r = sim::Run(sc);
        const auto e = sim::Errors(r, kind == 0 ? 400 : 100);
        std::printf("%-4s %6.0f %4llu %10.3f %10.3f %10.3f %12.1f %12.1f %10.4f\n",
                    kind == 0 ? "emg" : "imu", ppm, static_cast<unsigned long long>(seed),
                    e.mean * 1e-6, e.rms_dev * 1e-6, e.max_abs * 1e-6, e.spacing_rms_dev * 1e-3,
                    e.arrival_spacing_rms_dev * 1e-3, r.stats.rate_hz);
      }
    }
  }
  return 0;
}
