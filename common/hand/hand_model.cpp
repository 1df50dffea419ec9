#include "hand/hand_model.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <set>
#include <sstream>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

namespace dtgrasp::hand {

double Shape::Thickness() const {
  switch (type) {
    case ShapeType::kBox:
      return size.minCoeff();
    case ShapeType::kCylinder:
      return std::min(2.0 * radius, length);
    case ShapeType::kSphere:
      return 2.0 * radius;
  }
  return 0.0;
}

Eigen::Vector3d Shape::BoundingHalfExtents() const {
  switch (type) {
    case ShapeType::kBox:
      return 0.5 * size;
    case ShapeType::kCylinder:
      return Eigen::Vector3d(radius, radius, 0.5 * length);
    case ShapeType::kSphere:
      return Eigen::Vector3d::Constant(radius);
  }
  return Eigen::Vector3d::Zero();
}

int HandModel::FindLink(std::string_view name) const {
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return static_cast<int>(i);
  return -1;
}

int HandModel::FindJoint(std::string_view name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return -1;
}

bool HandModel::CollisionEnabled(int link_a, int link_b) const {
  const int n = static_cast<int>(links_.size());
  if (link_a < 0 || link_b < 0 || link_a >= n || link_b >= n) return false;
  return collision_enabled_[static_cast<std::size_t>(link_a) * links_.size() + static_cast<std::size_t>(link_b)] != 0;
}

Eigen::AlignedBox3d HandBounds(const HandModel& hand, const std::vector<double>& joint_values) {
  std::vector<Eigen::Isometry3d> X_HL;
  hand.ForwardKinematics(joint_values, X_HL);
  Eigen::AlignedBox3d box;
  for (std::size_t l = 0; l < hand.links().size(); ++l) {
    for (const Shape& shape : hand.links()[l].shapes) {
      const Eigen::Isometry3d X_HG = X_HL[l] * shape.X_LG;
      const Eigen::Matrix3d R = X_HG.linear();
      // Half extent along each axis of H of the shape turned by R.
      Eigen::Vector3d half = Eigen::Vector3d::Zero();
      switch (shape.type) {
        case ShapeType::kBox:
          half = R.cwiseAbs() * (0.5 * shape.size);
          break;
        case ShapeType::kCylinder:
          for (int i = 0; i < 3; ++i) {
            const double c = std::abs(R(i, 2));  // cosine between axis i of H and the cylinder's axis
            half[i] = 0.5 * shape.length * c + shape.radius * std::sqrt(std::max(0.0, 1.0 - c * c));
          }
          break;
        case ShapeType::kSphere:
          half.setConstant(shape.radius);
          break;
      }
      box.extend(X_HG.translation() - half);
      box.extend(X_HG.translation() + half);
    }
  }
  return box;
}

double HandSpan(const HandModel& hand) {
  const HandState open = hand.MakeState(hand.settings().spread_preset);
  const Eigen::AlignedBox3d box = HandBounds(hand, open.joint_values);
  return box.isEmpty() ? 0.0 : box.sizes().maxCoeff();
}

HandState HandModel::MakeState(double spread) const {
  if (!std::isfinite(spread) || spread < spread_.lower || spread > spread_.upper) {
    std::ostringstream msg;
    msg << "hand " << name_ << ": spread " << spread << " rad is outside [" << spread_.lower << ", "
        << spread_.upper << "]";
    throw std::invalid_argument(msg.str());
  }
  HandState state;
  state.joint_values.assign(joints_.size(), 0.0);
  state.stopped.assign(joints_.size(), 0);
  state.finger_values.assign(fingers_.size(), 0.0);
  state.spread = spread;
  for (const DofJoint& dj : spread_.joints) {
    const Joint& j = joints_[static_cast<std::size_t>(dj.joint)];
    state.joint_values[static_cast<std::size_t>(dj.joint)] = std::clamp(dj.ratio * spread, j.lower, j.upper);
  }
  for (std::size_t f = 0; f < fingers_.size(); ++f) SetFinger(state, f, fingers_[f].lower);
  return state;
}

void HandModel::SetFinger(HandState& state, std::size_t finger, double q) const {
  const Dof& dof = fingers_.at(finger);
  q = std::clamp(q, dof.lower, dof.upper);
  state.finger_values[finger] = q;
  for (const DofJoint& dj : dof.joints) {
    const std::size_t ji = static_cast<std::size_t>(dj.joint);
    if (state.stopped[ji]) continue;
    state.joint_values[ji] = std::clamp(dj.ratio * q, joints_[ji].lower, joints_[ji].upper);
  }
}

std::vector<Eigen::Isometry3d> HandModel::ForwardKinematics(const HandState& state) const {
  std::vector<Eigen::Isometry3d> X_HL;
  ForwardKinematics(state.joint_values, X_HL);
  return X_HL;
}

void HandModel::ForwardKinematics(const std::vector<double>& joint_values,
                                  std::vector<Eigen::Isometry3d>& X_HL) const {
  if (joint_values.size() != joints_.size())
    throw std::invalid_argument("hand " + name_ + ": " + std::to_string(joint_values.size()) +
                                " joint values for " + std::to_string(joints_.size()) + " joints");
  X_HL.resize(links_.size());
  X_HL[0] = X_HR_;  // links_[0] is the root
  for (std::size_t l = 1; l < links_.size(); ++l) {
    const std::size_t ji = static_cast<std::size_t>(links_[l].parent_joint);
    const Joint& j = joints_[ji];
    Eigen::Isometry3d X_PC = j.X_PJ;
    if (j.type == JointType::kRevolute) X_PC.rotate(Eigen::AngleAxisd(joint_values[ji], j.axis_J));
    if (j.type == JointType::kPrismatic) X_PC.translate(joint_values[ji] * j.axis_J);
    X_HL[l] = X_HL[static_cast<std::size_t>(j.parent_link)] * X_PC;
  }
}

// ---------------------------------------------------------------------------------------
// Loading

namespace {

constexpr const char* kDefaultHandsDir = DTGRASP_HANDS_SOURCE_DIR;
// Where `cmake --install` puts the hands, relative to the installed executable's folder
// (CMAKE_INSTALL_BINDIR to CMAKE_INSTALL_DATADIR/dtgrasp/hands).
constexpr const char* kHandsRelativeToExecutable = DTGRASP_HANDS_RELATIVE_TO_EXECUTABLE;

std::string ReadFile(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw HandError(path.string() + ": " + what + " not found (no such file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw HandError(path.string() + ": cannot open " + what);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Collects urdfdom's console_bridge messages while it parses, so a failed parse can say
// why. console_bridge has one global handler, hence the mutex.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

urdf::ModelInterfaceSharedPtr ParseUrdf(const std::string& xml, const std::filesystem::path& path) {
  static std::mutex mutex;
  std::lock_guard lock(mutex);
  CaptureHandler capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  std::string error;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    error = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    if (error.empty()) error = capture.text().empty() ? "malformed URDF" : capture.text();
    throw HandError(path.string() + ": cannot parse URDF: " + error);
  }
  return model;
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  X.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

bool Finite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

}  // namespace

class HandLoader {
 public:
  explicit HandLoader(const std::filesystem::path& config) : config_(config) {}

  HandModel Load() {
    const std::string text = ReadFile(config_, "grasp config");
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      Fail("malformed YAML: " + std::string(e.what()));
    }
    if (!root.IsMap()) Fail("expected a mapping at the top level");
    try {
      return Build(root);
    } catch (const YAML::Exception& e) {  // e.g. a value of the wrong type
      Fail(e.what());
    }
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const { throw HandError(config_.string() + ": " + what); }

  const YAML::Node Required(const YAML::Node& node, const std::string& key, const std::string& where) const {
    const YAML::Node v = node[key];
    if (!v) Fail(where + ": missing '" + key + "'");
    return v;
  }

  double Number(const YAML::Node& node, const std::string& what) const {
    double v = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, v)) Fail(what + ": not a number");
    if (!std::isfinite(v)) Fail(what + ": not finite");
    return v;
  }

  double NumberOr(const YAML::Node& map, const std::string& key, double fallback, double lo, double hi,
                  bool lo_open) const {
    const YAML::Node v = map[key];
    if (!v) return fallback;
    const double x = Number(v, key);
    if ((lo_open ? x <= lo : x < lo) || x > hi) {
      std::ostringstream msg;
      msg << key << ": " << x << " is outside " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
      Fail(msg.str());
    }
    return x;
  }

  Eigen::Vector3d UnitVector(const YAML::Node& node, const std::string& what) const {
    if (!node.IsSequence() || node.size() != 3) Fail(what + ": expected [x, y, z]");
    Eigen::Vector3d v(Number(node[0], what), Number(node[1], what), Number(node[2], what));
    if (v.norm() < 1e-12) Fail(what + ": zero vector");
    return v.normalized();
  }

  std::string String(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) Fail(what + ": expected a name");
    return node.as<std::string>();
  }

  HandModel Build(const YAML::Node& root) {
    HandModel m;
    m.source_ = config_;
    const std::string urdf_name = String(Required(root, "urdf", "config"), "urdf");
    urdf_path_ = config_.parent_path() / urdf_name;
    LoadUrdf(m);
    ResolveMimics(m);
    m.name_ = root["name"] ? String(root["name"], "name") : urdf_model_name_;

    const std::string palm = String(Required(root, "palm_link", "config"), "palm_link");
    m.palm_link_ = m.FindLink(palm);
    if (m.palm_link_ < 0) Fail("palm_link: unknown link '" + palm + "' (not in " + urdf_path_.string() + ")");

    GraspSettings& s = m.settings_;
    if (root["approach_axis"]) s.approach_axis_H = UnitVector(root["approach_axis"], "approach_axis");
    if (root["thumb_axis"]) s.thumb_axis_H = UnitVector(root["thumb_axis"], "thumb_axis");
    if (std::abs(s.approach_axis_H.dot(s.thumb_axis_H)) > 1e-6)
      Fail("thumb_axis: not orthogonal to approach_axis");
    s.close_step = NumberOr(root, "close_step", s.close_step, 0.0, 0.1, true);
    s.max_travel = NumberOr(root, "max_travel", s.max_travel, 0.0, 10.0, true);
    s.contact_threshold = NumberOr(root, "contact_threshold", s.contact_threshold, 0.0, 0.005, true);
    s.contact_merge_distance = NumberOr(root, "contact_merge_distance", s.contact_merge_distance, 0.0, 0.05, false);
    s.tcp_depth = NumberOr(root, "tcp_depth", s.tcp_depth, 0.0, 1.0, false);
    s.approach_aim = NumberOr(root, "approach_aim", s.approach_aim, 0.0, 1.0, false);

    std::vector<int> owner(m.joints_.size(), -1);  // DOF using each joint (-2 = spread)
    if (const YAML::Node spread = root["spread"]) {
      m.spread_ = ParseDof(m, spread, "spread", -2, owner, false);
      if (spread["preset_deg"] && spread["preset"]) Fail("spread: give preset or preset_deg, not both");
      double preset = m.spread_.lower;
      if (spread["preset_deg"]) preset = Number(spread["preset_deg"], "spread: preset_deg") * std::numbers::pi / 180.0;
      if (spread["preset"]) preset = Number(spread["preset"], "spread: preset");
      if (preset < m.spread_.lower - 1e-12 || preset > m.spread_.upper + 1e-12) {
        std::ostringstream msg;
        msg << "spread: preset " << preset << " rad is outside the spread range [" << m.spread_.lower << ", "
            << m.spread_.upper << "]";
        Fail(msg.str());
      }
      s.spread_preset = std::clamp(preset, m.spread_.lower, m.spread_.upper);
    }
    const YAML::Node fingers = Required(root, "fingers", "config");
    if (!fingers.IsSequence() || fingers.size() == 0) Fail("fingers: expected a non-empty list");
    for (std::size_t f = 0; f < fingers.size(); ++f) {
      m.fingers_.push_back(ParseDof(m, fingers[f], "fingers[" + std::to_string(f) + "]",
                                    static_cast<int>(f), owner, true));
    }

    AddMimicJoints(m, owner);
    // A mimic joint may have narrowed the spread range the preset was checked against.
    if (s.spread_preset < m.spread_.lower - 1e-12 || s.spread_preset > m.spread_.upper + 1e-12) {
      std::ostringstream msg;
      msg << "spread: preset " << s.spread_preset << " rad is outside the spread range [" << m.spread_.lower << ", "
          << m.spread_.upper << "] that its mimic joints leave";
      Fail(msg.str());
    }

    // Which finger moves each link: the nearest finger joint on its path to the root.
    m.finger_of_link_.assign(m.links_.size(), -1);
    for (std::size_t l = 1; l < m.links_.size(); ++l) {
      const int ji = m.links_[l].parent_joint;
      const int o = owner[static_cast<std::size_t>(ji)];
      m.finger_of_link_[l] = o >= 0 ? o : m.finger_of_link_[static_cast<std::size_t>(m.joints_[ji].parent_link)];
    }

    // Collision pairs.
    const std::size_t n = m.links_.size();
    m.collision_enabled_.assign(n * n, 1);
    for (std::size_t l = 0; l < n; ++l) {
      m.collision_enabled_[l * n + l] = 0;
      if (l > 0) {
        const std::size_t p = static_cast<std::size_t>(m.joints_[m.links_[l].parent_joint].parent_link);
        m.collision_enabled_[l * n + p] = m.collision_enabled_[p * n + l] = 0;
      }
    }
    if (const YAML::Node dis = root["disabled_collisions"]) {
      if (!dis.IsSequence()) Fail("disabled_collisions: expected a list of [link, link] pairs");
      for (std::size_t i = 0; i < dis.size(); ++i) {
        const std::string where = "disabled_collisions[" + std::to_string(i) + "]";
        if (!dis[i].IsSequence() || dis[i].size() != 2) Fail(where + ": expected [link, link]");
        int ab[2];
        for (int k = 0; k < 2; ++k) {
          const std::string name = String(dis[i][k], where);
          ab[k] = m.FindLink(name);
          if (ab[k] < 0) Fail(where + ": unknown link '" + name + "'");
        }
        m.collision_enabled_[static_cast<std::size_t>(ab[0]) * n + static_cast<std::size_t>(ab[1])] = 0;
        m.collision_enabled_[static_cast<std::size_t>(ab[1]) * n + static_cast<std::size_t>(ab[0])] = 0;
      }
    }

    // Thinnest shape and joint reach.
    m.thinnest_ = std::numeric_limits<double>::infinity();
    for (const Link& link : m.links_)
      for (const Shape& shape : link.shapes) m.thinnest_ = std::min(m.thinnest_, shape.Thickness());
    if (!std::isfinite(m.thinnest_)) Fail("the hand has no collision shapes (" + urdf_path_.string() + ")");
    ComputeReach(m);

    // H is the palm link's frame: X_HR = (X_R,palm)^-1, from the tree at joint values 0.
    std::vector<Eigen::Isometry3d> X_RL;
    m.X_HR_ = Eigen::Isometry3d::Identity();
    m.ForwardKinematics(std::vector<double>(m.joints_.size(), 0.0), X_RL);
    Eigen::Isometry3d X_RP = X_RL[static_cast<std::size_t>(m.palm_link_)];
    // The path root -> palm must not pass a movable joint, or H would move with it.
    for (int l = m.palm_link_; l > 0; l = m.joints_[m.links_[l].parent_joint].parent_link) {
      if (m.joints_[m.links_[l].parent_joint].type != JointType::kFixed)
        Fail("palm_link: '" + palm + "' is moved by joint '" + m.joints_[m.links_[l].parent_joint].name + "'");
    }
    m.X_HR_ = X_RP.inverse();
    m.reach_ += m.X_HR_.translation().norm();
    return m;
  }

  Dof ParseDof(const HandModel& m, const YAML::Node& node, const std::string& where, int id,
               std::vector<int>& owner, bool closing) const {
    if (!node.IsMap()) Fail(where + ": expected a mapping");
    Dof dof;
    dof.name = node["name"] ? String(node["name"], where + ": name") : where;
    const YAML::Node joints = Required(node, "joints", where);
    if (!joints.IsSequence() || joints.size() == 0) Fail(where + ": joints: expected a non-empty list");
    dof.lower = -std::numeric_limits<double>::infinity();
    dof.upper = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < joints.size(); ++k) {
      const std::string w = where + ": joints[" + std::to_string(k) + "]";
      const YAML::Node jn = joints[k];
      if (!jn.IsMap()) Fail(w + ": expected {joint: name, ratio: r}");
      const std::string jname = String(Required(jn, "joint", w), w + ": joint");
      const int ji = m.FindJoint(jname);
      if (ji < 0) Fail(w + ": unknown joint '" + jname + "' (not in " + urdf_path_.string() + ")");
      const Joint& j = m.joints_[static_cast<std::size_t>(ji)];
      if (j.type == JointType::kFixed) Fail(w + ": joint '" + jname + "' is fixed");
      if (owner[static_cast<std::size_t>(ji)] != -1) Fail(w + ": joint '" + jname + "' is already in a DOF");
      owner[static_cast<std::size_t>(ji)] = id;
      DofJoint dj;
      dj.joint = ji;
      if (jn["ratio"]) {
        double r = 0.0;
        if (!jn["ratio"].IsScalar() || !YAML::convert<double>::decode(jn["ratio"], r) || !std::isfinite(r) ||
            r == 0.0)
          Fail(w + ": bad ratio '" + (jn["ratio"].IsScalar() ? jn["ratio"].Scalar() : std::string("?")) +
               "' for joint '" + jname + "' (must be a finite, non-zero number)");
        dj.ratio = r;
      }
      if (jn["breakaway"]) {
        if (!closing) Fail(w + ": breakaway applies to closing DOFs only");
        bool b = false;
        if (!YAML::convert<bool>::decode(jn["breakaway"], b)) Fail(w + ": breakaway: expected true or false");
        dj.breakaway = b;
      }
      if (closing && k > 0 && !IsDescendant(m, ji, dof.joints.back().joint))
        Fail(w + ": joint '" + jname + "' does not come after '" +
             m.joints_[static_cast<std::size_t>(dof.joints.back().joint)].name +
             "' on the finger's chain (list joints from the palm outwards)");
      double lo = j.lower / dj.ratio, hi = j.upper / dj.ratio;
      if (lo > hi) std::swap(lo, hi);
      dof.lower = std::max(dof.lower, lo);
      dof.upper = std::min(dof.upper, hi);
      dof.joints.push_back(dj);
    }
    if (!(dof.lower < dof.upper) || !std::isfinite(dof.lower) || !std::isfinite(dof.upper)) {
      std::ostringstream msg;
      msg << where << ": the joint limits over the ratios leave DOF '" << dof.name << "' no finite range ["
          << dof.lower << ", " << dof.upper << "]";
      Fail(msg.str());
    }
    return dof;
  }

  // A joint with <mimic> that no DOF lists follows its master's DOF at ratio multiplier x
  // the master's ratio. In a closing DOF it must lie on the finger's chain after the DOF's
  // joints (a DOF closes from the palm outwards); a jaw on a branch of its own is a DOF of
  // its own in the grasp config.
  void AddMimicJoints(HandModel& m, std::vector<int>& owner) const {
    for (std::size_t ji = 0; ji < m.joints_.size(); ++ji) {
      const Joint& j = m.joints_[ji];
      if (j.mimic < 0 || owner[ji] != -1) continue;
      const std::string w = urdf_path_.string() + ": joint '" + j.name + "': mimic";
      const Joint& master = m.joints_[static_cast<std::size_t>(j.mimic)];
      const int o = owner[static_cast<std::size_t>(j.mimic)];
      if (o == -1) continue;  // the master is in no DOF: both stay at 0
      Dof& dof = o == -2 ? m.spread_ : m.fingers_[static_cast<std::size_t>(o)];
      const auto it = std::find_if(dof.joints.begin(), dof.joints.end(),
                                   [&](const DofJoint& d) { return d.joint == j.mimic; });
      DofJoint dj;
      dj.joint = static_cast<int>(ji);
      dj.ratio = j.mimic_multiplier * it->ratio;
      if (o >= 0 && !IsDescendant(m, dj.joint, dof.joints.back().joint))
        throw HandError(w + ": it follows '" + master.name + "' of closing DOF '" + dof.name +
                        "' but is not on that finger's chain after it; give it a DOF of its own in " +
                        config_.string());
      double lo = j.lower / dj.ratio, hi = j.upper / dj.ratio;
      if (lo > hi) std::swap(lo, hi);
      dof.lower = std::max(dof.lower, lo);
      dof.upper = std::min(dof.upper, hi);
      if (!(dof.lower < dof.upper))
        throw HandError(w + ": its limits over the ratio leave DOF '" + dof.name + "' no range");
      dof.joints.push_back(dj);
      owner[ji] = o;
    }
  }

  static int ParentLink(const HandModel& m, int link) {
    const int pj = m.links_[static_cast<std::size_t>(link)].parent_joint;
    return pj < 0 ? -1 : m.joints_[static_cast<std::size_t>(pj)].parent_link;
  }

  // Whether joint `a` lies below joint `b` in the tree (b's child link is an ancestor of a's).
  static bool IsDescendant(const HandModel& m, int a, int b) {
    const int target = m.joints_[static_cast<std::size_t>(b)].child_link;
    for (int l = m.joints_[static_cast<std::size_t>(a)].parent_link; l >= 0; l = ParentLink(m, l))
      if (l == target) return true;
    return false;
  }

  void LoadUrdf(HandModel& m) {
    const std::string xml = ReadFile(urdf_path_, "URDF (named by 'urdf' in " + config_.string() + ")");
    const urdf::ModelInterfaceSharedPtr model = ParseUrdf(xml, urdf_path_);
    urdf_model_name_ = model->getName();
    const urdf::LinkConstSharedPtr root = model->getRoot();
    if (!root) throw HandError(urdf_path_.string() + ": no root link");

    // Depth-first from the root, children by joint name (urdfdom keeps them in maps).
    std::vector<std::pair<urdf::LinkConstSharedPtr, urdf::JointConstSharedPtr>> stack{{root, nullptr}};
    std::map<std::string, int> link_index;
    while (!stack.empty()) {
      auto [ulink, ujoint] = stack.back();
      stack.pop_back();
      Link link;
      link.name = ulink->name;
      if (ujoint) {
        Joint j;
        j.name = ujoint->name;
        j.parent_link = link_index.at(ujoint->parent_link_name);
        j.child_link = static_cast<int>(m.links_.size());
        j.X_PJ = ToIsometry(ujoint->parent_to_joint_origin_transform);
        if (!Finite(j.X_PJ)) throw HandError(urdf_path_.string() + ": joint '" + j.name + "': non-finite origin");
        switch (ujoint->type) {
          case urdf::Joint::FIXED:
            j.type = JointType::kFixed;
            break;
          case urdf::Joint::REVOLUTE:
          case urdf::Joint::CONTINUOUS:
          case urdf::Joint::PRISMATIC: {
            const bool prismatic = ujoint->type == urdf::Joint::PRISMATIC;
            j.type = prismatic ? JointType::kPrismatic : JointType::kRevolute;
            const Eigen::Vector3d axis(ujoint->axis.x, ujoint->axis.y, ujoint->axis.z);
            if (!axis.allFinite() || axis.norm() < 1e-9)
              throw HandError(urdf_path_.string() + ": joint '" + j.name + "': bad axis");
            j.axis_J = axis.normalized();
            if (prismatic && !ujoint->limits)  // (urdfdom refuses it already)
              throw HandError(urdf_path_.string() + ": joint '" + j.name + "': a prismatic joint needs <limit>");
            if (ujoint->type == urdf::Joint::CONTINUOUS || !ujoint->limits) {
              j.lower = -std::numeric_limits<double>::infinity();
              j.upper = std::numeric_limits<double>::infinity();
            } else {
              j.lower = ujoint->limits->lower;
              j.upper = ujoint->limits->upper;
              if (!std::isfinite(j.lower) || !std::isfinite(j.upper) || j.lower > j.upper)
                throw HandError(urdf_path_.string() + ": joint '" + j.name + "': bad limits");
            }
            break;
          }
          default:
            throw HandError(urdf_path_.string() + ": joint '" + j.name +
                            "': unsupported type (only revolute, continuous, prismatic and fixed joints)");
        }
        if (ujoint->mimic) {
          if (j.type == JointType::kFixed)
            throw HandError(urdf_path_.string() + ": joint '" + j.name + "': mimic on a fixed joint");
          const double mult = ujoint->mimic->multiplier, offset = ujoint->mimic->offset;
          if (!std::isfinite(mult) || mult == 0.0)
            throw HandError(urdf_path_.string() + ": joint '" + j.name + "': mimic multiplier must be finite and non-zero");
          if (offset != 0.0)
            throw HandError(urdf_path_.string() + ": joint '" + j.name + "': mimic offset " + std::to_string(offset) +
                            " is not supported (only 0)");
          j.mimic_multiplier = mult;
          mimic_names_.emplace_back(m.joints_.size(), ujoint->mimic->joint_name);
        }
        link.parent_joint = static_cast<int>(m.joints_.size());
        m.joints_.push_back(j);
      }
      for (const urdf::CollisionSharedPtr& c : ulink->collision_array) {
        if (!c || !c->geometry) continue;
        Shape shape;
        shape.X_LG = ToIsometry(c->origin);
        const std::string where = urdf_path_.string() + ": link '" + link.name + "': collision ";
        switch (c->geometry->type) {
          case urdf::Geometry::BOX: {
            const auto& box = static_cast<const urdf::Box&>(*c->geometry);
            shape.type = ShapeType::kBox;
            shape.size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
            break;
          }
          case urdf::Geometry::CYLINDER: {
            const auto& cyl = static_cast<const urdf::Cylinder&>(*c->geometry);
            shape.type = ShapeType::kCylinder;
            shape.radius = cyl.radius;
            shape.length = cyl.length;
            break;
          }
          case urdf::Geometry::SPHERE: {
            shape.type = ShapeType::kSphere;
            shape.radius = static_cast<const urdf::Sphere&>(*c->geometry).radius;
            break;
          }
          default:
            throw HandError(where + "mesh: not supported (use boxes, cylinders, spheres)");
        }
        if (!Finite(shape.X_LG) || !shape.size.allFinite() || !std::isfinite(shape.radius) ||
            !std::isfinite(shape.length) || !(shape.Thickness() > 0.0))
          throw HandError(where + "shape: sizes must be finite and positive");
        link.shapes.push_back(shape);
      }
      link_index[link.name] = static_cast<int>(m.links_.size());
      m.links_.push_back(std::move(link));

      std::vector<urdf::JointSharedPtr> children = ulink->child_joints;
      std::sort(children.begin(), children.end(), [](const auto& a, const auto& b) { return a->name > b->name; });
      for (const urdf::JointSharedPtr& cj : children) {  // pushed in reverse: popped by name
        const urdf::LinkConstSharedPtr child = model->getLink(cj->child_link_name);
        if (!child) throw HandError(urdf_path_.string() + ": joint '" + cj->name + "': unknown child link");
        stack.emplace_back(child, cj);
      }
    }
  }

  // After LoadUrdf: each mimic joint's master, by name.
  void ResolveMimics(HandModel& m) const {
    for (const auto& [ji, name] : mimic_names_) {
      Joint& j = m.joints_[ji];
      const int master = m.FindJoint(name);
      const std::string w = urdf_path_.string() + ": joint '" + j.name + "': mimic";
      if (master < 0) throw HandError(w + ": unknown joint '" + name + "'");
      const Joint& mj = m.joints_[static_cast<std::size_t>(master)];
      if (master == static_cast<int>(ji) || mj.type == JointType::kFixed)
        throw HandError(w + ": joint '" + name + "' cannot be followed (itself or fixed)");
      if (mj.type != j.type) throw HandError(w + ": joint '" + name + "' is of another type");
      j.mimic = master;
    }
    for (const auto& [ji, name] : mimic_names_) {
      if (m.joints_[static_cast<std::size_t>(m.joints_[ji].mimic)].mimic >= 0)
        throw HandError(urdf_path_.string() + ": joint '" + m.joints_[ji].name + "': mimic: joint '" + name +
                        "' itself follows another (chains of mimic joints are not supported)");
    }
  }

  static void ComputeReach(HandModel& m) {
    // Bound on the distance from joint j's origin to any point it moves: the sum of
    // joint-origin offsets down the tree plus each shape's bounding radius.
    const std::size_t nl = m.links_.size();
    std::vector<double> shape_radius(nl, 0.0);  // over the link's shapes, from its origin
    for (std::size_t l = 0; l < nl; ++l) {
      for (const Shape& s : m.links_[l].shapes) {
        double half = 0.0;
        switch (s.type) {
          case ShapeType::kBox:
            half = 0.5 * s.size.norm();
            break;
          case ShapeType::kCylinder:
            half = std::hypot(s.radius, 0.5 * s.length);
            break;
          case ShapeType::kSphere:
            half = s.radius;
            break;
        }
        shape_radius[l] = std::max(shape_radius[l], s.X_LG.translation().norm() + half);
      }
    }
    // reach_from_link[l]: farthest point of l's subtree from l's origin. Children come
    // after parents, so walk backwards.
    std::vector<double> reach(nl, 0.0);
    for (std::size_t l = nl; l-- > 0;) {
      reach[l] = std::max(reach[l], shape_radius[l]);
      if (l == 0) break;
      const Joint& j = m.joints_[static_cast<std::size_t>(m.links_[l].parent_joint)];
      const std::size_t p = static_cast<std::size_t>(j.parent_link);
      // A prismatic joint carries its child up to its farthest limit away.
      const double travel = j.type == JointType::kPrismatic ? std::max(std::abs(j.lower), std::abs(j.upper)) : 0.0;
      reach[p] = std::max(reach[p], j.X_PJ.translation().norm() + travel + reach[l]);
    }
    m.joint_reach_.assign(m.joints_.size(), 0.0);
    for (std::size_t ji = 0; ji < m.joints_.size(); ++ji)
      m.joint_reach_[ji] = m.joints_[ji].type == JointType::kPrismatic
                               ? 1.0
                               : reach[static_cast<std::size_t>(m.joints_[ji].child_link)];
    m.reach_ = nl > 0 ? reach[0] : 0.0;  // from the root link's origin; Load adds |p_HR|
  }

  std::filesystem::path config_;
  std::filesystem::path urdf_path_;
  std::string urdf_model_name_;
  std::vector<std::pair<std::size_t, std::string>> mimic_names_;  // joint index, master's name
};

HandModel HandModel::Load(const std::filesystem::path& config_yaml) { return HandLoader(config_yaml).Load(); }

std::vector<HandsFolder> HandsSearchPath(const std::string& env_hands_dir, const std::filesystem::path& executable) {
  if (!env_hands_dir.empty()) return {{env_hands_dir, "$DTGRASP_HANDS_DIR"}};
  std::vector<HandsFolder> out;
  if (!executable.empty()) {
    out.push_back({(executable.parent_path() / kHandsRelativeToExecutable).lexically_normal(),
                   "next to the executable"});
  }
  out.push_back({kDefaultHandsDir, "the source tree"});
  return out;
}

std::vector<HandsFolder> HandsSearchPath() {
  const char* env = std::getenv("DTGRASP_HANDS_DIR");
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return HandsSearchPath(env != nullptr ? env : "", ec ? std::filesystem::path() : exe);
}

namespace {

std::filesystem::path HandFile(const std::filesystem::path& folder, const std::string& name) {
  return folder / name / (name + ".yaml");
}

}  // namespace

std::filesystem::path HandsDir(std::string_view name) {
  const std::string n(name);
  if (n.empty() || n == "." || n == ".." || n.find('/') != std::string::npos) {
    throw HandError("hand name \"" + n + "\" is not a folder name (expected e.g. \"barrett\")");
  }
  const std::vector<HandsFolder> folders = HandsSearchPath();
  std::string looked;
  for (const HandsFolder& f : folders) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(HandFile(f.path, n), ec)) return f.path;
    looked += (looked.empty() ? "" : ", ") + HandFile(f.path, n).string() + " (" + f.origin + ")";
  }
  throw HandError("hand \"" + n + "\" not found: looked for " + looked +
                  "; set DTGRASP_HANDS_DIR to the folder holding " + n + "/" + n + ".yaml, or pass --hand FILE");
}

std::filesystem::path HandConfigPath(std::string_view name) { return HandFile(HandsDir(name), std::string(name)); }

}  // namespace dtgrasp::hand
