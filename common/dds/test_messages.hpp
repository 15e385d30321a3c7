// Test helpers: random messages (every field set) and the deterministic stiffness sequence that
// the multi-process tests publish and check (the Cyclone DDS C peer recomputes it on its own).
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "messages/messages.hpp"

namespace tonus::dds::testing_msgs {

template <class A>
void FillArray(A* a, std::mt19937_64& rng) {
  using V = typename A::value_type;
  for (auto& v : *a) {
    if constexpr (std::is_floating_point_v<V>) {
      v = std::uniform_real_distribution<V>(-1e3, 1e3)(rng);
    } else {
      v = static_cast<V>(rng());
    }
  }
}
inline int64_t I64(std::mt19937_64& rng) { return static_cast<int64_t>(rng()); }
inline double D(std::mt19937_64& rng) {
  return std::uniform_real_distribution<double>(-1e3, 1e3)(rng);
}
inline uint8_t U8(std::mt19937_64& rng) { return static_cast<uint8_t>(rng() % 3); }
inline bool B(std::mt19937_64& rng) { return (rng() & 1) != 0; }
template <std::size_t N>
void Text(msg::BoundedString<N>* s, std::mt19937_64& rng) {
  std::string t;
  const std::size_t n = 1 + rng() % N;
  for (std::size_t i = 0; i < n; ++i) t += static_cast<char>('a' + rng() % 26);
  s->Set(t);
}

inline void Randomize(msg::EmgSample* m, std::mt19937_64& r) {
  m->stamp_ns = I64(r);
  m->source_stamp_ns = I64(r);
  m->armband = U8(r) % 2;
  m->seq = static_cast<uint32_t>(r());
  FillArray(&m->emg, r);
}
inline void Randomize(msg::ImuSample* m, std::mt19937_64& r) {
  m->stamp_ns = I64(r);
  m->source_stamp_ns = I64(r);
  m->armband = 1;
  m->seq = static_cast<uint32_t>(r());
  FillArray(&m->orientation, r);
  FillArray(&m->accel, r);
  FillArray(&m->gyro, r);
}
inline void Randomize(msg::RobotState* m, std::mt19937_64& r) {
  m->stamp_ns = I64(r);
  m->source_stamp_ns = I64(r);
  FillArray(&m->position, r);
  FillArray(&m->orientation, r);
  FillArray(&m->linear_velocity, r);
  FillArray(&m->wrench, r);
  m->wrench_frame = 1;
}
inline void Randomize(msg::ArmPosture* m, std::mt19937_64& r) {
  m->stamp_ns = I64(r);
  m->source_stamp_ns = I64(r);
  FillArray(&m->q, r);
  FillArray(&m->r, r);
  FillArray(&m->l, r);
  m->alpha = D(r);
  FillArray(&m->elbow, r);
  FillArray(&m->wrist, r);
  m->flags = static_cast<uint32_t>(r());
  m->valid = B(r);
}
inline void Randomize(msg::Coactivation* m, std::mt19937_64& r) {
  m->stamp_ns = I64(r);
  m->source_stamp_ns = I64(r);
  m->p = D(r);
  m->coc = D(r);
  m->envelope_biceps = D(r);
  m->envelope_triceps = D(r);
  m->level = U8(r);
  m->valid = B(r);
}
inline void Randomize(msg::ArmStiffness* m, std::mt19937_64& r) {
  m->stamp_ns = I64(r);
  m->source_stamp_ns = I64(r);
  FillArray(&m->k, r);
  m->has_6x6 = B(r);
  FillArray(&m->k6, r);
  m->c = D(r);
  m->p = D(r);
  m->manipulability = D(r);
  m->method = 1;
  m->valid = B(r);
  m->degraded = B(r);
}
inline void Randomize(msg::ArmImpedance* m, std::mt19937_64& r) {
  m->stamp_ns = I64(r);
  m->source_stamp_ns = I64(r);
  FillArray(&m->m, r);
  FillArray(&m->d, r);
  FillArray(&m->k, r);
  m->level = U8(r);
  m->extrapolated = B(r);
  m->valid = B(r);
}
inline void Randomize(msg::AdmittanceCommand* m, std::mt19937_64& r) {
  m->stamp_ns = I64(r);
  m->source_stamp_ns = I64(r);
  FillArray(&m->m_d, r);
  FillArray(&m->d_d, r);
  FillArray(&m->k_d, r);
  m->mode = 1;
  Text(&m->reason, r);
  m->stability_margin = D(r);
  m->passivity_margin = D(r);
  FillArray(&m->m_d_robot, r);
  FillArray(&m->d_d_robot, r);
  FillArray(&m->k_d_robot, r);
}
inline void Randomize(msg::Calibration* m, std::mt19937_64& r) {
  m->stamp_ns = I64(r);
  m->source_stamp_ns = I64(r);
  m->upper_arm_length = D(r);
  m->forearm_length = D(r);
  m->hand_length = D(r);
  m->upper_arm_mass = D(r);
  m->upper_arm_com = D(r);
  m->forearm_mass = D(r);
  m->forearm_com = D(r);
  FillArray(&m->kbar_j, r);
  m->c1 = D(r);
  m->c2 = D(r);
  m->p0 = D(r);
  m->version = static_cast<uint32_t>(r());
  Text(&m->label, r);
}

inline void Randomize(msg::ProcessStatus* m, std::mt19937_64& r) {
  m->stamp_ns = I64(r);
  m->source_stamp_ns = I64(r);
  Text(&m->process, r);
  m->pid = static_cast<uint32_t>(r());
  m->seq = static_cast<uint32_t>(r());
  m->uptime_s = D(r);
  m->exiting = true;
  m->exit_code = static_cast<int32_t>(r() % 4);
  for (uint64_t* c : {&m->published, &m->publish_failed, &m->received, &m->dropped, &m->sample_lost,
                      &m->unmatched, &m->listener_errors, &m->events_dropped})
    *c = r();
  for (int64_t* c : {&m->inputs, &m->outputs, &m->invalid, &m->failures}) *c = I64(r);
}

inline void Randomize(msg::MyoStatus* m, std::mt19937_64& r) {
  m->stamp_ns = I64(r);
  m->source_stamp_ns = I64(r);
  m->armband = static_cast<uint8_t>(r() % 2);
  Text(&m->address, r);
  m->link = static_cast<uint8_t>(r() % 3);
  m->battery = static_cast<int32_t>(r() % 101);
  m->rssi = -static_cast<int32_t>(r() % 100);
  m->seq = static_cast<uint32_t>(r());
  m->exiting = true;
  m->emg_rate_hz = D(r);
  m->imu_rate_hz = D(r);
  m->emg_jitter_ms = D(r);
  for (uint64_t* c : {&m->emg_samples, &m->imu_samples, &m->emg_missing, &m->imu_missing, &m->gaps,
                      &m->malformed, &m->reconnects, &m->connect_failures})
    *c = r();
}

// Sample i (0-based) of the multi-process tests. dds_cyclone_sub.c has the same formula in C.
inline msg::ArmStiffness StiffnessSample(int i) {
  msg::ArmStiffness m;
  m.stamp_ns = 1000000LL * (i + 1);
  m.source_stamp_ns = m.stamp_ns - 500;
  for (int j = 0; j < 9; ++j) m.k[j] = 100.0 * (i + 1) + j + 0.25;
  m.has_6x6 = (i % 2) == 1;
  for (int j = 0; j < 36; ++j) m.k6[j] = -0.5 * j + i;
  m.c = 1.0 + 0.01 * i;
  m.p = 0.1 * i;
  m.manipulability = 0.001 * (i + 1);
  m.method = static_cast<uint8_t>(i % 2);
  m.valid = true;
  m.degraded = (i % 3) == 0;
  return m;
}

}  // namespace tonus::dds::testing_msgs
