// JobRequest and JobStatus written and read back through a Cyclone writer and reader in
// one process, on the loopback configuration: small and multi-MB (fragmented) samples.

#include <gtest/gtest.h>
#include <net/if.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dtgrasp.h"
#include "transport/dds.h"
#include "transport/qos.h"
#include "transport/sequence.h"

namespace dtgrasp::transport {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr auto kTimeout = 20s;  // generous: a failure is a hang, not a slow pass

// dtgrasp never relies on Cyclone's default configuration (multicast on every
// interface): the loopback one must be in force, or the test fails before any
// participant exists.
void AssertLoopbackConfiguration() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  ASSERT_NE(uri, nullptr) << "CYCLONEDDS_URI is not set: run this test through "
                             "scripts/with-loopback-dds (ctest does)";
  const std::string_view value(uri);
  ASSERT_TRUE(value.starts_with("file://")) << "CYCLONEDDS_URI=" << value
                                            << " is not a file:// URI";
  const std::string path(value.substr(std::string_view("file://").size()));
  std::ifstream in(path);
  ASSERT_TRUE(in) << "CYCLONEDDS_URI names " << path << ", which cannot be read";
  const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* required : {
           R"(<NetworkInterface name="lo" multicast="false"/>)",
           "<AllowMulticast>false</AllowMulticast>",
           "<EnableMulticastLoopback>false</EnableMulticastLoopback>",
           "<ParticipantIndex>auto</ParticipantIndex>",
           R"(<Peer Address="127.0.0.1"/>)",
       }) {
    ASSERT_NE(xml.find(required), std::string::npos)
        << path << " is not the loopback-only configuration: it lacks " << required;
  }
}

// Network interfaces this process sees: only "lo" inside with-loopback-dds's namespace.
std::string Interfaces() {
  std::string names;
  if (struct if_nameindex* list = if_nameindex()) {
    for (struct if_nameindex* i = list; i->if_index != 0; ++i) {
      names += names.empty() ? "" : ", ";
      names += i->if_name;
    }
    if_freenameindex(list);
  }
  return names;
}

// A domain of its own for every test of every process, so that runs outside a network
// namespace do not cross-talk: 1 + 4 * (pid mod 57) + (test number mod 4), <= 228.
dds_domainid_t NextDomain() {
  static unsigned next = 0;
  return static_cast<dds_domainid_t>(1 + 4 * (::getpid() % 57) + (next++ % 4));
}

struct MeshData {
  std::vector<double> vertices;      // p_OV, xyz, metres
  std::vector<uint32_t> triangles;   // counter-clockwise from outside
};

// The 12-triangle cube of edge `edge` centred at the origin, outward normals.
MeshData Cube(double edge) {
  const double h = edge / 2;
  MeshData m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.insert(m.vertices.end(), {i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h});
  }
  m.triangles = {0, 2, 1, 1, 2, 3,   // z = -h
                 4, 5, 6, 5, 7, 6,   // z = +h
                 0, 1, 4, 1, 5, 4,   // y = -h
                 2, 6, 3, 3, 6, 7,   // y = +h
                 0, 4, 2, 2, 4, 6,   // x = -h
                 1, 3, 5, 3, 7, 5};  // x = +h
  return m;
}

// An n x n height field over 0.2 m x 0.2 m with a wavy, irregular z (every double
// distinct, so that a misplaced fragment shows): n^2 vertices, 2 (n-1)^2 triangles.
MeshData HeightField(int n) {
  MeshData m;
  m.vertices.reserve(3 * static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double x = 0.2 * i / (n - 1), y = 0.2 * j / (n - 1);
      m.vertices.insert(m.vertices.end(),
                        {x, y, 0.01 * std::sin(37 * x) * std::cos(11 * y) + 1e-9 * (i ^ j)});
    }
  }
  m.triangles.reserve(6 * static_cast<std::size_t>(n - 1) * (n - 1));
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const auto v = static_cast<uint32_t>(j * n + i), n32 = static_cast<uint32_t>(n);
      m.triangles.insert(m.triangles.end(), {v, v + 1, v + n32, v + 1, v + n32 + 1, v + n32});
    }
  }
  return m;
}

struct Job {
  std::string job_id;
  std::string source;
  MeshData mesh;
  dtgrasp_msg_PlanParams params{};
  int64_t stamp_us = 0;
};

Job MakeJob(std::string job_id, MeshData mesh) {
  Job job;
  job.job_id = std::move(job_id);
  job.source = "procedural/" + job.job_id + ".ply";
  job.mesh = std::move(mesh);
  job.params.leaves = dtgrasp_msg_DEFAULT_LEAVES;
  job.params.mode = dtgrasp_msg_PLAN_SINGLE_LEVEL;
  job.params.single_level = 3;
  job.params.quality_threshold = dtgrasp_msg_DEFAULT_QUALITY_THRESHOLD;
  job.params.top_k = dtgrasp_msg_DEFAULT_TOP_K;
  job.params.friction_mu = dtgrasp_msg_DEFAULT_FRICTION_MU;
  job.params.seed = 0x0123456789abcdefULL;
  job.stamp_us = 1'700'000'000'123'456;
  return job;
}

// The sample borrows the job's vectors: valid while `job` lives, never sample_free'd.
dtgrasp_msg_JobRequest ToSample(const Job& job) {
  dtgrasp_msg_JobRequest r{};
  SetString(r.job_id, job.job_id, "job_id");
  SetString(r.source, job.source, "source");
  r.mesh.vertices = Borrow<dds_sequence_double>(job.mesh.vertices);
  r.mesh.triangles = Borrow<dds_sequence_unsigned_long>(job.mesh.triangles);
  r.params = job.params;
  r.stamp_us = job.stamp_us;
  return r;
}

void ExpectEqual(const Job& job, const dtgrasp_msg_JobRequest& r) {
  EXPECT_EQ(GetString(r.job_id), job.job_id);
  EXPECT_EQ(GetString(r.source), job.source);
  // Whole-vector compares first: one line on failure, not a million.
  EXPECT_TRUE(ToVector(r.mesh.vertices) == job.mesh.vertices)
      << "vertices differ: " << r.mesh.vertices._length << " received, "
      << job.mesh.vertices.size() << " sent";
  EXPECT_TRUE(ToVector(r.mesh.triangles) == job.mesh.triangles)
      << "triangles differ: " << r.mesh.triangles._length << " received, "
      << job.mesh.triangles.size() << " sent";
  EXPECT_EQ(r.params.leaves, job.params.leaves);
  EXPECT_EQ(r.params.mode, job.params.mode);
  EXPECT_EQ(r.params.single_level, job.params.single_level);
  EXPECT_EQ(r.params.quality_threshold, job.params.quality_threshold);
  EXPECT_EQ(r.params.top_k, job.params.top_k);
  EXPECT_EQ(r.params.friction_mu, job.params.friction_mu);
  EXPECT_EQ(r.params.seed, job.params.seed);
  EXPECT_EQ(r.stamp_us, job.stamp_us);
}

dtgrasp_msg_JobStatus MakeStatus(std::string_view job_id, dtgrasp_msg_JobState state,
                                 std::string_view message) {
  dtgrasp_msg_JobStatus s{};
  SetString(s.job_id, job_id, "job_id");
  s.state = state;
  s.level = 2;
  s.level_count = 6;
  s.candidates_generated = 1234;
  s.candidates_simulated = 567;
  s.grasps_stable = 89;
  s.best_quality = 0.1875;
  SetString(s.message, message, "message");
  s.stamp_us = 1'700'000'000'654'321;
  return s;
}

void ExpectEqual(const dtgrasp_msg_JobStatus& a, const dtgrasp_msg_JobStatus& b) {
  EXPECT_EQ(GetString(a.job_id), GetString(b.job_id));
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.level, b.level);
  EXPECT_EQ(a.level_count, b.level_count);
  EXPECT_EQ(a.candidates_generated, b.candidates_generated);
  EXPECT_EQ(a.candidates_simulated, b.candidates_simulated);
  EXPECT_EQ(a.grasps_stable, b.grasps_stable);
  EXPECT_EQ(a.best_quality, b.best_quality);
  EXPECT_EQ(GetString(a.message), GetString(b.message));
  EXPECT_EQ(a.stamp_us, b.stamp_us);
}

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

class DdsRoundTripTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::cout << "[ info     ] network interfaces: " << Interfaces() << "\n";
  }
  void SetUp() override {
    ASSERT_NO_FATAL_FAILURE(AssertLoopbackConfiguration());
    domain_ = NextDomain();
    participant_ = std::make_unique<Participant>(domain_);
  }
  void TearDown() override { participant_.reset(); }

  // A job id unique to this process, so that a sample from another run is recognised.
  std::string JobId(std::string_view name) const {
    return std::string(name) + "-" + std::to_string(::getpid());
  }

  dds_domainid_t domain_ = 0;
  std::unique_ptr<Participant> participant_;
};

TEST_F(DdsRoundTripTest, CubeJobRequestRoundTripsThroughALoan) {
  Topic<dtgrasp_msg_JobRequest> topic(*participant_, dtgrasp_msg_JobRequest_desc,
                                      dtgrasp_msg_JOB_REQUEST_TOPIC);
  Writer<dtgrasp_msg_JobRequest> writer(*participant_, topic, qos::Jobs());
  Reader<dtgrasp_msg_JobRequest> reader(*participant_, topic, qos::Jobs());
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));
  ASSERT_TRUE(reader.WaitForWriters(1, kTimeout));

  const Job job = MakeJob(JobId("cube"), Cube(0.1));
  ASSERT_EQ(job.mesh.triangles.size(), 36u);
  writer.Write(ToSample(job));

  ASSERT_TRUE(reader.WaitForData(kTimeout));
  Loan<dtgrasp_msg_JobRequest> loan = reader.Take();
  ASSERT_EQ(loan.size(), 1u);
  ASSERT_TRUE(loan.info(0).valid_data);
  ExpectEqual(job, loan[0]);
  loan.Release();
  EXPECT_TRUE(loan.empty());
  EXPECT_TRUE(reader.Take().empty());  // taken: nothing left
}

TEST_F(DdsRoundTripTest, LargeMeshJobRequestRoundTripsFragmented) {
  Topic<dtgrasp_msg_JobRequest> topic(*participant_, dtgrasp_msg_JobRequest_desc,
                                      dtgrasp_msg_JOB_REQUEST_TOPIC);
  Writer<dtgrasp_msg_JobRequest> writer(*participant_, topic, qos::Jobs());
  Reader<dtgrasp_msg_JobRequest> reader(*participant_, topic, qos::Jobs());
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));

  // 448^2 = 200 704 vertices, 399 618 triangles: about 9.6 MB, ~150 fragments.
  const Job job = MakeJob(JobId("heightfield"), HeightField(448));
  const double megabytes =
      (job.mesh.vertices.size() * sizeof(double) + job.mesh.triangles.size() * sizeof(uint32_t)) /
      1e6;

  Sample<dtgrasp_msg_JobRequest> sample(dtgrasp_msg_JobRequest_desc);
  dds_sample_info_t info;
  // Twice: the first includes Cyclone's warm-up (buffer growth); the second is the
  // steady state. The same Sample is reused, its buffers replaced.
  for (int round = 1; round <= 2; ++round) {
    const auto start = Clock::now();
    writer.Write(ToSample(job));
    const auto written = Clock::now();
    ASSERT_TRUE(reader.WaitForData(kTimeout));
    ASSERT_TRUE(reader.TakeOne(&sample, &info));
    const auto received = Clock::now();
    ASSERT_TRUE(info.valid_data);
    ExpectEqual(job, sample.get());
    std::cout << "[ info     ] round " << round << ": " << job.mesh.vertices.size() / 3
              << " vertices, " << job.mesh.triangles.size() / 3 << " triangles, " << megabytes
              << " MB: write " << Ms(written - start) << " ms, write to take "
              << Ms(received - start) << " ms\n";
    RecordProperty("round_trip_ms_" + std::to_string(round),
                   std::to_string(Ms(received - start)));
  }
  EXPECT_FALSE(reader.TakeOne(&sample, &info));
}

TEST_F(DdsRoundTripTest, JobStatusReachesALateJoiningReader) {
  Topic<dtgrasp_msg_JobStatus> topic(*participant_, dtgrasp_msg_JobStatus_desc,
                                     dtgrasp_msg_JOB_STATUS_TOPIC);
  Writer<dtgrasp_msg_JobStatus> writer(*participant_, topic, qos::Status());
  const std::string a = JobId("a"), b = JobId("b");
  // Two states of job a (keep-last 1: only the second survives), one of job b; all
  // written before any reader exists.
  writer.Write(MakeStatus(a, dtgrasp_msg_JOB_QUEUED, "queued"));
  const dtgrasp_msg_JobStatus a_latest = MakeStatus(a, dtgrasp_msg_JOB_SIMULATING, "level 2 of 6");
  writer.Write(a_latest);
  const dtgrasp_msg_JobStatus b_latest =
      MakeStatus(b, dtgrasp_msg_JOB_FAILED, "JobRequest.params.leaves = 0 is out of range [1, 64]");
  writer.Write(b_latest);

  Reader<dtgrasp_msg_JobStatus> reader(*participant_, topic, qos::Status());
  std::map<std::string, dtgrasp_msg_JobStatus> latest;
  const auto deadline = Clock::now() + kTimeout;
  while (latest.size() < 2 && reader.WaitForData(deadline - Clock::now())) {
    const Loan<dtgrasp_msg_JobStatus> loan = reader.Take();
    for (std::size_t i = 0; i < loan.size(); ++i) {
      ASSERT_TRUE(loan.info(i).valid_data);
      const std::string id(GetString(loan[i].job_id));
      EXPECT_FALSE(latest.contains(id)) << "more than the latest state of " << id;
      latest[id] = loan[i];
    }
  }
  ASSERT_EQ(latest.size(), 2u);
  ExpectEqual(latest.at(a), a_latest);
  ExpectEqual(latest.at(b), b_latest);
}

TEST_F(DdsRoundTripTest, WaitsTimeOutWithNobodyOnTheOtherSide) {
  Topic<dtgrasp_msg_JobStatus> topic(*participant_, dtgrasp_msg_JobStatus_desc,
                                     dtgrasp_msg_JOB_STATUS_TOPIC);
  {
    Reader<dtgrasp_msg_JobStatus> reader(*participant_, topic, qos::Status());
    uint32_t mask_before = 0, mask_after = 0;
    ASSERT_EQ(dds_get_status_mask(reader.handle(), &mask_before), DDS_RETCODE_OK);
    const auto start = Clock::now();
    EXPECT_FALSE(reader.WaitForWriters(1, 100ms));
    ASSERT_EQ(dds_get_status_mask(reader.handle(), &mask_after), DDS_RETCODE_OK);
    EXPECT_EQ(mask_after, mask_before) << "WaitForWriters left the status mask changed";
    EXPECT_FALSE(reader.WaitForData(100ms));
    EXPECT_GE(Clock::now() - start, 200ms);
    EXPECT_TRUE(reader.Take().empty());
  }
  Writer<dtgrasp_msg_JobStatus> writer(*participant_, topic, qos::Status());
  EXPECT_FALSE(writer.WaitForReaders(1, 100ms));
  EXPECT_EQ(writer.MatchedReaders(), 0u);
}

TEST_F(DdsRoundTripTest, CyclonesRefusalIsADdsErrorNamingTheCall) {
  try {
    Topic<dtgrasp_msg_JobStatus> topic(*participant_, dtgrasp_msg_JobStatus_desc,
                                       "not a valid topic name*");
    FAIL() << "no exception";
  } catch (const DdsError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("dds_create_topic(not a valid topic name*)"), std::string::npos) << what;
    EXPECT_NE(what.find("Bad Parameter (dds_return_t -3)"), std::string::npos) << what;
    EXPECT_EQ(e.code(), DDS_RETCODE_BAD_PARAMETER);
  }
}

TEST(SequenceTest, OverlongBoundedStringIsRejectedNamingTheField) {
  dtgrasp_msg_JobRequest r{};
  try {
    SetString(r.job_id, std::string(65, 'x'), "job_id");
    FAIL() << "no exception";
  } catch (const std::length_error& e) {
    EXPECT_STREQ(e.what(), "job_id: 65 characters, at most 64");
  }
  SetString(r.job_id, std::string(64, 'y'), "job_id");
  EXPECT_EQ(GetString(r.job_id), std::string(64, 'y'));
}

}  // namespace
}  // namespace dtgrasp::transport
