#include "archive/grasp.h"

#include "archive/convert.h"

namespace dtgrasp::archive {

GraspResult ToProto(const sim::SimModel& model, const sim::EvalRequest& request, const sim::EvalResult& result) {
  GraspResult out;
  out.set_status(std::string(sim::ToString(result.status)));
  ToProto(request.X_OH, out.mutable_x_oh_start());
  ToProto(result.X_OH, out.mutable_x_oh());
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.add_r_oh_start(request.X_OH.linear()(r, c));
  out.set_approach_distance(result.approach_distance);
  out.set_spread(request.spread.value_or(model.hand().settings().spread_preset));
  const auto& joints = model.hand().joints();
  for (std::size_t j = 0; j < result.joint_values.size() && j < joints.size(); ++j) {
    out.add_joint_names(joints[j].name);
    out.add_joint_values(result.joint_values[j]);
  }
  for (const sim::Contact& c : result.contacts) {
    Contact* pc = out.add_contacts();
    ToProto(c.p_OC, pc->mutable_p_oc());
    ToProto(c.nhat_OC, pc->mutable_nhat_oc());
    pc->set_link(c.link_name);
    pc->set_merged(static_cast<std::uint32_t>(c.merged));
  }
  out.set_epsilon(result.epsilon);
  out.set_has_volume(result.volume.has_value());
  out.set_volume(result.volume.value_or(0.0));
  out.set_force_closure(result.force_closure);
  out.set_quality_status(result.quality_computed ? std::string(quality::ToString(result.quality_status)) : "not_computed");
  out.set_quality_fell_back(result.quality_fell_back);
  out.set_mu(request.mu);
  out.set_approach_steps(static_cast<std::uint32_t>(result.steps.approach));
  out.set_close_steps(static_cast<std::uint32_t>(result.steps.close));
  out.set_collision_queries(static_cast<std::uint64_t>(result.steps.collision_queries));
  return out;
}

}  // namespace dtgrasp::archive
