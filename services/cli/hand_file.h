#pragma once
// Where the CLI finds hand descriptions: --hand FILE, else $DTGRASP_HANDS_DIR/barrett/
// barrett.yaml, else the source tree's hands/ folder (set at build time).

#include <cstdlib>
#include <filesystem>
#include <string>

namespace dtgrasp::cli {

inline std::filesystem::path DefaultHandFile() {
  std::filesystem::path dir = DTGRASP_HANDS_DIR;
  if (const char* env = std::getenv("DTGRASP_HANDS_DIR"); env != nullptr && *env != '\0') dir = env;
  return dir / "barrett" / "barrett.yaml";
}

}  // namespace dtgrasp::cli
