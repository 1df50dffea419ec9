#pragma once
// Simulated grasps in the archive schema.

#include <string>

#include "archive.pb.h"
#include "sim/sim.h"

namespace dtgrasp::archive {

/// The result of one simulated grasp, with the request's start pose and friction, joint
/// names from the model's hand.
GraspResult ToProto(const sim::SimModel& model, const sim::EvalRequest& request, const sim::EvalResult& result);

/// The result ToProto took, bit for bit (for archives of this version: older ones lack
/// fingers, contact link indices and triangles, bisection steps). Throws
/// std::invalid_argument naming the field of `where` ("grasps[2].result.status = 'x' is
/// not one of the 3") for an unknown status, a non-finite number, a pose that is not one.
sim::EvalResult FromProto(const GraspResult& result, const std::string& where);

}  // namespace dtgrasp::archive
