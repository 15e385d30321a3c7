#pragma once
// The thesis' simulation (§4.2, spec §2.11): the hand moves in a straight line from P5 to P7 at
// constant speed in 0.5 s, sampled every 0.01 s, in the horizontal plane at shoulder height
// (postures by the planar IK of spec §2.9); co-activation is raised at 0.2 s and reset at 0.3 s.
// Both stiffness methods run on it through stiffness::StiffnessEstimator, i.e. exactly the code of
// `tonus estimate` and the stiffness service.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "arm/kinematics.hpp"
#include "stiffness/estimator.hpp"

namespace tonus::fitting {

struct ThesisScenarioOptions {
  Eigen::Vector2d start{-0.2, 0.3};  // P5 of the shipped layout [m, base frame]
  Eigen::Vector2d end{-0.4, 0.3};    // P7 [m]
  double duration_s = 0.5;           // [s] start -> end at constant speed
  double dt_s = 0.01;                // [s] sampling period
  double raise_s = 0.2;              // [s] co-activation raised at this time (inclusive)
  double reset_s = 0.3;              // [s] and reset to the base level here (inclusive)
  double base_level = 0.0;           // nominal level [fraction of MVC] outside the window
  double raised_level = 0.5;         // nominal level inside [raise_s, reset_s)
  bool IsValid(std::string* why) const;
};

struct SimulationSample {
  double t_s = 0.0;
  Eigen::Vector2d hand = Eigen::Vector2d::Zero();  // commanded hand (x, y) [m]
  double level = 0.0;   // nominal level
  double p = 0.0;       // co-activation index, p = 2 level
  double coc = 0.0;     // COC = 100 level
  arm::JointVector q = arm::JointVector::Zero();
  Eigen::Vector3d elbow, wrist, palm;  // [m, base frame] for drawing the arm
  stiffness::StiffnessEstimate proposed;
  stiffness::StiffnessEstimate previous;
};

// Throws std::runtime_error naming the time and position if a path point is unreachable.
std::vector<SimulationSample> SimulateThesisScenario(
    const stiffness::ProposedModel& model, const stiffness::PreviousMethodCoefficients& previous,
    const ThesisScenarioOptions& options);

// t,x,y,level,p,coc,c,proposed_kxx..proposed_kzz,proposed_valid,previous_kxx..previous_kzz
std::string SimulationCsv(const std::vector<SimulationSample>& samples);

// Writes the data files and DIR/plots.gp, runs gnuplot (`gnuplot` by default) and returns the
// figure paths (PNG, pngcairo): stiffness_previous.png, stiffness_proposed.png (thesis Figs. 4.6,
// 4.7), stiffness_ellipses.png. Throws std::runtime_error if gnuplot is missing or fails.
std::vector<std::string> PlotSimulation(const std::vector<SimulationSample>& samples,
                                        const ThesisScenarioOptions& options,
                                        const std::string& dir,
                                        const std::string& gnuplot = "gnuplot");

}  // namespace tonus::fitting
