// The named default objects and the analytic reference values.

#include "objects/procedural.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "objects/mesh_builders.h"

namespace dtgrasp::objects {

using geometry::TriangleMesh;

namespace {

constexpr double kPi = 3.141592653589793238462643383280;

// Default dimensions, shared by MakeObject and ReferenceMassProperties.
constexpr double kBox[3] = {0.06, 0.09, 0.14};
constexpr int kBoxCells = 24;
constexpr double kSphereRadius = 0.04;
constexpr int kSphereFrequency = 44;
constexpr double kCylinderRadius = 0.035, kCylinderHeight = 0.12;
constexpr int kCylinderSegments = 192;
constexpr double kSuperquadric[5] = {0.03, 0.04, 0.05, 0.5, 1.0};
constexpr int kSuperquadricResolution = 192;

[[noreturn]] void ThrowUnknown(std::string_view name) {
  std::ostringstream msg;
  msg << "unknown object name '" << name << "'; known objects:";
  for (const auto& known : ObjectNames()) msg << ' ' << known;
  throw std::invalid_argument(msg.str());
}

AnalyticMassProperties Diagonal(double volume, double ixx, double iyy, double izz) {
  AnalyticMassProperties m;
  m.volume = volume;
  m.I_Cm_unit.diagonal() << ixx, iyy, izz;
  return m;
}

}  // namespace

const std::vector<std::string>& ObjectNames() {
  static const std::vector<std::string> names = {"box",   "sphere",    "cylinder", "superquadric",
                                                 "glass", "bottle",    "flask",    "hourglass",
                                                 "mug",   "dumbbell",  "l_bracket"};
  return names;
}

TriangleMesh MakeObject(std::string_view name) {
  if (name == "box") return MakeBox(kBox[0], kBox[1], kBox[2], kBoxCells);
  if (name == "sphere") return MakeGeodesicSphere(kSphereRadius, kSphereFrequency);
  if (name == "cylinder") return MakeCylinder(kCylinderRadius, kCylinderHeight, kCylinderSegments);
  if (name == "superquadric") {
    return MakeSuperquadric(kSuperquadric[0], kSuperquadric[1], kSuperquadric[2], kSuperquadric[3],
                            kSuperquadric[4], kSuperquadricResolution);
  }
  if (name == "glass") return MakeGlass();
  if (name == "bottle") return MakeBottle();
  if (name == "flask") return MakeFlask();
  if (name == "hourglass") return MakeHourglass();
  if (name == "mug") return MakeMug();
  if (name == "dumbbell") return MakeDumbbell();
  if (name == "l_bracket") return MakeLBracket();
  ThrowUnknown(name);
}

AnalyticMassProperties BoxMassProperties(double sx, double sy, double sz) {
  const double v = sx * sy * sz;
  return Diagonal(v, v * (sy * sy + sz * sz) / 12.0, v * (sx * sx + sz * sz) / 12.0, v * (sx * sx + sy * sy) / 12.0);
}

AnalyticMassProperties SphereMassProperties(double r) {
  const double v = 4.0 / 3.0 * kPi * r * r * r, i = 0.4 * v * r * r;
  return Diagonal(v, i, i, i);
}

AnalyticMassProperties CylinderMassProperties(double r, double h) {
  const double v = kPi * r * r * h, i = v * (3.0 * r * r + h * h) / 12.0;
  return Diagonal(v, i, i, 0.5 * v * r * r);
}

AnalyticMassProperties SuperquadricMassProperties(double a1, double a2, double a3, double e1, double e2) {
  const double k = a1 * a2 * a3 * e1 * e2;
  const double v = 2.0 * k * std::beta(0.5 * e1 + 1.0, e1) * std::beta(0.5 * e2, 0.5 * e2);
  // ∫x² and ∫y² share B(3e2/2, e2/2) B(e1/2, 2e1+1); ∫z² is B(e2/2, e2/2+1) B(3e1/2, e1+1).
  const double xy = 0.5 * k * std::beta(1.5 * e2, 0.5 * e2) * std::beta(0.5 * e1, 2.0 * e1 + 1.0);
  const double zz = 2.0 * k * std::beta(0.5 * e2, 0.5 * e2 + 1.0) * std::beta(1.5 * e1, e1 + 1.0);
  return Diagonal(v, a2 * a2 * xy + a3 * a3 * zz, a1 * a1 * xy + a3 * a3 * zz, (a1 * a1 + a2 * a2) * xy);
}

std::optional<AnalyticMassProperties> ReferenceMassProperties(std::string_view name) {
  if (name == "box") return BoxMassProperties(kBox[0], kBox[1], kBox[2]);
  if (name == "sphere") return SphereMassProperties(kSphereRadius);
  if (name == "cylinder") return CylinderMassProperties(kCylinderRadius, kCylinderHeight);
  if (name == "superquadric") {
    return SuperquadricMassProperties(kSuperquadric[0], kSuperquadric[1], kSuperquadric[2], kSuperquadric[3],
                                      kSuperquadric[4]);
  }
  for (const auto& known : ObjectNames())
    if (name == known) return std::nullopt;
  ThrowUnknown(name);
}

}  // namespace dtgrasp::objects
