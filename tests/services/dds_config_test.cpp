// The peers a dtgrasp process adds to its Cyclone configuration from DTGRASP_DDS_PEER_HOSTS:
// every address of every name (a scaled compose service is one name for many
// addresses), as a fragment after the configuration's URI. No DDS: the URI is only built.

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "service.h"

namespace dtgrasp::service {
namespace {

// A resolver with a fixed table: "sim-worker" is three replicas, "ranker" one address,
// anything else nothing.
std::vector<std::string> Table(const std::string& host) {
  static const std::map<std::string, std::vector<std::string>> table = {
      {"sim-worker", {"10.89.0.7", "10.89.0.8", "10.89.0.9"}},
      {"ranker", {"10.89.0.4"}},
      {"both", {"10.89.0.4", "10.89.0.7"}},
  };
  const auto it = table.find(host);
  return it == table.end() ? std::vector<std::string>{} : it->second;
}

TEST(WithPeersResolved, AddsEveryAddressOfEveryNameAfterTheUri) {
  const std::string uri = WithPeersResolved("file:///etc/dtgrasp/cyclonedds.xml", "sim-worker, ranker", Table);
  EXPECT_EQ(uri,
            "file:///etc/dtgrasp/cyclonedds.xml,<Discovery><Peers>"
            "<Peer Address=\"10.89.0.7\"/><Peer Address=\"10.89.0.8\"/><Peer Address=\"10.89.0.9\"/>"
            "<Peer Address=\"10.89.0.4\"/></Peers></Discovery>");
}

TEST(WithPeersResolved, AnAddressTwiceIsOnePeer) {
  const std::string uri = WithPeersResolved("file:///c.xml", "ranker,both,sim-worker", Table);
  EXPECT_EQ(uri,
            "file:///c.xml,<Discovery><Peers><Peer Address=\"10.89.0.4\"/><Peer Address=\"10.89.0.7\"/>"
            "<Peer Address=\"10.89.0.8\"/><Peer Address=\"10.89.0.9\"/></Peers></Discovery>");
}

TEST(WithPeersResolved, ReportsNamesThatResolveToNothingAndKeepsTheUriWhenNoneDoes) {
  std::vector<std::string> unresolved;
  EXPECT_EQ(WithPeersResolved("file:///c.xml", "client,,  nowhere ", Table, &unresolved), "file:///c.xml");
  EXPECT_EQ(unresolved, (std::vector<std::string>{"client", "nowhere"}));
  unresolved.clear();
  EXPECT_EQ(WithPeersResolved("file:///c.xml", "client,ranker", Table, &unresolved),
            "file:///c.xml,<Discovery><Peers><Peer Address=\"10.89.0.4\"/></Peers></Discovery>");
  EXPECT_EQ(unresolved, (std::vector<std::string>{"client"}));
}

TEST(ResolveIPv4, ResolvesLocalNamesAndNumericAddresses) {
  // Neither needs a name server: a dotted quad is itself, localhost is in /etc/hosts.
  EXPECT_EQ(ResolveIPv4("127.0.0.2"), (std::vector<std::string>{"127.0.0.2"}));
  const std::vector<std::string> local = ResolveIPv4("localhost");
  EXPECT_NE(std::find(local.begin(), local.end(), "127.0.0.1"), local.end());
}

}  // namespace
}  // namespace dtgrasp::service
