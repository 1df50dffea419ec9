#include "reference/graspit_reference.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "math/statistics.h"
#include "objects/procedural.h"

namespace dtgrasp::reference {
namespace {

using math::Median;

[[noreturn]] void Fail(const std::filesystem::path& path, int line, const std::string& what) {
  throw std::runtime_error(path.string() + ":" + std::to_string(line) + ": " + what);
}

std::vector<std::string> Tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> tokens;
  for (std::string t; in >> t;) tokens.push_back(t);
  return tokens;
}

double Number(const std::string& text, const std::filesystem::path& path, int line) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    Fail(path, line, "not a number: '" + text + "'");
  }
  if (used != text.size() || !std::isfinite(value)) Fail(path, line, "not a number: '" + text + "'");
  return value;
}

Eigen::Isometry3d Pose(const std::vector<std::string>& t, const std::filesystem::path& path, int line) {
  if (t.size() != 8) Fail(path, line, t[0] + " needs x y z qw qx qy qz");
  std::array<double, 7> v{};
  for (int i = 0; i < 7; ++i) v[i] = Number(t[i + 1], path, line);
  Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (std::abs(q.norm() - 1.0) > 1e-6) Fail(path, line, "quaternion is not unit");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return X;
}

// Average ranks (1-based), ties sharing the mean of their positions.
std::vector<double> Ranks(const std::vector<double>& x) {
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> rank(x.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && x[order[j + 1]] == x[order[i]]) ++j;
    const double mean = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = mean;
    i = j + 1;
  }
  return rank;
}

}  // namespace

double GraspitGrasp::TrueEpsilon() const {
  const double e = qhull_failure ? epsilon_recomputed : epsilon;
  return e > 0.0 ? e : 0.0;
}

const GraspitObject& GraspitReference::Object(const std::string& name) const {
  for (const GraspitObject& o : objects) {
    if (o.name == name) return o;
  }
  throw std::invalid_argument("no object '" + name + "' in the GraspIt! reference");
}

std::filesystem::path DefaultReferencePath() {
  return std::filesystem::path(DTGRASP_SOURCE_DIR) / "tests" / "data" / "graspit_barrett_procedural.txt";
}

GraspitReference ReadGraspitReference(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  GraspitReference ref;
  GraspitGrasp g;
  bool in_block = false;
  int declared_contacts = -1;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    const std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    if (t[0][0] == '#') {
      // The OBJECTS table: '# name dtg_name vertices triangles volume bbox_min(3) bbox_max(3)
      // CoG(3) maxRadius standoff approach_max translation(3)'.
      if (t.size() == 21 && t[2].rfind("dtg_", 0) == 0) {
        GraspitObject o;
        o.name = t[1];
        o.vertices = static_cast<int>(Number(t[3], path, line_no));
        o.triangles = static_cast<int>(Number(t[4], path, line_no));
        o.volume = Number(t[5], path, line_no);
        o.p_OCm = Eigen::Vector3d(Number(t[12], path, line_no), Number(t[13], path, line_no),
                                  Number(t[14], path, line_no));
        o.max_radius = Number(t[15], path, line_no);
        ref.objects.push_back(o);
      }
      continue;
    }
    const std::string& key = t[0];
    auto need = [&](std::size_t n) {
      if (t.size() != n + 1) Fail(path, line_no, key + " needs " + std::to_string(n) + " values");
    };
    if (key == "grasp") {
      if (in_block) Fail(path, line_no, "grasp before the previous block's end");
      need(1);
      g = GraspitGrasp{};
      g.index = static_cast<int>(Number(t[1], path, line_no));
      in_block = true;
      declared_contacts = -1;
      continue;
    }
    if (!in_block) Fail(path, line_no, "'" + key + "' outside a grasp block");
    if (key == "object") {
      need(2);
      g.object = t[1];
      g.pose_index = static_cast<int>(Number(t[2], path, line_no));
    } else if (key == "start") {
      g.X_OH_start = Pose(t, path, line_no);
    } else if (key == "final") {
      g.X_OH_final = Pose(t, path, line_no);
    } else if (key == "spread") {
      need(1);
      g.spread = Number(t[1], path, line_no);
    } else if (key == "approach_max") {
      need(1);
      g.approach_max = Number(t[1], path, line_no);
    } else if (key == "start_ok") {
      need(1);
      g.start_ok = Number(t[1], path, line_no) != 0.0;
    } else if (key == "epsilon") {
      need(1);
      g.epsilon = Number(t[1], path, line_no);
    } else if (key == "volume") {
      need(1);
      g.volume = Number(t[1], path, line_no);
    } else if (key == "ncontacts") {
      need(1);
      declared_contacts = static_cast<int>(Number(t[1], path, line_no));
    } else if (key == "joints") {
      need(8);
      for (int i = 0; i < 8; ++i) g.joints[i] = Number(t[i + 1], path, line_no);
    } else if (key == "dofs") {
      need(4);
      for (int i = 0; i < 4; ++i) g.dofs[i] = Number(t[i + 1], path, line_no);
    } else if (key == "contact") {
      need(7);
      GraspitContact c;
      c.link = t[1];
      c.p_OC = Eigen::Vector3d(Number(t[2], path, line_no), Number(t[3], path, line_no), Number(t[4], path, line_no));
      c.n_in = Eigen::Vector3d(Number(t[5], path, line_no), Number(t[6], path, line_no), Number(t[7], path, line_no));
      g.contacts.push_back(c);
    } else if (key == "qhull_failure") {
      need(5);
      g.qhull_failure = true;
      g.epsilon_recomputed = Number(t[3], path, line_no);
    } else if (key == "runs") {
      need(1);
      g.runs = static_cast<int>(Number(t[1].substr(0, t[1].find('/')), path, line_no));
    } else if (key == "alt") {
      // Other results of other GraspIt! runs: not used.
    } else if (key == "end") {
      if (declared_contacts != static_cast<int>(g.contacts.size())) {
        Fail(path, line_no, "grasp " + std::to_string(g.index) + ": ncontacts " + std::to_string(declared_contacts) +
                                " but " + std::to_string(g.contacts.size()) + " contact lines");
      }
      if (g.object.empty()) Fail(path, line_no, "grasp " + std::to_string(g.index) + " names no object");
      ref.grasps.push_back(g);
      in_block = false;
    } else {
      Fail(path, line_no, "unknown key '" + key + "'");
    }
  }
  if (in_block) Fail(path, line_no, "the last grasp block has no end");
  for (const GraspitGrasp& grasp : ref.grasps) ref.Object(grasp.object);  // every object is listed
  return ref;
}

std::string DtgraspLinkName(const std::string& body) {
  if (body == "BarrettBase") return "palm";
  static const std::array<const char*, 3> kFinger = {"f1", "f2", "f3"};
  const std::string prefix = "Barrett_chain";
  if (body.size() == prefix.size() + 7 && body.rfind(prefix, 0) == 0 &&
      body.compare(prefix.size() + 1, 5, "_link") == 0) {
    const int chain = body[prefix.size()] - '0';
    const int link = body.back() - '0';
    if (chain >= 0 && chain <= 1 && link >= 0 && link <= 2) {
      static const std::array<const char*, 3> kPart = {"knuckle", "proximal", "distal"};
      return std::string(kFinger[chain]) + "_" + kPart[link];
    }
    if (chain == 2 && link >= 0 && link <= 1) return std::string("f3_") + (link == 0 ? "proximal" : "distal");
  }
  throw std::invalid_argument("unknown GraspIt! Barrett body '" + body + "'");
}

const std::array<const char*, 8>& DtgraspJointNames() {
  static const std::array<const char*, 8> kNames = {"f1_spread", "f1_proximal", "f1_distal", "f2_spread",
                                                    "f2_proximal", "f2_distal", "f3_proximal", "f3_distal"};
  return kNames;
}

std::vector<PoseComparison> ComparePoses(const sim::SimModel& model, const std::vector<const GraspitGrasp*>& grasps) {
  const hand::HandModel& hand = model.hand();
  std::array<int, 8> joint{};
  for (int i = 0; i < 8; ++i) {
    joint[i] = hand.FindJoint(DtgraspJointNames()[i]);
    if (joint[i] < 0) throw std::invalid_argument(std::string("the hand has no joint ") + DtgraspJointNames()[i]);
  }
  // GraspIt! body of each dtgrasp link, for the per-link contact counts.
  std::map<std::string, std::string> body_of_link;
  for (const char* body : {"BarrettBase", "Barrett_chain0_link0", "Barrett_chain0_link1", "Barrett_chain0_link2",
                           "Barrett_chain1_link0", "Barrett_chain1_link1", "Barrett_chain1_link2",
                           "Barrett_chain2_link0", "Barrett_chain2_link1"}) {
    body_of_link[DtgraspLinkName(body)] = body;
  }
  static constexpr std::array<int, 6> kClosing = {1, 2, 4, 5, 6, 7};

  sim::SimData data(model);
  std::vector<PoseComparison> out;
  out.reserve(grasps.size());
  for (const GraspitGrasp* g : grasps) {
    PoseComparison c;
    c.reference = g;
    sim::EvalRequest request;
    request.X_OH = g->X_OH_start;
    request.spread = g->spread;
    request.mu = 1.0;
    request.max_travel = g->approach_max;
    c.result = sim::Evaluate(model, data, request);
    c.force_closure = c.result.force_closure;
    c.epsilon = c.force_closure ? c.result.epsilon : 0.0;
    c.palm_distance = (c.result.X_OH.translation() - g->X_OH_final.translation()).norm();
    if (!c.result.joint_values.empty()) {
      for (std::size_t k = 0; k < kClosing.size(); ++k) {
        c.joint_delta[k] = c.result.joint_values[joint[kClosing[k]]] - g->joints[kClosing[k]];
      }
    }
    for (const sim::Contact& contact : c.result.contacts) {
      auto it = body_of_link.find(contact.link_name);
      ++c.dtgrasp_contacts[it == body_of_link.end() ? contact.link_name : it->second];
    }
    for (const GraspitContact& contact : g->contacts) ++c.graspit_contacts[contact.link];
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<PoseComparison> CompareObject(const GraspitReference& ref, std::shared_ptr<const hand::HandModel> hand,
                                          const std::string& object) {
  ref.Object(object);  // throws for an object the file does not list
  std::vector<const GraspitGrasp*> grasps;
  for (const GraspitGrasp& g : ref.grasps)
    if (g.object == object) grasps.push_back(&g);
  const sim::SimModel model(std::move(hand), objects::MakeObject(object));
  return ComparePoses(model, grasps);
}

double Spearman(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) throw std::invalid_argument("Spearman: sizes differ");
  if (a.size() < 2) return 0.0;
  const std::vector<double> ra = Ranks(a), rb = Ranks(b);
  const double n = static_cast<double>(a.size());
  const double mean = (n + 1.0) / 2.0;
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (ra[i] - mean) * (rb[i] - mean);
    saa += (ra[i] - mean) * (ra[i] - mean);
    sbb += (rb[i] - mean) * (rb[i] - mean);
  }
  if (saa == 0.0 || sbb == 0.0) return 0.0;
  return sab / std::sqrt(saa * sbb);
}

AgreementSummary Summarise(const std::vector<PoseComparison>& poses) {
  AgreementSummary s;
  std::vector<double> ours, theirs, ours_fc, theirs_fc, abs_de, palm, joints;
  double sum_de = 0.0;
  for (const PoseComparison& p : poses) {
    ++s.poses;
    const bool ref_fc = p.reference->ForceClosure();
    s.dtgrasp_fc += p.force_closure ? 1 : 0;
    s.graspit_fc += ref_fc ? 1 : 0;
    s.force_closure_agree += p.force_closure == ref_fc ? 1 : 0;
    const double e_ref = p.reference->TrueEpsilon();
    ours.push_back(p.epsilon);
    theirs.push_back(e_ref);
    if (p.force_closure && ref_fc) {
      ours_fc.push_back(p.epsilon);
      theirs_fc.push_back(e_ref);
    }
    abs_de.push_back(std::abs(p.epsilon - e_ref));
    sum_de += p.epsilon - e_ref;
    if (p.result.status == sim::EvalStatus::kGrasped) {
      ++s.both_grasped;
      palm.push_back(p.palm_distance);
      for (double d : p.joint_delta) joints.push_back(std::abs(d));
    }
  }
  if (s.poses == 0) return s;
  s.force_closure_agreement = static_cast<double>(s.force_closure_agree) / s.poses;
  s.spearman_all = Spearman(ours, theirs);
  s.spearman_both_fc = Spearman(ours_fc, theirs_fc);
  s.median_abs_depsilon = Median(abs_de);
  s.mean_depsilon = sum_de / s.poses;
  s.median_palm_distance = Median(palm);
  s.median_abs_djoint = Median(joints);
  return s;
}

}  // namespace dtgrasp::reference
