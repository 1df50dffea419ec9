// dtgrasp evaluate MESH --pose x,y,z,qw,qx,qy,qz [--spread-deg 60 | --spread RAD] [--units mm] [--json]
//                  [--env SCENE.bt|.ot] [--object-pose x,y,z,qw,qx,qy,qz] [--table] [--clearance M]

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "archive/archive.h"
#include "archive/grasp.h"
#include "commands.h"
#include "environment_options.h"
#include "pose_option.h"
#include "shared_options.h"
#include "geometry/mesh_io.h"
#include "hand/hand_model.h"
#include "planner/planner.h"
#include "sim/sim.h"

namespace dtgrasp::cli {

namespace {

struct EvaluateOptions {
  std::string mesh;
  std::string units = "m";
  std::vector<double> pose;
  std::optional<double> spread_deg;  ///< unset: the hand's preset
  std::optional<double> spread;      ///< rad, exact (grasps.json's result.spread)
  double mu = 1.0;
  std::string hand;
  bool volume = false;
  bool json = false;
  EnvironmentOptions environment;
};

// --spread-deg in radians, checked in the degrees the user typed: not finite or outside
// the hand's spread range is an error naming the value and the range in degrees.
double SpreadFromDegrees(double deg, const hand::HandModel& hand) {
  const double lo = hand.spread().lower * 180.0 / M_PI, hi = hand.spread().upper * 180.0 / M_PI;
  if (!std::isfinite(deg)) {
    throw std::invalid_argument("--spread-deg " + std::to_string(deg) + " is not a finite angle");
  }
  constexpr double kRoundingDeg = 1e-9;  // the range ends converted to degrees and back
  if (!(deg >= lo - kRoundingDeg && deg <= hi + kRoundingDeg)) {
    std::ostringstream msg;
    msg << "--spread-deg " << deg << " is outside the " << hand.name() << " hand's spread range [" << lo
        << ", " << hi << "] degrees";
    throw std::invalid_argument(msg.str());
  }
  // Rounding must not take a range end in degrees outside the range in radians.
  return std::clamp(deg * M_PI / 180.0, hand.spread().lower, hand.spread().upper);
}

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(4) << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

void PrintText(const sim::SimModel& model, const sim::EvalResult& r, std::ostream& out) {
  out << "status        " << sim::ToString(r.status) << (r.start_blocked ? " (an obstacle)" : "") << "\n";
  // A miss whose fingers closed on nothing still shows where it stopped and what it touched.
  const bool closed_on_nothing = r.status == sim::EvalStatus::kMissed && !r.contacts.empty();
  if (r.status != sim::EvalStatus::kGrasped && !closed_on_nothing) return;
  if (closed_on_nothing) out << "              the fingers closed on nothing (no contact they pressed into)\n";
  if (r.approach_stopped) out << "approach      stopped at an obstacle before touching the object\n";
  const Eigen::Quaterniond q(r.X_OH.rotation());
  out << "final pose    p " << Vec(r.X_OH.translation()) << " m  q (" << std::setprecision(5) << q.w() << ", "
      << q.x() << ", " << q.y() << ", " << q.z() << ")  after " << std::setprecision(4) << r.approach_distance
      << " m of approach\n";
  out << "joints       ";  // revolute in degrees, prismatic in millimetres
  const auto& joints = model.hand().joints();
  for (std::size_t j = 0; j < r.joint_values.size(); ++j) {
    if (joints[j].type == hand::JointType::kFixed) continue;
    const bool prismatic = joints[j].type == hand::JointType::kPrismatic;
    out << " " << joints[j].name << "=" << std::fixed << std::setprecision(1)
        << r.joint_values[j] * (prismatic ? 1000.0 : 180.0 / M_PI) << (prismatic ? "mm" : "deg");
  }
  out.unsetf(std::ios::floatfield);
  out << "\nfingers      ";
  for (const sim::FingerOutcome& f : r.fingers) {
    out << " " << sim::ToString(f.stop) << (f.touched_obstacle ? " (obstacle)" : "") << (f.broke_away ? " (broke away)" : "");
  }
  out << "\ncontacts      " << r.contacts.size() << "\n";
  for (const auto& c : r.contacts) {
    out << "  " << std::left << std::setw(14) << c.link_name << std::right << " p_OC " << Vec(c.p_OC) << "  nhat_OC "
        << Vec(c.nhat_OC) << "\n";
  }
  out << "epsilon       " << std::setprecision(4) << r.epsilon << (r.force_closure ? "  (force closure)" : "  (not force closure)")
      << "\n";
  if (r.volume) out << "volume        " << *r.volume << "\n";
}

}  // namespace

void RegisterEvaluate(CLI::App& app) {
  auto opts = std::make_shared<EvaluateOptions>();
  CLI::App* cmd = app.add_subcommand("evaluate", "Simulate one grasp of the hand on a mesh and print its contacts and quality");
  cmd->add_option("mesh", opts->mesh, "Mesh file (any format assimp reads)")->required();
  cmd->add_option("--pose", opts->pose,
                  "Start pose X_OH of the hand in the object frame: x,y,z (m),qw,qx,qy,qz, or x,y,z and the "
                  "rotation matrix row-major (12 numbers, exact); the hand approaches along its +z")
      ->required()
      ->delimiter(',')
      ->expected(7, 12);
  CLI::Option* deg =
      cmd->add_option("--spread-deg", opts->spread_deg, "Spread of the fingers, degrees (default: the hand's preset, 60)");
  cmd->add_option("--spread", opts->spread,
                  "Spread of the fingers, rad, exactly (grasps.json's result.spread, to reproduce a grasp bit for bit)")
      ->excludes(deg);
  cmd->add_option("--units", opts->units, "Length unit of the mesh file (the pose is always in metres)")
      ->check(CLI::IsMember({"m", "cm", "mm", "in"}))
      ->default_val("m");
  cmd->add_option("--mu", opts->mu, "Friction coefficient for the quality (rubber on plastic: 1.0)")->default_val(1.0);
  cmd->add_option("--hand", opts->hand, "Hand: a name (barrett, franka: hands/<name>/<name>.yaml) or a grasp config file (YAML); default barrett");
  cmd->add_flag("--volume", opts->volume, "Also compute the grasp wrench space volume");
  cmd->add_flag("--json", opts->json, "Print the result as JSON (the archive's GraspResult)");
  AddEnvironmentOptions(cmd, &opts->environment);
  cmd->callback([opts]() {
    geometry::LoadOptions load;
    load.unit = geometry::ParseLengthUnit(opts->units);
    geometry::LoadedMesh loaded = geometry::LoadMesh(opts->mesh, load);
    const auto hand = LoadHand(opts->hand);
    const Environment env = LoadEnvironment(opts->environment, loaded.mesh);
    const sim::SimModel model(hand, std::move(loaded.mesh));
    sim::SimData data(model);
    // The obstacles as `plan` uses them (the same octree, pose and clearance give the
    // same simulation, and the same final check).
    sim::EvalRequest request;
    request.X_OH = PoseFromList(opts->pose, "--pose");
    planner::PlannerConfig config;
    if (env.occupied) {
      planner::UseEnvironment(config, env.occupied, env.X_WO, opts->environment.clearance, hand,
                              planner::ReachRegion(*hand, request.X_OH.translation(), config));
    }
    request.obstacles = config.simulation.obstacles;
    if (opts->spread_deg) request.spread = SpreadFromDegrees(*opts->spread_deg, model.hand());
    if (opts->spread) request.spread = *opts->spread;  // Evaluate checks the range, naming the value
    request.mu = opts->mu;
    request.compute_volume = opts->volume;
    sim::EvalResult result = sim::Evaluate(model, data, request);
    planner::CheckFinalPose(config.culler.get(), result);
    if (opts->json) {
      std::cout << archive::ToJson(archive::ToProto(model, request, result));
    } else {
      PrintText(model, result, std::cout);
    }
  });
}

}  // namespace dtgrasp::cli
