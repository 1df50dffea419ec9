#include "service.h"

#include <netdb.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <pthread.h>
#include <signal.h>
#include <sys/socket.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <algorithm>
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

std::vector<std::string> ResolveIPv4(const std::string& host) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* list = nullptr;
  std::vector<std::string> addresses;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &list) != 0) return addresses;
  for (const addrinfo* a = list; a != nullptr; a = a->ai_next) {
    char text[INET_ADDRSTRLEN] = {};
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ai_addr);
    if (inet_ntop(AF_INET, &in->sin_addr, text, sizeof text) == nullptr) continue;
    if (std::find(addresses.begin(), addresses.end(), text) == addresses.end()) addresses.emplace_back(text);
  }
  freeaddrinfo(list);
  return addresses;
}

std::string WithPeersResolved(const std::string& uri, const std::string& names, const Resolver& resolve,
                              std::vector<std::string>* unresolved) {
  std::vector<std::string> peers;
  std::size_t start = 0;
  while (start <= names.size()) {
    std::size_t end = names.find(',', start);
    if (end == std::string::npos) end = names.size();
    std::string name = names.substr(start, end - start);
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    start = end + 1;
    if (name.empty()) continue;
    const std::vector<std::string> addresses = resolve(name);
    if (addresses.empty() && unresolved != nullptr) unresolved->push_back(name);
    for (const std::string& a : addresses) {
      if (std::find(peers.begin(), peers.end(), a) == peers.end()) peers.push_back(a);
    }
  }
  if (peers.empty()) return uri;
  std::string fragment = "<Discovery><Peers>";
  for (const std::string& a : peers) fragment += "<Peer Address=\"" + a + "\"/>";
  fragment += "</Peers></Discovery>";
  return uri.empty() ? fragment : uri + "," + fragment;
}

std::string ConfigureDds(std::string_view process) {
  // Once per process: a second participant must not add the same peers again.
  static const std::string configured = [process] {
    const std::string uri = UseLoopbackConfigUnlessSet();
    const char* names = std::getenv("DTGRASP_DDS_PEER_HOSTS");
    if (names == nullptr || *names == '\0') return uri;
    std::vector<std::string> unresolved;
    const std::string resolved = WithPeersResolved(uri, names, ResolveIPv4, &unresolved);
    for (const std::string& name : unresolved) {
      Log(process, "", "DTGRASP_DDS_PEER_HOSTS: " + name + " resolves to no IPv4 address now; not a peer");
    }
    setenv("CYCLONEDDS_URI", resolved.c_str(), 1);
    return resolved;
  }();
  return configured;
}

Loop::Loop(std::string_view service, StopSignal& stop, int domain)
    : service_(service),
      stop_(stop),
      uri_(ConfigureDds(service)),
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
