// Every reference in the repository can be followed with only a clone: each cited
// document (*.md), markdown link and repository path exists in the repository, nothing
// points outside it, and each cited section (docs/method.md §5) is a heading of the
// document it names.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fixture/fixture.h"

namespace dtgrasp {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = fs::weakly_canonical(DTGRASP_SOURCE_DIR);
const fs::path kBinary = fs::weakly_canonical(DTGRASP_BINARY_DIR);

struct TextFile {
  fs::path path;  ///< absolute
  std::string text;
};

std::string Relative(const fs::path& p) { return p.lexically_relative(kSource).generic_string(); }

// The repository's text files: everything under the source tree but version control,
// build trees, .deps (what scripts/build-ode downloads and builds) and binary files.
const std::vector<TextFile>& Files() {
  static const std::vector<TextFile> files = [] {
    std::vector<TextFile> out;
    for (auto it = fs::recursive_directory_iterator(kSource); it != fs::recursive_directory_iterator(); ++it) {
      const fs::path& p = it->path();
      const std::string name = p.filename().string();
      if (it->is_directory()) {
        if (name == ".git" || name.rfind("build", 0) == 0 || p == kSource / ".deps" || fs::equivalent(p, kBinary))
          it.disable_recursion_pending();
        continue;
      }
      if (!it->is_regular_file() || name == ".git") continue;
      std::ifstream in(p, std::ios::binary);
      std::stringstream s;
      s << in.rdbuf();
      std::string text = s.str();
      if (text.find('\0') != std::string::npos) continue;  // binary
      out.push_back({p, std::move(text)});
    }
    return out;
  }();
  return files;
}

bool Inside(const fs::path& p) {
  const std::string rel = fs::weakly_canonical(p).lexically_relative(kSource).generic_string();
  return !rel.empty() && rel.rfind("..", 0) != 0;
}

// Where a cited name resolves: relative to the citing file's folder, else to the
// repository root; empty if neither exists inside the repository.
fs::path Resolve(const TextFile& from, const std::string& target) {
  if (fs::path(target).is_absolute()) return {};
  for (const fs::path& base : {from.path.parent_path(), kSource}) {
    const fs::path p = base / target;
    if (Inside(p) && fs::exists(p)) return fs::weakly_canonical(p);
  }
  return {};
}

// 1-based line of a character offset, for the failure messages.
std::size_t LineOf(const std::string& text, std::size_t offset) {
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(offset), '\n'));
}

std::string Where(const TextFile& f, std::size_t offset) {
  return Relative(f.path) + ":" + std::to_string(LineOf(f.text, offset));
}

TEST(ReferencesTest, TheScanSeesTheRepository) {
  std::set<std::string> names;
  for (const TextFile& f : Files()) names.insert(Relative(f.path));
  EXPECT_TRUE(names.count("README.md"));
  EXPECT_TRUE(names.count("docs/method.md"));
  EXPECT_TRUE(names.count("common/quality/fast_epsilon.cpp"));
  EXPECT_TRUE(names.count("config/cyclonedds-local.xml"));
  for (const std::string& n : names) EXPECT_NE(n.rfind("build/", 0), 0u) << n;
}

// A document named anywhere (code comments, docs, configs) is a file of the repository.
TEST(ReferencesTest, EveryCitedDocumentIsInTheRepository) {
  const std::regex doc(R"(((?:[A-Za-z0-9_.~-]*/)*[A-Za-z0-9_-]+\.md)\b)");
  for (const TextFile& f : Files()) {
    for (auto it = std::sregex_iterator(f.text.begin(), f.text.end(), doc); it != std::sregex_iterator(); ++it) {
      const std::size_t at = static_cast<std::size_t>(it->position(1));
      // Part of a URL: not ours to check.
      const std::size_t line_start = f.text.rfind('\n', at) + 1;
      const std::string before = f.text.substr(line_start, at - line_start);
      if (before.find("://") != std::string::npos) continue;
      // After a variable ($prefix/share/doc/dtgrasp/README.md): a path somewhere else.
      if (at > 0 && (f.text[at - 1] == '$' || f.text[at - 1] == '}')) continue;
      std::string target = (*it)[1];
      if (at > 0 && f.text[at - 1] == '/') target = "/" + target;  // an absolute path
      EXPECT_FALSE(Resolve(f, target).empty())
          << Where(f, at) << " cites " << target << ", which is not a file of the repository";
    }
  }
}

// Markdown links [text](target) to something that is not a URL resolve from the linking
// file's folder.
TEST(ReferencesTest, EveryRelativeMarkdownLinkResolves) {
  const std::regex link(R"(\]\(([^)\s#]+)(#[^)\s]*)?\))");
  int links = 0;
  for (const TextFile& f : Files()) {
    if (f.path.extension() != ".md") continue;
    for (auto it = std::sregex_iterator(f.text.begin(), f.text.end(), link); it != std::sregex_iterator(); ++it) {
      const std::string target = (*it)[1];
      if (target.find("://") != std::string::npos || target.rfind("mailto:", 0) == 0) continue;
      ++links;
      const fs::path p = f.path.parent_path() / target;
      EXPECT_TRUE(!fs::path(target).is_absolute() && Inside(p) && fs::exists(p))
          << Where(f, static_cast<std::size_t>(it->position(1))) << " links to " << target;
    }
  }
  EXPECT_GE(links, 1);
}

// Paths into the repository's top-level folders (common/math/NOTATION.md, scripts/build,
// hands/barrett/) name files or folders that exist. Placeholders (common/<area>/) are not
// paths and are skipped by the pattern; built files are written build/...
TEST(ReferencesTest, EveryRepositoryPathExists) {
  const std::regex path(
      R"((?:^|[\s`'"(\[])((?:common|docs|tests|idl|config|scripts|hands|services|bench)/[A-Za-z0-9_./-]*[A-Za-z0-9_]))");
  int paths = 0;
  for (const TextFile& f : Files()) {
    for (auto it = std::sregex_iterator(f.text.begin(), f.text.end(), path); it != std::sregex_iterator(); ++it) {
      const std::size_t at = static_cast<std::size_t>(it->position(1));
      const std::size_t after = at + static_cast<std::size_t>(it->length(1));
      if (after < f.text.size() && (f.text[after] == '<' || f.text[after] == '*' || f.text[after] == '$')) continue;
      ++paths;
      const std::string target = (*it)[1];
      EXPECT_TRUE(fs::exists(kSource / target)) << Where(f, at) << " names " << target << ", which does not exist";
    }
  }
  EXPECT_GE(paths, 10);
}

// Nothing refers to the machine it was written on or to a folder beside the clone.
TEST(ReferencesTest, NothingPointsOutsideTheRepository) {
  const std::regex up(R"((?:^|[\s`'"(])((?:\.\./)+[A-Za-z0-9_.-][A-Za-z0-9_./-]*))");
  // The development machine's shared folder, spelled in two pieces so that this file
  // does not contain it.
  const std::string machine = std::string("/wor") + "k/";
  for (const TextFile& f : Files()) {
    const std::size_t at = f.text.find(machine);
    EXPECT_EQ(at, std::string::npos) << Where(f, at == std::string::npos ? 0 : at) << " cites a path under " << machine;
    for (auto it = std::sregex_iterator(f.text.begin(), f.text.end(), up); it != std::sregex_iterator(); ++it) {
      const fs::path p = f.path.parent_path() / std::string((*it)[1]);
      EXPECT_TRUE(Inside(p) && fs::exists(p))
          << Where(f, static_cast<std::size_t>(it->position(1))) << " cites " << (*it)[1] << " outside the repository";
    }
  }
}

// The numbered headings of a markdown file: "## 5. Candidates" and "### 5.2 Stop" give
// "5" and "5.2".
std::set<std::string> Sections(const std::string& text) {
  std::set<std::string> out;
  const std::regex heading(R"((?:^|\n)#+\s+(?:§)?(\d+(?:\.\d+)*)\.?\s)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), heading); it != std::sregex_iterator(); ++it) {
    out.insert((*it)[1]);
  }
  return out;
}

// "docs/method.md §5–9", "docs/conventions.md §6": each section number is a heading of
// that document.
TEST(ReferencesTest, EveryCitedSectionIsAHeading) {
  const std::regex cite(
      R"(((?:[A-Za-z0-9_.-]*/)*[A-Za-z0-9_-]+\.md) §\s*(\d+(?:\.\d+)*)(?:\s*(?:–|-|,|and)\s*(\d+(?:\.\d+)*))?)");
  int cites = 0;
  for (const TextFile& f : Files()) {
    for (auto it = std::sregex_iterator(f.text.begin(), f.text.end(), cite); it != std::sregex_iterator(); ++it) {
      ++cites;
      const std::size_t at = static_cast<std::size_t>(it->position(1));
      const fs::path doc = Resolve(f, (*it)[1]);
      if (doc.empty()) {
        ADD_FAILURE() << Where(f, at) << " cites " << (*it)[1] << ", which is not a file of the repository";
        continue;
      }
      std::ifstream in(doc);
      std::stringstream s;
      s << in.rdbuf();
      const std::set<std::string> sections = Sections(s.str());
      for (int k : {2, 3}) {
        if (!(*it)[k].matched) continue;
        EXPECT_TRUE(sections.count((*it)[k]))
            << Where(f, at) << " cites " << (*it)[0] << ": " << Relative(doc) << " has no section " << (*it)[k];
      }
    }
  }
  EXPECT_GE(cites, 5);
}

}  // namespace
}  // namespace dtgrasp
