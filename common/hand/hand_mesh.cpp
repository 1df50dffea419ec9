#include "hand/hand_mesh.h"

#include <stdexcept>
#include <string>

#include "objects/procedural.h"

namespace dtgrasp::hand {

geometry::TriangleMesh HandMesh(const HandModel& hand, const std::vector<double>& joint_values,
                                const Eigen::Isometry3d& X_OH) {
  if (joint_values.size() != hand.joints().size()) {
    throw std::invalid_argument("HandMesh: " + std::to_string(joint_values.size()) + " joint values for " +
                                std::to_string(hand.joints().size()) + " joints");
  }
  std::vector<Eigen::Isometry3d> X_HL;
  hand.ForwardKinematics(joint_values, X_HL);
  geometry::TriangleMesh out;
  for (std::size_t l = 0; l < hand.links().size(); ++l) {
    for (const Shape& shape : hand.links()[l].shapes) {
      geometry::TriangleMesh piece;
      switch (shape.type) {
        case ShapeType::kBox: piece = objects::MakeBox(shape.size.x(), shape.size.y(), shape.size.z(), 1); break;
        case ShapeType::kCylinder: piece = objects::MakeCylinder(shape.radius, shape.length, 24); break;
        case ShapeType::kSphere: piece = objects::MakeSphere(shape.radius, 2); break;
      }
      geometry::Transform(piece, Eigen::Affine3d((X_OH * X_HL[l] * shape.X_LG).matrix()));
      geometry::Append(out, piece);
    }
  }
  return out;
}

}  // namespace dtgrasp::hand
