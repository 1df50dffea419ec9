// The deployment files, checked without a container engine and without DDS:
// compose.yaml (every command names an installed binary and options that binary has,
// every mounted file is in the repository, CYCLONEDDS_URI names a mounted file, the
// sim workers scale, the Cyclone peers are the services and the client finds every
// worker), tests/compose/compose.test.yaml (only the network internal and a client),
// docker/Dockerfile (its runtime stage installs no -dev package and every library the
// binaries link) and the Cyclone configurations (well-formed; the compose and network
// ones use one interface that is not lo and no multicast).

#include <stdio.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "fixture/fixture.h"

namespace dtgrasp {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = DTGRASP_SOURCE_DIR;
const fs::path kBinary = DTGRASP_BINARY_DIR;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs a shell command; its stdout, and its exit code in `code`.
std::string Output(const std::string& command, int* code = nullptr) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    if (code) *code = -1;
    return out;
  }
  std::array<char, 4096> buffer{};
  for (std::size_t n; (n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0;) out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  if (code) *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

std::string Quoted(const std::string& s) { return "'" + s + "'"; }

// The binaries `cmake --install` puts in bin/, and where each is in the build tree.
const std::map<std::string, fs::path>& BuildTreeBinaries() {
  static const std::map<std::string, fs::path> binaries = [] {
    std::map<std::string, fs::path> out = {{"dtgrasp", kBinary / "services" / "cli" / "dtgrasp"}};
    for (const std::string service : {"decomposer", "candidates", "sim-worker", "ranker"}) {
      out["dtgrasp-" + service] = kBinary / "services" / service / ("dtgrasp-" + service);
    }
    return out;
  }();
  return binaries;
}

// `binary [subcommand] --help`, once each.
const std::string& Help(const std::string& binary, const std::string& subcommand = "") {
  static std::map<std::string, std::string> cache;
  const std::string key = binary + " " + subcommand;
  auto it = cache.find(key);
  if (it == cache.end()) {
    std::string command = Quoted(BuildTreeBinaries().at(binary).string());
    if (!subcommand.empty()) {
      command += ' ';
      command += Quoted(subcommand);
    }
    command += " --help 2>&1";
    int code = 0;
    std::string out = Output(command, &code);
    EXPECT_EQ(code, 0) << command << ":\n" << out;
    it = cache.emplace(key, std::move(out)).first;
  }
  return it->second;
}

bool HelpHasOption(const std::string& help, const std::string& option) {
  const std::regex re("(^|[\\s,])" + option + "([\\s=,]|$)");
  return std::regex_search(help, re);
}

bool HelpHasSubcommand(const std::string& help, const std::string& subcommand) {
  const auto at = help.find("\nSubcommands:");
  if (at == std::string::npos) return false;
  const std::regex re("\\n  " + subcommand + "\\s");
  return std::regex_search(help.substr(at), re);
}

// YAML merge keys (<<: *anchor), which yaml-cpp 0.7 does not apply: the keys of the
// merged map(s) that the node does not set itself.
YAML::Node Merged(const YAML::Node& node) {
  if (!node.IsMap() || !node["<<"]) return node;
  YAML::Node out(YAML::NodeType::Map);
  const YAML::Node merge = node["<<"];
  std::vector<YAML::Node> sources;
  if (merge.IsSequence()) {
    for (const YAML::Node& m : merge) sources.push_back(Merged(m));
  } else {
    sources.push_back(Merged(merge));
  }
  for (const YAML::Node& source : sources) {
    for (const auto& kv : source) {
      if (!out[kv.first.as<std::string>()]) out[kv.first.as<std::string>()] = kv.second;
    }
  }
  for (const auto& kv : node) {
    if (kv.first.as<std::string>() != "<<") out[kv.first.as<std::string>()] = kv.second;
  }
  return out;
}

const YAML::Node& Compose() {
  static const YAML::Node compose = YAML::LoadFile((kSource / "compose.yaml").string());
  return compose;
}

std::map<std::string, YAML::Node> Services() {
  std::map<std::string, YAML::Node> out;
  for (const auto& kv : Compose()["services"]) out[kv.first.as<std::string>()] = Merged(kv.second);
  return out;
}

struct Mount {
  std::string type, source, target;
};

// A service's volumes, long or short syntax.
std::vector<Mount> Mounts(const YAML::Node& service) {
  std::vector<Mount> out;
  for (const YAML::Node& v : service["volumes"]) {
    if (v.IsScalar()) {
      const std::string s = v.as<std::string>();
      const auto colon = s.find(':');
      const std::string source = s.substr(0, colon);
      std::string target = colon == std::string::npos ? s : s.substr(colon + 1);
      target = target.substr(0, target.find(':'));
      const bool bind = source.rfind("./", 0) == 0 || source.rfind("/", 0) == 0 || source.rfind("../", 0) == 0;
      out.push_back({bind ? "bind" : "volume", source, target});
    } else {
      out.push_back({v["type"].as<std::string>(), v["source"].as<std::string>(""), v["target"].as<std::string>()});
    }
  }
  return out;
}

std::string WithoutCommentsOf(const std::string& xml) {
  return std::regex_replace(xml, std::regex(R"(<!--[\s\S]*?-->)"), "");
}

std::map<std::string, std::string> Environment(const YAML::Node& service) {
  std::map<std::string, std::string> out;
  const YAML::Node env = service["environment"];
  if (env.IsMap()) {
    for (const auto& kv : env) out[kv.first.as<std::string>()] = kv.second.as<std::string>("");
  } else if (env.IsSequence()) {
    for (const YAML::Node& e : env) {
      const std::string s = e.as<std::string>();
      const auto eq = s.find('=');
      out[s.substr(0, eq)] = eq == std::string::npos ? "" : s.substr(eq + 1);
    }
  }
  return out;
}

TEST(ComposeTest, HasOneServicePerProcessAndAClient) {
  const auto services = Services();
  for (const char* name : {"decomposer", "candidates", "sim-worker", "ranker", "client"}) {
    EXPECT_TRUE(services.count(name)) << name;
  }
  ASSERT_TRUE(services.count("client"));
  const YAML::Node profiles = services.at("client")["profiles"];
  ASSERT_TRUE(profiles.IsSequence()) << "the client runs on demand only (profiles: [client])";
  for (const auto& [name, service] : services) {
    EXPECT_TRUE(service["build"] && service["build"]["dockerfile"]) << name;
    if (service["build"]) {
      EXPECT_EQ(service["build"]["dockerfile"].as<std::string>(""), "docker/Dockerfile") << name;
    }
    if (name != "client") {
      const std::string restart = service["restart"].as<std::string>("");
      EXPECT_TRUE(restart == "unless-stopped" || restart == "on-failure" || restart == "always") << name;
    }
  }
}

TEST(ComposeTest, TheInstallRulesInstallEveryBinary) {
  const testing::TempDir dir;
  const fs::path prefix = dir / "prefix";
  int code = 0;
  const std::string out = Output(std::string(DTGRASP_CMAKE_COMMAND) + " --install " + Quoted(kBinary.string()) +
                                     " --prefix " + Quoted(prefix.string()) + " 2>&1",
                                 &code);
  ASSERT_EQ(code, 0) << out;
  for (const auto& [name, path] : BuildTreeBinaries()) EXPECT_TRUE(fs::exists(prefix / "bin" / name)) << name;
  EXPECT_TRUE(fs::exists(prefix / "share/dtgrasp/hands/barrett/barrett.yaml"));
  for (const char* c : {"cyclonedds-local.xml", "cyclonedds-compose.xml", "cyclonedds-network.xml"}) {
    EXPECT_TRUE(fs::exists(prefix / "share/dtgrasp/config" / c)) << c;
  }
}

TEST(ComposeTest, EveryCommandNamesAnInstalledBinaryAndItsOptions) {
  for (const auto& [name, service] : Services()) {
    SCOPED_TRACE(name);
    const YAML::Node command = service["command"];
    ASSERT_TRUE(command.IsSequence() && command.size() >= 1) << "command: [binary, options...]";
    std::vector<std::string> argv;
    for (const YAML::Node& a : command) argv.push_back(a.as<std::string>());
    ASSERT_TRUE(BuildTreeBinaries().count(argv[0])) << argv[0] << " is not one of the installed binaries";
    EXPECT_FALSE(service["entrypoint"]) << "the command names the binary";
    std::string subcommand;
    for (std::size_t i = 1; i < argv.size(); ++i) {
      const std::string& a = argv[i];
      if (a.rfind("-", 0) == 0) {
        const std::string option = a.substr(0, a.find('='));
        EXPECT_TRUE(HelpHasOption(Help(argv[0], subcommand), option))
            << argv[0] << (subcommand.empty() ? "" : " " + subcommand) << " has no option " << option << ":\n"
            << Help(argv[0], subcommand);
      } else if (argv[0] == "dtgrasp" && subcommand.empty() && argv[i - 1].rfind("-", 0) != 0) {
        subcommand = a;
        EXPECT_TRUE(HelpHasSubcommand(Help(argv[0]), subcommand)) << "dtgrasp has no subcommand " << subcommand;
      }
    }
  }
}

TEST(ComposeTest, MountedFilesAreInTheRepositoryAndCycloneUsesOneOfThem) {
  for (const auto& [name, service] : Services()) {
    SCOPED_TRACE(name);
    std::set<std::string> bound;
    for (const Mount& m : Mounts(service)) {
      if (m.type != "bind") continue;
      EXPECT_EQ(m.source.rfind("./", 0), 0u) << m.source << ": a path in the repository, relative to compose.yaml";
      const fs::path p = fs::weakly_canonical(kSource / m.source);
      EXPECT_EQ(p.lexically_relative(fs::weakly_canonical(kSource)).string().rfind("..", 0), std::string::npos)
          << m.source << " is outside the repository";
      EXPECT_TRUE(fs::is_regular_file(p)) << m.source << " does not exist";
      bound.insert(m.target);
    }
    const auto env = Environment(service);
    ASSERT_TRUE(env.count("CYCLONEDDS_URI")) << "no CYCLONEDDS_URI: Cyclone would use the installed loopback one";
    const std::string uri = env.at("CYCLONEDDS_URI");
    ASSERT_EQ(uri.rfind("file://", 0), 0u) << uri;
    EXPECT_TRUE(bound.count(uri.substr(7))) << uri << " is not a file mounted into the container";
  }
}

TEST(ComposeTest, SimWorkersScale) {
  const YAML::Node worker = Services().at("sim-worker");
  EXPECT_FALSE(worker["container_name"]) << "a fixed name allows one replica only";
  EXPECT_FALSE(worker["ports"]) << "fixed host ports allow one replica only";
  EXPECT_FALSE(worker["hostname"]);
  if (worker["networks"] && worker["networks"].IsMap()) {
    for (const auto& kv : worker["networks"]) EXPECT_FALSE(kv.second["ipv4_address"]) << "a fixed address";
  }
  EXPECT_FALSE(worker["network_mode"]);
  ASSERT_TRUE(worker["deploy"] && worker["deploy"]["replicas"]);
  // An integer, or ${DTGRASP_SIM_WORKERS:-N} (podman-compose 1.0.3 has no --scale).
  const std::string replicas = worker["deploy"]["replicas"].as<std::string>();
  std::smatch m;
  ASSERT_TRUE(std::regex_match(replicas, m, std::regex(R"((\d+)|\$\{DTGRASP_SIM_WORKERS:-(\d+)\})"))) << replicas;
  EXPECT_GE(std::stoi(m[1].matched ? m[1].str() : m[2].str()), 2);
  // Its worker id is the default (host name and pid), unique per container.
  for (const YAML::Node& a : worker["command"]) EXPECT_NE(a.as<std::string>(), "--id");
}

TEST(ComposeTest, TheRankerArchivesIntoANamedVolume) {
  const YAML::Node ranker = Services().at("ranker");
  std::string results;
  const YAML::Node command = ranker["command"];
  for (std::size_t i = 0; i + 1 < command.size(); ++i) {
    if (command[i].as<std::string>() == "--results") results = command[i + 1].as<std::string>();
  }
  ASSERT_FALSE(results.empty()) << "the ranker is given --results";
  bool mounted = false;
  for (const Mount& m : Mounts(ranker)) {
    if (m.type == "volume" && m.target == results) {
      mounted = true;
      EXPECT_TRUE(Compose()["volumes"][m.source]) << m.source << " is not a named volume";
    }
  }
  EXPECT_TRUE(mounted) << results << " is not a named volume";
}

// Cyclone's peers in the compose configuration are the three unscaled services, by
// name; nothing depends on fixed addresses (podman-compose 1.0.3 ignores them); the
// client adds every sim-worker replica's address (DTGRASP_DDS_PEER_HOSTS) to see them.
TEST(ComposeTest, TheCyclonePeersAreTheServicesAndTheClientFindsEveryWorker) {
  const std::string xml = WithoutCommentsOf(Read(kSource / "config/cyclonedds-compose.xml"));
  const std::regex peer(R"re(<Peer\s+Address="([^"]*)")re");
  const auto services = Services();
  std::set<std::string> peers;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), peer); it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1];
    peers.insert(name);
    ASSERT_TRUE(services.count(name)) << name << " is not a compose service";
  }
  EXPECT_EQ(peers, (std::set<std::string>{"decomposer", "candidates", "ranker"}));
  for (const auto& [name, service] : services) {
    SCOPED_TRACE(name);
    EXPECT_FALSE(service["network_mode"]) << "podman-compose 1.0.3 cannot combine it with the compose network";
    if (service["networks"].IsMap()) {
      for (const auto& kv : service["networks"]) EXPECT_FALSE(kv.second["ipv4_address"]) << "ignored by podman-compose";
    }
  }
  EXPECT_EQ(Environment(services.at("client"))["DTGRASP_DDS_PEER_HOSTS"], "sim-worker");
}

// The test override changes nothing a user runs: it only marks the network internal and
// adds a client of its own.
TEST(ComposeTest, TheTestOverrideOnlyMakesTheNetworkInternalAndAddsAClient) {
  const YAML::Node override_ = YAML::LoadFile((kSource / "tests/compose/compose.test.yaml").string());
  std::set<std::string> top;
  for (const auto& kv : override_) top.insert(kv.first.as<std::string>());
  EXPECT_EQ(top, (std::set<std::string>{"networks", "services"}));
  ASSERT_TRUE(override_["networks"]["dds"]);
  EXPECT_TRUE(override_["networks"]["dds"]["internal"].as<bool>());
  EXPECT_EQ(override_["networks"].size(), 1u);
  EXPECT_TRUE(Compose()["networks"]["dds"]) << "the override's network is compose.yaml's";
  ASSERT_EQ(override_["services"].size(), 1u);
  for (const auto& kv : override_["services"]) {
    const std::string name = kv.first.as<std::string>();
    EXPECT_FALSE(Compose()["services"][name]) << name << " overrides a service of compose.yaml";
    EXPECT_EQ(kv.second["image"].as<std::string>(""), Services().at("candidates")["image"].as<std::string>());
  }
}

// --- docker/Dockerfile ---

// The packages the last stage (the runtime) installs with apt-get.
std::vector<std::string> RuntimePackages() {
  std::string text = Read(kSource / "docker/Dockerfile");
  text = std::regex_replace(text, std::regex(R"(\\\n)"), " ");  // join continued lines
  const auto last_from = text.rfind("\nFROM ");
  EXPECT_NE(last_from, std::string::npos);
  const std::string runtime = text.substr(last_from);
  std::vector<std::string> packages;
  const std::regex install(R"(apt-get install([^&\n]*))");
  for (auto it = std::sregex_iterator(runtime.begin(), runtime.end(), install); it != std::sregex_iterator(); ++it) {
    std::istringstream words((*it)[1]);
    for (std::string w; words >> w;) {
      if (w.rfind("-", 0) != 0) packages.push_back(w);
    }
  }
  return packages;
}

TEST(DockerfileTest, TheRuntimeStageInstallsNoDevelopmentPackage) {
  const auto packages = RuntimePackages();
  ASSERT_FALSE(packages.empty());
  for (const std::string& p : packages) {
    const std::string name = p.substr(0, p.find(':'));  // without an :arch qualifier
    EXPECT_FALSE(name.size() > 4 && name.substr(name.size() - 4) == "-dev") << p;
  }
}

TEST(DockerfileTest, TheRuntimeStageInstallsEveryLibraryTheBinariesLink) {
  const auto packages = RuntimePackages();
  const std::set<std::string> installed(packages.begin(), packages.end());
  // Each binary's NEEDED libraries, where ldd finds them.
  std::map<std::string, std::set<std::string>> users;  // library file -> binaries
  for (const auto& [name, path] : BuildTreeBinaries()) {
    const std::string needed = Output("readelf -d " + Quoted(path.string()) + " | sed -n 's/.*(NEEDED).*\\[\\(.*\\)\\]/\\1/p'");
    const std::string ldd = Output("ldd " + Quoted(path.string()));
    std::istringstream libs(needed);
    for (std::string soname; libs >> soname;) {
      const std::regex where("\\s" + std::regex_replace(soname, std::regex(R"([.+])"), R"(\$&)") + R"( => (\S+))");
      std::smatch m;
      ASSERT_TRUE(std::regex_search(ldd, m, where)) << name << ": ldd does not resolve " << soname;
      users[m[1]].insert(name);
    }
  }
  ASSERT_FALSE(users.empty());
  // Their packages, in one dpkg -S: each file as ldd found it and by its real path (with
  // /usr merged, dpkg knows one of the two).
  std::string query = "dpkg -S";
  for (const auto& [lib, binaries] : users) {
    for (const std::string& file : {lib, fs::canonical(lib).string()}) {
      query += ' ';
      query += Quoted(file);
    }
  }
  std::map<std::string, std::string> owner;  // file -> package
  std::istringstream lines(Output(query + " 2>/dev/null"));
  for (std::string line; std::getline(lines, line);) {
    const auto sep = line.find(": ");
    if (sep == std::string::npos) continue;
    const std::string package = line.substr(0, sep);  // "name" or "name:arch"
    owner[line.substr(sep + 2)] = package.substr(0, package.find(':'));
  }
  for (const auto& [lib, binaries] : users) {
    const auto it = owner.count(lib) ? owner.find(lib) : owner.find(fs::canonical(lib).string());
    ASSERT_NE(it, owner.end()) << "no Debian package has " << lib;
    EXPECT_TRUE(installed.count(it->second)) << *binaries.begin() << " links " << lib << " from " << it->second
                                             << ", which docker/Dockerfile's runtime stage does not install";
  }
}

TEST(DockerfileTest, RunsAsANonRootUserWithTheBinariesOnThePath) {
  const std::string text = Read(kSource / "docker/Dockerfile");
  const std::string runtime = text.substr(text.rfind("\nFROM "));
  EXPECT_NE(runtime.find("\nFROM debian:bookworm"), std::string::npos);
  EXPECT_NE(text.find("FROM debian:bookworm AS toolchain"), std::string::npos);
  EXPECT_NE(text.find("FROM toolchain AS build"), std::string::npos);
  EXPECT_NE(runtime.find("COPY --from=build /opt/dtgrasp /opt/dtgrasp"), std::string::npos);
  EXPECT_NE(runtime.find("ENV PATH=/opt/dtgrasp/bin:$PATH"), std::string::npos);
  const std::regex user(R"(\nUSER\s+(\S+))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(runtime, m, user));
  EXPECT_NE(m[1], "root");
  EXPECT_NE(m[1], "0");
  // The build context leaves the build trees out.
  EXPECT_NE(Read(kSource / ".dockerignore").find("\nbuild\n"), std::string::npos);
}

// --- the Cyclone configurations ---

TEST(CycloneConfigTest, AllAreWellFormed) {
  for (const char* c : {"cyclonedds-local.xml", "cyclonedds-compose.xml", "cyclonedds-network.xml"}) {
    int code = 0;
    const std::string out = Output("python3 -c 'import sys, xml.dom.minidom; xml.dom.minidom.parse(sys.argv[1])' " +
                                       Quoted((kSource / "config" / c).string()) + " 2>&1",
                                   &code);
    EXPECT_EQ(code, 0) << c << ": " << out;
  }
}

TEST(CycloneConfigTest, ComposeAndNetworkUseOneInterfaceThatIsNotLoAndNoMulticast) {
  for (const char* c : {"cyclonedds-compose.xml", "cyclonedds-network.xml"}) {
    SCOPED_TRACE(c);
    const std::string xml = WithoutCommentsOf(Read(kSource / "config" / c));
    EXPECT_TRUE(std::regex_search(xml, std::regex(R"(<AllowMulticast>\s*false\s*</AllowMulticast>)")));
    EXPECT_TRUE(std::regex_search(xml, std::regex(R"(<EnableMulticastLoopback>\s*false\s*</EnableMulticastLoopback>)")));
    const std::regex interface(R"re(<NetworkInterface\s+name="([^"]*)"\s+multicast="false"\s*/>)re");
    const auto n = std::distance(std::sregex_iterator(xml.begin(), xml.end(), interface), std::sregex_iterator());
    EXPECT_EQ(n, 1) << "one NetworkInterface, by name, multicast=\"false\"";
    std::smatch m;
    if (std::regex_search(xml, m, interface)) {
      EXPECT_NE(m[1], "lo");
    }
    EXPECT_EQ(xml.find("autodetermine"), std::string::npos);
    EXPECT_TRUE(std::regex_search(xml, std::regex(R"(<ParticipantIndex>\s*auto\s*</ParticipantIndex>)")));
    EXPECT_TRUE(std::regex_search(xml, std::regex(R"(<Peer\s+Address=)")));
  }
  // The network one takes interface and peers from the environment, and refuses to start
  // without them (${NAME:?...}) rather than fall back on Cyclone's defaults.
  const std::string network = WithoutCommentsOf(Read(kSource / "config/cyclonedds-network.xml"));
  EXPECT_NE(network.find("name=\"${DTGRASP_DDS_INTERFACE:?"), std::string::npos);
  EXPECT_NE(network.find("Address=\"${DTGRASP_DDS_PEERS:?"), std::string::npos);
}

}  // namespace
}  // namespace dtgrasp
