// The dtgrasp binary as a user runs it: exit codes, one-line errors, outputs.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "archive.pb.h"
#include "archive/archive.h"
#include "cache/cache.h"
#include "fixture/fixture.h"
#include "fixture/run.h"
#include "geometry/mesh_io.h"
#include "geometry/topology.h"
#include "objects/procedural.h"

namespace dtgrasp {
namespace {

namespace fs = std::filesystem;
using testing::Quote;
using testing::RunCommand;
using testing::TempDir;

const std::string kCli = DTGRASP_CLI;

std::size_t Lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

// A planned grasp's start as evaluate takes it exactly: " --pose x,y,z,<R_OH_start row-major>".
std::string PoseArgs(const archive::GraspResult& r) {
  const auto& p = r.x_oh_start();
  std::ostringstream pose;
  pose << std::setprecision(17) << " --pose " << p.position().x() << "," << p.position().y() << "," << p.position().z();
  for (double v : r.r_oh_start()) pose << "," << v;
  return pose.str();
}

TEST(CliTest, HelpOnEverySubcommand) {
  const auto top = RunCommand(kCli + " --help");
  EXPECT_EQ(top.exit_code, 0);
  for (const char* sub : {"inspect", "make-object", "make-scene", "decompose", "evaluate", "quality", "plan", "submit", "status",
                          "result", "cancel", "workers", "monitor", "up"}) {
    EXPECT_NE(top.out.find(sub), std::string::npos) << sub;
    const auto r = RunCommand(kCli + " " + sub + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub << ": " << r.out;
  }
  EXPECT_EQ(RunCommand(kCli).exit_code, 2);  // no subcommand: usage error
  EXPECT_EQ(RunCommand(kCli + " frobnicate").exit_code, 2);
  EXPECT_EQ(RunCommand(kCli + " inspect x.stl --units furlong").exit_code, 2);
}

TEST(CliTest, MakeObjectWritesEveryObjectAndInspectReadsIt) {
  TempDir dir;
  const auto list = RunCommand(kCli + " make-object --list");
  ASSERT_EQ(list.exit_code, 0);
  EXPECT_EQ(Lines(list.out), objects::ObjectNames().size());
  for (const std::string& name : objects::ObjectNames()) {
    const fs::path file = dir / (name + ".stl");
    const auto made = RunCommand(kCli + " make-object " + name + " -o " + Quote(file.string()));
    ASSERT_EQ(made.exit_code, 0) << made.err;
    const auto inspected = RunCommand(kCli + " inspect " + Quote(file.string()));
    ASSERT_EQ(inspected.exit_code, 0) << inspected.err;
    EXPECT_NE(inspected.out.find("watertight    yes"), std::string::npos) << name << "\n" << inspected.out;
    EXPECT_EQ(inspected.out.find("warning"), std::string::npos) << name << "\n" << inspected.out;
  }
}

TEST(CliTest, MakeSceneWritesAnOctreeThatOctoMapReadsAndRefusesBadParts) {
  TempDir dir;
  const fs::path mug = dir / "mug.stl", scan = dir / "scan.xyz", bt = dir / "scene.bt";
  ASSERT_EQ(RunCommand(kCli + " make-object mug -o " + Quote(mug.string())).exit_code, 0);
  {
    std::ofstream out(scan);
    for (int i = 0; i < 50; ++i) out << 0.2 + 0.002 * i << " 0.2 0.01\n";
  }
  const auto made = RunCommand(kCli + " make-scene -o " + Quote(bt.string()) +
                               " --table 0.6,0.6,0 --bin 0.2,0.2,0.1,0.01,0,-0.3,0 --add " + Quote(mug.string()) +
                               "@0.1,0,0 --scan " + Quote(scan.string()) + " --sensor 0.2,0.2,0.5 --crop " +
                               Quote(mug.string()) + "@0.1,0,0");
  ASSERT_EQ(made.exit_code, 0) << made.err;
  EXPECT_TRUE(made.err.empty()) << made.err;  // nothing from liboctomap on stderr
  EXPECT_NE(made.out.find("inserted 50 scan points by ray casting"), std::string::npos) << made.out;
  EXPECT_NE(made.out.find("cropped"), std::string::npos) << made.out;
  std::ifstream in(bt, std::ios::binary);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "# Octomap OcTree binary file");
  for (const std::string& bad : {std::string(" --table 1,1"), std::string(" --table 0,1,0"), std::string(" --bin 1,1,x"),
                                 std::string(" --add nowhere.stl@0,0,0"), std::string(" --sensor 0,0,1 --table 1,1,0"),
                                 std::string(" --table 1,1,0 --resolution 0"), std::string("")}) {
    const auto r = RunCommand(kCli + " make-scene -o " + Quote((dir / "bad.bt").string()) + bad);
    EXPECT_EQ(r.exit_code, 1) << bad << ": " << r.err;
    EXPECT_EQ(Lines(r.err), 1u) << bad << ": " << r.err;
  }
  const auto txt = RunCommand(kCli + " make-scene -o " + Quote((dir / "scene.txt").string()) + " --table 1,1,0");
  EXPECT_EQ(txt.exit_code, 1);
  EXPECT_NE(txt.err.find(".bt (binary) or .ot (full)"), std::string::npos) << txt.err;
}

TEST(CliTest, PlanCullsOnATableAndRefusesABadOctree) {
  TempDir dir;
  const fs::path mug = dir / "mug.stl", bt = dir / "scene.bt", out = dir / "out";
  ASSERT_EQ(RunCommand(kCli + " make-object mug -o " + Quote(mug.string())).exit_code, 0);
  const std::string plan = kCli + " plan " + Quote(mug.string()) + " --no-cache --mode level=1";
  const auto table = RunCommand(plan + " --table -o " + Quote(out.string()));
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("candidates before simulation (the environment)"), std::string::npos) << table.out;
  std::ifstream json(out / "grasps.json");
  std::stringstream text;
  text << json.rdbuf();
  EXPECT_NE(text.str().find("\"start_blocked\""), std::string::npos) << "grasps.json counts the culled candidates";
  // The same table from make-scene (the mug's bounds grown by 0.3 m, its top at z = 0),
  // alone or with --table on top: the same culling (the octrees are not copied leaky).
  const auto culled = [&](const std::string& out) { return out.substr(out.find("culled "), out.find('\n', out.find("culled ")) - out.find("culled ")); };
  ASSERT_EQ(RunCommand(kCli + " make-scene -o " + Quote(bt.string()) + " --table 0.714,0.68,0,0.03,0.017,0").exit_code, 0);
  const auto scene = RunCommand(plan + " --env " + Quote(bt.string()));
  const auto both = RunCommand(plan + " --env " + Quote(bt.string()) + " --table");
  ASSERT_EQ(scene.exit_code, 0) << scene.err;
  ASSERT_EQ(both.exit_code, 0) << both.err;
  EXPECT_EQ(culled(scene.out), culled(table.out));
  EXPECT_EQ(culled(both.out), culled(table.out));
  // A scene file with the table far below: nothing culled.
  ASSERT_EQ(RunCommand(kCli + " make-scene -o " + Quote(bt.string()) + " --table 1,1,-3").exit_code, 0);
  const auto far = RunCommand(plan + " --env " + Quote(bt.string()) + " --object-pose 0,0,0,1,0,0,0");
  ASSERT_EQ(far.exit_code, 0) << far.err;
  EXPECT_EQ(far.out.find("before simulation"), std::string::npos) << far.out;
  // A corrupt octree: one line naming the file, before any decomposition.
  {
    std::ofstream bad(dir / "bad.bt", std::ios::binary);
    bad << "# Octomap OcTree binary file\nid OcTree\nsize 9\nres 0.01\ndata\n" << std::string(100, '\xff');
  }
  const auto corrupt = RunCommand(plan + " --env " + Quote((dir / "bad.bt").string()));
  EXPECT_EQ(corrupt.exit_code, 1);
  EXPECT_EQ(Lines(corrupt.err), 1u) << corrupt.err;
  EXPECT_NE(corrupt.err.find("bad.bt"), std::string::npos) << corrupt.err;
  const auto pose = RunCommand(plan + " --object-pose 0,0,0,1,0,0,0");
  EXPECT_EQ(pose.exit_code, 1);
  EXPECT_NE(pose.err.find("--object-pose needs --env"), std::string::npos) << pose.err;
}

// With obstacles the simulated hand stops at them; grasps.json records the environment,
// and `evaluate` with the same obstacle options reproduces every grasp bit for bit.
TEST(CliTest, PlanOnATableRecordsItAndEvaluateWithTheTableReproducesEachGrasp) {
  TempDir dir;
  // The procedural superquadric on the table: the open hand spans about 33 cm, so nearly
  // every start pose meets the table, and the grasp that remains closes a finger on it.
  // (The other procedural objects' reported grasps keep clear of the table; grasps whose
  // fingers reach it first close on nothing and are missed.)
  const fs::path object = dir / "superquadric.stl", out = dir / "out";
  ASSERT_EQ(RunCommand(kCli + " make-object superquadric -o " + Quote(object.string())).exit_code, 0);
  const auto r = RunCommand(kCli + " plan " + Quote(object.string()) + " --no-cache --mode full --top 5 --table -o " +
                            Quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream json_file(out / "grasps.json");
  std::stringstream json;
  json << json_file.rdbuf();
  archive::GraspPlan plan;
  archive::FromJson(json.str(), &plan);
  ASSERT_TRUE(plan.has_environment());
  EXPECT_EQ(plan.environment().source(), "table under the mesh");
  EXPECT_EQ(plan.environment().hash().size(), 32u);
  EXPECT_EQ(plan.environment().resolution(), 0.005);
  ASSERT_GT(plan.grasps_size(), 0);
  int differs_without = 0;
  for (const auto& g : plan.grasps()) {
    std::ostringstream spread;
    spread << std::setprecision(17) << g.result().spread();
    const std::string evaluate =
        kCli + " evaluate " + Quote(object.string()) + " --json" + PoseArgs(g.result()) + " --spread " + spread.str();
    const auto with = RunCommand(evaluate + " --table");
    ASSERT_EQ(with.exit_code, 0) << with.err;
    archive::GraspResult alone;
    archive::FromJson(with.out, &alone);
    EXPECT_EQ(alone.epsilon(), g.epsilon()) << g.candidate();
    // Every field the same (the plan also computed the volume, which evaluate does not
    // without --volume).
    archive::GraspResult planned = g.result();
    planned.clear_volume();
    planned.clear_has_volume();
    EXPECT_TRUE(alone.SerializeAsString() == planned.SerializeAsString()) << g.candidate() << ": " << with.out;
    const auto without = RunCommand(evaluate);
    ASSERT_EQ(without.exit_code, 0) << without.err;
    archive::GraspResult free;
    archive::FromJson(without.out, &free);
    differs_without += free.SerializeAsString() != planned.SerializeAsString() ? 1 : 0;
  }
  // The table is not decoration: some of these grasps close otherwise without it.
  EXPECT_GT(differs_without, 0);
}

TEST(CliTest, InspectJsonIsTheArchiveSchema) {
  TempDir dir;
  const fs::path file = dir / "box.obj";
  ASSERT_EQ(RunCommand(kCli + " make-object box -o " + Quote(file.string())).exit_code, 0);
  const auto r = RunCommand(kCli + " inspect --json " + Quote(file.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  archive::MeshSummary summary;
  archive::FromJson(r.out, &summary);  // throws on anything that is not the schema
  EXPECT_EQ(summary.source(), file.string());
  EXPECT_EQ(summary.file_units(), "m");
  EXPECT_TRUE(summary.watertight());
  EXPECT_EQ(summary.mass_model(), "solid");
  EXPECT_EQ(summary.inertia_unit_density_size(), 9);
  // The default box is 6 x 9 x 14 cm, centred at the origin.
  EXPECT_NEAR(summary.volume(), 0.06 * 0.09 * 0.14, 1e-9);
  EXPECT_NEAR(summary.size().z(), 0.14, 1e-7);
  EXPECT_NEAR(summary.center_of_mass().x(), 0.0, 1e-7);
  EXPECT_NEAR(summary.max_radius(), 0.5 * std::sqrt(0.06 * 0.06 + 0.09 * 0.09 + 0.14 * 0.14), 1e-7);
  EXPECT_EQ(summary.warnings_size(), 0);
}

TEST(CliTest, DecomposeWritesTheTreeAndLevelMeshesAndUsesTheCache) {
  TempDir dir;
  const fs::path mesh = dir / "l.ply", out = dir / "out", cache = dir / "cache";
  ASSERT_EQ(RunCommand(kCli + " make-object l_bracket -o " + Quote(mesh.string())).exit_code, 0);
  const std::string cmd = kCli + " decompose " + Quote(mesh.string()) + " --leaves 4 --points 1500 --cache " +
                          Quote(cache.string());
  const auto first = RunCommand(cmd + " -o " + Quote(out.string()));
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_NE(first.out.find("decomposed in"), std::string::npos) << first.out;
  EXPECT_TRUE(first.err.empty()) << first.err;  // no progress line in a pipe
  std::ifstream json_file(out / "tree.json");
  std::stringstream json;
  json << json_file.rdbuf();
  archive::DecompositionTree tree;
  archive::FromJson(json.str(), &tree);
  EXPECT_EQ(tree.nodes_size(), 7);
  EXPECT_EQ(tree.params().leaves(), 4u);
  for (int level = 1; level <= 4; ++level) {
    const fs::path file = out / ("level_" + std::to_string(level) + ".glb");
    ASSERT_TRUE(fs::exists(file)) << file;
    EXPECT_EQ(geometry::LoadMesh(file).report.meshes, static_cast<std::size_t>(level)) << file;
  }
  EXPECT_TRUE(fs::exists(out / "object.glb"));
  const auto second = RunCommand(cmd);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_NE(second.out.find("from the cache"), std::string::npos) << second.out;
  // The table is the same whether decomposed or read back.
  const auto table_start = first.out.find("level  node");
  const std::string first_table = first.out.substr(table_start, first.out.find("wrote") - table_start);
  EXPECT_EQ(first_table, second.out.substr(second.out.find("level  node")));

  const auto bad = RunCommand(kCli + " decompose " + Quote(mesh.string()) + " --leaves 0 --no-cache");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("leaves"), std::string::npos) << bad.err;
  EXPECT_EQ(Lines(bad.err), 1u);
}

TEST(CliTest, EvaluateAGraspAndCheckItsEpsilonWithQuality) {
  TempDir dir;
  const fs::path mesh = dir / "cyl.stl";
  ASSERT_EQ(RunCommand(kCli + " make-object cylinder -o " + Quote(mesh.string())).exit_code, 0);
  // From the side (+x), approach -x_O, fingers closing around the axis z_O.
  const std::string pose = " --pose 0.15,0,0,0.70710678118654757,0,-0.70710678118654757,0";
  const auto r = RunCommand(kCli + " evaluate " + Quote(mesh.string()) + pose + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  archive::GraspResult grasp;
  archive::FromJson(r.out, &grasp);
  EXPECT_EQ(grasp.status(), "grasped");
  EXPECT_TRUE(grasp.force_closure());
  EXPECT_GE(grasp.contacts_size(), 3);
  // The same contacts through `dtgrasp quality` give the same ε (the check any other
  // tool can make on the very same contacts).
  const auto summary = RunCommand(kCli + " inspect --json " + Quote(mesh.string()));
  archive::MeshSummary ms;
  archive::FromJson(summary.out, &ms);
  std::ofstream contacts(dir / "contacts.txt");
  contacts << std::setprecision(17) << "center " << ms.center_of_mass().x() << " " << ms.center_of_mass().y() << " "
           << ms.center_of_mass().z() << "\nmax_radius " << ms.max_radius() << "\n";
  for (const auto& c : grasp.contacts()) {
    contacts << "contact " << c.p_oc().x() << " " << c.p_oc().y() << " " << c.p_oc().z() << " " << -c.nhat_oc().x()
             << " " << -c.nhat_oc().y() << " " << -c.nhat_oc().z() << "\n";
  }
  contacts.close();
  const auto q = RunCommand(kCli + " quality " + Quote((dir / "contacts.txt").string()) + " --json");
  ASSERT_EQ(q.exit_code, 0) << q.err;
  const auto at = q.out.find("\"epsilon\":");
  ASSERT_NE(at, std::string::npos) << q.out;
  const double eps = std::stod(q.out.substr(at + 11));
  EXPECT_NEAR(eps, grasp.epsilon(), 1e-9 * std::max(1.0, grasp.epsilon())) << q.out;

  const auto missed = RunCommand(kCli + " evaluate " + Quote(mesh.string()) +
                                 " --pose 0.15,0.3,0,0.70710678118654757,0,-0.70710678118654757,0");
  ASSERT_EQ(missed.exit_code, 0) << missed.err;
  EXPECT_NE(missed.out.find("missed"), std::string::npos) << missed.out;
  const auto bad = RunCommand(kCli + " evaluate " + Quote(mesh.string()) + " --pose 0,0,0,2,0,0,0");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("quaternion"), std::string::npos) << bad.err;
  const auto bad_line = RunCommand(kCli + " quality " + Quote(mesh.string()));
  EXPECT_EQ(bad_line.exit_code, 1);
  EXPECT_EQ(Lines(bad_line.err), 1u) << bad_line.err;
}

TEST(CliTest, PlanWritesRankedGraspsThatEvaluateReproduces) {
  TempDir dir;
  const fs::path mesh = dir / "mug.stl", out = dir / "plan";
  ASSERT_EQ(RunCommand(kCli + " make-object mug -o " + Quote(mesh.string())).exit_code, 0);
  const auto r = RunCommand(kCli + " plan " + Quote(mesh.string()) + " --top 5 --no-cache -o " + Quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // quiet in a pipe
  std::ifstream json_file(out / "grasps.json");
  std::stringstream json;
  json << json_file.rdbuf();
  archive::GraspPlan plan;
  archive::FromJson(json.str(), &plan);
  archive::GraspPlan binary;
  archive::ReadBinary(out / "grasps.pb", &binary);
  EXPECT_EQ(binary.SerializeAsString(), plan.SerializeAsString());
  EXPECT_EQ(plan.params().mode(), "greedy");
  // The input hash identifies the file's mesh as loaded (the same as the tree's and the
  // decomposition cache's), not the simulation's re-oriented copy.
  EXPECT_EQ(plan.input_hash(), cache::MeshHash(geometry::LoadMesh(mesh).mesh));
  EXPECT_EQ(plan.tree().mesh_hash(), plan.input_hash());
  EXPECT_EQ(plan.tree().nodes_size(), 11);
  ASSERT_EQ(plan.grasps_size(), 5);
  EXPECT_GE(plan.grasps(0).epsilon(), 0.1);
  EXPECT_EQ(geometry::LoadMesh(out / "scene.glb").report.meshes, 1u + 6u + 5u);  // object, leaves, hands
  for (int i = 0; i < plan.grasps_size(); ++i) {
    const auto& g = plan.grasps(i);
    if (i > 0) {
      EXPECT_LE(g.epsilon(), plan.grasps(i - 1).epsilon());
    }
    // Re-evaluated alone from its start pose (the exact rotation matrix), every grasp
    // gives the same ε.
    ASSERT_EQ(g.result().r_oh_start_size(), 9);
    std::ostringstream spread;
    spread << std::setprecision(17) << g.result().spread() * 180.0 / M_PI;
    const auto e = RunCommand(kCli + " evaluate " + Quote(mesh.string()) + " --json" + PoseArgs(g.result()) +
                              " --spread-deg " + spread.str());
    ASSERT_EQ(e.exit_code, 0) << e.err;
    archive::GraspResult alone;
    archive::FromJson(e.out, &alone);
    EXPECT_EQ(alone.epsilon(), g.epsilon()) << g.candidate();
    EXPECT_EQ(alone.contacts_size(), g.result().contacts_size()) << g.candidate();
  }
  for (const char* bad : {" --leaves 0", " --threshold -1", " --mode level=9", " --mode sideways"}) {
    const auto b = RunCommand(kCli + " plan " + Quote(mesh.string()) + " --no-cache" + bad);
    EXPECT_EQ(b.exit_code, 1) << bad << ": " << b.err;
    EXPECT_EQ(Lines(b.err), 1u) << bad << ": " << b.err;
  }
  std::ofstream(dir / "empty.obj") << "";
  EXPECT_EQ(RunCommand(kCli + " plan " + Quote((dir / "empty.obj").string())).exit_code, 1);
}

// plan --refine: refined grasps are marked, recorded in grasps.json, and each
// re-evaluates alone (its own start pose and spread) to the same ε bit for bit.
TEST(CliTest, PlanRefineMarksRefinedGraspsThatEvaluateReproduces) {
  TempDir dir;
  const fs::path mesh = dir / "mug.stl", out = dir / "plan";
  ASSERT_EQ(RunCommand(kCli + " make-object mug -o " + Quote(mesh.string())).exit_code, 0);
  const auto r = RunCommand(kCli + " plan " + Quote(mesh.string()) +
                            " --mode level=2 --top 5 --refine 3 --refine-sims 12 --no-cache -o " + Quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("refined the best 3 distinct grasps"), std::string::npos) << r.out;
  std::ifstream json_file(out / "grasps.json");
  std::stringstream json;
  json << json_file.rdbuf();
  archive::GraspPlan plan;
  archive::FromJson(json.str(), &plan);
  EXPECT_EQ(plan.params().refine_top(), 3u);
  EXPECT_EQ(plan.params().refine_algorithm(), "cobyla");
  EXPECT_EQ(plan.stats().refined(), 3u);
  EXPECT_LE(plan.stats().refinement_simulations(), 36u);
  int refined = 0;
  for (const auto& g : plan.grasps()) {
    if (!g.refined()) continue;
    ++refined;
    EXPECT_NE(r.out.find("refined from " + g.candidate()), std::string::npos) << g.candidate();
    std::ostringstream spread;
    spread << std::setprecision(17) << g.result().spread();
    const auto e = RunCommand(kCli + " evaluate " + Quote(mesh.string()) + " --json" + PoseArgs(g.result()) +
                              " --spread " + spread.str());
    ASSERT_EQ(e.exit_code, 0) << e.err;
    archive::GraspResult alone;
    archive::FromJson(e.out, &alone);
    EXPECT_EQ(alone.epsilon(), g.epsilon()) << g.candidate();
    EXPECT_EQ(alone.spread(), g.result().spread()) << g.candidate();
  }
  EXPECT_GT(refined, 0) << "no refined grasp to check";
  const auto bad = RunCommand(kCli + " plan " + Quote(mesh.string()) + " --no-cache --refine-algorithm newton");
  EXPECT_NE(bad.exit_code, 0);
}

// The pipeline commands check their arguments, the mesh and the config before they touch
// DDS (these runs create no participant): usage errors exit 2, bad values 1, one line.
TEST(CliTest, PipelineCommandsRefuseBadArgumentsBeforeAnyDds) {
  TempDir dir;
  const fs::path mesh = dir / "box.stl";
  ASSERT_EQ(RunCommand(kCli + " make-object box -o " + Quote(mesh.string())).exit_code, 0);
  const std::string submit = kCli + " submit " + Quote(mesh.string());
  for (const std::string& usage :
       {submit + " -o " + Quote((dir / "out").string()), submit + " --timeout 0", submit + " --budget -1",
        kCli + " up --workers 99", kCli + " monitor --interval 0", kCli + " status --domain 999", kCli + " result",
        kCli + " cancel", kCli + " workers extra"}) {
    const auto r = RunCommand(usage);
    EXPECT_EQ(r.exit_code, 2) << usage << ": " << r.err;
  }
  const auto leaves = RunCommand(submit + " --leaves 0");
  EXPECT_EQ(leaves.exit_code, 1) << leaves.err;
  EXPECT_EQ(Lines(leaves.err), 1u) << leaves.err;
  EXPECT_NE(leaves.err.find("leaves = 0 is out of range [1, 64]"), std::string::npos) << leaves.err;
  const auto long_id = RunCommand(submit + " --id " + std::string(65, 'x'));
  EXPECT_EQ(long_id.exit_code, 1) << long_id.err;
  EXPECT_NE(long_id.err.find(": 65 characters, at most 64"), std::string::npos) << long_id.err;
  const auto hand = RunCommand(submit + " --hand no_such_hand");
  EXPECT_EQ(hand.exit_code, 1) << hand.err;
  EXPECT_NE(hand.err.find("no_such_hand"), std::string::npos) << hand.err;
  const fs::path huge = dir / "huge.stl";
  {
    geometry::TriangleMesh m = objects::MakeObject("box");
    geometry::Transform(m, Eigen::Affine3d(Eigen::Scaling(100.0)));
    geometry::SaveMesh(m, huge);
  }
  const auto refused = RunCommand(kCli + " submit " + Quote(huge.string()));
  EXPECT_EQ(refused.exit_code, 1) << refused.err;
  EXPECT_NE(refused.err.find(": submit refuses it (--force plans anyway)"), std::string::npos) << refused.err;
  const auto missing = RunCommand("DTGRASP_BIN_DIR=" + Quote((dir / "nowhere").string()) + " " + kCli + " up");
  EXPECT_EQ(missing.exit_code, 1) << missing.err;
  EXPECT_EQ(missing.err, "dtgrasp: error: cannot find the service dtgrasp-decomposer (looked for " +
                             (dir / "nowhere" / "dtgrasp-decomposer").string() +
                             "): set DTGRASP_BIN_DIR to the folder that holds it\n");
}

// A procedural object scaled, as a file read in the wrong unit makes it (the box: 6 x 9 x
// 14 cm), saved as <name>_x<scale>.ply in dir.
fs::path ScaledObject(const TempDir& dir, const std::string& name, double scale) {
  geometry::TriangleMesh mesh = objects::MakeObject(name);
  geometry::Transform(mesh, Eigen::Affine3d(Eigen::Scaling(scale)));
  std::ostringstream file;
  file << name << "_x" << scale << ".ply";
  const fs::path path = dir / file.str();
  geometry::SaveMesh(mesh, path);
  return path;
}

archive::GraspPlan ReadPlan(const fs::path& dir) {
  std::ifstream json_file(dir / "grasps.json");
  std::stringstream json;
  json << json_file.rdbuf();
  archive::GraspPlan plan;
  archive::FromJson(json.str(), &plan);
  return plan;
}

// A 14 m box (centimetres read as metres) used to run a million simulations in 196 s and
// exit 0 without a word. plan now refuses it before any work, warns as inspect does, and
// with --force the candidate cap stops it.
TEST(CliTest, PlanRefusesAnObjectFarOutsideTheHandsScale) {
  TempDir dir;
  const fs::path huge = ScaledObject(dir, "box", 100.0);
  const auto refused = RunCommand(kCli + " plan " + Quote(huge.string()) + " --mode level=1 --no-cache");
  EXPECT_EQ(refused.exit_code, 1) << refused.err;
  EXPECT_EQ(Lines(refused.err), 1u) << refused.err;
  EXPECT_EQ(refused.err.rfind("dtgrasp: error: " + huge.string() + ": the object is 14 m across", 0), 0u)
      << refused.err;
  for (const char* part : {"--units cm", "times the span of the barrett_bh8 hand", "--force"}) {
    EXPECT_NE(refused.err.find(part), std::string::npos) << part << ": " << refused.err;
  }
  EXPECT_TRUE(refused.out.empty()) << refused.out;

  // Forced, a 2.8 mm box is planned on, with both warnings.
  const fs::path tiny = ScaledObject(dir, "box", 0.02);
  const auto forced = RunCommand(kCli + " plan " + Quote(tiny.string()) +
                                 " --mode level=1 --no-cache --force "
                                 "--budget 1");
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_EQ(
      forced.err.rfind("dtgrasp: warning: the object is only 0.0028 m across, too small for a hand\n", 0), 0u)
      << forced.err;
  EXPECT_NE(forced.err.find("dtgrasp: warning: it is 1/"), std::string::npos) << forced.err;
  EXPECT_NE(forced.err.find("of the span of the barrett_bh8 hand"), std::string::npos) << forced.err;
  EXPECT_NE(forced.err.find("planning anyway (--force)"), std::string::npos) << forced.err;
  EXPECT_EQ(Lines(forced.err), 2u) << forced.err;
  EXPECT_NE(forced.out.find("simulated 1 of "), std::string::npos) << forced.out;

  // The candidate cap: a level over it is refused before any simulation.
  const fs::path mug = dir / "mug.stl";
  ASSERT_EQ(RunCommand(kCli + " make-object mug -o " + Quote(mug.string())).exit_code, 0);
  const auto capped = RunCommand(kCli + " plan " + Quote(mug.string()) +
                                 " --mode level=1 --no-cache "
                                 "--max-candidates 10");
  EXPECT_EQ(capped.exit_code, 1) << capped.err;
  EXPECT_EQ(Lines(capped.err), 1u) << capped.err;
  EXPECT_EQ(capped.err.rfind("dtgrasp: error: level 1 (node 0) has ", 0), 0u) << capped.err;
  EXPECT_NE(capped.err.find("more than the cap of 10 "), std::string::npos) << capped.err;
  EXPECT_NE(capped.err.find("(--spacing, --max-candidates)"), std::string::npos) << capped.err;
  EXPECT_TRUE(capped.out.empty()) << capped.out;
}

TEST(CliTest, PlanWarnsOnALargeObjectAndReportsTheBudget) {
  TempDir dir;
  const fs::path mesh = ScaledObject(dir, "box", 7.0), out = dir / "plan";  // 0.98 m: implausible, not absurd
  const auto r = RunCommand(kCli + " plan " + Quote(mesh.string()) +
                            " --mode full --budget 5 --no-cache -o " + Quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.rfind("dtgrasp: warning: the object is 0.98 m across, too large for a hand", 0), 0u)
      << r.err;
  EXPECT_EQ(Lines(r.err), 1u) << r.err;
  EXPECT_NE(r.out.find("simulated 5 of "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("simulation budget of 5 reached (--budget): "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" candidates not simulated (the budget took the most promising)\n"), std::string::npos)
      << r.out;
  const archive::GraspPlan plan = ReadPlan(out);
  EXPECT_EQ(plan.params().max_simulations(), 5u);
  EXPECT_EQ(plan.stats().simulated(), 5u);
  EXPECT_TRUE(plan.stats().budget_reached());
  // Without a budget nothing is said about one.
  const auto mug = dir / "mug.stl";
  ASSERT_EQ(RunCommand(kCli + " make-object mug -o " + Quote(mug.string())).exit_code, 0);
  const auto free = RunCommand(kCli + " plan " + Quote(mug.string()) + " --mode level=1 --no-cache --top 1");
  ASSERT_EQ(free.exit_code, 0) << free.err;
  EXPECT_EQ(free.out.find("budget"), std::string::npos) << free.out;
}

// --aim turns the approaches toward the centroid: unset the hand's share (the Barrett's
// 0.5), recorded in grasps.pb; 0 the paper's normal approach, other candidates; outside
// [0, 1] refused.
TEST(CliTest, PlanAimsTheApproachesByTheHandsShareOrAim) {
  TempDir dir;
  const fs::path mesh = dir / "box.stl";
  ASSERT_EQ(RunCommand(kCli + " make-object box -o " + Quote(mesh.string())).exit_code, 0);
  const std::string plan = kCli + " plan " + Quote(mesh.string()) + " --no-cache --mode level=1 --threads 1 --top 3";
  const auto run = [&](const std::string& options, const std::string& name) {
    const auto r = RunCommand(plan + options + " -o " + Quote((dir / name).string()));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return ReadPlan(dir / name);
  };
  const archive::GraspPlan unset = run("", "unset"), half = run(" --aim 0.5", "half"), normal = run(" --aim 0", "normal");
  EXPECT_EQ(unset.params().aim(), 0.5);
  EXPECT_EQ(normal.params().aim(), 0.0);
  ASSERT_GT(unset.grasps_size(), 0);
  ASSERT_EQ(unset.grasps_size(), half.grasps_size());
  for (int i = 0; i < unset.grasps_size(); ++i) {
    EXPECT_EQ(unset.grasps(i).candidate(), half.grasps(i).candidate());
    EXPECT_EQ(unset.grasps(i).epsilon(), half.grasps(i).epsilon());
  }
  bool differs = unset.grasps_size() != normal.grasps_size();
  for (int i = 0; !differs && i < unset.grasps_size(); ++i) {
    differs = unset.grasps(i).epsilon() != normal.grasps(i).epsilon();
  }
  EXPECT_TRUE(differs) << "--aim 0 planned the same grasps as the Barrett's 0.5";
  const auto bad = RunCommand(plan + " --aim 1.5");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--aim"), std::string::npos) << bad.err;
}

// Counts and seeds are unsigned: a negative one wrapped to 2^64 - 1 (--budget: no limit,
// silently, and recorded so in grasps.json; --seed: another seed, silently).
TEST(CliTest, PlanAndDecomposeRefuseNegativeCounts) {
  TempDir dir;
  const fs::path mesh = dir / "box.stl";
  ASSERT_EQ(RunCommand(kCli + " make-object box -o " + Quote(mesh.string())).exit_code, 0);
  for (const std::string option : {"--budget", "--max-candidates", "--points", "--seed"}) {
    const auto r = RunCommand(kCli + " plan " + Quote(mesh.string()) + " --no-cache " + option + " -1");
    EXPECT_EQ(r.exit_code, 2) << option << ": " << r.err;
    EXPECT_NE(r.err.find(option + ": must be 0 or more, got -1"), std::string::npos) << r.err;
  }
  for (const std::string option : {"--points", "--seed"}) {
    const auto r = RunCommand(kCli + " decompose " + Quote(mesh.string()) + " --no-cache " + option + " -1");
    EXPECT_EQ(r.exit_code, 2) << option << ": " << r.err;
    EXPECT_NE(r.err.find(option + ": must be 0 or more, got -1"), std::string::npos) << r.err;
  }
}

// 400 threads used to abort the process (std::terminate from a thread that could not be
// created) and 300 took 12.6 s for 17 simulations.
TEST(CliTest, PlanBoundsTheThreads) {
  TempDir dir;
  const fs::path mesh = dir / "sphere.stl";
  ASSERT_EQ(RunCommand(kCli + " make-object sphere -o " + Quote(mesh.string())).exit_code, 0);
  const auto r = RunCommand(kCli + " plan " + Quote(mesh.string()) + " --no-cache --threads 400");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--threads"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("400"), std::string::npos) << r.err;
  const auto many = RunCommand(kCli + " plan " + Quote(mesh.string()) +
                               " --no-cache --mode level=1 --budget 3 "
                               "--threads 64 --top 1");
  ASSERT_EQ(many.exit_code, 0) << many.err;
  EXPECT_NE(many.out.find("simulated 3 of "), std::string::npos) << many.out;
  EXPECT_NE(many.out.find("(64 threads)"), std::string::npos) << many.out;
  if (std::thread::hardware_concurrency() < 64) {
    EXPECT_NE(many.err.find("dtgrasp: warning: --threads 64 is more than the "), std::string::npos) << many.err;
  }
}

// An unwritable -o directory was found only after the work; an unwritable cache made
// plan exit 1 after the decomposition.
TEST(CliTest, UnwritableOutputFailsFirstAndUnwritableCacheOnlyWarns) {
  TempDir dir;
  const fs::path mesh = dir / "sphere.stl", file = dir / "file";
  ASSERT_EQ(RunCommand(kCli + " make-object sphere -o " + Quote(mesh.string())).exit_code, 0);
  std::ofstream(file) << "a file, not a directory";
  for (const char* sub : {"plan", "decompose"}) {
    const std::string cmd = kCli + " " + sub + " " + Quote(mesh.string()) + " --leaves 2 --points 500";
    // -o under a regular file: not even root can create it.
    const auto bad_out = RunCommand(cmd + " --no-cache -o " + Quote((file / "out").string()));
    EXPECT_EQ(bad_out.exit_code, 1) << sub << ": " << bad_out.err;
    EXPECT_EQ(Lines(bad_out.err), 1u) << sub << ": " << bad_out.err;
    EXPECT_NE(
        bad_out.err.find("dtgrasp: error: -o '" + (file / "out").string() + "': cannot create the directory"),
        std::string::npos)
        << sub << ": " << bad_out.err;
    EXPECT_TRUE(bad_out.out.empty()) << sub << ": the work was done first:\n" << bad_out.out;

    const auto bad_cache = RunCommand(cmd + " --cache " + Quote((file / "cache").string()) + " -o " +
                                      Quote((dir / (std::string(sub) + "_out")).string()));
    EXPECT_EQ(bad_cache.exit_code, 0) << sub << ": " << bad_cache.err;
    EXPECT_EQ(bad_cache.err.rfind("dtgrasp: warning: decomposition cache '" + (file / "cache").string() +
                                      "': cannot create the directory",
                                  0),
              0u)
        << sub << ": " << bad_cache.err;
    EXPECT_NE(bad_cache.err.find("going on without the cache"), std::string::npos)
        << sub << ": " << bad_cache.err;
    EXPECT_EQ(Lines(bad_cache.err), 1u) << sub << ": " << bad_cache.err;
    EXPECT_NE(bad_cache.out.find("wrote"), std::string::npos) << sub << ": " << bad_cache.out;
  }
}

// No silent defaults: NaN was evaluate's "unset" marker, and an out-of-range spread was
// reported in radians to a user who typed degrees.
TEST(CliTest, EvaluateSpreadIsCheckedInDegrees) {
  TempDir dir;
  const fs::path mesh = dir / "cyl.stl";
  ASSERT_EQ(RunCommand(kCli + " make-object cylinder -o " + Quote(mesh.string())).exit_code, 0);
  const std::string cmd = kCli + " evaluate " + Quote(mesh.string()) +
                          " --pose 0.15,0,0,0.70710678118654757,0,-0.70710678118654757,0";
  for (const char* bad : {"nan", "inf"}) {
    const auto r = RunCommand(cmd + " --spread-deg " + bad);
    EXPECT_EQ(r.exit_code, 1) << bad << ": " << r.out;
    EXPECT_NE(r.err.find("--spread-deg"), std::string::npos) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("is not a finite angle"), std::string::npos) << bad << ": " << r.err;
  }
  const auto wide = RunCommand(cmd + " --spread-deg 200");
  EXPECT_EQ(wide.exit_code, 1) << wide.out;
  EXPECT_EQ(wide.err,
            "dtgrasp: error: --spread-deg 200 is outside the barrett_bh8 hand's spread range [0, 180] "
            "degrees\n");
  const auto edge = RunCommand(cmd + " --spread-deg 180 --json");
  EXPECT_EQ(edge.exit_code, 0) << edge.err;
  archive::GraspResult at_edge;
  archive::FromJson(edge.out, &at_edge);
  EXPECT_NEAR(at_edge.spread(), M_PI, 1e-15);
  const auto preset = RunCommand(cmd + " --json");  // unset: the hand's preset
  ASSERT_EQ(preset.exit_code, 0) << preset.err;
  archive::GraspResult unset;
  archive::FromJson(preset.out, &unset);
  EXPECT_NEAR(unset.spread(), M_PI / 3.0, 1e-15);
}

TEST(CliTest, AbsurdScalesAndNonUnitNormalsAreRefused) {
  TempDir dir;
  const fs::path huge = ScaledObject(dir, "box", 1e30);
  // The hand starts inside this box; at 1e30 the ray parity test used to say "missed".
  const auto r = RunCommand(kCli + " evaluate " + Quote(huge.string()) + " --pose 0,0,0,1,0,0,0");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("absurd scale"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  std::ofstream(dir / "contacts.txt") << "center 0 0 0\nmax_radius 0.05\ncontact 0.05 0 0 -2 0 0\n";
  const auto q = RunCommand(kCli + " quality " + Quote((dir / "contacts.txt").string()));
  EXPECT_EQ(q.exit_code, 1) << q.out;
  EXPECT_NE(q.err.find(":3: contact normal (-2, 0, 0) has length 2, not 1"), std::string::npos) << q.err;
}

TEST(CliTest, InspectWarnsWhenAMillimetreFileIsReadAsMetres) {
  TempDir dir;
  const fs::path file = ScaledObject(dir, "mug", 1000.0);
  const auto as_m = RunCommand(kCli + " inspect " + Quote(file.string()));
  ASSERT_EQ(as_m.exit_code, 0) << as_m.err;
  EXPECT_NE(as_m.out.find("warning: the object is"), std::string::npos) << as_m.out;
  EXPECT_NE(as_m.out.find("--units mm"), std::string::npos) << as_m.out;
  const auto as_mm = RunCommand(kCli + " inspect " + Quote(file.string()) + " --units mm");
  ASSERT_EQ(as_mm.exit_code, 0) << as_mm.err;
  EXPECT_EQ(as_mm.out.find("warning"), std::string::npos) << as_mm.out;
}

TEST(CliTest, BadInputGivesOneLineErrorAndExitCodeOne) {
  TempDir dir;
  std::vector<fs::path> bad{dir / "missing.obj", testing::AssimpModels() / "OFF" / "invalid.off"};
  for (const auto& entry : fs::directory_iterator(testing::AssimpModels() / "invalid")) bad.push_back(entry.path());
  for (const fs::path& file : bad) {
    const auto r = RunCommand(kCli + " inspect " + Quote(file.string()));
    EXPECT_EQ(r.exit_code, 1) << file << ": " << r.err;
    EXPECT_EQ(Lines(r.err), 1u) << file << ": " << r.err;
    EXPECT_EQ(r.err.rfind("dtgrasp: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  const auto unknown = RunCommand(kCli + " make-object teapot -o " + Quote((dir / "t.stl").string()));
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find("teapot"), std::string::npos) << unknown.err;
  const auto bad_ext = RunCommand(kCli + " make-object box -o " + Quote((dir / "box.off").string()));
  EXPECT_EQ(bad_ext.exit_code, 1);
  EXPECT_NE(bad_ext.err.find(".off"), std::string::npos) << bad_ext.err;
}

}  // namespace
}  // namespace dtgrasp
