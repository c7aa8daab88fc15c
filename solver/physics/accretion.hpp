// Accretion of gas onto point masses (sink particles) after Bate, Bonnell & Price (1995, MNRAS 277,
// 362, sec. 2.2.3), as a StepModule acting on the gas particles that start a step. A particle
// inside a point mass's accretion radius is accreted if its specific angular momentum about it
// could not keep it outside the radius (|j|^2 < M r_acc), it is bound to it (v^2/2 - M/r < 0) and
// more bound to it than to any other point mass; inside the optional inner radius without tests.
// Its mass, momentum and angular momentum go to the point mass (placed at the joint centre of
// mass; the orbital angular momentum that position does not carry becomes the point mass's spin),
// so mass, momentum and angular momentum of gas plus point masses are unchanged to round-off; the
// energy the merger removes (relative kinetic, thermal and potential) is summed as a sink term.
// Over several processes (Simulation::domain) each tests its own gas, and every process applies
// every event of the step to the point masses it holds, in id order.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "solver/driver/simulation.hpp"

namespace aprsph {

// One row of accretion.csv: a point mass that accreted during the step starting at `time`.
struct AccretionRow {
  double time;
  std::uint64_t id;
  long n_step;           // particles accreted this step
  double dm_step;        // mass accreted this step
  double accreted_mass;  // cumulative, as stored on the point mass
  double mass;
  Vec3 pos, vel, spin;
  double energy_removed;  // cumulative energy sink term of all accretion so far
};

// A gas particle as it was when a point mass accreted it (for measurements that follow gas by id).
struct AccretedGas {
  std::uint64_t id;
  double mass;
  Vec3 pos, vel;
};

template <int D>
class Accretion : public StepModule<D> {
 public:
  const char* name() const override { return "accretion"; }
  bool distributed() const override { return true; }
  void before_step(Simulation<D>& sim) override;
  // accretion.csv: a row per point mass that accreted during a step (AccretionRow).
  std::vector<SeriesFile> series_files() const override;
  void take_series_rows(std::map<std::string, std::vector<std::string>>& rows) override;
  void save_state(std::map<std::string, double>& state) const override {
    state["accretion.energy_removed"] = energy_removed_;
  }
  void load_state(const std::map<std::string, double>& state) override {
    if (const auto it = state.find("accretion.energy_removed"); it != state.end()) energy_removed_ = it->second;
  }

  // Energy taken out of (kinetic + thermal + potential) by every accretion event so far.
  double energy_removed() const override { return energy_removed_; }
  void set_energy_removed(double e) { energy_removed_ = e; }
  const std::vector<AccretionRow>& rows() const { return rows_; }
  // The gas accreted by this step's before_step, in the order it was accreted.
  const std::vector<AccretedGas>& accreted_this_step() const { return this_step_; }

 private:
  std::vector<AccretionRow> rows_;
  std::vector<AccretedGas> this_step_;
  std::size_t emitted_ = 0;  // rows already handed out as CSV
  double energy_removed_ = 0.0;
};

// The index of the point mass that accretes gas particle i, or -1 (the tests above; the first
// point mass in index order that passes). Exposed for tests.
template <int D>
int accreting_point_mass(const ParticleSet<D>& p, const PointMassSet<D>& pm, std::size_t i);

extern template class Accretion<1>;
extern template class Accretion<2>;
extern template class Accretion<3>;

}  // namespace aprsph
