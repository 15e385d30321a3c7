// tonus-bench estimator: one full stiffness estimate (FK, Jacobian, G(q), pseudo-inverse, c(p),
// K_C) with the project's analytic path, against a baseline built here from Orocos KDL: KDL's
// Jacobian solver and KDL's gravity (ChainDynParam) with G(q) by central differences, then the
// same pseudo-inverse and K_C. Same postures, same run; medians of repeated batches.

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <Eigen/Cholesky>
#include <cmath>
#include <iostream>
#include <random>

#include "stiffness/proposed_model.hpp"
#include "tools/bench/bench.hpp"

namespace tonus::bench {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The spec §2.1 DH table as a KDL chain. KDL's Frame::DH(a, alpha, d, theta) is the standard
// (distal) convention; a segment's joint turns about z of the frame before the DH step.
KDL::Chain BuildChain(const arm::ArmParameters& a) {
  KDL::Chain chain;
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), KDL::Frame::DH(0, -kPi / 2, 0, -kPi / 2)));
  const double d[7] = {0, 0, a.upper_arm_length, 0, a.forearm_length, 0, 0};
  const double len[7] = {0, 0, 0, 0, 0, 0, a.hand_length};
  const double alpha[7] = {kPi / 2, -kPi / 2, kPi / 2, -kPi / 2, kPi / 2, -kPi / 2, kPi};
  for (int i = 0; i < 7; ++i) {
    // Inertia: the upper arm's COM sits on z_2 at upper_arm_com from o_2 = shoulder, i.e. in
    // segment 3's frame (origin at the elbow) at -(l_u - com) along the upper-arm axis. KDL puts
    // a segment's inertia in its tip frame: segment index 2 (joint 3) ends at the elbow.
    KDL::RigidBodyInertia inertia = KDL::RigidBodyInertia::Zero();
    if (i == 2 || i == 4) {
      const bool upper = i == 2;
      const double mass = upper ? a.upper_arm_mass : a.forearm_mass;
      const double back = upper ? a.upper_arm_length - a.upper_arm_com
                                : a.forearm_length - a.forearm_com;
      // Segment axis (z_{i}) expressed in frame i+1: after Rz(q) Tz(d) Rx(alpha = +90 deg) the
      // previous z axis is +y of the new frame, so the COM is at -back along +y.
      inertia = KDL::RigidBodyInertia(mass, KDL::Vector(0, -back, 0));
    }
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                                  KDL::Frame::DH(len[i], alpha[i], d[i], 0.0), inertia));
  }
  return chain;
}

struct KdlBaseline {
  explicit KdlBaseline(const arm::ArmParameters& arm)
      : chain(BuildChain(arm)), jac_solver(chain), dyn(chain, KDL::Vector(0, 0, -arm::kGravity)),
        fk(chain), q(7), qp(7), qm(7), gp(7), gm(7), jac(7) {}

  // tau_g(q) = -(KDL gravity compensation torque).
  void Gravity(const KDL::JntArray& x, KDL::JntArray* out) { dyn.JntToGravity(x, *out); }

  Eigen::Matrix3d Estimate(const arm::JointVector& qv, double c, const arm::JointMatrix& kbar) {
    for (int i = 0; i < 7; ++i) q(i) = qv[i];
    jac_solver.JntToJac(q, jac);  // reference point: tip frame origin (palm), base coordinates
    const Eigen::Matrix<double, 3, 7> j = jac.data.topRows<3>();
    const double h = 1e-6;
    arm::JointMatrix g;
    for (int k = 0; k < 7; ++k) {
      qp = q;
      qm = q;
      qp(k) += h;
      qm(k) -= h;
      Gravity(qp, &gp);
      Gravity(qm, &gm);
      // d tau_g / dq = -d(compensation)/dq
      g.col(k) = -(gp.data - gm.data) / (2 * h);
    }
    const Eigen::Matrix3d jjt = j * j.transpose();
    const Eigen::Matrix<double, 7, 3> pinv = j.transpose() * jjt.ldlt().solve(Eigen::Matrix3d::Identity());
    return pinv.transpose() * (c * kbar - g) * pinv;
  }

  KDL::Chain chain;
  KDL::ChainJntToJacSolver jac_solver;
  KDL::ChainDynParam dyn;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::JntArray q, qp, qm, gp, gm;
  KDL::Jacobian jac;
};

struct Args {
  int postures = 256;
  int batches = 41;
};

int Run(const Args& args) {
  stiffness::ProposedModel model;
  model.arm = arm::ArmParameters::ThesisSubject();
  model.size_index = {0.8, 3.0, 0.0};
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  arm::JointMatrix a;
  for (int i = 0; i < 49; ++i) a(i) = u(rng);
  model.kbar_j = 5.0 * a * a.transpose() + arm::JointMatrix::Identity();
  std::vector<arm::JointVector> qs;
  std::vector<double> ps;
  for (int n = 0; n < args.postures; ++n) {
    arm::JointVector q = arm::InitialConfiguration();
    for (int i = 0; i < 7; ++i) q[i] += 0.6 * u(rng);
    qs.push_back(q);
    ps.push_back(0.5 + 0.5 * u(rng));
  }
  KdlBaseline kdl(model.arm);

  // Agreement first: the two paths must compute the same K_C, or the timing means nothing.
  stiffness::ProposedWorkspace ws;
  stiffness::StiffnessEstimate est;
  double worst = 0.0;
  for (std::size_t n = 0; n < qs.size(); ++n) {
    stiffness::EstimateProposed(model, {qs[n], ps[n], Eigen::Vector3d::Zero()}, &ws, &est);
    if (est.degraded) continue;
    const Eigen::Matrix3d ref = kdl.Estimate(qs[n], est.c, model.kbar_j);
    worst = std::max(worst, (est.k - ref).norm() / ref.norm());
  }
  std::cout << "agreement: max ||K_tonus - K_kdl||_F / ||K_kdl||_F = " << worst << " over "
            << qs.size() << " postures\n";
  if (!(worst < 1e-5)) throw std::runtime_error("KDL baseline and estimator disagree");

  std::vector<double> tonus_ns, kdl_ns;
  volatile double sink = 0.0;
  for (int b = 0; b < args.batches; ++b) {
    double t0 = NowNs();
    for (std::size_t n = 0; n < qs.size(); ++n) {
      stiffness::EstimateProposed(model, {qs[n], ps[n], Eigen::Vector3d::Zero()}, &ws, &est);
      sink = sink + est.k(0, 0);
    }
    tonus_ns.push_back((NowNs() - t0) / static_cast<double>(qs.size()));
    t0 = NowNs();
    for (std::size_t n = 0; n < qs.size(); ++n) {
      const double c = stiffness::SizeIndex(ps[n], model.size_index);
      sink = sink + kdl.Estimate(qs[n], c, model.kbar_j)(0, 0);
    }
    kdl_ns.push_back((NowNs() - t0) / static_cast<double>(qs.size()));
  }
  const double e = Median(tonus_ns), k = Median(kdl_ns);
  std::cout << "per estimate, median of " << args.batches << " batches of " << qs.size()
            << " postures\n";
  std::cout << "estimator_ns=" << static_cast<long>(std::lround(e))
            << " kdl_baseline_ns=" << static_cast<long>(std::lround(k)) << " speedup=" << k / e
            << "\n";
  return 0;
}

const bool kRegistered = RegisterBench(
    "estimator", "one stiffness estimate vs an Orocos KDL baseline (G by central differences)",
    [](CLI::App* app) {
      auto args = std::make_shared<Args>();
      // At least one of each: an empty batch would time nothing (and print 0/0 as a speedup).
      app->add_option("--postures", args->postures, "postures per batch (1..10^7)")
          ->check(CLI::Range(1, 10'000'000))
          ->capture_default_str();
      app->add_option("--batches", args->batches, "batches, median taken (1..10^5)")
          ->check(CLI::Range(1, 100'000))
          ->capture_default_str();
      return [args] { return Run(*args); };
    });

}  // namespace
}  // namespace tonus::bench
