// pipeline_bench: what the distributed pipeline costs and gains, measured side by side in
// one run on this machine (issue: DDS overhead <= 5 %, two workers >= 1.8 x one).
//   1. Candidates simulated per second: planner::Plan in this process (one thread) and
//      the pipeline with one and with two sim workers, and with one worker on two
//      threads (--threads 2), on the same jobs: three systems side by side, the jobs
//      taking turns over --repeats rounds (3), medians of each round's ratios.
//   2. The time to ship a 400k-triangle mesh to two reader processes.
//   3. A job's end-to-end latency for the mug (submit -> GraspSet), decomposition cold
//      and from the cache.
// Runs the services from the build tree on the loopback configuration (run it through
// scripts/with-loopback-dds). Usage: pipeline_bench [--quick (the mug, one round)] [--repeats N]
//   (internally also: pipeline_bench --receive JOB_ID DOMAIN, a reader process of 2.)

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "math/statistics.h"
#include "objects/procedural.h"
#include "planner/planner.h"
#include "sim/sim.h"
#include "superquadric/decomposition.h"
#include "pipeline.h"

namespace dtgrasp::testing {
namespace {

using math::Median;

double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

planner::PlannerConfig BenchConfig(double spacing) {
  planner::PlannerConfig c = messages::ToPlannerConfig(messages::DefaultPlanParams());
  c.mode = planner::Mode::kFull;
  c.candidates.spacing = spacing;
  c.compute_volume = false;  // ranking-time qhull would blur the simulation rate
  c.top = 5;
  return c;
}

// Simulations per second of the pipeline on `job`: simulated over the simulation phase
// as the candidates service reports it on rt/dtgrasp/rounds (from the first report, made
// when round 1 is dispatched, to the one saying the plan is complete; both stamped by
// the service), so decomposition and ranking are left out as they are in Plan's rounds.
double PipelineRate(Client& client, transport::Reader<dtgrasp_msg_PlanRounds>& rounds, const messages::Job& job,
                    std::size_t* simulated) {
  client.Submit(job);
  std::int64_t first_us = 0, last_us = 0;
  while (last_us == 0) {
    if (!rounds.WaitForData(std::chrono::seconds(300))) break;
    for (auto loan = rounds.Take(8); !loan.empty(); loan = rounds.Take(8)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data || transport::GetString(loan[i].job_id) != job.job_id) continue;
        const messages::PlanRounds r = messages::DecodePlanRounds(loan[i]);
        if (first_us == 0) first_us = r.stamp_us;
        if (r.complete) last_us = r.stamp_us;
      }
    }
  }
  std::string failure;
  const auto set = client.Wait(job.job_id, &failure);
  if (!set || last_us == 0) {
    std::fprintf(stderr, "job %s failed: %s\n", job.job_id.c_str(), failure.c_str());
    return 0.0;
  }
  *simulated = set->stats.simulated;
  return static_cast<double>(set->stats.simulated) / ((last_us - first_us) / 1e6);
}

// The services on `domain` (workers to be added) and what PipelineRate needs to follow
// a job: a client and a reader of the rounds.
struct Pipeline {
  Pipeline(int domain, const TempDir& dir)
      : system(domain, dir),
        client(domain),
        participant(domain),
        topics(participant),
        rounds(participant, topics.rounds, transport::qos::State()) {}
  /// PipelineRate of `job`, a second after the workers were added (joined before it starts).
  double Rate(const messages::Job& job, std::size_t* simulated) {
    std::this_thread::sleep_for(1s);
    return PipelineRate(client, rounds, job, simulated);
  }
  System system;
  Client client;
  transport::Participant participant;
  service::Topics topics;
  transport::Reader<dtgrasp_msg_PlanRounds> rounds;
};

int Receive(const std::string& id, int domain) {
  service::UseLoopbackConfigUnlessSet();
  transport::Participant participant(domain);
  service::Topics topics(participant);
  transport::Reader<dtgrasp_msg_JobRequest> reader(participant, topics.job_request, transport::qos::Jobs());
  std::printf("ready\n");
  std::fflush(stdout);
  for (;;) {
    reader.WaitForData(std::chrono::seconds(60));
    auto loan = reader.Take(1);
    if (loan.empty()) return 1;
    if (!loan.info(0).valid_data || transport::GetString(loan[0].job_id) != id) continue;
    const double ms = (service::NowMicros() - loan[0].stamp_us) / 1000.0;
    std::printf("received %u triangles in %.1f ms\n", loan[0].mesh.triangles._length / 3, ms);
    return 0;
  }
}

int Bench(bool quick, int repeats) {
  service::UseLoopbackConfigUnlessSet();
  const int domain = TestDomain();
  TempDir dir;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::printf("pipeline_bench (domain %d, %u hardware threads)\n", domain, std::thread::hardware_concurrency());

  // 1. Simulation rate. Three systems at once, on domains of their own (an idle one
  // waits on its waitsets): one worker, two workers, one worker on two threads. Each
  // round of the bench runs the job in process and on each system in turn, so that
  // the machine's load at the time weighs on all of them alike; the ratios are each
  // round's, and the table gives their medians.
  const double spacing = quick ? 0.02 : 0.012;
  const int rounds = quick ? 1 : repeats;
  const std::vector<std::string> objects = quick ? std::vector<std::string>{"mug"}
                                                 : std::vector<std::string>{"mug", "l_bracket", "cylinder"};
  const auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
  std::printf("\n1. candidates simulated per second (mode full, spacing %.3f m, no volumes; medians of %d rounds,\n"
              "   each running the job in process and on the three systems in turn)\n",
              spacing, rounds);
  std::printf("%-10s %9s %10s %10s %10s %10s %9s %9s %9s\n", "object", "sims", "plan 1 thr", "1 worker", "2 workers",
              "1w 2 thr", "1w/plan", "2w/1w", "1w2t/1w");
  double sum_overhead = 0.0, sum_scale = 0.0, sum_threads = 0.0;
  {
    TempDir dirs[3];
    Pipeline one(domain, dirs[0]), two(domain + 1, dirs[1]), threaded(domain + 2, dirs[2]);
    one.system.AddWorker("w1");
    two.system.AddWorker("w1");
    two.system.AddWorker("w2");
    threaded.system.AddWorker("t2", threaded.system.prefix(), {"--threads", "2"});
    for (const std::string& object : objects) {
      const geometry::TriangleMesh mesh = objects::MakeObject(object);
      planner::PlannerConfig c = BenchConfig(spacing);
      const sim::SimModel model(hand, mesh);
      const superquadric::DecompositionTree tree = superquadric::DecomposeMesh(mesh, c.decomposition);
      std::vector<double> plan_rate, rate_one, rate_two, rate_threaded, overhead, scale, threads;
      std::size_t sims = 0;
      for (int r = 0; r < rounds; ++r) {
        c.threads = 1;
        const planner::PlanResult plan = planner::Plan(model, tree, c);
        double plan_seconds = 0.0;
        for (const planner::LevelStats& l : plan.stats.levels) plan_seconds += l.seconds;
        plan_rate.push_back(plan.stats.simulated / plan_seconds);
        c.threads = 0;
        const std::string tag = object + "-" + std::to_string(r);
        rate_one.push_back(one.Rate(MakeJob(tag + "-1w", mesh, "bench", c), &sims));
        rate_two.push_back(two.Rate(MakeJob(tag + "-2w", mesh, "bench", c), &sims));
        rate_threaded.push_back(threaded.Rate(MakeJob(tag + "-t2", mesh, "bench", c), &sims));
        overhead.push_back(rate_one.back() / plan_rate.back());
        scale.push_back(rate_two.back() / rate_one.back());
        threads.push_back(rate_threaded.back() / rate_one.back());
      }
      sum_overhead += Median(overhead);
      sum_scale += Median(scale);
      sum_threads += Median(threads);
      std::printf("%-10s %9zu %10.0f %10.0f %10.0f %10.0f %9.3f %9.3f %9.3f", object.c_str(), sims, Median(plan_rate),
                  Median(rate_one), Median(rate_two), Median(rate_threaded), Median(overhead), Median(scale),
                  Median(threads));
      if (rounds > 1) std::printf("   2w/1w %.3f-%.3f", *std::min_element(scale.begin(), scale.end()),
                                  *std::max_element(scale.begin(), scale.end()));
      std::printf("\n");
    }
  }
  std::printf("mean: 1 worker / plan %.3f (DDS overhead %.1f %%), 2 workers / 1 worker %.3f, "
              "1 worker with 2 threads / 1 worker %.3f\n",
              sum_overhead / objects.size(), 100.0 * (1.0 - sum_overhead / objects.size()),
              sum_scale / objects.size(), sum_threads / objects.size());

  // 2. Shipping a 400k-triangle mesh to two reader processes (no services).
  {
    const geometry::TriangleMesh big = objects::MakeGeodesicSphere(0.1, quick ? 60 : 142);
    std::printf("\n2. a JobRequest of %zu triangles (%.1f MB) to 2 reader processes\n", big.triangles.size(),
                (big.vertices.size() * 24.0 + big.triangles.size() * 12.0) / 1e6);
    const int ship_domain = (domain + 100) % 230;
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    std::vector<std::unique_ptr<Process>> readers;
    for (int r = 0; r < 2; ++r) {
      readers.push_back(std::make_unique<Process>(
          std::vector<std::string>{self, "--receive", "big", std::to_string(ship_domain)},
          dir / ("reader" + std::to_string(r) + ".log")));
    }
    transport::Participant participant(ship_domain);
    service::Topics topics(participant);
    transport::Writer<dtgrasp_msg_JobRequest> writer(participant, topics.job_request, transport::qos::Jobs());
    writer.WaitForReaders(2, 30s);
    const messages::JobRequestOut out(MakeJob("big", big, "bench", BenchConfig(0.0254)));
    const auto t0 = Clock::now();
    dtgrasp_msg_JobRequest sample = out.sample();
    sample.stamp_us = service::NowMicros();
    writer.Write(sample);
    for (auto& r : readers) r->WaitExit(60s);
    std::printf("write returned after %.1f ms; ", 1000.0 * Since(t0));
    for (auto& r : readers) {
      std::string log = r->LogText();
      const auto at = log.find("received");
      std::printf("%s", at == std::string::npos ? "reader got nothing; " : log.substr(at).c_str());
    }
  }

  // 3. End-to-end latency of the mug, default greedy plan with volumes, two workers.
  {
    std::printf("\n3. end-to-end latency, mug, default plan (greedy, volumes), 2 workers\n");
    TempDir cache;
    System system(domain, dir, {}, cache.path().string());
    Client client(domain);
    system.AddWorker("w1");
    system.AddWorker("w2");
    std::this_thread::sleep_for(1s);
    const geometry::TriangleMesh mug = objects::MakeObject("mug");
    const planner::PlannerConfig c = messages::ToPlannerConfig(messages::DefaultPlanParams());
    for (const char* run : {"cold", "cached"}) {
      const auto t0 = Clock::now();
      client.Submit(MakeJob(std::string("mug-") + run, mug, "bench", c));
      std::string failure;
      const auto set = client.Wait(std::string("mug-") + run, &failure);
      std::printf("%-7s %.3f s (%s)\n", run, Since(t0),
                  set ? (std::to_string(set->stats.simulated) + " simulated").c_str() : failure.c_str());
    }
    const sim::SimModel model(hand, mug);
    const auto t0 = Clock::now();
    const superquadric::DecompositionTree tree = superquadric::DecomposeMesh(mug, c.decomposition);
    planner::PlannerConfig pc = c;
    pc.threads = 2;
    planner::Plan(model, tree, pc);
    std::printf("in-process (decompose + plan, 2 threads): %.3f s\n", Since(t0));
  }
  return 0;
}

}  // namespace
}  // namespace dtgrasp::testing

int main(int argc, char** argv) {
  if (argc == 4 && std::strcmp(argv[1], "--receive") == 0) return dtgrasp::testing::Receive(argv[2], std::atoi(argv[3]));
  bool quick = false;
  int repeats = 3;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      quick = true;
    } else if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc && std::atoi(argv[i + 1]) >= 1) {
      repeats = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: pipeline_bench [--quick] [--repeats N (>= 1, default 3)]\n");
      return 2;
    }
  }
  return dtgrasp::testing::Bench(quick, repeats);
}
