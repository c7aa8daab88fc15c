// The run-time invariants of InvariantMonitor<D>, instantiated for 1, 2 and 3 dimensions.
#include "verification/runner/invariants.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "solver/apr/apr.hpp"
#include "solver/hydro/density.hpp"
#include "solver/kernels/kernels.hpp"
#include "verification/runner/run_state.hpp"

namespace aprsph::verification {

namespace {

// The particle count beyond which the masses are not a handful of base values (then not checked).
constexpr std::size_t kMaxBaseMasses = 16;
// Pairs this close (relative, in r^2) to the interaction radius are left out of the comparison: a
// different rounding of the same separation could put them on either side.
constexpr double kBoundaryBand = 1e-12;

// SplitMix64 (Steele, Lea & Flood 2014): the sample of particles, the same for any thread count.
std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

template <int D>
int default_level(const Simulation<D>& sim) {
  for (const auto& m : sim.modules())
    if (const auto* apr = dynamic_cast<const Apr<D>*>(m.get())) return apr->config().default_level();
  return 0;
}

template <int D>
double base_mass(const ParticleSet<D>& p, std::size_t i, int level0) {
  const int level = p.apr_enabled() ? p.level[i] : level0;
  return std::ldexp(p.mass[i], level - level0);
}

std::string describe_difference(const std::vector<int>& want, const std::vector<int>& got, const char* query) {
  std::vector<int> missing, extra;
  std::set_difference(want.begin(), want.end(), got.begin(), got.end(), std::back_inserter(missing));
  std::set_difference(got.begin(), got.end(), want.begin(), want.end(), std::back_inserter(extra));
  std::ostringstream os;
  os << query << " misses " << missing.size() << " and adds " << extra.size() << " of " << want.size() << " pairs";
  return os.str();
}

}  // namespace

template <int D>
InvariantMonitor<D>::InvariantMonitor(Simulation<D>& sim, const InvariantSettings& settings) : settings_(settings) {
  sim.audit_limiter = static_cast<std::size_t>(std::max(0L, settings.sample));
  const int level0 = default_level(sim);
  for (std::size_t i = 0; i < sim.particles.size(); ++i) base_masses_.push_back(base_mass(sim.particles, i, level0));
  std::sort(base_masses_.begin(), base_masses_.end());
  base_masses_.erase(std::unique(base_masses_.begin(), base_masses_.end()), base_masses_.end());
}

template <int D>
void InvariantMonitor<D>::after_step(const Simulation<D>& sim, long steps, bool last) {
  if (!due(steps, last)) return;
  last_checked_ = steps;
  check_now(sim, steps);
}

template <int D>
void InvariantMonitor<D>::check_now(const Simulation<D>& sim, long steps) {
  if (sim.integrator.individual_timesteps && sim.integrator.limiter) {
    // The solver audits at every pass of the limiter; its running totals are the tally.
    const LimiterAudit& a = sim.limiter_audit;
    InvariantTally& t = tally_["bins"];
    t.checked = a.checked;
    t.violations = a.violations;
    if (a.violations > 0 && t.first.empty()) {
      std::ostringstream os;
      os << "step " << a.first_step << ", particle " << a.first_id << ": its bin minus that of neighbour "
         << a.first_neighbour << " is " << a.first_gap << " (the limiter allows at most "
         << sim.integrator.max_bin_difference() << ")";
      t.first = os.str();
    }
  }
  if (sim.tree().size() == sim.particles.size()) check_neighbours_and_density(sim, steps);
  if (base_masses_.size() <= kMaxBaseMasses) check_masses(sim, steps);
  check_ids(sim, steps);
}

// For each sampled particle i, one O(N) pass gives the brute-force pairs (r < R max(h_i, h_j)),
// the gather set (r < R h_i) and the kernel sums at h_i; the tree's three queries the solver uses
// (walk, cell cache, gather) must return exactly those pairs, and rho_i, h_i the relation with
// h_fact and the sum. Bound of the sum: the h-rho iteration stops when its step |dh/h| is below
// h_tolerance, and f'(h) = Omega D rho / h, so |sum / rho - 1| < D Omega tol per Newton step;
// 8 D tol allows a last bisection step (twice the step) and Omega up to 2, plus 1e-12 of round-off.
template <int D>
void InvariantMonitor<D>::check_neighbours_and_density(const Simulation<D>& sim, long steps) {
  const auto& p = sim.particles;
  const std::size_t n = p.size();
  if (n == 0) return;
  const auto& cfg = sim.hydro;
  const double support = kernels::support_radius(cfg.kernel);
  const double tol_sum = 8.0 * D * cfg.h_tolerance + 1e-12;
  const bool scaled = p.h_scale.size() == n;
  const std::size_t count = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(0L, settings_.sample)));
  tally_["neighbours"], tally_["h_rho"];  // listed even when nothing is sampled (their gates then fail)
  std::vector<Neighbour<D>> nb;
  CellCache<D> cache;
  std::vector<int> sel, want_sym, want_gather, got;
  kernels::dispatch<D>(cfg.kernel, [&](auto kernel) {
    using K = decltype(kernel);
    for (std::size_t s = 0; s < count; ++s) {
      const std::size_t i = count == n ? s : splitmix(static_cast<std::uint64_t>(steps) * 7919u + s) % n;
      const Vec<D> xi = p.pos[i];
      const double hi = p.h[i];
      want_sym.clear();
      want_gather.clear();
      double rho_sum = 0.0, n_sum = 0.0;
      for (std::size_t j = 0; j < n; ++j) {
        const double r2 = sim.box.separation(xi, p.pos[j]).squaredNorm();
        const double rs = support * std::max(hi, p.h[j]), rg = support * hi;
        if (std::abs(r2 - rs * rs) > kBoundaryBand * rs * rs && r2 < rs * rs) want_sym.push_back(static_cast<int>(j));
        if (r2 < rg * rg) {
          if (std::abs(r2 - rg * rg) > kBoundaryBand * rg * rg) want_gather.push_back(static_cast<int>(j));
          const double w = K::w(std::sqrt(r2), hi);
          rho_sum += p.mass[j] * w;
          n_sum += w;
        }
      }
      // The found pairs in the ambiguous band are dropped too, so only clear misses and additions count.
      auto compare = [&](const std::vector<int>& want, std::vector<int> found, const char* query, bool gather) {
        found.erase(std::remove_if(found.begin(), found.end(),
                                   [&](int j) {
                                     const double r2 = sim.box.separation(xi, p.pos[j]).squaredNorm();
                                     const double r = support * (gather ? hi : std::max(hi, p.h[j]));
                                     return std::abs(r2 - r * r) <= kBoundaryBand * r * r;
                                   }),
                    found.end());
        std::sort(found.begin(), found.end());
        if (found != want) record("neighbours", steps, sim, p.id[i], describe_difference(want, found, query));
      };
      ++tally_["neighbours"].checked;
      sim.tree().symmetric(xi, hi, support, nb);
      got.clear();
      for (const auto& x : nb) got.push_back(x.j);
      compare(want_sym, got, "tree.symmetric", false);
      sim.tree().collect_symmetric(xi, xi, hi, support, cache);
      cache.select_symmetric(xi, hi, support, sel);
      got.clear();
      for (int k : sel) got.push_back(cache.j[k]);
      compare(want_sym, got, "cell cache (symmetric)", false);
      sim.tree().gather(xi, support * hi, nb);
      got.clear();
      for (const auto& x : nb) got.push_back(x.j);
      compare(want_gather, got, "tree.gather", true);

      ++tally_["h_rho"].checked;
      const double scale = scaled ? p.h_scale[i] : 1.0;
      std::ostringstream os;
      os.precision(6);
      if (cfg.number_density_h) {
        const double dn = n_sum / density_from_h<D>(scale, hi, cfg.h_fact) - 1.0;
        const double dr = rho_sum / p.rho[i] - 1.0;
        if (!(std::abs(dn) <= tol_sum) || !(std::abs(dr) <= 1e-10)) {
          os << "number density sum / (h_fact / h)^d - 1 = " << dn << ", mass sum / rho - 1 = " << dr;
          record("h_rho", steps, sim, p.id[i], os.str());
        }
      } else {
        const double dh = density_from_h<D>(p.mass[i] * scale, hi, cfg.h_fact) / p.rho[i] - 1.0;
        const double dr = rho_sum / p.rho[i] - 1.0;
        if (!(std::abs(dh) <= 1e-12) || !(std::abs(dr) <= tol_sum)) {
          os << "m (h_fact / h)^d / rho - 1 = " << dh << ", kernel sum / rho - 1 = " << dr << " (bound " << tol_sum
             << ")";
          record("h_rho", steps, sim, p.id[i], os.str());
        }
      }
    }
  });
}

template <int D>
void InvariantMonitor<D>::check_masses(const Simulation<D>& sim, long steps) {
  const auto& p = sim.particles;
  const int level0 = default_level(sim);
  InvariantTally& t = tally_["mass"];
  for (std::size_t i = 0; i < p.size(); ++i) {
    ++t.checked;
    const double m0 = base_mass(p, i, level0);
    if (std::binary_search(base_masses_.begin(), base_masses_.end(), m0)) continue;
    char buf[160];
    std::snprintf(buf, sizeof buf, "m 2^(level - %d) = %.17g is not a base mass of the start (%.17g)", level0, m0,
                  base_masses_.empty() ? 0.0 : base_masses_.front());
    record("mass", steps, sim, p.id[i], buf);
  }
}

template <int D>
void InvariantMonitor<D>::check_ids(const Simulation<D>& sim, long steps) {
  std::vector<std::uint64_t> ids = sim.particles.id;
  std::sort(ids.begin(), ids.end());
  InvariantTally& t = tally_["ids"];
  t.checked += static_cast<long>(ids.size());
  for (std::size_t k = 1; k < ids.size(); ++k)
    if (ids[k] == ids[k - 1]) record("ids", steps, sim, ids[k], "the ID is held by another particle too");
}

template <int D>
void InvariantMonitor<D>::record(const std::string& invariant, long steps, const Simulation<D>& sim, std::uint64_t id,
                                 const std::string& what) {
  InvariantTally& t = tally_[invariant];
  if (t.violations++ > 0) return;
  std::ostringstream os;
  os.precision(6);
  os << "step " << steps << " (t = " << sim.time << "), particle " << id << ": " << what;
  t.first = os.str();
}

namespace {

constexpr const char* kTally = "invariants.tally.";
constexpr const char* kBaseMass = "invariants.base_mass.";

// The limiter audit's numbers by name, for saving and restoring alike (IDs below 2^53 are exact).
template <class Audit, class F>
void visit_audit(Audit& a, F&& f) {
  double first_id = static_cast<double>(a.first_id), first_neighbour = static_cast<double>(a.first_neighbour);
  double checked = static_cast<double>(a.checked), violations = static_cast<double>(a.violations);
  double step = static_cast<double>(a.first_step), gap = a.first_gap;
  f("checked", checked);
  f("violations", violations);
  f("first_step", step);
  f("first_id", first_id);
  f("first_neighbour", first_neighbour);
  f("first_gap", gap);
  a.checked = static_cast<long>(checked);
  a.violations = static_cast<long>(violations);
  a.first_step = static_cast<long>(step);
  a.first_id = static_cast<std::uint64_t>(first_id);
  a.first_neighbour = static_cast<std::uint64_t>(first_neighbour);
  a.first_gap = static_cast<int>(gap);
}

}  // namespace

template <int D>
void InvariantMonitor<D>::save_state(const Simulation<D>& sim, std::map<std::string, double>& state,
                                     std::map<std::string, std::string>& notes) const {
  state["invariants.last_checked"] = static_cast<double>(last_checked_);
  state["invariants.base_masses"] = static_cast<double>(base_masses_.size());
  for (std::size_t k = 0; k < base_masses_.size(); ++k) state[kBaseMass + std::to_string(k)] = base_masses_[k];
  for (const auto& [name, t] : tally_) {
    state[kTally + name + ".checked"] = static_cast<double>(t.checked);
    state[kTally + name + ".violations"] = static_cast<double>(t.violations);
    if (!t.first.empty()) notes[kTally + name + ".first"] = t.first;
  }
  LimiterAudit a = sim.limiter_audit;
  visit_audit(a, [&](const std::string& k, double& v) { state["limiter_audit." + k] = v; });
}

template <int D>
void InvariantMonitor<D>::restore_state(Simulation<D>& sim, const std::map<std::string, double>& state,
                                        const std::map<std::string, std::string>& notes) {
  last_checked_ = static_cast<long>(state_value(state, "invariants.last_checked"));
  base_masses_.assign(static_cast<std::size_t>(state_value(state, "invariants.base_masses")), 0.0);
  for (std::size_t k = 0; k < base_masses_.size(); ++k) base_masses_[k] = state_value(state, kBaseMass + std::to_string(k));
  tally_.clear();
  const std::string prefix = kTally, suffix = ".checked";
  for (auto it = state.lower_bound(prefix); it != state.end() && it->first.compare(0, prefix.size(), prefix) == 0; ++it) {
    const std::string& key = it->first;
    if (key.size() <= prefix.size() + suffix.size() || key.compare(key.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string name = key.substr(prefix.size(), key.size() - prefix.size() - suffix.size());
    InvariantTally& t = tally_[name];
    t.checked = static_cast<long>(it->second);
    t.violations = static_cast<long>(state_value(state, prefix + name + ".violations"));
    const auto note = notes.find(prefix + name + ".first");
    t.first = note == notes.end() ? std::string() : note->second;
  }
  visit_audit(sim.limiter_audit, [&](const std::string& k, double& v) { v = state_value(state, "limiter_audit." + k); });
}

template <int D>
nlohmann::json InvariantMonitor<D>::to_json() const {
  nlohmann::json checks = nlohmann::json::object();
  for (const auto& [name, t] : tally_)
    checks[name] = {{"checked", t.checked}, {"violations", t.violations},
                    {"first", t.first.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.first)}};
  return {{"every", settings_.every}, {"sample", settings_.sample}, {"checks", checks}};
}

template <int D>
void InvariantMonitor<D>::add_metrics(Metrics& metrics) const {
  double total = 0.0;
  for (const auto& [name, t] : tally_) {
    metrics["invariant_checked_" + name] = static_cast<double>(t.checked);
    // Nothing examined is no evidence: a zero-violation gate on it must fail.
    metrics["invariant_violations_" + name] = t.checked > 0 ? static_cast<double>(t.violations) : NAN;
    total += static_cast<double>(t.violations);
  }
  metrics["invariant_violations"] = total;
}

template class InvariantMonitor<1>;
template class InvariantMonitor<2>;
template class InvariantMonitor<3>;

}  // namespace aprsph::verification
