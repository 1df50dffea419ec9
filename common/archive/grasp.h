#pragma once
// Simulated grasps in the archive schema.

#include "archive.pb.h"
#include "sim/sim.h"

namespace dtgrasp::archive {

/// The result of one simulated grasp, with the request's start pose and friction, joint
/// names from the model's hand.
GraspResult ToProto(const sim::SimModel& model, const sim::EvalRequest& request, const sim::EvalResult& result);

}  // namespace dtgrasp::archive
