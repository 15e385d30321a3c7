#include "fitting/simulate.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "arm/planar_ik.hpp"
#include "core/csv.hpp"
#include "fitting/trials.hpp"

namespace tonus::fitting {
namespace {

constexpr double kPi = 3.14159265358979323846;
const char* const kComponents[] = {"kxx", "kxy", "kxz", "kyx", "kyy", "kyz", "kzx", "kzy", "kzz"};

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

bool ThesisScenarioOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!start.allFinite() || !end.allFinite()) return fail("start/end must be finite");
  if (!(duration_s > 0)) return fail("duration_s = " + std::to_string(duration_s) + " must be > 0");
  if (!(dt_s > 0) || dt_s > duration_s)
    return fail("dt_s = " + std::to_string(dt_s) + " must be in (0, duration_s]");
  if (!(raise_s <= reset_s)) return fail("raise_s must be <= reset_s");
  if (!(base_level >= 0 && base_level <= 1 && raised_level >= 0 && raised_level <= 1))
    return fail("levels must be fractions of MVC in [0, 1]");
  return true;
}

std::vector<SimulationSample> SimulateThesisScenario(
    const stiffness::ProposedModel& model, const stiffness::PreviousMethodCoefficients& previous,
    const ThesisScenarioOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("thesis-4.2 scenario: " + why);
  stiffness::StiffnessEstimator proposed(model, stiffness::Method::kProposed, previous);
  stiffness::StiffnessEstimator prev(model, stiffness::Method::kPrevious, previous);
  const int steps = static_cast<int>(std::lround(o.duration_s / o.dt_s));
  std::vector<SimulationSample> out;
  out.reserve(static_cast<std::size_t>(steps) + 1);
  for (int k = 0; k <= steps; ++k) {
    SimulationSample s;
    s.t_s = k * o.dt_s;
    const double u = std::min(1.0, s.t_s / o.duration_s);
    s.hand = o.start + u * (o.end - o.start);
    // Half a sample of tolerance so that 0.2 and 0.3 s fall on the intended side despite rounding.
    const bool raised = s.t_s >= o.raise_s - 1e-9 && s.t_s < o.reset_s - 1e-9;
    s.level = raised ? o.raised_level : o.base_level;
    s.p = PFromLevel(s.level);
    s.coc = CocFromLevel(s.level);
    const arm::PlanarIkResult ik = arm::SolvePlanarIk(model.arm, s.hand, model.options.endpoint);
    if (!ik.reachable)
      throw std::runtime_error("thesis-4.2 scenario: t = " + std::to_string(s.t_s) + " s: " +
                               ik.reason);
    s.q = ik.q;
    arm::ArmFrames frames;
    arm::ForwardKinematics(model.arm, s.q, &frames);
    s.elbow = frames.elbow();
    s.wrist = frames.wrist();
    s.palm = frames.palm();
    stiffness::StiffnessInput in;
    in.q = s.q;
    in.p = s.p;
    s.proposed = proposed.Estimate(in);
    s.previous = prev.Estimate(in, s.coc);
    out.push_back(s);
  }
  return out;
}

std::string SimulationCsv(const std::vector<SimulationSample>& samples) {
  std::ostringstream out;
  out << "t,x,y,level,p,coc,c";
  for (const char* c : kComponents) out << ",proposed_" << c;
  out << ",proposed_valid";
  for (const char* c : kComponents) out << ",previous_" << c;
  out << "\n";
  for (const auto& s : samples) {
    out << core::FormatDouble(s.t_s) << ',' << core::FormatDouble(s.hand.x()) << ','
        << core::FormatDouble(s.hand.y()) << ',' << core::FormatDouble(s.level) << ','
        << core::FormatDouble(s.p) << ',' << core::FormatDouble(s.coc) << ','
        << core::FormatDouble(s.proposed.c);
    for (int i = 0; i < 9; ++i) out << ',' << core::FormatDouble(s.proposed.k(i / 3, i % 3));
    out << ',' << (stiffness::StiffnessEstimator::Trusted(s.proposed) ? 1 : 0);
    for (int i = 0; i < 9; ++i) out << ',' << core::FormatDouble(s.previous.k(i / 3, i % 3));
    out << '\n';
  }
  return out.str();
}

std::vector<std::string> PlotSimulation(const std::vector<SimulationSample>& samples,
                                        const ThesisScenarioOptions& o, const std::string& dir,
                                        const std::string& gnuplot) {
  if (std::system((gnuplot + " --version > /dev/null 2>&1").c_str()) != 0)
    throw std::runtime_error("'" + gnuplot +
                             "' not found or not runnable: install gnuplot (Debian gnuplot-nox) "
                             "to get the plots (the CSV was written)");
  // Arm segments and ellipses every 5 samples (0.05 s): the force response F = K d of the
  // planar (x, y) block to a displacement d on a circle, drawn at the palm. Scale: `scale` m per
  // N/m so that the largest ellipse is ~7 cm.
  double k_max = 1.0;
  for (const auto& s : samples)
    for (const auto* e : {&s.proposed, &s.previous}) {
      Eigen::JacobiSVD<Eigen::Matrix2d> svd(e->k.topLeftCorner<2, 2>());
      k_max = std::max(k_max, svd.singularValues()[0]);
    }
  const double scale = 0.07 / k_max;
  std::ostringstream arm, ell_prop, ell_prev;
  for (std::size_t i = 0; i < samples.size(); i += 5) {
    const auto& s = samples[i];
    arm << "0 0\n"
        << s.elbow.x() << ' ' << s.elbow.y() << '\n'
        << s.wrist.x() << ' ' << s.wrist.y() << '\n'
        << s.palm.x() << ' ' << s.palm.y() << "\n\n";
    for (int which = 0; which < 2; ++which) {
      const Eigen::Matrix2d k =
          (which == 0 ? s.proposed.k : s.previous.k).topLeftCorner<2, 2>();
      std::ostringstream& e = which == 0 ? ell_prop : ell_prev;
      for (int a = 0; a <= 72; ++a) {
        const double th = 2.0 * kPi * a / 72.0;
        const Eigen::Vector2d f = k * Eigen::Vector2d(std::cos(th), std::sin(th));
        e << s.palm.x() + scale * f.x() << ' ' << s.palm.y() + scale * f.y() << ' '
          << s.level << '\n';
      }
      e << "\n";
    }
  }
  core::WriteFileAtomically(dir + "/arm_segments.dat", arm.str());
  core::WriteFileAtomically(dir + "/ellipses_proposed.dat", ell_prop.str());
  core::WriteFileAtomically(dir + "/ellipses_previous.dat", ell_prev.str());

  std::ostringstream gp;
  gp << "# Generated by tonus simulate --scenario thesis-4.2; run: gnuplot plots.gp (in this dir)\n"
     << "set datafile separator ','\n"
     << "set terminal pngcairo size 1000,620 enhanced font 'Sans,12' linewidth 1.5\n"
     << "set grid\nset key outside right top\nset xlabel 'time t [s]'\n"
     << "set ylabel 'endpoint stiffness [N/m]'\n"
     << "set object 1 rect from " << o.raise_s << ", graph 0 to " << o.reset_s
     << ", graph 1 fc rgb '#eeeeee' fs solid noborder behind\n"
     << "set label 1 'co-activation raised' at " << o.raise_s << ", graph 0.96 offset 0.5,0\n";
  auto plot = [&gp](const char* prefix, const char* file, const char* title, bool diag_only) {
    gp << "set output '" << file << "'\nset title '" << title << "'\n"
       << "plot 'stiffness.csv' using 1:(column('" << prefix << "_kxx')) with linespoints pt 7 ps 0.5 title 'K_{xx}', \\\n"
       << "     '' using 1:(column('" << prefix << "_kyy')) with linespoints pt 5 ps 0.5 title 'K_{yy}'";
    if (!diag_only)
      gp << ", \\\n     '' using 1:(column('" << prefix << "_kxy')) with linespoints pt 9 ps 0.5 title 'K_{xy}', \\\n"
         << "     '' using 1:(column('" << prefix << "_kyx')) with linespoints pt 11 ps 0.5 title 'K_{yx}'";
    gp << "\n";
  };
  plot("previous", "stiffness_previous.png",
       "Previous method (eqs. 4.19-4.21, Table 4.2) along P5 -> P7 (cf. thesis Fig. 4.6)", true);
  plot("proposed", "stiffness_proposed.png",
       "Proposed method (eq. 3.12) along P5 -> P7 (cf. thesis Fig. 4.7)", false);
  gp << "unset object 1\nunset label 1\nset datafile separator whitespace\n"
     << "set terminal pngcairo size 1400,720 enhanced font 'Sans,11' linewidth 1.2\n"
     << "set output 'stiffness_ellipses.png'\n"
     << "set multiplot layout 1,2 title 'Planar stiffness ellipses (F = K d for |d| = 1, "
     << scale * 1000 << " mm per N/m) over the arm, every 0.05 s'\n"
     << "set size ratio -1\nset xlabel 'x [m] (subject right)'\nset ylabel 'y [m] (forward)'\n"
     << "set xrange [-0.5:0.2]\nset yrange [-0.05:0.42]\nset key inside bottom left box opaque\n"
     << "set palette defined (0 '#1f77b4', 0.5 '#d62728')\nunset colorbox\n";
  for (int which = 0; which < 2; ++which) {
    gp << "set title '" << (which == 0 ? "proposed (eq. 3.12)" : "previous (eqs. 4.19-4.21)")
       << "'\n"
       << "plot 'arm_segments.dat' using 1:2 with linespoints lc rgb '#888888' pt 7 ps 0.4 "
          "title 'shoulder-elbow-wrist-palm', \\\n"
       << "     '" << (which == 0 ? "ellipses_proposed.dat" : "ellipses_previous.dat")
       << "' using 1:2:3 with lines lc palette lw 1.5 title 'ellipse (red: raised)'\n";
  }
  gp << "unset multiplot\n";
  core::WriteFileAtomically(dir + "/plots.gp", gp.str());
  const std::string command =
      "cd " + Quote(dir) + " && " + gnuplot + " plots.gp > gnuplot.log 2>&1";
  if (std::system(command.c_str()) != 0)
    throw std::runtime_error("gnuplot failed on " + dir + "/plots.gp: see " + dir + "/gnuplot.log");
  return {dir + "/stiffness_previous.png", dir + "/stiffness_proposed.png",
          dir + "/stiffness_ellipses.png"};
}

}  // namespace tonus::fitting
