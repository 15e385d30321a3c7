#include "arm/armband_model.hpp"

namespace tonus::arm {
namespace {
constexpr double kHalfPi = 1.57079632679489661923;
}  // namespace

int SegmentFrame(Segment segment) { return segment == Segment::kUpperArm ? 3 : 5; }

Eigen::Quaterniond MountingRotation(double roll) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(kHalfPi, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

Eigen::Quaterniond ArmbandOrientation(const ArmFrames& frames, Segment segment,
                                      const ArmbandMounting& mounting) {
  const Eigen::Quaterniond heading(Eigen::AngleAxisd(mounting.heading, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond body(frames.rotation[SegmentFrame(segment)]);
  return (heading * body * MountingRotation(mounting.roll)).normalized();
}

}  // namespace tonus::arm
