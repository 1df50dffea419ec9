#include "hand/hand_model.h"

#include <cmath>
#include <fstream>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "hand/hand_mesh.h"

namespace dtgrasp::hand {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

const HandModel& Barrett() {
  static const HandModel hand = HandModel::Load(HandConfigPath("barrett"));
  return hand;
}

std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteText(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

// The Barrett fingertip in H, mm, computed by hand from GraspIt!'s Barrett.xml layout:
// each finger curls in a vertical plane; its proximal joint is 50 mm out from the spread
// axis (f1, f2 at x = +-25 mm) or from the palm centre (thumb), 1 mm below z = 0; the
// proximal link (70 mm) is at q + 5 deg above the horizontal, the distal (55 mm) at
// q + 5 + q/3 + 40 deg (distal_q overrides q/3 after a breakaway).
Eigen::Vector3d ExpectedTip_mm(int finger, double spread, double q, double distal_q) {
  const double t1 = q + 5 * kDeg, t12 = t1 + distal_q + 40 * kDeg;
  const double r = 50 + 70 * std::cos(t1) + 55 * std::cos(t12);
  const double z = -1 + 70 * std::sin(t1) + 55 * std::sin(t12);
  Eigen::Vector3d base, out;
  switch (finger) {
    case 0:  // f1: from +y towards +x as the spread opens
      base = {25, 0, 0};
      out = {std::sin(spread), std::cos(spread), 0};
      break;
    case 1:  // f2: from +y towards -x
      base = {-25, 0, 0};
      out = {-std::sin(spread), std::cos(spread), 0};
      break;
    default:  // the thumb points along -y
      base = {0, 0, 0};
      out = {0, -1, 0};
      break;
  }
  return base + r * out + Eigen::Vector3d(0, 0, z);
}

TEST(HandModelTest, LoadsBarrett) {
  const HandModel& h = Barrett();
  EXPECT_EQ(h.name(), "barrett_bh8");
  EXPECT_EQ(h.settings().approach_aim, 0.5);
  ASSERT_EQ(h.links().size(), 12u);
  ASSERT_EQ(h.joints().size(), 11u);
  EXPECT_EQ(h.links()[0].name, "palm");
  EXPECT_EQ(h.palm_link(), 0);
  for (std::size_t l = 1; l < h.links().size(); ++l) {
    const Joint& j = h.joints()[static_cast<std::size_t>(h.links()[l].parent_joint)];
    EXPECT_EQ(j.child_link, static_cast<int>(l));
    EXPECT_LT(j.parent_link, static_cast<int>(l));  // topological order
  }
  ASSERT_EQ(h.fingers().size(), 3u);
  for (const Dof& f : h.fingers()) {
    ASSERT_EQ(f.joints.size(), 2u);
    EXPECT_TRUE(f.joints[0].breakaway);
    EXPECT_FALSE(f.joints[1].breakaway);
    EXPECT_DOUBLE_EQ(f.joints[0].ratio, 1.0);
    EXPECT_NEAR(f.joints[1].ratio, 1.0 / 3.0, 1e-15);
    EXPECT_DOUBLE_EQ(f.lower, 0.0);
    EXPECT_NEAR(f.upper, 144 * kDeg, 1e-12);  // distal 48 deg / (1/3) = 144 deg too
  }
  EXPECT_EQ(h.spread().joints.size(), 2u);
  EXPECT_DOUBLE_EQ(h.spread().lower, 0.0);
  EXPECT_NEAR(h.spread().upper, std::numbers::pi, 1e-15);
  EXPECT_NEAR(h.settings().spread_preset, 60 * kDeg, 1e-15);
  EXPECT_EQ(h.settings().approach_axis_H, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(h.settings().thumb_axis_H, -Eigen::Vector3d::UnitY());
  EXPECT_DOUBLE_EQ(h.settings().contact_threshold, 0.0002);
  EXPECT_DOUBLE_EQ(h.settings().close_step, 0.01);
  EXPECT_DOUBLE_EQ(h.settings().contact_merge_distance, 0.003);
  // The box under the shortest edge of the thumb housing's (and the knuckle hubs') profile,
  // from (-62.7, 5.8) to (-64.1, 0) mm: 5.96 mm long.
  EXPECT_DOUBLE_EQ(h.thinnest_shape(), 0.005956);
}

// The exact bounds of the shapes against the bounds of their tessellation (HandMesh,
// cylinders as 24-gons: inside the exact bounds, at most r (1 - cos 7.5°) < 0.3 mm short).
TEST(HandModelTest, BoundsAndSpanOfTheShapes) {
  const HandModel& h = Barrett();
  for (const double q : {0.0, 1.0}) {
    HandState state = h.MakeState(h.settings().spread_preset);
    for (std::size_t f = 0; f < h.fingers().size(); ++f) h.SetFinger(state, f, q);
    const Eigen::AlignedBox3d exact = HandBounds(h, state.joint_values);
    const Eigen::AlignedBox3d mesh = HandMesh(h, state.joint_values, Eigen::Isometry3d::Identity()).Bounds();
    EXPECT_TRUE(exact.contains(mesh.min() + Eigen::Vector3d::Constant(1e-12))) << q;
    EXPECT_TRUE(exact.contains(mesh.max() - Eigen::Vector3d::Constant(1e-12))) << q;
    EXPECT_LT((exact.min() - mesh.min()).cwiseAbs().maxCoeff(), 3e-4) << q;
    EXPECT_LT((exact.max() - mesh.max()).cwiseAbs().maxCoeff(), 3e-4) << q;
  }
  // The span is the open preshape's largest extent: the Barrett's is about 0.2 m.
  const HandState open = h.MakeState(h.settings().spread_preset);
  EXPECT_EQ(HandSpan(h), HandBounds(h, open.joint_values).sizes().maxCoeff());
  EXPECT_GT(HandSpan(h), 0.1);
  EXPECT_LT(HandSpan(h), 0.4);
  DTGRASP_EXPECT_THROWS_MESSAGE(HandBounds(h, {0.0}), std::invalid_argument, "1 joint values for 11 joints");
}

TEST(HandModelTest, FingerOfLinkAndCollisionPairs) {
  const HandModel& h = Barrett();
  const auto finger = [&](const char* link) { return h.finger_of_link()[static_cast<std::size_t>(h.FindLink(link))]; };
  EXPECT_EQ(finger("palm"), -1);
  EXPECT_EQ(finger("f1_knuckle"), -1);
  EXPECT_EQ(finger("f1_proximal"), 0);
  EXPECT_EQ(finger("f1_tip"), 0);
  EXPECT_EQ(finger("f2_distal"), 1);
  EXPECT_EQ(finger("f3_proximal"), 2);
  const auto enabled = [&](const char* a, const char* b) { return h.CollisionEnabled(h.FindLink(a), h.FindLink(b)); };
  EXPECT_FALSE(enabled("palm", "f3_proximal"));      // disabled in the config
  EXPECT_FALSE(enabled("f1_knuckle", "f1_proximal"));  // parent and child
  EXPECT_FALSE(enabled("f1_proximal", "f1_proximal"));
  EXPECT_TRUE(enabled("palm", "f1_distal"));
  EXPECT_TRUE(enabled("f1_distal", "f3_distal"));
  EXPECT_TRUE(enabled("f3_distal", "f1_distal"));
  EXPECT_EQ(h.FindLink("nope"), -1);
  // The proximal joint moves points up to 125 mm out (70 + 55) and a little more.
  const double reach = h.joint_reach()[static_cast<std::size_t>(h.FindJoint("f1_proximal"))];
  EXPECT_GT(reach, 0.125);
  EXPECT_LT(reach, 0.2);
}

TEST(HandModelTest, FingertipsAtPreshapeAndLimits) {
  const HandModel& h = Barrett();
  const int tips[3] = {h.FindLink("f1_tip"), h.FindLink("f2_tip"), h.FindLink("f3_tip")};
  for (double spread : {0.0, 60 * kDeg, 90 * kDeg, 180 * kDeg}) {
    for (double q : {0.0, 30 * kDeg, 90 * kDeg, 144 * kDeg}) {
      HandState s = h.MakeState(spread);
      for (std::size_t f = 0; f < 3; ++f) h.SetFinger(s, f, q);
      const auto X_HL = h.ForwardKinematics(s);
      for (int f = 0; f < 3; ++f) {
        const Eigen::Vector3d p_mm = 1000.0 * X_HL[static_cast<std::size_t>(tips[f])].translation();
        EXPECT_LT((p_mm - ExpectedTip_mm(f, spread, q, q / 3)).norm(), 1e-9)
            << "finger " << f << " spread " << spread << " q " << q << ": " << p_mm.transpose();
      }
    }
  }
  // Spot values at q = 0, spread 0 (mm): r = 50 + 70 cos 5 + 55 cos 45, z = -1 + 70 sin 5 + 55 sin 45.
  const auto X_HL = h.ForwardKinematics(h.MakeState(0.0));
  EXPECT_LT((1000.0 * X_HL[static_cast<std::size_t>(tips[0])].translation() -
             Eigen::Vector3d(25, 158.624502, 43.991775)).norm(), 1e-4);
  EXPECT_LT((1000.0 * X_HL[static_cast<std::size_t>(tips[2])].translation() -
             Eigen::Vector3d(0, -158.624502, 43.991775)).norm(), 1e-4);
  // The palm is the hand frame.
  EXPECT_TRUE(X_HL[0].isApprox(Eigen::Isometry3d::Identity()));
}

TEST(HandModelTest, SetFingerFollowsRatiosClampsAndRespectsStoppedJoints) {
  const HandModel& h = Barrett();
  HandState s = h.MakeState(h.settings().spread_preset);
  const int prox = h.FindJoint("f1_proximal"), dist = h.FindJoint("f1_distal");
  const int spread1 = h.FindJoint("f1_spread"), spread2 = h.FindJoint("f2_spread");
  EXPECT_NEAR(s.joint_values[static_cast<std::size_t>(spread1)], 60 * kDeg, 1e-15);
  EXPECT_NEAR(s.joint_values[static_cast<std::size_t>(spread2)], 60 * kDeg, 1e-15);
  h.SetFinger(s, 0, 0.9);
  EXPECT_DOUBLE_EQ(s.joint_values[static_cast<std::size_t>(prox)], 0.9);
  EXPECT_NEAR(s.joint_values[static_cast<std::size_t>(dist)], 0.3, 1e-15);
  h.SetFinger(s, 0, 10.0);  // clamped to 144 deg
  EXPECT_NEAR(s.finger_values[0], 144 * kDeg, 1e-15);
  EXPECT_LE(s.joint_values[static_cast<std::size_t>(dist)], h.joints()[static_cast<std::size_t>(dist)].upper);
  h.SetFinger(s, 0, -1.0);
  EXPECT_EQ(s.joint_values[static_cast<std::size_t>(prox)], 0.0);
  // Breakaway: the proximal stops at 0.9, the distal keeps following q/3.
  h.SetFinger(s, 0, 0.9);
  s.stopped[static_cast<std::size_t>(prox)] = 1;
  h.SetFinger(s, 0, 1.5);
  EXPECT_DOUBLE_EQ(s.joint_values[static_cast<std::size_t>(prox)], 0.9);
  EXPECT_NEAR(s.joint_values[static_cast<std::size_t>(dist)], 0.5, 1e-15);
  const auto X_HL = h.ForwardKinematics(s);
  const Eigen::Vector3d tip = 1000.0 * X_HL[static_cast<std::size_t>(h.FindLink("f1_tip"))].translation();
  EXPECT_LT((tip - ExpectedTip_mm(0, 60 * kDeg, 0.9, 0.5)).norm(), 1e-9);
  // Other fingers untouched.
  EXPECT_EQ(s.finger_values[1], 0.0);
}

TEST(HandModelTest, BadSpreadAndJointCountThrow) {
  const HandModel& h = Barrett();
  DTGRASP_EXPECT_THROWS_MESSAGE(h.MakeState(-0.1), std::invalid_argument, "spread");
  DTGRASP_EXPECT_THROWS_MESSAGE(h.MakeState(std::nan("")), std::invalid_argument, "spread");
  std::vector<Eigen::Isometry3d> X;
  DTGRASP_EXPECT_THROWS_MESSAGE(h.ForwardKinematics(std::vector<double>(3, 0.0), X), std::invalid_argument,
                                "3 joint values for 11 joints");
}

// A copy of hands/<name> (its YAML saved as `yaml_name`, its URDF under its own name, as
// the YAML names it) in a temp dir, to be edited by regexes.
class HandCopyTest : public ::testing::Test {
 protected:
  HandCopyTest(std::string name, std::string yaml_name) : name_(std::move(name)), yaml_name_(std::move(yaml_name)) {}
  void SetUp() override {
    const auto src = HandsDir() / name_;
    yaml_ = ReadText(src / (name_ + ".yaml"));
    urdf_ = ReadText(src / (name_ + ".urdf"));
    ASSERT_FALSE(yaml_.empty());
    ASSERT_FALSE(urdf_.empty());
  }
  std::filesystem::path Write(const std::string& yaml, const std::string& urdf) {
    WriteText(dir_ / yaml_name_, yaml);
    WriteText(dir_ / (name_ + ".urdf"), urdf);
    return dir_ / yaml_name_;
  }
  static std::string Edit(const std::string& text, const std::string& pattern, const std::string& replacement) {
    const std::string edited = std::regex_replace(text, std::regex(pattern), replacement);
    EXPECT_NE(edited, text) << "pattern " << pattern << " did not match";
    return edited;
  }
  std::filesystem::path WithYaml(const std::string& pattern, const std::string& replacement) {
    return Write(Edit(yaml_, pattern, replacement), urdf_);
  }
  std::string name_, yaml_name_;
  testing::TempDir dir_;
  std::string yaml_, urdf_;
};

class BadConfigTest : public HandCopyTest {
 protected:
  BadConfigTest() : HandCopyTest("barrett", "hand.yaml") {}
};

TEST_F(BadConfigTest, CopyLoads) { EXPECT_NO_THROW(HandModel::Load(Write(yaml_, urdf_))); }

TEST_F(BadConfigTest, MissingFiles) {
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(dir_ / "none.yaml"), HandError, "none.yaml: grasp config not found");
  const auto path = WithYaml("urdf: barrett.urdf", "urdf: missing.urdf");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(path), HandError, "missing.urdf: URDF");
}

TEST_F(BadConfigTest, UnknownJointAndLink) {
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(WithYaml("joint: f2_distal", "joint: f2_middle")), HandError,
                                "unknown joint 'f2_middle'");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(WithYaml("palm_link: palm", "palm_link: hand")), HandError,
                                "palm_link: unknown link 'hand'");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(WithYaml("\\[palm, f3_proximal\\]", "[palm, f4_proximal]")),
                                HandError, "unknown link 'f4_proximal'");
}

TEST_F(BadConfigTest, BadRatio) {
  for (const char* bad : {"0", "abc", ".nan", "1/3"}) {
    const auto path = WithYaml("joint: f2_distal, ratio: 0.3333333333333333", std::string("joint: f2_distal, ratio: ") + bad);
    DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(path), HandError, "bad ratio");
    DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(path), HandError, "f2_distal");
    DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(path), HandError, "hand.yaml");
  }
}

TEST_F(BadConfigTest, StructuralErrors) {
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(WithYaml("joint: f2_distal,", "joint: f1_distal,")), HandError,
                                "already in a DOF");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(WithYaml("joint: f3_proximal,", "joint: f3_tip,")), HandError,
                                "is fixed");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(WithYaml("preset_deg: 60", "preset_deg: 200")), HandError,
                                "preset");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(WithYaml("thumb_axis: \\[0, -1, 0\\]", "thumb_axis: [0, 0, 1]")),
                                HandError, "not orthogonal");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(WithYaml("contact_threshold: 0.0002", "contact_threshold: -1")),
                                HandError, "contact_threshold");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(WithYaml("approach_aim: 0.5", "approach_aim: 1.5")), HandError,
                                "approach_aim");
  // Distal listed before proximal: not palm-outwards.
  const std::string swapped = std::regex_replace(
      yaml_, std::regex("(      - \\{joint: f1_proximal[^\\n]*\\n)(      - \\{joint: f1_distal[^\\n]*\\n)"), "$2$1");
  ASSERT_NE(swapped, yaml_);
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(Write(swapped, urdf_)), HandError, "from the palm outwards");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(Write("fingers: [", urdf_)), HandError, "malformed YAML");
}

TEST_F(BadConfigTest, BadUrdf) {
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(Write(yaml_, "<robot name='x'><link name='a'>")), HandError,
                                "barrett.urdf: cannot parse URDF");
  const std::string mesh = std::regex_replace(urdf_, std::regex("<box size=\"0.088616 0.03 0.0345\"/>"),
                                              "<mesh filename=\"palm.stl\"/>");
  ASSERT_NE(mesh, urdf_);
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(Write(yaml_, mesh)), HandError, "link 'palm': collision mesh");
}


// --- the Franka Hand: prismatic jaws ----------------------------------------------------

const HandModel& Franka() {
  static const HandModel hand = HandModel::Load(HandConfigPath("franka"));
  return hand;
}

TEST(FrankaHandTest, LoadsTwoPrismaticJawsEachItsOwnClosingDof) {
  const HandModel& h = Franka();
  EXPECT_EQ(h.name(), "franka_hand");
  ASSERT_EQ(h.links().size(), 3u);
  ASSERT_EQ(h.fingers().size(), 2u);
  EXPECT_TRUE(h.spread().joints.empty());
  for (const Dof& dof : h.fingers()) {
    ASSERT_EQ(dof.joints.size(), 1u) << dof.name;  // the YAML's own DOF overrides the URDF's <mimic>
    const Joint& j = h.joints()[static_cast<std::size_t>(dof.joints[0].joint)];
    EXPECT_EQ(j.type, JointType::kPrismatic);
    EXPECT_DOUBLE_EQ(j.lower, 0.0);
    EXPECT_DOUBLE_EQ(j.upper, 0.04);
    EXPECT_DOUBLE_EQ(dof.lower, -0.04);  // ratio -1: open at the DOF's lower bound
    EXPECT_DOUBLE_EQ(dof.upper, 0.0);
    EXPECT_DOUBLE_EQ(h.joint_reach()[static_cast<std::size_t>(dof.joints[0].joint)], 1.0);
  }
  const int j2 = h.FindJoint("finger_joint2");
  ASSERT_GE(j2, 0);
  EXPECT_EQ(h.joints()[static_cast<std::size_t>(j2)].mimic, h.FindJoint("finger_joint1"));
  EXPECT_DOUBLE_EQ(h.settings().tcp_depth, 0.1034);
  EXPECT_EQ(h.settings().approach_aim, 0.0);  // unset: the paper's approach along the normal
  EXPECT_DOUBLE_EQ(h.thinnest_shape(), 0.0038);  // the carriage sledge
}

TEST(FrankaHandTest, JawsSlideAlongYAndCloseToTheMiddle) {
  const HandModel& h = Franka();
  HandState s = h.MakeState(0.0);
  const int left = h.FindLink("leftfinger"), right = h.FindLink("rightfinger");
  // Open: each finger frame 40 mm out from the middle on y, at z = 58.4 mm.
  std::vector<Eigen::Isometry3d> X = h.ForwardKinematics(s);
  EXPECT_TRUE(X[left].translation().isApprox(Eigen::Vector3d(0, 0.04, 0.0584), 1e-12)) << X[left].translation();
  EXPECT_TRUE(X[right].translation().isApprox(Eigen::Vector3d(0, -0.04, 0.0584), 1e-12)) << X[right].translation();
  // The rubber tips' inner faces (7.58 mm - 7.6 mm from the finger frame, inwards) are
  // then 80 mm apart: the stroke.
  const Eigen::AlignedBox3d open = HandBounds(h, s.joint_values);
  EXPECT_NEAR(open.max().z(), 0.0584 + 0.04525 + 0.00925, 1e-12);  // the tips' ends
  // Closing by 15 mm each.
  h.SetFinger(s, 0, -0.025);
  h.SetFinger(s, 1, -0.025);
  X = h.ForwardKinematics(s);
  EXPECT_NEAR(X[left].translation().y(), 0.025, 1e-15);
  EXPECT_NEAR(X[right].translation().y(), -0.025, 1e-15);
  EXPECT_TRUE(X[right].linear().isApprox(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-12));
  // Beyond closed: clamped at the limit.
  h.SetFinger(s, 0, 0.5);
  EXPECT_DOUBLE_EQ(s.joint_values[static_cast<std::size_t>(h.FindJoint("finger_joint1"))], 0.0);
}

class BadGripperTest : public HandCopyTest {
 protected:
  BadGripperTest() : HandCopyTest("franka", "gripper.yaml") {}
};

TEST_F(BadGripperTest, CopyLoads) { EXPECT_NO_THROW(HandModel::Load(Write(yaml_, urdf_))); }

TEST_F(BadGripperTest, APrismaticJointNeedsLimits) {
  const std::string urdf =
      Edit(urdf_, "<limit effort=\"100\" lower=\"0.0\" upper=\"0.04\" velocity=\"0.2\"/>\n    <mimic", "<mimic");
  // urdfdom refuses it already; the message names the file and the joint.
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(Write(yaml_, urdf)), HandError, "franka.urdf: cannot parse URDF");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(Write(yaml_, urdf)), HandError, "finger_joint2");
}

TEST_F(BadGripperTest, MimicErrorsNameTheJoint) {
  DTGRASP_EXPECT_THROWS_MESSAGE(
      HandModel::Load(Write(yaml_, Edit(urdf_, "<mimic joint=\"finger_joint1\"/>",
                                        "<mimic joint=\"finger_joint1\" offset=\"0.01\"/>"))),
      HandError, "joint 'finger_joint2': mimic offset");
  DTGRASP_EXPECT_THROWS_MESSAGE(
      HandModel::Load(Write(yaml_, Edit(urdf_, "<mimic joint=\"finger_joint1\"/>", "<mimic joint=\"finger_joint9\"/>"))),
      HandError, "joint 'finger_joint2': mimic: unknown joint 'finger_joint9'");
  // Left to its <mimic>, the right jaw would follow the left jaw's DOF, but it is not on
  // that jaw's chain: the config must give it a DOF of its own.
  const std::string one_dof = Edit(yaml_, "  - name: right\n    joints:\n      - \\{joint: finger_joint2, ratio: -1.0\\}\n", "");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(Write(one_dof, urdf_)), HandError,
                                "joint 'finger_joint2': mimic: it follows 'finger_joint1' of closing DOF 'left'");
}

TEST_F(BadGripperTest, AMimicJointWithoutADofFollowsItsMastersSpreadDof) {
  // Both jaws as one "spread" DOF (no closing DOF needs the chain rule there) and a
  // dummy closing DOF: the mimic joint joins the spread at multiplier x ratio.
  std::string yaml = Edit(yaml_, "  - name: right\n    joints:\n      - \\{joint: finger_joint2, ratio: -1.0\\}\n", "");
  yaml = Edit(yaml, "fingers:\n  - name: left\n    joints:\n      - \\{joint: finger_joint1, ratio: -1.0\\}\n",
              "spread:\n  joints:\n    - {joint: finger_joint1, ratio: 0.5}\nfingers:\n  - name: dummy\n    joints:\n"
              "      - {joint: extra_joint, ratio: 1.0}\n");
  const std::string urdf = Edit(
      Edit(urdf_, "<mimic joint=\"finger_joint1\"/>", "<mimic joint=\"finger_joint1\" multiplier=\"2\"/>"),
      "</robot>",
      "  <link name=\"extra\"><collision><geometry><box size=\"0.01 0.01 0.01\"/></geometry></collision></link>\n"
      "  <joint name=\"extra_joint\" type=\"revolute\"><parent link=\"hand\"/><child link=\"extra\"/>"
      "<origin xyz=\"0.2 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n"
      "</robot>");
  // A preset inside finger_joint1's range / 0.5 = [0, 0.08] but outside what the mimic
  // joint leaves, [0, 0.04], is refused at load (not at the first evaluation).
  const std::string preset = Edit(yaml, "    - \\{joint: finger_joint1, ratio: 0.5\\}\n",
                                  "    - {joint: finger_joint1, ratio: 0.5}\n  preset: 0.06\n");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandModel::Load(Write(preset, urdf)), HandError,
                                "spread: preset 0.06 rad is outside the spread range [0, 0.04] that its mimic joints leave");
  const HandModel h = HandModel::Load(Write(yaml, urdf));
  ASSERT_EQ(h.spread().joints.size(), 2u);
  EXPECT_EQ(h.spread().joints[1].joint, h.FindJoint("finger_joint2"));
  EXPECT_DOUBLE_EQ(h.spread().joints[1].ratio, 1.0);  // 2 x 0.5
  EXPECT_DOUBLE_EQ(h.spread().upper, 0.04);           // finger_joint2's 0.04 / 1.0 is the tighter bound
  const HandState s = h.MakeState(0.03);
  EXPECT_DOUBLE_EQ(s.joint_values[static_cast<std::size_t>(h.FindJoint("finger_joint1"))], 0.015);
  EXPECT_DOUBLE_EQ(s.joint_values[static_cast<std::size_t>(h.FindJoint("finger_joint2"))], 0.03);
}

}  // namespace
}  // namespace dtgrasp::hand
