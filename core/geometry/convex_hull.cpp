#include "core/geometry/convex_hull.h"

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>

#include "core/common/error.h"

extern "C" {
#include <libqhull_r/libqhull_r.h>
}

namespace geomatch {
namespace {

// qhull's mismatch check exits the process; it runs once, before the first hull.
void CheckQhullLibrary() {
  static std::once_flag once;
  std::call_once(once, [] { QHULL_LIB_CHECK });
}

// One qhull run: its state and its message stream live exactly as long as this object, so every
// return path frees qhull's memory. qhull reports errors by longjmp back into qh_new_qhull (a C
// frame) and returns the code, so no qhull error unwinds through C++ frames.
class QhullRun {
 public:
  QhullRun() : qh_(std::make_unique<qhT>()) {
    errors_ = open_memstream(&error_text_, &error_size_);
    if (!errors_) throw Error("convex hull: cannot open a memory stream for qhull's messages");
    qh_zero(qh_.get(), errors_);
  }
  ~QhullRun() {
    int long_blocks = 0, long_bytes = 0;
    qh_freeqhull(qh_.get(), !qh_ALL);
    qh_memfreeshort(qh_.get(), &long_blocks, &long_bytes);
    std::fclose(errors_);
    std::free(error_text_);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;

  // `coordinates` (row-major, points x dim) must outlive this object: qhull keeps pointers to it.
  int Build(std::vector<double>& coordinates, int dim) {
    // Qt: triangulated output; FA: facet areas and the total volume (qh->totvol).
    char command[] = "qhull Qt FA";
    return qh_new_qhull(qh_.get(), dim, static_cast<int>(coordinates.size() / dim), coordinates.data(), False, command,
                        nullptr, errors_);
  }
  qhT* qh() { return qh_.get(); }
  // qhull's first message line (e.g. "QH6154 Qhull precision error: ...").
  std::string FirstMessage() {
    std::fflush(errors_);
    const std::string text(error_text_ ? error_text_ : "", error_size_);
    const size_t start = text.find_first_not_of(" \n");
    return start == std::string::npos ? "" : text.substr(start, text.find('\n', start) - start);
  }

 private:
  std::unique_ptr<qhT> qh_;
  FILE* errors_ = nullptr;
  char* error_text_ = nullptr;
  size_t error_size_ = 0;
};

}  // namespace

ConvexHull ComputeConvexHull(const Eigen::MatrixXd& points) {
  ConvexHull out;
  out.dim = static_cast<int>(points.cols());
  if (out.dim < 2 || out.dim > 8) throw Error("convex hull: dimension " + std::to_string(out.dim) + " is not within 2..8");
  if (!points.allFinite()) throw Error("convex hull: a point has a NaN or infinite coordinate");
  if (points.rows() <= out.dim) {
    out.message = "fewer points than a simplex needs";
    return out;
  }
  std::vector<double> coordinates(points.size());
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(coordinates.data(), points.rows(),
                                                                                     out.dim) = points;
  CheckQhullLibrary();
  QhullRun run;
  const int code = run.Build(coordinates, out.dim);
  qhT* qh = run.qh();
  if (code != qh_ERRnone || !qh->hasAreaVolume) {
    out.message = "qhull failed (code " + std::to_string(code) + "): " + run.FirstMessage();
    return out;
  }
  for (facetT* facet = qh->facet_list; facet && facet->next; facet = facet->next) {
    if (!facet->normal || facet->upperdelaunay) continue;
    out.normals.push_back(Eigen::Map<const Eigen::VectorXd>(facet->normal, out.dim));
    out.offsets.push_back(facet->offset);
    std::vector<int> ids;
    vertexT *vertex, **vertexp;
    FOREACHvertex_(facet->vertices) ids.push_back(qh_pointid(qh, vertex->point));
    out.facets.push_back(std::move(ids));
  }
  for (vertexT* v = qh->vertex_list; v && v->next; v = v->next) out.vertices.push_back(qh_pointid(qh, v->point));
  out.volume = qh->totvol;
  out.ok = true;
  return out;
}

}  // namespace geomatch
