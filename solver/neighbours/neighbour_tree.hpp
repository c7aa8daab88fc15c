// kd-tree for SPH neighbour search: gather (r < R h_i) and symmetric (r < R max(h_i, h_j)) queries,
// open or periodic per axis, with a brute-force twin for tests.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <vector>

#include "solver/core/box.hpp"
#include "solver/core/vec.hpp"

namespace aprsph {

// One neighbour candidate: its index, the separation x_i - x_j (minimum image) and |dx|^2.
template <int D>
struct Neighbour {
  int j;
  double r2;
  Vec<D> dx;
};

// Candidates of a group of query points (a subtree of the tree, a "cell"), gathered by one tree
// walk: tree position x_j, the periodic image shift s (separation = (x_i - x_j) - s, bit-identical
// to Box::separation for the pairs that interact), h_j and the particle index, in tree order.
template <int D>
struct CellCache {
  // Entries [0, size()) are valid; the arrays are kept at their capacity, so a push is a store.
  std::vector<double> x[D], s[D];
  std::vector<double> h;
  std::vector<int> j;
  int size() const { return n_; }
  void clear() { n_ = 0; }
  // Room for `extra` more entries before the pushes that fill them.
  void reserve_more(int extra) {
    if (n_ + extra <= static_cast<int>(j.size())) return;
    const std::size_t cap = std::max<std::size_t>(2 * j.size(), n_ + extra);
    for (int a = 0; a < D; ++a) {
      x[a].resize(cap);
      s[a].resize(cap);
    }
    h.resize(cap);
    j.resize(cap);
  }
  void push(const Vec<D>& xj, const double* sj, double hj, int idx) {
    reserve_more(1);
    push_reserved(xj, sj, hj, idx);
  }
  // A push after reserve_more, kept only if `keep` (written either way, so there is no branch).
  void push_reserved(const Vec<D>& xj, const double* sj, double hj, int idx, bool keep = true) {
    for (int a = 0; a < D; ++a) {
      x[a][n_] = xj[a];
      s[a][n_] = sj[a];
    }
    h[n_] = hj;
    j[n_] = idx;
    n_ += keep;
  }
  // Separation x_i - x_j (minimum image) of entry c.
  Vec<D> dx(const Vec<D>& xi, int c) const {
    Vec<D> d;
    for (int a = 0; a < D; ++a) d[a] = (xi[a] - x[a][c]) - s[a][c];
    return d;
  }

  // Entries with |x_i - x_j|^2 < r2max: their indices into sel, |dx|^2 into r2 (indexed by entry).
  // The squared norm is summed in the order of Eigen's squaredNorm, so it equals dx(xi, c).squaredNorm().
  void select(const Vec<D>& xi, double r2max, std::vector<int>& sel) {
    distances(xi);
    const int n = size();
    sel.resize(n);
    int m = 0;
    for (int c = 0; c < n; ++c) {
      sel[m] = c;
      m += r2[c] < r2max;
    }
    sel.resize(m);
  }
  // Entries with |x_i - x_j| < support max(h_i, h_j) (the symmetric criterion).
  void select_symmetric(const Vec<D>& xi, double h_i, double support, std::vector<int>& sel) {
    distances(xi);
    const int n = size();
    sel.resize(n);
    int m = 0;
    for (int c = 0; c < n; ++c) {
      const double r = support * std::max(h_i, h[c]);
      sel[m] = c;
      m += r2[c] < r * r;
    }
    sel.resize(m);
  }
  std::vector<double> r2;  // scratch of select*: |x_i - x_j|^2 per entry

 private:
  int n_ = 0;
  void distances(const Vec<D>& xi) {
    const int n = size();
    r2.resize(n);
    double* __restrict out = r2.data();
    if constexpr (D == 3) {
      const double* __restrict x0 = x[0].data();
      const double* __restrict x1 = x[1].data();
      const double* __restrict x2 = x[2].data();
      const double* __restrict s0 = s[0].data();
      const double* __restrict s1 = s[1].data();
      const double* __restrict s2 = s[2].data();
      for (int c = 0; c < n; ++c) {
        const double d0 = (xi[0] - x0[c]) - s0[c], d1 = (xi[1] - x1[c]) - s1[c], d2 = (xi[2] - x2[c]) - s2[c];
        out[c] = d0 * d0 + d1 * d1 + d2 * d2;
      }
    } else {
      for (int c = 0; c < n; ++c) {
        double acc = 0.0;
        for (int a = 0; a < D; ++a) {
          const double d = (xi[a] - x[a][c]) - s[a][c];
          acc = a == 0 ? d * d : acc + d * d;
        }
        out[c] = acc;
      }
    }
  }
};

template <int D>
class NeighbourTree {
 public:
  static constexpr int kLeafSize = 12;

  struct Node {
    Vec<D> lo, hi;
    double hmax;
    int begin, end;   // range in tree order
    int left, right;  // children; -1 for a leaf
  };

  // O(N log N): median splits along the longest axis of each node's bounding box.
  void build(const std::vector<Vec<D>>& pos, const std::vector<double>& h, const Box<D>& box) {
    box_ = box;
    const int n = static_cast<int>(pos.size());
    perm_.resize(n);
    std::iota(perm_.begin(), perm_.end(), std::size_t{0});
    nodes_.clear();
    if (n > 0) {
      // Nodes are numbered in pre-order (a node, its left subtree, its right subtree), which the
      // sizes alone fix, so subtrees built as parallel tasks fill the same nodes as a serial build.
      nodes_.resize(subtree_nodes(n));
#pragma omp parallel if (n > kParallelBuild)
#pragma omp single
      build_node(pos, 0, n, 0);
    }
    x_.resize(n);
    h_.resize(n);
    slot_.resize(n);
#pragma omp parallel for schedule(static) if (n > kParallelBuild)
    for (int k = 0; k < n; ++k) {
      x_[k] = pos[perm_[k]];
      h_[k] = h[perm_[k]];
      slot_[perm_[k]] = k;
    }
    refit_boxes();
  }

  // Tree order: slot k holds input particle permutation()[k]. Reorder the particles by it and
  // call relabel_identity() so query indices are particle indices in the new order.
  const std::vector<std::size_t>& permutation() const { return perm_; }
  void relabel_identity() {
    std::iota(perm_.begin(), perm_.end(), std::size_t{0});
    std::iota(slot_.begin(), slot_.end(), 0);
  }

  // Keep the topology, update positions and h, recompute boxes (for small moves between rebuilds).
  void refit(const std::vector<Vec<D>>& pos, const std::vector<double>& h) {
    for (std::size_t k = 0; k < perm_.size(); ++k) {
      x_[k] = pos[perm_[k]];
      h_[k] = h[perm_[k]];
    }
    refit_boxes();
  }

  // All j with |x - x_j| < radius.
  void gather(const Vec<D>& x, double radius, std::vector<Neighbour<D>>& out) const {
    out.clear();
    if (nodes_.empty()) return;
    const double r2max = radius * radius;
    walk(x, [&](const Node& nd) { return min_dist2(x, nd) < r2max; },
         [&](int k, const Vec<D>& dx, double r2) {
           if (r2 < r2max) out.push_back({static_cast<int>(perm_[k]), r2, dx});
         });
  }

  // All j with |x - x_j| < support * max(h_i, h_j): the pairs that interact in the force sum.
  void symmetric(const Vec<D>& x, double h_i, double support, std::vector<Neighbour<D>>& out) const {
    out.clear();
    if (nodes_.empty()) return;
    walk(x,
         [&](const Node& nd) {
           const double r = support * std::max(h_i, open_hmax(nd));
           return min_dist2(x, nd) < r * r;
         },
         [&](int k, const Vec<D>& dx, double r2) {
           const double r = support * std::max(h_i, h_[k]);
           if (r2 < r * r) out.push_back({static_cast<int>(perm_[k]), r2, dx});
         });
  }

  std::size_t node_count() const { return nodes_.size(); }
  std::size_t size() const { return perm_.size(); }
  const Node& node(int k) const { return nodes_[k]; }
  const Box<D>& box() const { return box_; }
  // Tree slot of input particle i (inverse of permutation()).
  int slot_of(std::size_t i) const { return slot_[i]; }
  // Input particle index at tree slot k.
  int particle_at(int k) const { return static_cast<int>(perm_[k]); }

  // Cells for cached queries: the largest nodes holding at most max_size particles, in tree order
  // (so they partition the slots in increasing order).
  void cells(int max_size, std::vector<int>& out) const {
    out.clear();
    if (nodes_.empty()) return;
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const int k = stack[--top];
      const Node& nd = nodes_[k];
      if (nd.left < 0 || nd.end - nd.begin <= max_size) {
        out.push_back(k);
      } else {
        stack[top++] = nd.right;
        stack[top++] = nd.left;
      }
    }
  }

  // Every image of every j whose distance to the box [lo, hi] is < radius, in tree order: a
  // superset of gather(x, r) for every x in the box and r <= radius.
  void collect_gather(const Vec<D>& lo, const Vec<D>& hi, double radius, CellCache<D>& out) const {
    out.clear();
    if (nodes_.empty()) return;
    const double r2 = radius * radius;
    collect(lo, hi, [&](const Node& nd) { return r2; }, [&](int) { return r2; }, out);
  }

  // Every image of every j whose distance to the box [lo, hi] is < support max(h_query, h_j): a
  // superset of symmetric(x, h, support) for every x in the box and h <= h_query.
  void collect_symmetric(const Vec<D>& lo, const Vec<D>& hi, double h_query, double support,
                         CellCache<D>& out) const {
    out.clear();
    if (nodes_.empty()) return;
    collect(
        lo, hi,
        [&](const Node& nd) {
          const double r = support * std::max(h_query, open_hmax(nd));
          return r * r;
        },
        [&](int k) {
          const double r = support * std::max(h_query, h_[k]);
          return r * r;
        },
        out);
  }

  // Groups the particle indices `idx` by cell (cells(max_size)): group g is the particles
  // members[offsets[g] .. offsets[g+1]) in cell cell_nodes[g], in the order they appear in idx;
  // cells without any of them are left out. Requires every index < size().
  void group_by_cell(const std::vector<int>& idx, int max_size, std::vector<int>& cell_nodes,
                     std::vector<int>& offsets, std::vector<int>& members) const {
    std::vector<int> all;
    cells(max_size, all);
    std::vector<int> cell_of_slot(perm_.size());
    for (int c = 0; c < static_cast<int>(all.size()); ++c)
      for (int k = nodes_[all[c]].begin; k < nodes_[all[c]].end; ++k) cell_of_slot[k] = c;
    std::vector<int> count(all.size() + 1, 0);
    for (int i : idx) ++count[cell_of_slot[slot_[i]] + 1];
    for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
    members.resize(idx.size());
    std::vector<int> fill(count.begin(), count.end() - 1);
    for (int i : idx) members[fill[cell_of_slot[slot_[i]]]++] = i;
    cell_nodes.clear();
    offsets.assign(1, 0);
    for (std::size_t c = 0; c < all.size(); ++c) {
      if (count[c + 1] == count[c]) continue;
      cell_nodes.push_back(all[c]);
      offsets.push_back(count[c + 1]);
    }
  }

  // Largest h in the tree (0 when empty).
  double hmax() const { return nodes_.empty() ? 0.0 : nodes_[0].hmax; }

  // Test-only (InjectedDefects::neighbour_opening, set by the Simulation): symmetric queries open a
  // node by the query's own h, so pairs inside the larger kernel of a neighbour with bigger h but
  // outside the query's own are missed whenever their node is farther than support h_i.
  bool defect_open_own_h = false;

 private:
  Box<D> box_;
  std::vector<Node> nodes_;
  std::vector<std::size_t> perm_;
  std::vector<int> slot_;
  std::vector<Vec<D>> x_;
  std::vector<double> h_;

  // Below this many particles a build runs on one thread; subtrees above kTaskMin become tasks.
  static constexpr int kParallelBuild = 20000, kTaskMin = 4096;

  // Nodes of the subtree over m particles (median splits: m/2 and m - m/2 until a leaf).
  static int subtree_nodes(int m) { return m <= kLeafSize ? 1 : 1 + subtree_nodes(m / 2) + subtree_nodes(m - m / 2); }

  // Builds the subtree over perm_[begin, end) into nodes_[self] and the pre-order slots after it.
  void build_node(const std::vector<Vec<D>>& pos, int begin, int end, int self) {
    nodes_[self] = Node{Vec<D>::Zero(), Vec<D>::Zero(), 0.0, begin, end, -1, -1};
    if (end - begin <= kLeafSize) {
      // A leaf keeps its particles in input order. With the index tie-break below this makes a
      // build over particles already in tree order return the identity and the same nodes, so a
      // tree rebuilt over a restart snapshot is the tree the uninterrupted run kept.
      std::sort(perm_.begin() + begin, perm_.begin() + end);
      return;
    }
    Vec<D> lo = pos[perm_[begin]], hi = lo;
    for (int k = begin + 1; k < end; ++k) {
      lo = lo.cwiseMin(pos[perm_[k]]);
      hi = hi.cwiseMax(pos[perm_[k]]);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const int mid = begin + (end - begin) / 2;
    // Ties broken by index so the split, and hence every sum order, is deterministic.
    std::nth_element(perm_.begin() + begin, perm_.begin() + mid, perm_.begin() + end,
                     [&](std::size_t a, std::size_t b) {
                       const double xa = pos[a][axis], xb = pos[b][axis];
                       return xa < xb || (xa == xb && a < b);
                     });
    const int l = self + 1, r = self + 1 + subtree_nodes(mid - begin);
    nodes_[self].left = l;
    nodes_[self].right = r;
    if (end - begin > kTaskMin) {
      // Named shared: the tasks write disjoint ranges of perm_ and nodes_.
#pragma omp task shared(pos) firstprivate(begin, mid, l)
      build_node(pos, begin, mid, l);
      build_node(pos, mid, end, r);
#pragma omp taskwait
    } else {
      build_node(pos, begin, mid, l);
      build_node(pos, mid, end, r);
    }
  }

  void refit_boxes() {
    for (int n = static_cast<int>(nodes_.size()) - 1; n >= 0; --n) {
      Node& nd = nodes_[n];
      if (nd.left < 0) {
        nd.lo = x_[nd.begin];
        nd.hi = x_[nd.begin];
        nd.hmax = h_[nd.begin];
        for (int k = nd.begin + 1; k < nd.end; ++k) {
          nd.lo = nd.lo.cwiseMin(x_[k]);
          nd.hi = nd.hi.cwiseMax(x_[k]);
          nd.hmax = std::max(nd.hmax, h_[k]);
        }
      } else {
        const Node& a = nodes_[nd.left];
        const Node& b = nodes_[nd.right];
        nd.lo = a.lo.cwiseMin(b.lo);
        nd.hi = a.hi.cwiseMax(b.hi);
        nd.hmax = std::max(a.hmax, b.hmax);
      }
    }
  }

  // The h a symmetric query opens a node with, beside its own: the node's largest h.
  double open_hmax(const Node& nd) const { return defect_open_own_h ? 0.0 : nd.hmax; }

  // Squared distance from x to the node's box, over periodic images on periodic axes.
  double min_dist2(const Vec<D>& x, const Node& nd) const {
    double d2 = 0.0;
    for (int k = 0; k < D; ++k) {
      double d = std::max({nd.lo[k] - x[k], 0.0, x[k] - nd.hi[k]});
      if (box_.periodic[k] && d > 0.0) {
        const double L = box_.length(k);
        const double dp = std::max({nd.lo[k] - (x[k] + L), 0.0, (x[k] + L) - nd.hi[k]});
        const double dm = std::max({nd.lo[k] - (x[k] - L), 0.0, (x[k] - L) - nd.hi[k]});
        d = std::min({d, dp, dm});
      }
      d2 += d * d;
    }
    return d2;
  }

  // Squared distance between the intervals [alo, ahi] and [blo, bhi] (plus its periodic images).
  double gap1(double alo, double ahi, double blo, double bhi, int k) const {
    double d = std::max({blo - ahi, 0.0, alo - bhi});
    if (box_.periodic[k] && d > 0.0) {
      const double L = box_.length(k);
      d = std::min({d, std::max({blo - (ahi + L), 0.0, (alo + L) - bhi}),
                    std::max({blo - (ahi - L), 0.0, (alo - L) - bhi})});
    }
    return d * d;
  }

  template <class NodeR2, class PointR2>
  void collect(const Vec<D>& lo, const Vec<D>& hi, NodeR2&& node_r2, PointR2&& point_r2,
               CellCache<D>& out) const {
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& nd = nodes_[stack[--top]];
      double d2 = 0.0;
      for (int k = 0; k < D; ++k) d2 += gap1(nd.lo[k], nd.hi[k], lo[k], hi[k], k);
      if (!(d2 < node_r2(nd))) continue;
      if (nd.left >= 0) {
        stack[top++] = nd.right;
        stack[top++] = nd.left;
        continue;
      }
      // Per axis, the image shifts (0, +L, -L) under which this leaf can reach the cell.
      const double r2n = node_r2(nd);
      double sh[D][3];
      int ns[D];
      for (int ax = 0; ax < D; ++ax) {
        ns[ax] = 0;
        const int nimg = box_.periodic[ax] ? 3 : 1;
        for (int m = 0; m < nimg; ++m) {
          const double sv = m == 0 ? 0.0 : m == 1 ? box_.length(ax) : -box_.length(ax);
          const double d = gap(nd.lo[ax] + sv, nd.hi[ax] + sv, lo[ax], hi[ax]);
          if (d * d < r2n) sh[ax][ns[ax]++] = sv;
        }
      }
      bool single = true, none = false;
      for (int ax = 0; ax < D; ++ax) {
        single = single && ns[ax] == 1;
        none = none || ns[ax] == 0;
      }
      if (none) continue;
      int images = 1;
      for (int ax = 0; ax < D; ++ax) images *= ns[ax];
      out.reserve_more(images * (nd.end - nd.begin));
      if (single) {
        // The common case: one image per axis.
        double sv[D];
        for (int ax = 0; ax < D; ++ax) sv[ax] = sh[ax][0];
        for (int k = nd.begin; k < nd.end; ++k) {
          double d2p = 0.0;
          for (int ax = 0; ax < D; ++ax) {
            const double y = x_[k][ax] + sv[ax];
            const double d = gap(y, y, lo[ax], hi[ax]);
            d2p += d * d;
          }
          out.push_reserved(x_[k], sv, h_[k], static_cast<int>(perm_[k]), d2p < point_r2(k));
        }
        continue;
      }
      for (int k = nd.begin; k < nd.end; ++k) {
        const double r2 = point_r2(k);
        double g2[D][3];
        for (int ax = 0; ax < D; ++ax)
          for (int m = 0; m < ns[ax]; ++m) {
            const double y = x_[k][ax] + sh[ax][m];
            const double d = gap(y, y, lo[ax], hi[ax]);
            g2[ax][m] = d * d;
          }
        int idx[D] = {};
        while (true) {
          double d2p = 0.0;
          double sv[D];
          for (int ax = 0; ax < D; ++ax) {
            d2p += g2[ax][idx[ax]];
            sv[ax] = sh[ax][idx[ax]];
          }
          if (d2p < r2) out.push_reserved(x_[k], sv, h_[k], static_cast<int>(perm_[k]));
          int ax = 0;
          while (ax < D && ++idx[ax] == ns[ax]) idx[ax++] = 0;
          if (ax == D) break;
        }
      }
    }
  }

  // Gap between the intervals [alo, ahi] and [blo, bhi] (0 when they overlap).
  static double gap(double alo, double ahi, double blo, double bhi) {
    const double d1 = blo - ahi, d2 = alo - bhi;
    const double d = d1 > d2 ? d1 : d2;
    return d > 0.0 ? d : 0.0;
  }

  template <class Open, class Visit>
  void walk(const Vec<D>& x, Open&& open, Visit&& visit) const {
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& nd = nodes_[stack[--top]];
      if (!open(nd)) continue;
      if (nd.left < 0) {
        for (int k = nd.begin; k < nd.end; ++k) {
          const Vec<D> dx = box_.separation(x, x_[k]);
          visit(k, dx, dx.squaredNorm());
        }
      } else {
        stack[top++] = nd.right;
        stack[top++] = nd.left;
      }
    }
  }
};

// Bounding box and largest h of the particles members[b..e): the query region of one cell.
template <int D>
void cell_extent(const std::vector<Vec<D>>& pos, const std::vector<double>& h, const std::vector<int>& members,
                 int b, int e, Vec<D>& lo, Vec<D>& hi, double& hmax) {
  lo = hi = pos[members[b]];
  hmax = h[members[b]];
  for (int a = b + 1; a < e; ++a) {
    lo = lo.cwiseMin(pos[members[a]]);
    hi = hi.cwiseMax(pos[members[a]]);
    hmax = std::max(hmax, h[members[a]]);
  }
}

// Brute-force twins of the tree queries: O(N) per query, for tests only.
template <int D>
std::vector<int> brute_force_gather(const std::vector<Vec<D>>& pos, const Box<D>& box, const Vec<D>& x,
                                    double radius) {
  std::vector<int> out;
  for (std::size_t j = 0; j < pos.size(); ++j)
    if (box.separation(x, pos[j]).squaredNorm() < radius * radius) out.push_back(static_cast<int>(j));
  return out;
}

template <int D>
std::vector<int> brute_force_symmetric(const std::vector<Vec<D>>& pos, const std::vector<double>& h,
                                       const Box<D>& box, const Vec<D>& x, double h_i, double support) {
  std::vector<int> out;
  for (std::size_t j = 0; j < pos.size(); ++j) {
    const double r = support * std::max(h_i, h[j]);
    if (box.separation(x, pos[j]).squaredNorm() < r * r) out.push_back(static_cast<int>(j));
  }
  return out;
}

}  // namespace aprsph
