#include "service.h"

#include <pthread.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <vector>
#include <iostream>
#include <sstream>

namespace dtgrasp::service {

namespace {

sigset_t StopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

}  // namespace

StopSignal::StopSignal() {
  const sigset_t set = StopSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  thread_ = std::thread([this] { Wait(); });
}

StopSignal::~StopSignal() {
  closing_ = true;
  // Wake the waiting thread with a signal it waits for; it sees closing_ and ends.
  pthread_kill(thread_.native_handle(), SIGTERM);
  thread_.join();
}

void StopSignal::Wait() {
  const sigset_t set = StopSignals();
  for (;;) {
    int sig = 0;
    if (sigwait(&set, &sig) != 0) continue;
    if (closing_) return;
    signal_ = sig;
    requested_ = true;
    if (transport::GuardCondition* guard = guard_.load()) guard->Trigger();
  }
}

void StopSignal::Attach(transport::GuardCondition* guard) {
  guard_ = guard;
  if (guard != nullptr && requested_) guard->Trigger();
}

std::string UseLoopbackConfigUnlessSet() {
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr && *uri != '\0') return uri;
  std::vector<std::filesystem::path> folders;
  if (const char* dir = std::getenv("DTGRASP_CONFIG_DIR"); dir != nullptr && *dir != '\0') {
    folders.emplace_back(dir);
  } else {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) folders.push_back((exe.parent_path() / DTGRASP_CONFIG_RELATIVE_TO_EXECUTABLE).lexically_normal());
    folders.emplace_back(DTGRASP_CONFIG_SOURCE_DIR);
  }
  std::string looked;
  for (const std::filesystem::path& folder : folders) {
    const std::filesystem::path file = folder / "cyclonedds-local.xml";
    std::error_code ec;
    if (std::filesystem::is_regular_file(file, ec)) {
      const std::string uri = "file://" + std::filesystem::absolute(file).string();
      setenv("CYCLONEDDS_URI", uri.c_str(), 1);
      return uri;
    }
    looked += (looked.empty() ? "" : ", ") + file.string();
  }
  throw std::runtime_error("CYCLONEDDS_URI is not set and the loopback configuration is not found (looked for " +
                           looked + "): set CYCLONEDDS_URI or DTGRASP_CONFIG_DIR");
}

Loop::Loop(std::string_view service, StopSignal& stop, int domain)
    : service_(service),
      stop_(stop),
      uri_(UseLoopbackConfigUnlessSet()),
      participant_(domain < 0 ? DDS_DOMAIN_DEFAULT : static_cast<dds_domainid_t>(domain)),
      guard_(participant_),
      waitset_(participant_) {
  waitset_.Attach(guard_);
  stop_.Attach(&guard_);
}

Loop::~Loop() {
  stop_.Attach(nullptr);
  if (stop_.requested()) Log(service_, "", "stopping on signal " + std::to_string(stop_.signal()));
}

void Loop::Started(const std::string& what) { Log(service_, "", "started (" + uri_ + ")" + what); }

bool Loop::Wait(std::chrono::nanoseconds timeout) {
  if (stop_.requested()) return false;
  waitset_.Wait(timeout);
  return !stop_.requested();
}

std::int64_t NowMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void Log(std::string_view service, std::string_view job, std::string_view message) {
  const std::int64_t us = NowMicros();
  const std::time_t seconds = static_cast<std::time_t>(us / 1000000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char stamp[64];
  std::snprintf(stamp, sizeof stamp, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900, utc.tm_mon + 1,
                utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec, static_cast<int>(us / 1000 % 1000));
  std::ostringstream line;
  line << stamp << " " << service;
  if (!job.empty()) line << " job=" << job;
  line << " " << message << "\n";
  std::cerr << line.str() << std::flush;
}

int Run(std::string_view service, const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    Log(service, "", std::string("error: ") + e.what());
    return 1;
  }
}

}  // namespace dtgrasp::service
