#pragma once
// What several subcommands do the same way: load the hand, open the decomposition cache,
// prepare the output directory, warn.

#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "archive/archive.h"
#include "cache/cache.h"
#include "cache/decomposition_cache.h"
#include "hand/hand_model.h"

namespace dtgrasp::cli {

/// For options read into unsigned fields (counts, seeds): CLI11 would take "-1" as
/// 2^64 - 1 (for --budget: no limit), silently. A leading minus is a usage error.
inline CLI::Validator Unsigned() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const auto first = text.find_first_not_of(" \t");
        return first != std::string::npos && text[first] == '-' ? "must be 0 or more, got " + text : "";
      },
      "UINT");
}

/// One line on stderr, "dtgrasp: warning: ...": the command goes on.
inline void Warn(const std::string& message) { std::cerr << "dtgrasp: warning: " << message << "\n"; }

/// The hand from --hand FILE, or the Barrett hand when FILE is empty.
/// --hand: empty for the Barrett; a name without '/' or '.' (barrett, franka) for
/// hands/<name>/<name>.yaml as the services resolve it; else a grasp config file.
inline std::shared_ptr<const hand::HandModel> LoadHand(const std::string& hand_option) {
  const bool name = !hand_option.empty() && hand_option.find_first_of("/.") == std::string::npos;
  return std::make_shared<const hand::HandModel>(hand::HandModel::Load(
      hand_option.empty() ? hand::HandConfigPath("barrett")
                          : name ? hand::HandConfigPath(hand_option) : std::filesystem::path(hand_option)));
}

/// The cache in --cache DIR (or the default directory); none with --no-cache. A cache
/// directory that cannot be written is no reason to fail: warn and go on without it.
inline std::unique_ptr<cache::Cache> OpenCache(const std::string& dir, bool no_cache) {
  if (no_cache) return nullptr;
  auto cache =
      std::make_unique<cache::Cache>(dir.empty() ? cache::DefaultCacheDir() : std::filesystem::path(dir));
  if (const auto problem = cache->WriteProblem()) {
    Warn("decomposition cache " + *problem + "; going on without the cache");
    return nullptr;
  }
  return cache;
}

/// Warns when the decomposition could not be stored in the cache (the result stands).
inline void WarnIfNotStored(const cache::CachedDecomposition& decomposition) {
  if (!decomposition.store_error.empty()) {
    Warn("the decomposition was not cached: " + decomposition.store_error);
  }
}

/// Creates the -o directory (when given) and checks that it can be written, before any
/// work. Throws std::runtime_error naming the directory.
inline void PrepareOutputDir(const std::string& dir) {
  if (dir.empty()) return;
  if (const auto problem = archive::MakeWritableDirectory(dir)) throw std::runtime_error("-o " + *problem);
}

}  // namespace dtgrasp::cli
