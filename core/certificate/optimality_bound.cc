#include "core/certificate/optimality_bound.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <limits>
#include <vector>

#include "core/certificate/cluster_bounds.h"
#include "core/certificate/cluster_tree.h"
#include "core/quality/grasp_quality.h"
#include "core/quality/objective.h"

namespace graspd {
namespace {

// Directions a node passes to its children (its lowest-valued ones), and the extra facet
// normals taken from each representative evaluation.
constexpr int kInheritedDirections = 3;
constexpr int kExtraDirections = 8;
// A node with at most this many grasps has them evaluated (or bounded one by one) instead of
// being split further: splitting costs about one evaluation per node.
constexpr int64_t kEnumerateGraspsUpTo = 16;
// Clusters compact in space more than in normals: the reachability bound then prunes far more
// and the delta term shrinks faster. On spot's level 0 (2 s; bench/optimality_bound_benchmark)
// a normal weight of 0.1 with splits by radius + 0.5 half-angle gave bounds of 0.35 (m = 3,
// r = 0.133) and 0.83 (r = 0.5), against 0.64 and 0.88 at 0.5 and radius + half-angle, 0.98
// and 1.03 at 1; two soft fingers at r = 0.133 closed on the optimum (0.0376) instead of 0.139.
constexpr double kTreeNormalWeight = 0.1;
constexpr double kSplitHalfAngleWeight = 0.5;

struct SearchNode {
  double bound = 0.0;
  int64_t order = 0;  // creation order: ties between equal bounds are broken by it
  std::array<int32_t, kMaxContacts> members{};  // tree nodes, ascending (a multiset)
  std::array<Vec6, kInheritedDirections> directions;
  int num_directions = 0;
  // Bounded with its representative's own directions too (else with its parent's only).
  bool refined = false;
};

// Best-first: the largest bound on top, the older node first among equals.
struct LowerPriority {
  bool operator()(const SearchNode& x, const SearchNode& y) const {
    return x.bound < y.bound || (x.bound == y.bound && x.order > y.order);
  }
};

class BranchAndBound {
 public:
  BranchAndBound(const ContactSurface& surface, const SolverParameters& params,
                 const BoundOptions& options)
      : surface_(surface),
        params_(params),
        options_(options),
        m_(params.contacts),
        tree_(surface, kTreeNormalWeight),
        bounder_(tree_, surface, params.friction),
        incumbent_(std::max(0.0, options.known_q)),
        start_(std::chrono::steady_clock::now()) {}

  BoundResult Run() {
    if (static_cast<int>(tree_.faces().size()) >= m_) {
      SearchNode root;
      root.members.fill(0);
      std::vector<Vec6> axes;
      for (int k = 0; k < 6; ++k) {
        for (double sign : {1.0, -1.0}) axes.push_back(sign * Vec6::Unit(k));
      }
      Consider(root, axes, std::numeric_limits<double>::infinity());
    }
    double reported = CurrentBound();
    if (options_.on_progress) Report(reported);  // the root's bound
    while (!heap_.empty() && heap_.front().bound > incumbent_) {
      if (OutOfBudget()) break;
      std::pop_heap(heap_.begin(), heap_.end(), LowerPriority());
      SearchNode node = heap_.back();
      heap_.pop_back();
      if (!node.refined) {
        Refine(node);
        continue;
      }
      ++result_.nodes;
      Split(node);
      const double bound = CurrentBound();
      if (options_.on_progress && bound < reported * (1 - 1e-4)) {
        reported = bound;
        Report(bound);
      }
    }
    result_.exact = heap_.empty() || heap_.front().bound <= incumbent_;
    result_.upper_bound = CurrentBound();
    result_.seconds = Seconds();
    if (options_.on_progress) Report(result_.upper_bound);
    return result_;
  }

 private:
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  bool OutOfBudget() const {
    if (options_.max_nodes > 0 && result_.nodes >= options_.max_nodes) return true;
    if (static_cast<int64_t>(heap_.size()) >= options_.max_queue) return true;
    if (options_.stop != nullptr && options_.stop->StopRequested()) return true;
    return options_.max_seconds > 0 && Seconds() >= options_.max_seconds;
  }
  // Every reachable grasp is either evaluated (<= incumbent), in a pruned node (<= incumbent)
  // or in a queued node (<= its bound).
  double CurrentBound() const {
    return heap_.empty() ? incumbent_ : std::max(incumbent_, heap_.front().bound);
  }
  void Report(double bound) const {
    options_.on_progress(BoundProgress{.upper_bound = bound,
                                       .incumbent = incumbent_,
                                       .nodes = result_.nodes,
                                       .evaluations = result_.evaluations,
                                       .seconds = Seconds()});
  }

  // Splits the member that sets the node's bound: the non-leaf one with the largest
  // SupportBound along the node's best direction (splitting any other leaves that bound where it
  // is; on spot's level 0 this gave 5-17 % lower bounds at 20,000 nodes than splitting the
  // largest cluster), ties to the largest by radius + half angle. All its copies at once, so
  // that distinct members stay disjoint and every grasp of the node lies in exactly one child:
  // c copies of X become, for j = 0..c, j copies of X's left child and c - j of its right.
  void Split(const SearchNode& node) {
    int32_t chosen = -1;
    std::pair<double, double> largest = {-std::numeric_limits<double>::infinity(), -1.0};
    for (int i = 0; i < m_; ++i) {
      const ClusterNode& c = tree_.node(node.members[i]);
      if (c.is_leaf()) continue;
      const std::pair<double, double> score = {
          node.num_directions > 0 ? bounder_.SupportBound(node.members[i], node.directions[0])
                                  : 0.0,
          c.radius + kSplitHalfAngleWeight * c.half_angle};
      if (score > largest) {
        largest = score;
        chosen = node.members[i];
      }
    }
    std::vector<int32_t> others;
    int copies = 0;
    for (int i = 0; i < m_; ++i) {
      if (node.members[i] == chosen) {
        ++copies;
      } else {
        others.push_back(node.members[i]);
      }
    }
    const std::vector<Vec6> inherited(node.directions.begin(),
                                      node.directions.begin() + node.num_directions);
    const ClusterNode& split = tree_.node(chosen);
    for (int j = 0; j <= copies; ++j) {
      SearchNode child;
      int n = 0;
      for (int32_t o : others) child.members[n++] = o;
      for (int i = 0; i < j; ++i) child.members[n++] = split.left;
      for (int i = j; i < copies; ++i) child.members[n++] = split.right;
      std::sort(child.members.begin(), child.members.begin() + m_);
      Consider(child, inherited, node.bound);
    }
  }

  // Bounds a new node and queues it unless it provably holds no reachable grasp better than
  // the incumbent; a node of m leaves is one grasp, evaluated exactly.
  // `parent_bound` holds for every grasp of the node too (it is the parent's subset), which
  // keeps bounds non-increasing down the tree: the certified bound never grows.
  void Consider(SearchNode& node, const std::vector<Vec6>& inherited, double parent_bound) {
    const absl::Span<const int32_t> members(node.members.data(), m_);
    // A cluster used c times must hold c distinct faces (a grasp never uses one face twice).
    for (int i = 0; i < m_;) {
      int k = i;
      while (k < m_ && members[k] == members[i]) ++k;
      if (tree_.node(members[i]).size() < k - i) return;
      i = k;
    }
    std::array<const ClusterNode*, kMaxContacts> clusters;
    bool all_leaves = true;
    for (int i = 0; i < m_; ++i) {
      clusters[i] = &tree_.node(members[i]);
      all_leaves = all_leaves && clusters[i]->is_leaf();
    }
    if (!IsReachable(ReachabilityLowerBound({clusters.data(), static_cast<size_t>(m_)}), params_)) {
      return;
    }
    if (all_leaves || CountGrasps(members) <= kEnumerateGraspsUpTo) {
      std::vector<int32_t> faces;
      EnumerateGrasps(members, 0, 0, inherited, &faces);
      return;
    }
    std::vector<Vec6> kept;
    node.bound = std::min(parent_bound, BoundWith(members, inherited, &kept));
    if (node.bound <= incumbent_) return;
    Queue(node, kept);
  }

  // Lazily, once a node reaches the top of the queue (most never do: the incumbent or the
  // budget ends them first), the exact evaluation of a representative grasp gives the
  // directions whose support values come closest to Q for grasps near it (and may improve the
  // incumbent). The node goes back into the queue with the tighter bound.
  void Refine(SearchNode& node) {
    const absl::Span<const int32_t> members(node.members.data(), m_);
    std::vector<Vec6> directions;
    EvaluateGrasp(RepresentativeFaces(members), &directions, {});
    directions.insert(directions.end(), node.directions.begin(),
                      node.directions.begin() + node.num_directions);
    std::vector<Vec6> kept;
    node.bound = std::min(node.bound, BoundWith(members, directions, &kept));
    node.refined = true;
    if (node.bound > incumbent_) Queue(node, kept);
  }

  void Queue(SearchNode& node, const std::vector<Vec6>& directions) {
    node.num_directions = static_cast<int>(directions.size());
    std::copy(directions.begin(), directions.end(), node.directions.begin());
    node.order = next_order_++;
    heap_.push_back(node);
    std::push_heap(heap_.begin(), heap_.end(), LowerPriority());
  }

  // Q(g) <= h_g(u) = max over g's wrenches of <u, w> for every unit u (the ball of radius Q
  // about the origin lies in the hull), and each contact's wrenches are bounded by its
  // cluster's SupportBound; Q >= 0. So every grasp of the node has Q <= max(0, min_u max_i
  // SupportBound(N_i, u)). *kept gets the (at most kInheritedDirections) lowest-valued u.
  double BoundWith(absl::Span<const int32_t> members, const std::vector<Vec6>& directions,
                   std::vector<Vec6>* kept) {
    std::vector<std::pair<double, int>> values;
    for (int d = 0; d < static_cast<int>(directions.size()); ++d) {
      double value = -std::numeric_limits<double>::infinity();
      for (int i = 0; i < m_; ++i) {
        if (i > 0 && members[i] == members[i - 1]) continue;  // the same cluster, same bound
        value = std::max(value, bounder_.SupportBound(members[i], directions[d]));
      }
      values.push_back({value, d});
    }
    const int keep = std::min<int>(kInheritedDirections, values.size());
    std::partial_sort(values.begin(), values.begin() + keep, values.end());
    kept->clear();
    for (int i = 0; i < keep; ++i) kept->push_back(directions[values[i].second]);
    if (values.empty()) return std::numeric_limits<double>::infinity();
    return std::max(0.0, values.front().first);
  }

  // The number of grasps of a node, capped above kEnumerateGraspsUpTo: the product over its
  // distinct members of C(size, uses).
  int64_t CountGrasps(absl::Span<const int32_t> members) const {
    int64_t count = 1;
    for (int i = 0; i < m_;) {
      int k = i;
      while (k < m_ && members[k] == members[i]) ++k;
      const int64_t size = tree_.node(members[i]).size();
      for (int j = 0; j < k - i; ++j) {
        count = count * (size - j) / (j + 1);  // C(size, j + 1), exact at every step
        if (count > kEnumerateGraspsUpTo) return count;
      }
      i = k;
    }
    return count;
  }

  // Every grasp of a node: members[i] gives contact i; the uses of one cluster take its faces
  // in ascending positions, so each set is produced once.
  void EnumerateGrasps(absl::Span<const int32_t> members, int i, int32_t first,
                       const std::vector<Vec6>& directions, std::vector<int32_t>* faces) {
    if (i == m_) {
      EvaluateGrasp(*faces, nullptr, directions);
      return;
    }
    const ClusterNode& c = tree_.node(members[i]);
    const int32_t begin = i > 0 && members[i] == members[i - 1] ? first : c.begin;
    for (int32_t pos = begin; pos < c.end; ++pos) {
      faces->push_back(tree_.faces()[pos]);
      EnumerateGrasps(members, i + 1, pos + 1, directions, faces);
      faces->pop_back();
    }
  }

  // One face per use of a cluster: its representative, or for c uses c members spread over it.
  std::vector<int32_t> RepresentativeFaces(absl::Span<const int32_t> members) const {
    std::vector<int32_t> faces;
    for (int i = 0; i < m_;) {
      int k = i;
      while (k < m_ && members[k] == members[i]) ++k;
      const ClusterNode& c = tree_.node(members[i]);
      if (k - i == 1) {
        faces.push_back(c.representative);
      } else {
        for (int j = 0; j < k - i; ++j) {
          faces.push_back(tree_.faces()[c.begin + static_cast<int64_t>(j) * c.size() / (k - i)]);
        }
      }
      i = k;
    }
    return faces;
  }

  // Exact Q and R of a grasp of distinct faces, scored in ascending face order as the planner
  // does; a reachable one may become the incumbent. *directions (if not null) gets the unit
  // witness and facet normals of the evaluation. Without it, a grasp that `prune_directions`
  // prove no better than the incumbent (Q <= min_u h(u), QualityUpperBound) is not evaluated.
  void EvaluateGrasp(std::vector<int32_t> faces, std::vector<Vec6>* directions,
                     const std::vector<Vec6>& prune_directions) {
    std::sort(faces.begin(), faces.end());
    contacts_.clear();
    normals_.clear();
    for (int32_t f : faces) {
      contacts_.push_back(surface_.midpoint(f));
      normals_.push_back(surface_.inward_normal(f));
    }
    const bool reachable = IsReachable(Reachability(contacts_), params_);
    // Only reachable grasps can change the incumbent: skip the others unless their
    // directions are wanted.
    if (!reachable && directions == nullptr) return;
    wrenches_ = GraspWrenches(contacts_, normals_, params_.friction);
    if (directions == nullptr && !prune_directions.empty()) {
      // The margin keeps a grasp whose reported Q ties the bound up to rounding.
      double scale = 1.0;
      for (const Vec6& w : wrenches_) scale = std::max(scale, w.norm());
      if (QualityUpperBound(wrenches_, prune_directions) + kBoundRoundingMargin * scale <=
          incumbent_) {
        return;
      }
    }
    ++result_.evaluations;
    std::vector<Vec6> extra;
    const QualityResult q = evaluator_.Evaluate(wrenches_, &extra, kExtraDirections);
    if (reachable && q.q > incumbent_) {
      incumbent_ = q.q;
      result_.best_q = q.q;
      result_.best_faces = faces;
    }
    if (directions == nullptr) return;
    extra.push_back(q.witness);
    for (const Vec6& u : extra) {
      const double norm = u.norm();
      if (norm > 0.5) directions->push_back(u / norm);
    }
  }

  const ContactSurface& surface_;
  const SolverParameters& params_;
  const BoundOptions& options_;
  const int m_;
  ClusterTree tree_;
  ClusterSupportBounder bounder_;
  QualityEvaluator evaluator_;
  double incumbent_;
  std::chrono::steady_clock::time_point start_;
  std::vector<SearchNode> heap_;
  int64_t next_order_ = 0;
  BoundResult result_;
  std::vector<Vec3> contacts_, normals_;
  std::vector<Vec6> wrenches_;
};

}  // namespace

absl::StatusOr<BoundResult> CertifyOptimalityBound(const ContactSurface& surface,
                                                   const SolverParameters& params,
                                                   const BoundOptions& options) {
  if (absl::Status status = ValidateSolverParameters(params); !status.ok()) return status;
  if (options.max_nodes < 0) {
    return absl::InvalidArgumentError("max_nodes must be >= 0 (0 = no limit)");
  }
  if (options.max_queue < 1) return absl::InvalidArgumentError("max_queue must be >= 1");
  if (!(options.known_q >= 0)) return absl::InvalidArgumentError("known_q must be >= 0");
  return BranchAndBound(surface, params, options).Run();
}

double OptimalityGap(double upper_bound, double q) {
  if (upper_bound <= 0) return 0.0;
  return std::max(0.0, (upper_bound - q) / upper_bound);
}

}  // namespace graspd
