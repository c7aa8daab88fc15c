// MpiDomain<D>: a Simulation's share of a domain decomposed over MPI processes (built with
// APRSPH_MPI; see solver/driver/domain.hpp for the hooks). Each process owns the particles whose
// Morton keys fall in its contiguous range of the key line; the ranges are cut so that each holds
// as many particles as the others, and recut when the largest share exceeds the mean by more than
// imbalance_threshold. Ghosts are the other processes' particles within kernel reach of one of
// this share's pieces (the bounding boxes of its particles in coarse Morton cells; periodic images
// included): sent with every field before the tree build and refreshed (h, rho, Omega, alpha and
// the rest) after the density pass, so the density and force sums of an owned particle see
// exactly the neighbours the single-process run sees.
// Particles travel as raw bytes of the particle set's field list, so a new field needs no code here.
#pragma once
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/core/error.hpp"
#include "solver/driver/domain.hpp"
#include "solver/mpi/all_reduce.hpp"
#include "solver/mpi/morton.hpp"

namespace aprsph {

template <int D>
class MpiDomain final : public Domain<D> {
 public:
  // reach_factor: the growth of h during a density pass that the ghosts allow for before the
  // exchange is redone (h changes by a few per cent per Courant-limited step).
  explicit MpiDomain(MPI_Comm comm, double reach_factor = 1.1) : comm_(comm), reach_factor_(reach_factor) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    next_factor_ = reach_factor_;
  }

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  double imbalance_threshold = 0.05;
  // A density pass that fails with ghosts chosen this far (in kernel supports of h) fails alone.
  static constexpr double kMaxReach = 8.0;
  // Test-only: ghosts keep the values they were sent with before the density pass.
  bool defect_stale_ghosts = false;

  // Figures of the last exchange (ghosts held until the force pass ended, the owned particles) and
  // totals over the run (bytes sent, recuts of the ranges, particles migrated), this process.
  long ghosts() const { return ghost_count_; }
  long owned() const { return owned_count_; }
  double bytes_sent() const { return bytes_sent_; }
  long recuts() const { return recuts_; }
  long migrated() const { return migrated_; }

  // Keeps this process's share of a scene that every process built whole (the same particles in
  // the same order everywhere, as a problem's setup makes them). Without it, such a scene would be
  // held P times over. A scene built in parts needs no call: the first exchange cuts the ranges.
  // Throws InputError on every process when the processes hold different sets (counts, ids or
  // positions differ), which would otherwise lose or duplicate particles.
  void take_share(ParticleSet<D>& p, const Box<D>& box) override {
    // FNV-1a over the ids and the positions' bits: equal on every process for the same set.
    std::uint64_t hash = 1469598103934665603ull;
    const auto mix = [&](const void* data, std::size_t bytes) {
      const auto* c = static_cast<const unsigned char*>(data);
      for (std::size_t k = 0; k < bytes; ++k) hash = (hash ^ c[k]) * 1099511628211ull;
    };
    for (std::size_t i = 0; i < p.size(); ++i) {
      mix(&p.id[i], sizeof(p.id[i]));
      mix(p.pos[i].data(), sizeof(double) * D);
    }
    const std::uint64_t mine[2] = {hash, static_cast<std::uint64_t>(p.size())};
    std::uint64_t lo_set[2], hi_set[2];
    MPI_Allreduce(mine, lo_set, 2, MPI_UINT64_T, MPI_MIN, comm_);
    MPI_Allreduce(mine, hi_set, 2, MPI_UINT64_T, MPI_MAX, comm_);
    if (lo_set[0] != hi_set[0] || lo_set[1] != hi_set[1])
      throw InputError("take_share: the processes hold different particle sets (" + std::to_string(lo_set[1]) +
                       " to " + std::to_string(hi_set[1]) + " particles); each must hold the whole scene alike");
    Vec<D> lo = Vec<D>::Constant(INFINITY), hi = Vec<D>::Constant(-INFINITY);
    for (const auto& x : p.pos) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
    set_frame(box, lo, hi);
    const std::vector<std::uint64_t> keys = keys_of(p);
    std::vector<long> hist(std::size_t{1} << kMortonBinBits<D>, 0);
    for (auto k : keys) ++hist[morton_bin<D>(k)];
    cut_from(hist);
    std::vector<char> drop(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) drop[i] = owner_of(keys[i]) != rank_;
    p.remove_if(drop);
  }

  // Every process's owned particles on `root`, sorted by id (an empty set on the other processes).
  ParticleSet<D> gather(const ParticleSet<D>& p) const override { return gather_on(p, 0); }
  ParticleSet<D> gather_on(const ParticleSet<D>& p, int root) const {
    std::vector<int> all(p.size());
    std::iota(all.begin(), all.end(), 0);
    std::vector<char> mine;
    pack(p, all, nullptr, mine);
    // Counted in particle records, not bytes: an int of bytes overflows at 2^31 bytes on the root
    // (a 3D Noh of 15.6 million particles on 2 processes did).
    const RecordType rec(particle_bytes(p, false));
    const int my_count = checked_count(p.size());
    std::vector<int> counts(size_), displs(size_, 0);
    MPI_Gather(&my_count, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm_);
    std::vector<char> buf;
    if (rank_ == root) {
      long total = 0;
      for (int r = 0; r < size_; ++r) {
        displs[r] = checked_count(static_cast<std::size_t>(total));
        total += counts[r];
      }
      checked_count(static_cast<std::size_t>(total));
      buf.resize(static_cast<std::size_t>(total) * rec.bytes);
    }
    MPI_Gatherv(mine.data(), my_count, rec.type, buf.data(), counts.data(), displs.data(), rec.type, root, comm_);
    // The id allocator continues past every id any process has handed out.
    std::uint64_t next = p.ids.next;
    MPI_Reduce(rank_ == root ? MPI_IN_PLACE : &next, &next, 1, MPI_UINT64_T, MPI_MAX, root, comm_);
    ParticleSet<D> out = empty_like(p);
    if (rank_ != root) return out;
    out.ids.next = next;
    out.ids.stride = p.ids.stride;
    unpack_append(out, buf, nullptr);
    std::vector<std::size_t> order(out.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return out.id[a] < out.id[b]; });
    out.reorder(order);
    return out;
  }

  void exchange(ParticleSet<D>& p, const Box<D>& box, double support, std::vector<double>& carried) override {
    if (!ghost_.empty() && std::find(ghost_.begin(), ghost_.end(), 1) != ghost_.end())
      throw std::logic_error("MpiDomain::exchange: the particle set still holds ghosts");
    carried.resize(p.size(), INFINITY);
    migrate(p, box, carried);
    owned_count_ = static_cast<long>(p.size());
    choose_ghosts(p, box, support, carried);
  }

  void reordered(const std::vector<std::size_t>& order) override {
    std::vector<std::size_t> inv(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) inv[order[k]] = k;
    std::vector<char> g(order.size());
    std::vector<double> hx(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      g[k] = ghost_[order[k]];
      hx[k] = h_exchanged_[order[k]];
    }
    ghost_ = std::move(g);
    h_exchanged_ = std::move(hx);
    for (auto& list : send_) for (int& i : list) i = static_cast<int>(inv[static_cast<std::size_t>(i)]);
    for (int& i : ghost_slots_) i = static_cast<int>(inv[static_cast<std::size_t>(i)]);
  }

  // Only the fields the density pass, the switch and the velocity gradient write between the
  // exchange and the force pass travel (refreshed()); the ghosts arrived with the rest. The
  // agreement tests fail if one the force pass reads is missing (stale ghosts: 4e-4 to 2e-2).
  void refresh_ghosts(ParticleSet<D>& p) override {
    if (defect_stale_ghosts) return;
    std::vector<std::vector<char>> out(size_);
    for (int r = 0; r < size_; ++r) pack(p, send_[r], nullptr, out[r], refreshed);
    const std::size_t per = particle_bytes(p, false, refreshed);
    std::vector<char> in = all_to_all(out, per);
    if (in.size() != per * ghost_slots_.size()) throw std::logic_error("MpiDomain: ghost refresh size mismatch");
    const char* src = in.data();
    for (int slot : ghost_slots_) {
      const std::size_t i = static_cast<std::size_t>(slot);
      p.for_each_field([&](const FieldInfo& f, auto& v) {
        if (!refreshed(f)) return;
        std::memcpy(static_cast<void*>(&v[i]), src, sizeof(v[i]));
        src += sizeof(v[i]);
      });
    }
  }

  typename Domain<D>::Reach reach_exceeded(const ParticleSet<D>& p, bool failed) override {
    using R = typename Domain<D>::Reach;
    double state[2] = {0.0, failed ? 1.0 : 0.0};  // the largest growth of h, and any failure
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!ghost_[i]) state[0] = std::max(state[0], p.h[i] / h_exchanged_[i]);
    MPI_Allreduce(MPI_IN_PLACE, state, 2, MPI_DOUBLE, MPI_MAX, comm_);
    if (state[1] > 0.0) {  // a failed pass: twice the reach, up to kMaxReach
      if (used_factor_ >= kMaxReach) return R::given_up;
      next_factor_ = std::min(kMaxReach, 2.0 * used_factor_);
      return R::redo;
    }
    if (state[0] <= used_factor_) {
      next_factor_ = reach_factor_;
      return R::enough;
    }
    next_factor_ = 1.1 * state[0];  // room for the grown h
    return R::redo;
  }

  const std::vector<char>& ghost_mask() const override { return ghost_; }

  void ghosts_dropped() override {
    std::vector<char> g;
    std::vector<double> hx;
    for (std::size_t i = 0; i < ghost_.size(); ++i)
      if (!ghost_[i]) {
        g.push_back(0);
        hx.push_back(h_exchanged_[i]);
      }
    ghost_ = std::move(g);
    h_exchanged_ = std::move(hx);
    for (auto& list : send_) list.clear();
    ghost_slots_.clear();
  }

  double min_over_processes(double x) override { return all_reduce(x, MPI_MIN, comm_); }

  void sum_over_processes(std::vector<double>& x) override {
    MPI_Allreduce(MPI_IN_PLACE, x.data(), static_cast<int>(x.size()), MPI_DOUBLE, MPI_SUM, comm_);
  }

  std::vector<double> gather_everywhere(const std::vector<double>& x) override {
    std::vector<double> all(x.size() * static_cast<std::size_t>(size_));
    MPI_Allgather(x.data(), static_cast<int>(x.size()), MPI_DOUBLE, all.data(), static_cast<int>(x.size()), MPI_DOUBLE,
                  comm_);
    return all;
  }

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  double reach_factor_, next_factor_, used_factor_ = 1.0;
  std::vector<std::uint32_t> cut_;    // rank r owns the histogram bins [cut_[r], cut_[r+1])
  std::vector<char> ghost_;           // per particle: 1 for a ghost
  std::vector<double> h_exchanged_;   // per particle: h when the ghosts were chosen
  std::vector<std::vector<int>> send_ = std::vector<std::vector<int>>(1);  // owned sent to each rank as ghosts
  std::vector<int> ghost_slots_;      // the ghosts' indices, in the order they arrived
  long ghost_count_ = 0, owned_count_ = 0, recuts_ = 0, migrated_ = 0;
  double bytes_sent_ = 0.0;

  // An empty set with the modules (so the fields) of p.
  static ParticleSet<D> empty_like(const ParticleSet<D>& p) {
    ParticleSet<D> out;
    p.for_each_field([&](const FieldInfo& info, const auto&) { out.enable(info.module); });
    return out;
  }

  // The box the keys are taken in: the domain's on periodic axes; on open axes the particles'
  // extent [lo, hi] and 5% more on each side, fixed until the next recut (a particle outside it
  // takes the key of the nearest face).
  Vec<D> frame_lo_ = Vec<D>::Zero(), frame_hi_ = Vec<D>::Ones();
  void set_frame(const Box<D>& box, const Vec<D>& lo, const Vec<D>& hi) {
    for (int k = 0; k < D; ++k) {
      if (box.periodic[k] || !(hi[k] >= lo[k])) {
        frame_lo_[k] = box.lo[k];
        frame_hi_[k] = box.hi[k];
        continue;
      }
      const double margin = 0.05 * std::max(hi[k] - lo[k], 1e-12 * std::max(1.0, std::abs(lo[k])));
      frame_lo_[k] = lo[k] - margin;
      frame_hi_[k] = hi[k] + margin;
    }
  }
  // The same frame on every process: the extent of all their particles.
  void set_frame_everywhere(const ParticleSet<D>& p, const Box<D>& box) {
    std::vector<double> ext(2 * D);
    for (int k = 0; k < D; ++k) {
      ext[k] = INFINITY;       // -min
      ext[D + k] = -INFINITY;  // max
    }
    for (const auto& x : p.pos)
      for (int k = 0; k < D; ++k) {
        ext[k] = std::min(ext[k], x[k]);
        ext[D + k] = std::max(ext[D + k], x[k]);
      }
    for (int k = 0; k < D; ++k) ext[k] = -ext[k];
    MPI_Allreduce(MPI_IN_PLACE, ext.data(), 2 * D, MPI_DOUBLE, MPI_MAX, comm_);
    Vec<D> lo, hi;
    for (int k = 0; k < D; ++k) {
      lo[k] = -ext[k];
      hi[k] = ext[D + k];
    }
    set_frame(box, lo, hi);
  }

  std::vector<std::uint64_t> keys_of(const ParticleSet<D>& p) const {
    std::vector<std::uint64_t> k(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) k[i] = morton_key<D>(p.pos[i], frame_lo_, frame_hi_);
    return k;
  }

  // Cuts the bins into size_ ranges of equal counts: rank r starts at the first bin before which
  // r/size_ of all particles lie (integer arithmetic, so every process finds the same cut).
  void cut_from(const std::vector<long>& hist) {
    const long total = std::accumulate(hist.begin(), hist.end(), 0L);
    cut_.assign(static_cast<std::size_t>(size_) + 1, static_cast<std::uint32_t>(hist.size()));
    cut_[0] = 0;
    long before = 0;
    int r = 1;
    for (std::size_t b = 0; b < hist.size() && r < size_; ++b) {
      while (r < size_ && before * size_ >= static_cast<long>(r) * total) cut_[r++] = static_cast<std::uint32_t>(b);
      before += hist[b];
    }
    ++recuts_;
  }

  int owner_of(std::uint64_t key) const {
    const std::uint32_t b = morton_bin<D>(key);
    return static_cast<int>(std::upper_bound(cut_.begin(), cut_.end(), b) - cut_.begin()) - 1;
  }

  static bool every_field(const FieldInfo&) { return true; }
  // What the density pass (h, rho, omega, psi, div v), the switch (alpha) and the physical
  // viscosity's velocity gradient (dvdx) write; the force pass reads them of its neighbours.
  static bool refreshed(const FieldInfo& f) {
    for (const char* name : {"h", "rho", "omega", "psi", "divv", "alpha", "dvdx"})
      if (f.name == name) return true;
    return false;
  }
  using FieldFilter = bool (*)(const FieldInfo&);

  static std::size_t particle_bytes(const ParticleSet<D>& p, bool with_carried, FieldFilter keep = every_field) {
    std::size_t n = with_carried ? sizeof(double) : 0;
    p.for_each_field([&](const FieldInfo& f, const auto& v) {
      if (keep(f)) n += sizeof(typename std::decay_t<decltype(v)>::value_type);
    });
    return n;
  }

  static void pack(const ParticleSet<D>& p, const std::vector<int>& which, const std::vector<double>* carried,
                   std::vector<char>& buf, FieldFilter keep = every_field) {
    buf.resize(which.size() * particle_bytes(p, carried != nullptr, keep));
    char* dst = buf.data();
    for (int i : which) {
      p.for_each_field([&](const FieldInfo& f, const auto& v) {
        if (!keep(f)) return;
        std::memcpy(dst, static_cast<const void*>(&v[static_cast<std::size_t>(i)]), sizeof(v[0]));
        dst += sizeof(v[0]);
      });
      if (carried) {
        std::memcpy(dst, &(*carried)[static_cast<std::size_t>(i)], sizeof(double));
        dst += sizeof(double);
      }
    }
  }

  static void unpack_append(ParticleSet<D>& p, const std::vector<char>& buf, std::vector<double>* carried) {
    const std::size_t per = particle_bytes(p, carried != nullptr);
    if (per == 0 || buf.size() % per != 0) throw std::logic_error("MpiDomain: a particle buffer of the wrong size");
    const std::size_t n0 = p.size(), n = buf.size() / per;
    p.resize(n0 + n);
    if (carried) carried->resize(n0 + n);
    const char* src = buf.data();
    for (std::size_t i = n0; i < n0 + n; ++i) {
      p.for_each_field([&](const FieldInfo&, auto& v) {
        std::memcpy(static_cast<void*>(&v[i]), src, sizeof(v[i]));
        src += sizeof(v[i]);
      });
      if (carried) {
        std::memcpy(&(*carried)[i], src, sizeof(double));
        src += sizeof(double);
      }
    }
  }

  // One packed particle record of `bytes` bytes as an MPI datatype, so message counts and offsets
  // are in particles.
  struct RecordType {
    MPI_Datatype type;
    std::size_t bytes;
    explicit RecordType(std::size_t b) : bytes(b) {
      MPI_Type_contiguous(static_cast<int>(b), MPI_BYTE, &type);
      MPI_Type_commit(&type);
    }
    ~RecordType() { MPI_Type_free(&type); }
    RecordType(const RecordType&) = delete;
    RecordType& operator=(const RecordType&) = delete;
  };
  static int checked_count(std::size_t n) {
    if (n > static_cast<std::size_t>(INT32_MAX))
      throw std::runtime_error("MpiDomain: more than 2^31 particles in one message");
    return static_cast<int>(n);
  }

  // Sends out[r] (whole records of `per` bytes) to rank r; returns what arrived, in rank order.
  std::vector<char> all_to_all(const std::vector<std::vector<char>>& out, std::size_t per) {
    const RecordType rec(per);
    std::vector<int> sc(size_), rc(size_), sd(size_, 0), rd(size_, 0);
    for (int r = 0; r < size_; ++r) {
      if (out[r].size() % per != 0) throw std::logic_error("MpiDomain: a message of partial records");
      sc[r] = checked_count(out[r].size() / per);
      bytes_sent_ += r == rank_ ? 0.0 : static_cast<double>(out[r].size());
    }
    MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, comm_);
    std::vector<char> send;
    long sent = 0;
    for (int r = 0; r < size_; ++r) {
      sd[r] = checked_count(static_cast<std::size_t>(sent));
      sent += sc[r];
      send.insert(send.end(), out[r].begin(), out[r].end());
    }
    long total = 0;
    for (int r = 0; r < size_; ++r) {
      rd[r] = checked_count(static_cast<std::size_t>(total));
      total += rc[r];
    }
    std::vector<char> in(static_cast<std::size_t>(total) * per);
    MPI_Alltoallv(send.data(), sc.data(), sd.data(), rec.type, in.data(), rc.data(), rd.data(), rec.type, comm_);
    return in;
  }

  // Particles whose key left this range go to their new owner; the ranges are recut first when
  // the shares they would give are out of balance.
  void migrate(ParticleSet<D>& p, const Box<D>& box, std::vector<double>& carried) {
    std::vector<std::uint64_t> keys = keys_of(p);
    auto owners = [&] {
      std::vector<int> o(p.size());
      for (std::size_t i = 0; i < p.size(); ++i) o[i] = owner_of(keys[i]);
      return o;
    };
    std::vector<int> owner;
    bool recut = cut_.size() != static_cast<std::size_t>(size_) + 1;
    if (!recut) {
      owner = owners();
      std::vector<long> load(size_, 0);
      for (int o : owner) ++load[o];
      MPI_Allreduce(MPI_IN_PLACE, load.data(), size_, MPI_LONG, MPI_SUM, comm_);
      const long total = std::accumulate(load.begin(), load.end(), 0L);
      const long largest = *std::max_element(load.begin(), load.end());
      recut = total > 0 && static_cast<double>(largest) * size_ > (1.0 + imbalance_threshold) * static_cast<double>(total);
    }
    if (recut) {
      set_frame_everywhere(p, box);
      keys = keys_of(p);
      std::vector<long> hist(std::size_t{1} << kMortonBinBits<D>, 0);
      for (auto k : keys) ++hist[morton_bin<D>(k)];
      MPI_Allreduce(MPI_IN_PLACE, hist.data(), static_cast<int>(hist.size()), MPI_LONG, MPI_SUM, comm_);
      cut_from(hist);
      owner = owners();
    }
    std::vector<std::vector<int>> leave(size_);
    std::vector<char> gone(p.size(), 0);
    for (std::size_t i = 0; i < p.size(); ++i)
      if (owner[i] != rank_) {
        leave[owner[i]].push_back(static_cast<int>(i));
        gone[i] = 1;
      }
    std::vector<std::vector<char>> out(size_);
    for (int r = 0; r < size_; ++r) {
      pack(p, leave[r], &carried, out[r]);
      migrated_ += static_cast<long>(leave[r].size());
    }
    const std::vector<char> in = all_to_all(out, particle_bytes(p, true));
    p.remove_if(gone);
    std::size_t w = 0;
    for (std::size_t r = 0; r < gone.size(); ++r)
      if (!gone[r]) carried[w++] = carried[r];
    carried.resize(w);
    unpack_append(p, in, &carried);
  }

  // Distance between the boxes [alo, ahi] and [blo, bhi] (a point is a box with alo = ahi), with
  // the nearest periodic image on periodic axes.
  static double gap(const Vec<D>& alo, const Vec<D>& ahi, const Vec<D>& blo, const Vec<D>& bhi, const Box<D>& box) {
    double d2 = 0.0;
    for (int k = 0; k < D; ++k) {
      auto axis_gap = [&](double shift) { return std::max({0.0, blo[k] + shift - ahi[k], alo[k] - bhi[k] - shift}); };
      double d = axis_gap(0.0);
      if (box.periodic[k]) d = std::min({d, axis_gap(box.length(k)), axis_gap(-box.length(k))});
      d2 += d * d;
    }
    return std::sqrt(d2);
  }

  // A piece of a share: the bounding box and largest h of its particles in one coarse Morton cell.
  struct Piece {
    Vec<D> lo, hi;
    double h_max;
  };
  static constexpr int kPieceValues = 2 * D + 1;
  // Coarse cells: 3 bits per axis in 3D, 4 in 2D, 8 in 1D, so a share is described by at most 512
  // (3D) or 256 pieces, and its ghosts are chosen against the pieces rather than one box, which a
  // Morton range made of disjoint parts would make far too large.
  static constexpr int kPieceBits = D == 3 ? 9 : 8;

  void choose_ghosts(ParticleSet<D>& p, const Box<D>& box, double support, std::vector<double>& carried) {
    used_factor_ = next_factor_;
    const std::size_t n = p.size();
    // This share's pieces.
    std::vector<int> piece_of(n);
    std::vector<Piece> mine;
    {
      std::vector<int> slot(std::size_t{1} << kPieceBits, -1);
      for (std::size_t i = 0; i < n; ++i) {
        const auto c = static_cast<std::size_t>(morton_key<D>(p.pos[i], frame_lo_, frame_hi_) >> (kMortonBits<D> - kPieceBits));
        if (slot[c] < 0) {
          slot[c] = static_cast<int>(mine.size());
          mine.push_back({p.pos[i], p.pos[i], 0.0});
        }
        Piece& pc = mine[static_cast<std::size_t>(slot[c])];
        pc.lo = pc.lo.cwiseMin(p.pos[i]);
        pc.hi = pc.hi.cwiseMax(p.pos[i]);
        pc.h_max = std::max(pc.h_max, p.h[i]);
        piece_of[i] = slot[c];
      }
    }
    // Every share's pieces, on every process.
    std::vector<double> flat;
    for (const Piece& pc : mine) {
      for (int k = 0; k < D; ++k) flat.push_back(pc.lo[k]);
      for (int k = 0; k < D; ++k) flat.push_back(pc.hi[k]);
      flat.push_back(pc.h_max);
    }
    std::vector<int> counts(size_), displs(size_, 0);
    const int my_count = static_cast<int>(flat.size());
    MPI_Allgather(&my_count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
    for (int r = 1; r < size_; ++r) displs[r] = displs[r - 1] + counts[r - 1];
    std::vector<double> all(static_cast<std::size_t>(displs[size_ - 1] + counts[size_ - 1]));
    MPI_Allgatherv(flat.data(), my_count, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, comm_);
    auto piece = [&](std::size_t at) {
      Piece pc;
      for (int k = 0; k < D; ++k) {
        pc.lo[k] = all[at + k];
        pc.hi[k] = all[at + D + k];
      }
      pc.h_max = all[at + 2 * D];
      return pc;
    };
    // Particle i goes to rank r when it lies within reach of one of r's pieces: the support of
    // the larger h of the two (the piece's largest), with room for h to grow by used_factor_.
    send_.assign(size_, {});
    for (int r = 0; r < size_; ++r) {
      if (r == rank_) continue;
      std::vector<Piece> theirs;
      for (int at = displs[r]; at < displs[r] + counts[r]; at += kPieceValues) theirs.push_back(piece(static_cast<std::size_t>(at)));
      // Their pieces near each of mine.
      std::vector<std::vector<int>> near(mine.size());
      for (std::size_t a = 0; a < mine.size(); ++a)
        for (std::size_t b = 0; b < theirs.size(); ++b) {
          const double reach = used_factor_ * support * std::max(mine[a].h_max, theirs[b].h_max);
          if (gap(mine[a].lo, mine[a].hi, theirs[b].lo, theirs[b].hi, box) < reach) near[a].push_back(static_cast<int>(b));
        }
      for (std::size_t i = 0; i < n; ++i)
        for (int b : near[static_cast<std::size_t>(piece_of[i])]) {
          const Piece& t = theirs[static_cast<std::size_t>(b)];
          if (gap(p.pos[i], p.pos[i], t.lo, t.hi, box) < used_factor_ * support * std::max(t.h_max, p.h[i])) {
            send_[r].push_back(static_cast<int>(i));
            break;
          }
        }
    }
    std::vector<std::vector<char>> out(size_);
    for (int r = 0; r < size_; ++r) pack(p, send_[r], &carried, out[r]);
    const std::vector<char> in = all_to_all(out, particle_bytes(p, true));
    h_exchanged_ = p.h;
    unpack_append(p, in, &carried);
    ghost_count_ = static_cast<long>(p.size() - n);
    ghost_.assign(p.size(), 0);
    ghost_slots_.resize(static_cast<std::size_t>(ghost_count_));
    for (std::size_t k = 0; k < ghost_slots_.size(); ++k) {
      ghost_[n + k] = 1;
      ghost_slots_[k] = static_cast<int>(n + k);
    }
    h_exchanged_.resize(p.size(), INFINITY);
  }
};

}  // namespace aprsph
