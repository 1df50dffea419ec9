// One source of truth for the interface's parameter ranges (common/math/ranges.h): the
// IDL states them, the comments that restate a range next to its constant's name agree
// with it, the IDL's defaults are the libraries' defaults, and Validate() accepts the
// range's ends and rejects what lies just outside, naming the range.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dtgrasp.h"
#include "fixture/fixture.h"
#include "hand/hand_model.h"
#include "math/ranges.h"
#include "objects/procedural.h"
#include "planner/planner.h"
#include "quality/quality.h"
#include "sim/sim.h"
#include "superquadric/decomposition.h"

namespace dtgrasp {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = DTGRASP_SOURCE_DIR;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << "cannot read " << path;
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The range every interface constant stands for, by its name in the code.
const std::map<std::string, math::Range>& Constants() {
  static const std::map<std::string, math::Range> constants = {
      {"kLeavesRange", math::kLeavesRange},
      {"kQualityThresholdRange", math::kQualityThresholdRange},
      {"kTopRange", math::kTopRange},
      {"kFrictionMuRange", math::kFrictionMuRange},
      {"kFrictionConeEdgesRange", math::kFrictionConeEdgesRange},
      {"kSpacingRange", math::kSpacingRange},
      {"kStandoffRange", math::kStandoffRange},
      {"kAimRange", math::kAimRange},
      {"kSamplePointsRange", math::kSamplePointsRange},
      {"kLimitRange", math::kLimitRange},
      {"kPositionToleranceRange", math::kPositionToleranceRange},
      {"kAngleToleranceDegRange", math::kAngleToleranceDegRange},
      {"kJointToleranceDegRange", math::kJointToleranceDegRange},
      {"kRefineTopRange", math::kRefineTopRange},
      {"kRefinePerGraspRange", math::kRefinePerGraspRange},
      {"kRefineBudgetShareRange", math::kRefineBudgetShareRange},
  };
  return constants;
}

// PlanParams field -> the range its comment must state.
const std::map<std::string, std::string>& PlanParamsRanges() {
  static const std::map<std::string, std::string> ranges = {
      {"leaves", math::kLeavesRange.ToString()},
      {"single_level", "[1, leaves]"},
      {"quality_threshold", math::kQualityThresholdRange.ToString()},
      {"top_k", math::kTopRange.ToString()},
      {"spacing", math::kSpacingRange.ToString()},
      {"standoff", math::kStandoffRange.ToString()},
      {"friction_mu", math::kFrictionMuRange.ToString()},
      {"sample_points", math::kSamplePointsRange.ToString()},
      {"max_simulations", math::kLimitRange.ToString()},
      {"max_candidates", math::kLimitRange.ToString()},
      {"position_tolerance", math::kPositionToleranceRange.ToString()},
      {"angle_tolerance_deg", math::kAngleToleranceDegRange.ToString()},
      {"joint_tolerance_deg", math::kJointToleranceDegRange.ToString()},
      {"refine_top", math::kRefineTopRange.ToString()},
      {"refine_per_grasp", math::kRefinePerGraspRange.ToString()},
      {"refine_budget_share", math::kRefineBudgetShareRange.ToString()},
      {"aim", math::kAimRange.ToString()},
  };
  return ranges;
}

const char* const kInterval = R"(([\[(][^\]\)\n]*[\]\)]))";

TEST(RangesTest, ToStringWritesTheInterval) {
  EXPECT_EQ((math::Range{1, 64}).ToString(), "[1, 64]");
  EXPECT_EQ((math::Range{0, math::kInf, false, true}).ToString(), "[0, inf)");
  EXPECT_EQ((math::Range{0, 10, true, false}).ToString(), "(0, 10]");
  EXPECT_EQ((math::Range{0.5, 1.25, true, true}).ToString(), "(0.5, 1.25)");
  EXPECT_TRUE((math::Range{0, 10, true, false}).Contains(10));
  EXPECT_FALSE((math::Range{0, 10, true, false}).Contains(0));
  EXPECT_FALSE(math::kQualityThresholdRange.Contains(math::kInf));
  EXPECT_FALSE(math::kQualityThresholdRange.Contains(std::nan("")));
}

// Each field of PlanParams: the comment block right above its declaration states
// "Range <interval>", and that interval is the constant's.
TEST(RangesTest, TheIdlStatesTheLibrariesRanges) {
  const std::string idl = ReadText(kSource / "idl/job.idl");
  const std::size_t begin = idl.find("struct PlanParams {");
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = idl.find("};", begin);
  ASSERT_NE(end, std::string::npos);
  std::istringstream lines(idl.substr(begin, end - begin));
  const std::regex declaration(R"(^\s*[A-Za-z_][\w ]*\s+(\w+);)");
  const std::regex range(std::string("[Rr]ange ") + kInterval);
  std::map<std::string, std::string> stated;
  std::string comment, line;
  while (std::getline(lines, line)) {
    const std::size_t slash = line.find("//");
    std::smatch m;
    if (slash != std::string::npos && line.find_first_not_of(" \t") == slash) {
      comment += line.substr(slash + 2) + "\n";
    } else if (std::regex_search(line, m, declaration)) {
      std::smatch r;
      std::string joined = std::regex_replace(comment, std::regex(R"(\n\s*)"), " ");
      if (std::regex_search(joined, r, range)) stated[m[1]] = r[1];
      comment.clear();
    } else {
      comment.clear();
    }
  }
  for (const auto& [field, expected] : PlanParamsRanges()) {
    ASSERT_TRUE(stated.count(field)) << "PlanParams." << field << " states no \"Range [..]\" in idl/job.idl";
    EXPECT_EQ(stated[field], expected) << "PlanParams." << field << " in idl/job.idl";
  }
  EXPECT_EQ(stated.size(), PlanParamsRanges().size()) << "a PlanParams range the test does not know";

  // The example failure messages quote the same ranges.
  const std::regex message(std::string(R"(params\.(\w+) = [^,"]+ is out of range )") + kInterval);
  int examples = 0;
  for (auto it = std::sregex_iterator(idl.begin(), idl.end(), message); it != std::sregex_iterator(); ++it) {
    ++examples;
    ASSERT_TRUE(PlanParamsRanges().count((*it)[1])) << (*it)[0];
    EXPECT_EQ((*it)[2], PlanParamsRanges().at((*it)[1])) << (*it)[0];
  }
  EXPECT_GE(examples, 1);
}

// Wherever a comment or doc restates a range next to its constant's name,
// "math::kLeavesRange ([1, 64]", it is the constant's range.
TEST(RangesTest, EveryRestatedRangeIsTheConstants) {
  const std::regex restated(std::string(R"((k\w+Range) \()") + kInterval);
  int found = 0;
  for (const char* dir : {"common", "idl", "services", "docs"}) {
    for (const auto& entry : fs::recursive_directory_iterator(kSource / dir)) {
      if (!entry.is_regular_file()) continue;
      const std::string text = ReadText(entry.path());
      for (auto it = std::sregex_iterator(text.begin(), text.end(), restated); it != std::sregex_iterator(); ++it) {
        ++found;
        const std::string name = (*it)[1];
        ASSERT_TRUE(Constants().count(name)) << entry.path() << ": unknown range constant " << name;
        EXPECT_EQ((*it)[2], Constants().at(name).ToString()) << entry.path() << ": " << (*it)[0];
      }
    }
  }
  EXPECT_GE(found, 5);
}

TEST(RangesTest, TheIdlDefaultsAreTheLibrariesDefaults) {
  EXPECT_EQ(dtgrasp_msg_DEFAULT_LEAVES, superquadric::DecompositionConfig{}.leaves);
  EXPECT_EQ(dtgrasp_msg_DEFAULT_QUALITY_THRESHOLD, planner::PlannerConfig{}.threshold);
  EXPECT_EQ(dtgrasp_msg_DEFAULT_TOP_K, static_cast<unsigned>(planner::PlannerConfig{}.top));
  EXPECT_EQ(dtgrasp_msg_DEFAULT_FRICTION_MU, planner::PlannerConfig{}.simulation.mu);
  const planner::PlannerConfig config;
  EXPECT_EQ(dtgrasp_msg_DEFAULT_SPACING, config.candidates.spacing);
  EXPECT_EQ(dtgrasp_msg_DEFAULT_STANDOFF, config.candidates.standoff);
  EXPECT_EQ(dtgrasp_msg_DEFAULT_SAMPLE_POINTS, config.decomposition.sample_points);
  EXPECT_EQ(dtgrasp_msg_DEFAULT_SEED, config.decomposition.seed);
  EXPECT_EQ(dtgrasp_msg_DEFAULT_MAX_CANDIDATES, config.max_candidates);
  EXPECT_EQ(dtgrasp_msg_DEFAULT_POSITION_TOLERANCE, config.distinct.position_tolerance);
  EXPECT_EQ(dtgrasp_msg_DEFAULT_ANGLE_TOLERANCE_DEG, config.distinct.angle_tolerance_deg);
  EXPECT_EQ(dtgrasp_msg_DEFAULT_JOINT_TOLERANCE_DEG, config.distinct.joint_tolerance_deg);
  EXPECT_EQ(dtgrasp_msg_DEFAULT_REFINE_TOP, config.refine.top);
  EXPECT_EQ(dtgrasp_msg_DEFAULT_REFINE_PER_GRASP, config.refine.per_grasp);
  EXPECT_EQ(dtgrasp_msg_DEFAULT_REFINE_BUDGET_SHARE, config.refine.budget_share);
}

TEST(RangesTest, DecompositionValidatesTheLeavesRange) {
  superquadric::DecompositionConfig c;
  c.leaves = static_cast<int>(math::kLeavesRange.max);
  EXPECT_NO_THROW(c.Validate());
  c.leaves = static_cast<int>(math::kLeavesRange.min);
  EXPECT_NO_THROW(c.Validate());
  c.leaves = static_cast<int>(math::kLeavesRange.max) + 1;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument,
                                "DecompositionConfig.leaves = 65 is out of range " + math::kLeavesRange.ToString());
  c.leaves = static_cast<int>(math::kLeavesRange.min) - 1;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
}

TEST(RangesTest, PlannerValidatesThresholdTopAndMu) {
  planner::PlannerConfig c;
  c.threshold = 1e6;  // no upper bound
  c.top = 0;
  c.simulation.mu = math::kFrictionMuRange.min;
  EXPECT_NO_THROW(c.Validate());
  c.simulation.mu = math::kFrictionMuRange.max;
  EXPECT_NO_THROW(c.Validate());

  planner::PlannerConfig bad = c;
  bad.threshold = -0.01;
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument,
                                "threshold = -0.01 is out of range " + math::kQualityThresholdRange.ToString());
  bad = c;
  bad.threshold = math::kInf;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  bad = c;
  bad.top = -1;
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument,
                                "top = -1 is out of range " + math::kTopRange.ToString());
  bad = c;
  bad.simulation.mu = math::kFrictionMuRange.max + 0.5;
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument,
                                "simulation.mu = 10.5 is out of range " + math::kFrictionMuRange.ToString());
  bad.simulation.mu = -0.5;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
}

TEST(RangesTest, SimulationValidatesMu) {
  const auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
  const sim::SimModel model(hand, objects::MakeObject("box"));
  sim::SimData data(model);
  sim::EvalRequest request;
  request.X_OH.translation() = Eigen::Vector3d(0, 0, 0.3);  // far off the box: nothing to simulate
  request.mu = math::kFrictionMuRange.max;
  EXPECT_NO_THROW(sim::Evaluate(model, data, request));
  request.mu = math::kFrictionMuRange.max + 0.5;
  DTGRASP_EXPECT_THROWS_MESSAGE(sim::Evaluate(model, data, request), std::invalid_argument,
                                "EvalRequest.mu: 10.5 is outside " + math::kFrictionMuRange.ToString());
}

TEST(RangesTest, QualityValidatesTheConeEdges) {
  quality::QualityRequest request;
  request.max_radius = 1.0;
  const std::vector<quality::Contact> contacts(3);
  request.cone_edges = static_cast<int>(math::kFrictionConeEdgesRange.max);
  EXPECT_NO_THROW(quality::EvaluateQuality(contacts, request));
  request.cone_edges = static_cast<int>(math::kFrictionConeEdgesRange.max) + 1;
  DTGRASP_EXPECT_THROWS_MESSAGE(quality::EvaluateQuality(contacts, request), std::invalid_argument,
                                "cone_edges must be in " + math::kFrictionConeEdgesRange.ToString() + ", got 1001");
  request.cone_edges = static_cast<int>(math::kFrictionConeEdgesRange.min) - 1;
  EXPECT_THROW(quality::EvaluateQuality(contacts, request), std::invalid_argument);
}

TEST(RangesTest, PlannerValidatesTheCandidateDistinctAndSamplingRanges) {
  planner::PlannerConfig c;
  c.candidates.standoff = math::kStandoffRange.max;
  c.distinct.position_tolerance = math::kPositionToleranceRange.max;
  c.distinct.angle_tolerance_deg = math::kAngleToleranceDegRange.max;
  c.distinct.joint_tolerance_deg = math::kJointToleranceDegRange.max;
  c.decomposition.sample_points = static_cast<std::size_t>(math::kSamplePointsRange.max);
  EXPECT_NO_THROW(c.Validate());
  c.decomposition.sample_points = static_cast<std::size_t>(math::kSamplePointsRange.min);
  EXPECT_NO_THROW(c.Validate());

  planner::PlannerConfig bad = c;
  bad.candidates.spacing = 0.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument,
                                "CandidateConfig.spacing = 0 is out of range " + math::kSpacingRange.ToString() + " m");
  bad = c;
  bad.candidates.standoff = 1.5;
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument,
                                "CandidateConfig.standoff = 1.5 is out of range " + math::kStandoffRange.ToString());
  bad = c;
  bad.distinct.position_tolerance = 2;
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument,
                                "position_tolerance = 2 is out of range " + math::kPositionToleranceRange.ToString());
  bad = c;
  bad.distinct.angle_tolerance_deg = 181;
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument,
                                "angle_tolerance_deg = 181 is out of range " + math::kAngleToleranceDegRange.ToString());
  bad = c;
  bad.distinct.joint_tolerance_deg = -1;
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument,
                                "joint_tolerance_deg = -1 is out of range " + math::kJointToleranceDegRange.ToString());
  bad = c;
  bad.decomposition.sample_points = 99;
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument,
                                "DecompositionConfig.sample_points = 99 is out of range [100, 1000000]");
}

}  // namespace
}  // namespace dtgrasp
