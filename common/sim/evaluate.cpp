#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "math/ranges.h"
#include "sim/closest.h"
#include "sim/scene.h"
#include "sim/sim.h"
#include "math/clock.h"

namespace dtgrasp::sim {

std::string_view ToString(EvalStatus status) {
  switch (status) {
    case EvalStatus::kGrasped:
      return "grasped";
    case EvalStatus::kStartInCollision:
      return "start_in_collision";
    case EvalStatus::kMissed:
      return "missed";
    case EvalStatus::kFinalBlocked:
      return "final_blocked";
  }
  return "unknown";
}

std::string_view ToString(FingerStop stop) {
  switch (stop) {
    case FingerStop::kNotMoved:
      return "not_moved";
    case FingerStop::kContact:
      return "contact";
    case FingerStop::kLimit:
      return "limit";
  }
  return "unknown";
}

quality::QualityResult GraspQuality(const SimModel& model, const std::vector<Contact>& contacts, double mu,
                                    quality::Method method, bool compute_volume) {
  quality::QualityRequest q;
  q.mu = mu;
  q.p_OCm = model.p_OCm();
  q.max_radius = model.max_radius();
  q.method = method;
  q.compute_volume = compute_volume;
  return quality::EvaluateQuality(QualityContacts(contacts), q);
}

std::vector<quality::Contact> QualityContacts(const std::vector<Contact>& contacts) {
  std::vector<quality::Contact> out;
  out.reserve(contacts.size());
  for (const Contact& c : contacts) out.push_back({c.p_OC, -c.nhat_OC});
  return out;
}

namespace {

using math::Clock;
using math::Seconds;

// The request with defaults filled in from the hand's config, validated.
struct Settings {
  double spread, mu, threshold, tolerance, max_travel, approach_step, close_step, merge;
};

[[noreturn]] void Bad(const std::string& field, double value, const std::string& range) {
  std::ostringstream msg;
  msg << "EvalRequest." << field << ": " << value << " is outside " << range;
  throw std::invalid_argument(msg.str());
}

double Check(const std::string& field, double v, double lo, double hi, bool lo_open, bool hi_open) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    std::ostringstream range;
    range << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    Bad(field, v, range.str());
  }
  return v;
}

}  // namespace

double DefaultApproachStep(const hand::HandModel& hand) { return 0.45 * hand.thinnest_shape(); }

namespace {

Settings Resolve(const hand::HandModel& hand, const EvalRequest& r) {
  const hand::GraspSettings& g = hand.settings();
  const Eigen::Matrix4d& X = r.X_OH.matrix();
  if (!X.allFinite()) throw std::invalid_argument("EvalRequest.X_OH: not finite");
  const Eigen::Matrix3d R = X.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0 ||
      X.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    throw std::invalid_argument("EvalRequest.X_OH: not a rigid transform (rotation not orthonormal within 1e-6)");
  Settings s;
  s.spread = r.spread ? Check("spread", *r.spread, hand.spread().lower, hand.spread().upper, false, false)
                      : g.spread_preset;
  s.mu = Check("mu", r.mu, math::kFrictionMuRange.min, math::kFrictionMuRange.max, math::kFrictionMuRange.min_open,
               math::kFrictionMuRange.max_open);
  s.threshold = Check("contact_threshold", r.contact_threshold.value_or(g.contact_threshold), 0.0, 0.005, true, false);
  s.tolerance = 0.5 * s.threshold;
  s.max_travel = Check("max_travel", r.max_travel.value_or(g.max_travel), 0.0, 10.0, true, false);
  // Steps: below 1e-5 the loops would run for ever (q + step == q) or near enough; above
  // half the thinnest shape per step a link could jump wholly inside the mesh, where ODE
  // does not see it. For the fingers that bound is on the fastest point's travel, the
  // DOF step times the lever (sum of |ratio| x reach over the finger's joints).
  s.approach_step = Check("approach_step", r.approach_step.value_or(DefaultApproachStep(hand)), 1e-5,
                          0.5 * hand.thinnest_shape(), false, true);
  double lever = 0.0;
  for (const hand::Dof& dof : hand.fingers()) {
    double l = 0.0;
    for (const hand::DofJoint& j : dof.joints) l += std::abs(j.ratio) * hand.joint_reach()[static_cast<std::size_t>(j.joint)];
    lever = std::max(lever, l);
  }
  const double max_close_step = lever > 0.0 ? std::min(0.1, 0.5 * hand.thinnest_shape() / lever) : 0.1;
  s.close_step = Check("close_step", r.close_step.value_or(g.close_step), 1e-5, max_close_step, false, false);
  s.merge = Check("merge_distance", r.merge_distance.value_or(g.contact_merge_distance), 0.0, 0.05, false, false);
  return s;
}

// The cosine of the largest angle, 60 deg, between a contact's normal and the surface's
// where the surface is smooth (FindContacts).
constexpr double kLeanCos = 0.5;
// m: closest points nearer than this give no direction (FindContacts).
constexpr double kMinGap = 1e-9;

class Simulation {
 public:
  Simulation(const SimModel& model, SimData& data, const Settings& s, const EvalRequest& request)
      : model_(model),
        hand_(model.hand()),
        scene_(data.scene()),
        s_(s),
        request_(request),
        nl_(hand_.links().size()),
        obstacles_(request.obstacles.get()) {
    // Position within its finger's joint list of the joint that moves each link.
    dof_position_.assign(nl_, -1);
    for (std::size_t l = 1; l < nl_; ++l) {
      const int f = hand_.finger_of_link()[l];
      if (f < 0) continue;
      const hand::Dof& dof = hand_.fingers()[static_cast<std::size_t>(f)];
      const int ji = hand_.links()[l].parent_joint;
      int pos = -1;
      for (std::size_t k = 0; k < dof.joints.size(); ++k)
        if (dof.joints[k].joint == ji) pos = static_cast<int>(k);
      if (pos < 0) pos = dof_position_[static_cast<std::size_t>(hand_.joints()[ji].parent_link)];
      dof_position_[l] = pos;
    }
  }

  EvalResult Run() {
    EvalResult r;
    const auto t0 = Clock::now();
    scene_.queries = 0;
    scene_.SetInflation(s_.threshold);
    state_ = hand_.MakeState(s_.spread);
    hand_.ForwardKinematics(state_.joint_values, X_HL_);
    r.fingers.resize(hand_.fingers().size());
    const Eigen::Isometry3d& X_OH0 = request_.X_OH;

    const Eigen::Vector3d& a_H = hand_.settings().approach_axis_H;
    const auto pose_at = [&](double d) {
      Eigen::Isometry3d X = X_OH0;
      X.translate(d * a_H);
      return X;
    };
    // Every obstacle the hand can meet is in the obstacles' region: the hand's origin
    // moves at most max_travel, and no point of the hand lies farther than its reach
    // from the origin, whatever the joints do.
    if (obstacles_ && !obstacles_->Covers(X_OH0.translation(), hand_.reach() + s_.max_travel)) {
      throw std::invalid_argument(
          "EvalRequest.obstacles: the hand at this start pose can reach outside the region the obstacles were taken "
          "from");
    }
    // Start pose.
    PlaceHand(X_OH0);
    if (HandHitsObject() || HandInsideObject()) {
      Finish(r, EvalStatus::kStartInCollision, X_OH0, 0.0);
      timing_.approach = Seconds(t0, Clock::now());
      return r;
    }
    if (HandMeetsObstacle()) {
      r.start_blocked = true;
      Finish(r, EvalStatus::kStartInCollision, X_OH0, 0.0);
      timing_.approach = Seconds(t0, Clock::now());
      return r;
    }
    // Approach in steps, then bisect to the first contact with the object or an obstacle.
    const auto blocked = [&] { return HandHitsObject() || HandMeetsObstacle(); };
    double free = 0.0, hit = -1.0;
    while (free < s_.max_travel) {
      const double next = std::min(free + s_.approach_step, s_.max_travel);
      ++r.steps.approach;
      PlaceHand(pose_at(next));
      if (blocked()) {
        hit = next;
        break;
      }
      free = next;
    }
    if (hit < 0.0) {
      Finish(r, EvalStatus::kMissed, pose_at(s_.max_travel), s_.max_travel);
      timing_.approach = Seconds(t0, Clock::now());
      return r;
    }
    while (hit - free > s_.tolerance) {
      const double mid = 0.5 * (free + hit);
      ++r.steps.approach_bisection;
      PlaceHand(pose_at(mid));
      (blocked() ? hit : free) = mid;
    }
    if (obstacles_) {
      // What stopped it: the object within the tolerance ahead, or else an obstacle.
      PlaceHand(pose_at(hit));
      r.approach_stopped = HandMeetsObstacle() && !HandHitsObject();
    }
    X_OH_ = pose_at(free);
    PlaceHand(X_OH_);
    const auto t1 = Clock::now();
    timing_.approach = Seconds(t0, t1);

    Close(r);
    const auto t2 = Clock::now();
    timing_.close = Seconds(t1, t2);

    Finish(r, EvalStatus::kGrasped, X_OH_, free);
    FindContacts(r);
    const auto t3 = Clock::now();
    timing_.contacts = Seconds(t2, t3);

    if (request_.compute_quality) {
      const quality::QualityResult qr =
          GraspQuality(model_, r.contacts, s_.mu, request_.quality_method, request_.compute_volume);
      r.quality_computed = true;
      r.epsilon = qr.epsilon;
      r.volume = qr.volume;
      r.force_closure = qr.force_closure;
      r.quality_status = qr.status;
      r.quality_fell_back = qr.diagnostics.fell_back_to_qhull;
      // Touched, but the fingers closed on nothing: no finger contact that the closing
      // pressed into (a gripper's tips resting on an object wider than its stroke, or a
      // finger on a face it slid along). Without force closure that is a miss.
      if (!r.force_closure && r.quality_status != quality::QualityStatus::kPrecisionError && !AnyFingerPresses(r))
        r.status = EvalStatus::kMissed;
    }
    timing_.quality = Seconds(t3, Clock::now());
    return r;
  }

  const EvalTiming& timing() const { return timing_; }

 private:
  void PlaceHand(const Eigen::Isometry3d& X_OH) {
    for (std::size_t l = 0; l < nl_; ++l)
      if (scene_.HasShapes(l)) scene_.PlaceLink(l, X_OH * X_HL_[l]);
  }

  bool HandHitsObject() {
    for (std::size_t l = 0; l < nl_; ++l)
      if (scene_.HasShapes(l) && scene_.LinkHitsObject(l)) return true;
    return false;
  }

  // Whether a shape of link l, as placed, meets an obstacle (false without obstacles).
  bool LinkMeetsObstacle(std::size_t l) {
    if (!obstacles_) return false;
    boxes_.clear();
    scene_.ShapeBoxes(l, boxes_);
    for (const OrientedBox& b : boxes_)
      if (obstacles_->Meets(b)) return true;
    return false;
  }

  bool HandMeetsObstacle() {
    for (std::size_t l = 0; l < nl_; ++l)
      if (LinkMeetsObstacle(l)) return true;
    return false;
  }

  // A link wholly inside the object overlaps no triangle; on a closed mesh the parity of
  // a ray from each shape's centre tells.
  bool HandInsideObject() {
    if (!model_.watertight()) return false;
    std::vector<Eigen::Vector3d> centres;
    for (std::size_t l = 0; l < nl_; ++l) scene_.ShapeCentres(l, centres);
    const Eigen::AlignedBox3d bounds = model_.mesh().Bounds();
    for (const Eigen::Vector3d& c : centres)
      if (bounds.contains(c) && scene_.Inside(c)) return true;
    return false;
  }

  // Links of finger f moved by its joints from position `first` on.
  void MovingLinks(std::size_t f, int first, std::vector<std::size_t>& out) const {
    out.clear();
    for (std::size_t l = 0; l < nl_; ++l)
      if (hand_.finger_of_link()[l] == static_cast<int>(f) && dof_position_[l] >= first && scene_.HasShapes(l))
        out.push_back(l);
  }

  void PlaceLinks(const std::vector<std::size_t>& links) {
    for (std::size_t l : links) scene_.PlaceLink(l, X_OH_ * X_HL_[l]);
  }

  // Whether any moving link touches the object or (if enabled) another link. With
  // `touching`, collects every touching link instead of stopping at the first.
  bool Hits(const std::vector<std::size_t>& moving, std::vector<std::size_t>* touching) {
    bool any = false;
    for (std::size_t l : moving) {
      bool hit = scene_.LinkHitsObject(l);
      if (!hit && LinkMeetsObstacle(l)) {
        hit = true;
        if (touching) at_obstacle_.push_back(l);
      }
      if (!hit && request_.self_collision) {
        for (std::size_t m = 0; m < nl_ && !hit; ++m) {
          if (!scene_.HasShapes(m) || !hand_.CollisionEnabled(static_cast<int>(l), static_cast<int>(m))) continue;
          // A pair of moving links is tested once.
          if (m < l && std::find(moving.begin(), moving.end(), m) != moving.end()) continue;
          hit = scene_.LinksHit(l, m);
        }
      }
      if (hit) {
        any = true;
        if (!touching) return true;
        touching->push_back(l);
      }
    }
    return any;
  }

  // Sets finger f to q (state_ and X_HL_) and moves its links there.
  void SetFinger(std::size_t f, double q, const std::vector<std::size_t>& moving) {
    hand_.SetFinger(state_, f, q);
    hand_.ForwardKinematics(state_.joint_values, X_HL_);
    PlaceLinks(moving);
  }

  // GraspIt!'s autoGrasp: every finger advances one step per round until it stops.
  void Close(EvalResult& r) {
    const std::size_t nf = hand_.fingers().size();
    std::vector<int> first(nf, 0);  // first joint position still moving
    std::vector<char> active(nf, 1);
    std::vector<std::size_t> moving, touching;
    for (std::size_t f = 0; f < nf; ++f) {
      const hand::Dof& dof = hand_.fingers()[f];
      r.fingers[f].stop = FingerStop::kLimit;
      if (state_.finger_values[f] >= dof.upper) active[f] = 0;
    }
    bool any = std::find(active.begin(), active.end(), 1) != active.end();
    while (any) {
      any = false;
      for (std::size_t f = 0; f < nf; ++f) {
        if (!active[f]) continue;
        const hand::Dof& dof = hand_.fingers()[f];
        MovingLinks(f, first[f], moving);
        const double q0 = state_.finger_values[f];
        const double q1 = std::min(q0 + s_.close_step, dof.upper);
        ++r.steps.close;
        SetFinger(f, q1, moving);
        if (!Hits(moving, nullptr)) {
          if (q1 >= dof.upper) {
            active[f] = 0;
            r.fingers[f].stop = FingerStop::kLimit;
          }
          any = any || active[f];
          continue;
        }
        // Bisect to within the tolerance: no point of a moving link travels farther.
        double lever = 0.0;
        for (std::size_t k = static_cast<std::size_t>(first[f]); k < dof.joints.size(); ++k)
          lever += std::abs(dof.joints[k].ratio) * hand_.joint_reach()[static_cast<std::size_t>(dof.joints[k].joint)];
        double lo = q0, hi = q1;
        while ((hi - lo) * lever > s_.tolerance) {
          const double mid = 0.5 * (lo + hi);
          ++r.steps.close_bisection;
          SetFinger(f, mid, moving);
          (Hits(moving, nullptr) ? hi : lo) = mid;
        }
        SetFinger(f, hi, moving);
        touching.clear();
        at_obstacle_.clear();
        Hits(moving, &touching);
        if (!at_obstacle_.empty()) r.fingers[f].touched_obstacle = true;
        SetFinger(f, lo, moving);
        // The touching links stop with every joint up to the one that moves them.
        int stop_to = -1;
        for (std::size_t l : touching) stop_to = std::max(stop_to, dof_position_[l]);
        if (stop_to < 0) stop_to = static_cast<int>(dof.joints.size()) - 1;  // (not reached: hi overlapped)
        if (!dof.joints[static_cast<std::size_t>(stop_to)].breakaway)
          stop_to = static_cast<int>(dof.joints.size()) - 1;
        for (int k = 0; k <= stop_to; ++k) state_.stopped[static_cast<std::size_t>(dof.joints[k].joint)] = 1;
        first[f] = stop_to + 1;
        if (first[f] >= static_cast<int>(dof.joints.size())) {
          active[f] = 0;
          r.fingers[f].stop = FingerStop::kContact;
        } else {
          r.fingers[f].broke_away = true;
        }
        any = any || active[f];
      }
    }
  }

  // Whether some contact lies on a finger link whose closing motion there points into the
  // object: the velocity of the contact point when the finger's DOF closes (each of the
  // DOF's joints between the palm and the link at its ratio: a revolute joint turns the
  // point about its axis, a prismatic one moves it along its axis) makes an angle of less
  // than about 84 degrees (cosine 0.1) with the inward normal.
  bool AnyFingerPresses(const EvalResult& r) const {
    constexpr double kMinCosine = 0.1;
    const Eigen::Isometry3d X_HO = X_OH_.inverse();
    for (const Contact& c : r.contacts) {
      const int f = c.link >= 0 ? hand_.finger_of_link()[static_cast<std::size_t>(c.link)] : -1;
      if (f < 0) continue;
      const hand::Dof& dof = hand_.fingers()[static_cast<std::size_t>(f)];
      const Eigen::Vector3d p_H = X_HO * c.p_OC, inward_H = -(X_HO.linear() * c.nhat_OC);
      Eigen::Vector3d v_H = Eigen::Vector3d::Zero();
      for (int l = c.link; l > 0;) {
        const int ji = hand_.links()[static_cast<std::size_t>(l)].parent_joint;
        const hand::Joint& j = hand_.joints()[static_cast<std::size_t>(ji)];
        for (const hand::DofJoint& dj : dof.joints) {
          if (dj.joint != ji) continue;
          const Eigen::Isometry3d X_HJ = X_HL_[static_cast<std::size_t>(j.parent_link)] * j.X_PJ;
          const Eigen::Vector3d a_H = X_HJ.linear() * j.axis_J;
          v_H += dj.ratio * (j.type == hand::JointType::kPrismatic ? a_H : a_H.cross(p_H - X_HJ.translation()));
        }
        l = j.parent_link;
      }
      const double speed = v_H.norm();
      if (speed > 0.0 && v_H.dot(inward_H) > kMinCosine * speed) return true;
    }
    return false;
  }

  void Finish(EvalResult& r, EvalStatus status, const Eigen::Isometry3d& X_OH, double distance) {
    r.status = status;
    r.X_OH = X_OH;
    r.approach_distance = distance;
    r.joint_values = state_.joint_values;
    for (std::size_t f = 0; f < r.fingers.size(); ++f) {
      r.fingers[f].value = state_.finger_values[f];
      if (status != EvalStatus::kGrasped) r.fingers[f].stop = FingerStop::kNotMoved;
    }
    r.steps.collision_queries = scene_.queries;
  }

  // For every link, GraspIt!'s contacts (docs/method.md §6): each shape–triangle pair
  // that the link's inflated shapes report (the shape within the contact threshold of the
  // triangle) gives the closest points of the two (Scene::ClosestPair); the contact is
  // the triangle's point, its normal the direction from it to the shape's point (the
  // triangle's own where they meet). Of two contacts closer than the merge distance
  // (GraspIt!: 3 mm) on both bodies only the closer pair is kept; then points interior to
  // a planar patch are dropped (below).
  void FindContacts(EvalResult& r) {
    const geometry::TriangleMesh& mesh = model_.mesh();
    const auto& normals = model_.triangle_normals();
    std::vector<internal::RawContact> raw, unique;
    struct Pair {
      Contact contact;
      Eigen::Vector3d p_OQ;  // the shape's closest point
      double gap = 0.0;
    };
    std::vector<Pair> pairs;
    std::vector<std::size_t> order;
    std::vector<Contact> link_contacts;
    std::vector<Eigen::Vector3d> kept_q;
    const double merge2 = s_.merge * s_.merge;
    for (std::size_t l = 0; l < nl_; ++l) {
      if (!scene_.HasShapes(l)) continue;
      raw.clear();
      scene_.InflatedContacts(l, raw);
      pairs.clear();
      // One pair per shape and triangle: ODE reports several points on one triangle.
      // Sorted on the whole (shape, triangle, point), so that which point of a pair is kept
      // (a cylinder's start, Scene::ClosestPair) does not depend on the sort's algorithm.
      std::sort(raw.begin(), raw.end(), [](const internal::RawContact& x, const internal::RawContact& y) {
        if (x.shape != y.shape) return x.shape < y.shape;
        if (x.triangle != y.triangle) return x.triangle < y.triangle;
        return std::lexicographical_compare(x.p_O.data(), x.p_O.data() + 3, y.p_O.data(), y.p_O.data() + 3);
      });
      unique.clear();
      for (std::size_t i = 0; i < raw.size(); ++i) {
        const internal::RawContact& c = raw[i];
        if (i > 0 && raw[i - 1].shape == c.shape && raw[i - 1].triangle == c.triangle) continue;
        if (normals[c.triangle].isZero()) continue;  // a zero-area triangle: its neighbours give the contact
        unique.push_back(c);
      }
      const auto corners = [&](std::uint32_t triangle) {
        const geometry::Triangle& t = mesh.triangles[triangle];
        return std::array<const Eigen::Vector3d*, 3>{&mesh.vertices[t[0]], &mesh.vertices[t[1]], &mesh.vertices[t[2]]};
      };
      for (const internal::RawContact& c : unique) {
        const Eigen::Vector3d& n = normals[c.triangle];
        const auto [a, b, v] = corners(c.triangle);
        Eigen::Vector3d p, q;
        scene_.ClosestPair(c, *a, *b, *v, p, q);
        const Eigen::Vector3d between = q - p;
        const double gap = between.norm();
        // A pair leaning far from its triangle's normal is a contact only at an edge of the
        // surface (the object's sharp edge): there no triangle the link touches comes much
        // nearer the shape's point. Where the surface goes on smoothly past the triangle's
        // edge (a tessellated cylinder), a neighbour does: the bodies are not closest
        // there, and the neighbour's own pair is the contact. A pair pointing behind its
        // triangle (the far face's triangle at an edge the hand touches) is dropped when
        // another triangle comes as near: that one, on the face the hand is at, gives the
        // same points with a direction that is its own.
        const double along = between.dot(n);
        const bool behind = !(along > 0.0);
        if (gap > kMinGap && (behind || along < kLeanCos * gap)) {
          const double limit = behind ? gap * (1.0 + 1e-9) : kLeanCos * gap;
          bool nearer = false;
          for (const internal::RawContact& o : unique) {
            if (o.triangle == c.triangle) continue;
            const auto [oa, ob, ov] = corners(o.triangle);
            if ((internal::ClosestOnTriangle(q, *oa, *ob, *ov) - q).norm() < limit) {
              nearer = true;
              break;
            }
          }
          if (nearer) continue;
        }
        Pair pair;
        pair.contact.p_OC = p;
        pair.contact.triangle = c.triangle;
        pair.gap = gap;
        // Closer than a nanometre the direction is noise: the triangle's normal.
        pair.contact.nhat_OC = gap > kMinGap ? Eigen::Vector3d(between / gap) : n;
        pair.p_OQ = q;
        pairs.push_back(std::move(pair));
      }
      // Closer pairs first (ties by shape and triangle, so the result is deterministic).
      order.resize(pairs.size());
      std::iota(order.begin(), order.end(), std::size_t{0});
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t x, std::size_t y) { return pairs[x].gap < pairs[y].gap; });
      link_contacts.clear();
      kept_q.clear();
      for (std::size_t i : order) {
        const Pair& pr = pairs[i];
        bool near = false;
        for (std::size_t k = 0; k < link_contacts.size() && !near; ++k) {
          near = (link_contacts[k].p_OC - pr.contact.p_OC).squaredNorm() < merge2 &&
                 (kept_q[k] - pr.p_OQ).squaredNorm() < merge2;
          if (near) ++link_contacts[k].merged;
        }
        if (near) continue;
        Contact c = pr.contact;
        c.link = static_cast<int>(l);
        c.link_name = hand_.links()[l].name;
        c.merged = 1;
        link_contacts.push_back(std::move(c));
        kept_q.push_back(pr.p_OQ);
      }
      DropInteriorOfPlanarPatches(link_contacts, s_.threshold);
      for (Contact& c : link_contacts) r.contacts.push_back(std::move(c));
      const int f = hand_.finger_of_link()[l];
      if (f >= 0 && !link_contacts.empty()) r.fingers[static_cast<std::size_t>(f)].touched_object = true;
    }
    r.steps.collision_queries = scene_.queries;
  }

  // Contacts with the same normal in the same plane act through the same friction cone,
  // and a contact wrench is affine in the point: a point inside the convex hull of the
  // others adds nothing to the grasp wrench space (ε and volume are unchanged). Keep the
  // patch's 2-D hull vertices only (GraspIt! reduces contacts sharing a normal so). The
  // plane is as thick as the contact threshold: the contacts of one flat link face share
  // its normal and lie within the threshold of it, however the face is tilted against
  // the object's (a group is within the tolerance of its first member's plane, so at most
  // twice as thick; the points inside the hull move ε by at most that lever).
  static void DropInteriorOfPlanarPatches(std::vector<Contact>& contacts, double plane_tolerance) {
    // Normals equal to 1e-9; points within 0.1 µm of a hull edge count as on it.
    constexpr double kNormalTol = 1e-9, kTol = 1e-7;
    const std::size_t n = contacts.size();
    if (n < 3) return;
    std::vector<int> group(n, -1);
    std::vector<std::size_t> leaders;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t g = 0; g < leaders.size(); ++g) {
        const Contact& a = contacts[leaders[g]];
        if ((a.nhat_OC - contacts[i].nhat_OC).cwiseAbs().maxCoeff() < kNormalTol &&
            std::abs(a.nhat_OC.dot(contacts[i].p_OC - a.p_OC)) <= std::max(kTol, plane_tolerance)) {
          group[i] = static_cast<int>(g);
          break;
        }
      }
      if (group[i] < 0) {
        group[i] = static_cast<int>(leaders.size());
        leaders.push_back(i);
      }
    }
    std::vector<char> keep(n, 1);
    std::vector<std::size_t> members;
    for (std::size_t g = 0; g < leaders.size(); ++g) {
      members.clear();
      for (std::size_t i = 0; i < n; ++i)
        if (group[i] == static_cast<int>(g)) members.push_back(i);
      if (members.size() < 3) continue;
      // 2-D coordinates in the plane, then Andrew's monotone chain (collinear points off).
      const Eigen::Vector3d& nn = contacts[leaders[g]].nhat_OC;
      const Eigen::Vector3d u = nn.unitOrthogonal(), v = nn.cross(u);
      std::vector<std::pair<Eigen::Vector2d, std::size_t>> pts;
      for (std::size_t i : members) pts.push_back({Eigen::Vector2d(u.dot(contacts[i].p_OC), v.dot(contacts[i].p_OC)), i});
      std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
        return a.first.x() < b.first.x() || (a.first.x() == b.first.x() && (a.first.y() < b.first.y() ||
                                                                            (a.first.y() == b.first.y() && a.second < b.second)));
      });
      // a (the hull's last point) stays only if it lies more than kTol left of o -> b.
      const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
        return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x() - kTol * (b - o).norm();
      };
      std::vector<std::size_t> hull(2 * pts.size());
      std::size_t k = 0;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        while (k >= 2 && cross(pts[hull[k - 2]].first, pts[hull[k - 1]].first, pts[i].first) <= 0) --k;
        hull[k++] = i;
      }
      for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
        while (k >= t && cross(pts[hull[k - 2]].first, pts[hull[k - 1]].first, pts[i].first) <= 0) --k;
        hull[k++] = i;
      }
      std::vector<char> on_hull(pts.size(), 0);
      for (std::size_t i = 0; i + 1 < k || (k == 1 && i == 0); ++i) on_hull[hull[i]] = 1;
      if (k <= 2) {  // all points (nearly) on one line: keep its two ends
        on_hull.assign(pts.size(), 0);
        on_hull.front() = on_hull.back() = 1;
      }
      for (std::size_t i = 0; i < pts.size(); ++i)
        if (!on_hull[i]) keep[pts[i].second] = 0;
    }
    std::size_t w = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (keep[i]) {
        if (w != i) contacts[w] = std::move(contacts[i]);
        ++w;
      }
    contacts.resize(w);
  }

  const SimModel& model_;
  const hand::HandModel& hand_;
  internal::Scene& scene_;
  const Settings s_;
  const EvalRequest& request_;
  const std::size_t nl_;
  const Obstacles* obstacles_;
  std::vector<OrientedBox> boxes_;
  std::vector<std::size_t> at_obstacle_;  // links that met an obstacle in the last Hits(…, &touching)
  std::vector<int> dof_position_;
  hand::HandState state_;
  std::vector<Eigen::Isometry3d> X_HL_;
  Eigen::Isometry3d X_OH_ = Eigen::Isometry3d::Identity();
  EvalTiming timing_;
};

}  // namespace

EvalResult Evaluate(const SimModel& model, SimData& data, const EvalRequest& request) {
  if (data.model() != &model) throw std::invalid_argument("Evaluate: the SimData was made for another SimModel");
  const Settings s = Resolve(model.hand(), request);
  internal::EnsureOdeForThisThread();
  Simulation sim(model, data, s, request);
  EvalResult r = sim.Run();
  data.timing() = sim.timing();
  return r;
}

double MaxPenetration(const SimModel& model, SimData& data, const Eigen::Isometry3d& X_OH,
                      const std::vector<double>& joint_values) {
  if (data.model() != &model) throw std::invalid_argument("MaxPenetration: the SimData was made for another SimModel");
  internal::EnsureOdeForThisThread();
  std::vector<Eigen::Isometry3d> X_HL;
  model.hand().ForwardKinematics(joint_values, X_HL);
  internal::Scene& scene = data.scene();
  double depth = 0.0;
  for (std::size_t l = 0; l < X_HL.size(); ++l) {
    if (!scene.HasShapes(l)) continue;
    scene.PlaceLink(l, X_OH * X_HL[l]);
    depth = std::max(depth, scene.Penetration(l));
  }
  return depth;
}

}  // namespace dtgrasp::sim

namespace dtgrasp::sim {

std::vector<std::pair<int, int>> SelfCollisions(const SimModel& model, SimData& data,
                                                const std::vector<double>& joint_values) {
  if (data.model() != &model) throw std::invalid_argument("SelfCollisions: the SimData was made for another SimModel");
  internal::EnsureOdeForThisThread();
  const hand::HandModel& hand = model.hand();
  std::vector<Eigen::Isometry3d> X_HL;
  hand.ForwardKinematics(joint_values, X_HL);
  internal::Scene& scene = data.scene();
  for (std::size_t l = 0; l < X_HL.size(); ++l)
    if (scene.HasShapes(l)) scene.PlaceLink(l, X_HL[l]);
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t a = 0; a < X_HL.size(); ++a)
    for (std::size_t b = a + 1; b < X_HL.size(); ++b)
      if (scene.HasShapes(a) && scene.HasShapes(b) && hand.CollisionEnabled(static_cast<int>(a), static_cast<int>(b)) &&
          scene.LinksHit(a, b))
        pairs.emplace_back(static_cast<int>(a), static_cast<int>(b));
  return pairs;
}

}  // namespace dtgrasp::sim
