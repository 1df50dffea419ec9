#include "archive/grasp.h"

#include <stdexcept>
#include <string>
#include <string_view>

#include "archive/convert.h"

namespace dtgrasp::archive {

namespace {

// The enumerator of E (one of 0, 1, ..., count - 1) whose ToString is `text`.
template <typename E>
E ParseEnum(std::string_view text, int count, const std::string& field) {
  for (int i = 0; i < count; ++i) {
    if (ToString(static_cast<E>(i)) == text) return static_cast<E>(i);
  }
  throw std::invalid_argument(field + " = '" + std::string(text) + "' is not one of the " +
                              std::to_string(count));
}

}  // namespace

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
    pc->set_link_index(c.link);
    pc->set_triangle(c.triangle);
  }
  for (const sim::FingerOutcome& f : result.fingers) {
    FingerOutcome* pf = out.add_fingers();
    pf->set_stop(std::string(sim::ToString(f.stop)));
    pf->set_value(f.value);
    pf->set_broke_away(f.broke_away);
    pf->set_touched_object(f.touched_object);
    pf->set_touched_obstacle(f.touched_obstacle);
  }
  out.set_start_blocked(result.start_blocked);
  out.set_approach_stopped(result.approach_stopped);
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
  out.set_approach_bisection_steps(static_cast<std::uint32_t>(result.steps.approach_bisection));
  out.set_close_bisection_steps(static_cast<std::uint32_t>(result.steps.close_bisection));
  return out;
}

sim::EvalResult FromProto(const GraspResult& g, const std::string& where) {
  sim::EvalResult r;
  r.status = ParseEnum<sim::EvalStatus>(g.status(), 4, where + ".status");
  r.X_OH = FromProto(g.x_oh(), where + ".X_OH");
  r.approach_distance = Finite(g.approach_distance(), where + ".approach_distance");
  for (int j = 0; j < g.joint_values_size(); ++j) {
    r.joint_values.push_back(Finite(g.joint_values(j), where + ".joint_values[" + std::to_string(j) + "]"));
  }
  for (int i = 0; i < g.fingers_size(); ++i) {
    const FingerOutcome& f = g.fingers(i);
    const std::string field = where + ".fingers[" + std::to_string(i) + "]";
    r.fingers.push_back({ParseEnum<sim::FingerStop>(f.stop(), 3, field + ".stop"),
                         Finite(f.value(), field + ".value"), f.broke_away(), f.touched_object(),
                         f.touched_obstacle()});
  }
  r.start_blocked = g.start_blocked();
  r.approach_stopped = g.approach_stopped();
  for (int i = 0; i < g.contacts_size(); ++i) {
    const Contact& c = g.contacts(i);
    const std::string field = where + ".contacts[" + std::to_string(i) + "]";
    sim::Contact o;
    o.p_OC = Finite(FromProto(c.p_oc()), field + ".p_OC");
    o.nhat_OC = Finite(FromProto(c.nhat_oc()), field + ".nhat_OC");
    o.link = c.link_index();
    o.link_name = c.link();
    o.triangle = c.triangle();
    if (c.merged() == 0) throw std::invalid_argument(field + ".merged = 0 is out of range [1, inf)");
    o.merged = static_cast<int>(c.merged());
    r.contacts.push_back(std::move(o));
  }
  // "not_computed": the status keeps EvalResult's default, as Evaluate leaves it.
  r.quality_computed = g.quality_status() != "not_computed";
  if (r.quality_computed) {
    r.quality_status = ParseEnum<quality::QualityStatus>(g.quality_status(), 5, where + ".quality_status");
  }
  r.epsilon = Finite(g.epsilon(), where + ".epsilon");
  if (g.has_volume()) r.volume = Finite(g.volume(), where + ".volume");
  r.force_closure = g.force_closure();
  r.quality_fell_back = g.quality_fell_back();
  r.steps.approach = static_cast<int>(g.approach_steps());
  r.steps.approach_bisection = static_cast<int>(g.approach_bisection_steps());
  r.steps.close = static_cast<int>(g.close_steps());
  r.steps.close_bisection = static_cast<int>(g.close_bisection_steps());
  r.steps.collision_queries = static_cast<long>(g.collision_queries());
  return r;
}

}  // namespace dtgrasp::archive
