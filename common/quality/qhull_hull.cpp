// The reference ε and the volume: the full 6-D convex hull by qhull's reentrant C API.
//
// qhull reports errors by longjmp to qh->errexit. qh_new_qhull sets that jump buffer
// itself; any later call that can fail (qh_getarea) needs our own setjmp, and with
// NOerrexit still set qhull would call exit() instead. The setjmp lives in a small
// function with no C++ objects, so the longjmp skips only qhull's C frames.

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <libqhull_r/qhull_ra.h>

#include "quality/internal.h"

namespace dtgrasp::quality::internal {

namespace {

// Collects qhull's messages in memory (qhull needs a FILE*; nothing goes to stderr).
class MemoryFile {
 public:
  MemoryFile() : file_(open_memstream(&buffer_, &size_)) {}
  ~MemoryFile() {
    if (file_ != nullptr) std::fclose(file_);
    std::free(buffer_);
  }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  FILE* get() const { return file_; }
  /// The first line that mentions an error, else the first non-empty line.
  std::string FirstErrorLine() {
    if (file_ == nullptr) return "";
    std::fflush(file_);
    const std::string text(buffer_ == nullptr ? "" : buffer_, size_);
    std::string first;
    std::size_t start = 0;
    while (start < text.size()) {
      std::size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      const std::string line = text.substr(start, end - start);
      if (line.find("error") != std::string::npos) return line;
      if (first.empty() && !line.empty()) first = line;
      start = end + 1;
    }
    return first;
  }

 private:
  char* buffer_ = nullptr;
  std::size_t size_ = 0;
  FILE* file_ = nullptr;
};

// Frees every qhull allocation (long and short memory) when the run ends, also after
// an error exit: qhull keeps track of all of it in qhT.
class QhullSession {
 public:
  explicit QhullSession(FILE* errfile) : qh_(std::make_unique<qhT>()) { qh_zero(qh_.get(), errfile); }
  ~QhullSession() {
    qh_->NOerrexit = True;
    qh_freeqhull(qh_.get(), !qh_ALL);
    int curlong = 0;
    int totlong = 0;
    qh_memfreeshort(qh_.get(), &curlong, &totlong);
  }
  QhullSession(const QhullSession&) = delete;
  QhullSession& operator=(const QhullSession&) = delete;
  qhT* get() const { return qh_.get(); }

 private:
  std::unique_ptr<qhT> qh_;
};

// qh_getarea under our own error exit. No C++ objects live in this frame.
int GetAreaGuarded(qhT* qh) {
  const int code = setjmp(qh->errexit);
  if (code == 0) {
    qh->NOerrexit = False;
    qh_getarea(qh, qh->facet_list);
  }
  qh->NOerrexit = True;
  return code;
}

}  // namespace

QhullOutcome QhullHull(const WrenchMatrix& w, bool compute_volume, QhullOptions options) {
  QhullOutcome out;
  const int n = static_cast<int>(w.cols());
  // qhull wants a mutable row-per-point array: a column-major 6 x N matrix already is.
  std::vector<coordT> points(w.data(), w.data() + w.size());
  char flags_default[] = "qhull Qx Pp";
  char flags_joggle[] = "qhull QJ Pp";
  char* flags = options == QhullOptions::kJoggle ? flags_joggle : flags_default;

  MemoryFile errors;
  if (errors.get() == nullptr) {
    out.kind = QhullOutcome::Kind::kError;
    out.message = "could not open a memory stream for qhull's messages";
    return out;
  }
  QhullSession session(errors.get());
  qhT* qh = session.get();
  const int code = qh_new_qhull(qh, 6, n, points.data(), False, flags, nullptr, errors.get());
  if (code != 0) {
    out.exit_code = code;
    out.kind = code == qh_ERRsingular ? QhullOutcome::Kind::kFlat : QhullOutcome::Kind::kError;
    out.message = errors.FirstErrorLine();
    return out;
  }
  double min_distance = std::numeric_limits<double>::infinity();
  int facets = 0;
  for (facetT* facet = qh->facet_list; facet != nullptr && facet->next != nullptr; facet = facet->next) {
    // Outward normal, normal·x + offset = 0 on the facet: −offset is the origin's
    // signed distance inside.
    min_distance = std::min(min_distance, -facet->offset);
    ++facets;
  }
  out.facets = facets;
  out.signed_distance = min_distance;
  if (compute_volume) {
    const int area_code = GetAreaGuarded(qh);
    if (area_code == 0 && std::isfinite(qh->totvol)) out.volume = qh->totvol;
  }
  out.kind = facets > 0 ? QhullOutcome::Kind::kOk : QhullOutcome::Kind::kError;
  if (facets == 0) out.message = "qhull returned no facets";
  return out;
}

}  // namespace dtgrasp::quality::internal
