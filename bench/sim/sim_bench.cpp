// sim_bench: grasp evaluations per second per core (approach + autoGrasp close + contacts
// + ε) on the procedural objects and on a ~100k-triangle mesh, with the split between
// the phases; then the same poses on two threads (one SimData each), checked to give the
// same results. For scale (issue 4): GraspIt! takes a median of ~42 ms per autoGrasp + ε
// of a Barrett grasp on its mug.
//
// Usage: sim_bench [poses_per_object (default 240)]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "hand/hand_model.h"
#include "objects/procedural.h"
#include "quality/quality.h"
#include "sim/sim.h"

namespace {

using namespace dtgrasp;
using Clock = std::chrono::steady_clock;

// Start poses as the planner makes them: approach directions spread over the sphere
// (Fibonacci), the palm 2 cm outside the bounding sphere facing its centre, the thumb
// direction the cross product of the approach with each of the three axes of O.
std::vector<Eigen::Isometry3d> Poses(const geometry::TriangleMesh& mesh, int count) {
  const Eigen::AlignedBox3d box = mesh.Bounds();
  const Eigen::Vector3d centre = box.center();
  const double radius = 0.5 * box.diagonal().norm();
  std::vector<Eigen::Isometry3d> poses;
  const int directions = std::max(1, count / 3);
  for (int i = 0; i < directions; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / directions;
    const double phi = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
    const Eigen::Vector3d d(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
    const Eigen::Vector3d approach = -d;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d thumb = approach.cross(Eigen::Vector3d::Unit(a));
      if (thumb.norm() < 0.2) thumb = approach.cross(Eigen::Vector3d::Unit((a + 1) % 3));
      thumb.normalize();
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear().col(2) = approach;
      X.linear().col(1) = -thumb;  // the Barrett thumb points along -y_H
      X.linear().col(0) = X.linear().col(1).cross(approach);
      X.translation() = centre + d * (radius + 0.02 + 0.0128);
      poses.push_back(X);
    }
  }
  return poses;
}

struct Totals {
  sim::EvalTiming time;
  double wall = 0.0;
  int grasped = 0, start_in_collision = 0, missed = 0, force_closure = 0;
  long contacts = 0, close_steps = 0;
  std::vector<double> eps;
};

bool Same(const sim::EvalResult& a, const sim::EvalResult& b) {
  if (a.status != b.status || a.contacts.size() != b.contacts.size() || a.joint_values != b.joint_values) return false;
  if (std::memcmp(&a.epsilon, &b.epsilon, sizeof(double)) != 0) return false;
  for (std::size_t i = 0; i < a.contacts.size(); ++i)
    if (a.contacts[i].p_OC != b.contacts[i].p_OC || a.contacts[i].nhat_OC != b.contacts[i].nhat_OC) return false;
  return true;
}

void Bench(const std::shared_ptr<const hand::HandModel>& hand, const std::string& name, geometry::TriangleMesh mesh,
           int count) {
  const std::size_t triangles = mesh.triangles.size();
  const auto t_model = Clock::now();
  const sim::SimModel model(hand, std::move(mesh));
  sim::SimData data(model);
  const double setup = std::chrono::duration<double>(Clock::now() - t_model).count();
  const std::vector<Eigen::Isometry3d> poses = Poses(model.mesh(), count);

  std::vector<sim::EvalResult> results(poses.size());
  Totals t;
  sim::EvalRequest req;
  const auto t0 = Clock::now();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    req.X_OH = poses[i];
    results[i] = sim::Evaluate(model, data, req);
    const sim::EvalTiming& e = data.last_timing();
    t.time.approach += e.approach;
    t.time.close += e.close;
    t.time.contacts += e.contacts;
    t.time.quality += e.quality;
  }
  t.wall = std::chrono::duration<double>(Clock::now() - t0).count();
  for (const sim::EvalResult& r : results) {
    switch (r.status) {
      case sim::EvalStatus::kGrasped:
        ++t.grasped;
        t.contacts += static_cast<long>(r.contacts.size());
        t.close_steps += r.steps.close;
        t.eps.push_back(r.epsilon);
        t.force_closure += r.force_closure;
        break;
      case sim::EvalStatus::kStartInCollision:
        ++t.start_in_collision;
        break;
      case sim::EvalStatus::kMissed:
        ++t.missed;
        break;
      case sim::EvalStatus::kFinalBlocked:  // no obstacles here
        break;
    }
  }
  std::sort(t.eps.begin(), t.eps.end());

  // The qhull reference on the same contacts, for the ratio.
  double qhull_time = 0.0;
  quality::QualityRequest q;
  q.p_OCm = model.p_OCm();
  q.max_radius = model.max_radius();
  q.method = quality::Method::kQhull;
  for (const sim::EvalResult& r : results) {
    if (r.status != sim::EvalStatus::kGrasped) continue;
    const auto contacts = sim::QualityContacts(r.contacts);
    const auto a = Clock::now();
    quality::EvaluateQuality(contacts, q);
    qhull_time += std::chrono::duration<double>(Clock::now() - a).count();
  }

  // Two threads, one SimData each, the poses split between them.
  std::vector<sim::EvalResult> parallel(poses.size());
  const auto p0 = Clock::now();
  std::thread workers[2];
  for (int w = 0; w < 2; ++w)
    workers[w] = std::thread([&, w] {
      sim::SimData d(model);
      sim::EvalRequest r;
      for (std::size_t i = static_cast<std::size_t>(w); i < poses.size(); i += 2) {
        r.X_OH = poses[i];
        parallel[i] = sim::Evaluate(model, d, r);
      }
    });
  for (auto& w : workers) w.join();
  const double wall2 = std::chrono::duration<double>(Clock::now() - p0).count();
  std::size_t same = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) same += Same(results[i], parallel[i]);

  const double n = static_cast<double>(poses.size());
  const double g = std::max(1, t.grasped);
  std::printf("%-22s %7zu tri  setup %6.1f ms | %6.0f eval/s/core  %6.3f ms/eval = approach %5.3f + close %5.3f + "
              "contacts %5.3f + eps %5.3f\n",
              name.c_str(), triangles, 1e3 * setup, n / t.wall, 1e3 * t.wall / n, 1e3 * t.time.approach / n,
              1e3 * t.time.close / n, 1e3 * t.time.contacts / n, 1e3 * t.time.quality / n);
  std::printf("%-22s   %d poses: grasped %d (force closure %d), start_in_collision %d, missed %d; per grasp %.1f "
              "contacts, %.0f close steps, median eps %.3f | qhull eps %.3f ms/grasp (fast %.3f) | 2 threads %.0f "
              "eval/s, %zu/%zu identical\n",
              "", static_cast<int>(n), t.grasped, t.force_closure, t.start_in_collision, t.missed, t.contacts / g,
              t.close_steps / g, t.eps.empty() ? 0.0 : t.eps[t.eps.size() / 2], 1e3 * qhull_time / g,
              1e3 * t.time.quality / g, n / wall2, same, poses.size());
}

}  // namespace

int main(int argc, char** argv) {
  const int count = argc > 1 ? std::max(3, std::atoi(argv[1])) : 240;
  const auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
  std::printf("sim_bench: Barrett hand, %d start poses per object, spread 60 deg, mu 1, fast eps (1 core, then 2 "
              "threads)\n",
              count);
  for (const char* name : {"cylinder", "sphere", "box", "mug", "bottle", "superquadric"})
    Bench(hand, name, objects::MakeObject(name), count);
  Bench(hand, "geodesic sphere 100k", objects::MakeGeodesicSphere(0.04, 71), count);
  objects::MugParams mug;
  mug.segments = 384;
  mug.handle_segments = 64;
  Bench(hand, "mug (fine)", objects::MakeMug(mug), count);
  return 0;
}
