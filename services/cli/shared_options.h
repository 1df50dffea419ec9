#pragma once
// What several subcommands load the same way: the hand and the decomposition cache.

#include <filesystem>
#include <memory>
#include <string>

#include "archive/cache.h"
#include "hand/hand_model.h"

namespace dtgrasp::cli {

/// The hand from --hand FILE, or the Barrett hand when FILE is empty.
inline std::shared_ptr<const hand::HandModel> LoadHand(const std::string& file) {
  return std::make_shared<const hand::HandModel>(
      hand::HandModel::Load(file.empty() ? hand::HandConfigPath("barrett") : std::filesystem::path(file)));
}

/// The cache in --cache DIR (or the default directory); none with --no-cache.
inline std::unique_ptr<archive::Cache> OpenCache(const std::string& dir, bool no_cache) {
  if (no_cache) return nullptr;
  return std::make_unique<archive::Cache>(dir.empty() ? archive::DefaultCacheDir() : std::filesystem::path(dir));
}

}  // namespace dtgrasp::cli
