// What the run loop keeps between steps and writes into every snapshot (RunRecord), and the step
// modules' time series it appends as it goes: the state a resumed run continues from.
#pragma once
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/driver/simulation.hpp"
#include "solver/io/snapshot.hpp"
#include "solver/io/time_series.hpp"
#include "verification/runner/invariants.hpp"
#include "verification/runner/run_state.hpp"

namespace aprsph::verification {

// Opens the modules' series (apr_ledger.csv, accretion.csv), fresh or resumed.
template <int D>
void open_module_series(const Simulation<D>& sim, TimeSeriesSet& series) {
  for (const auto& m : sim.modules())
    for (const SeriesFile& f : m->series_files()) series.open(f.name, f.header);
}

// Appends the rows the modules made since the last call.
template <int D>
void append_module_rows(const Simulation<D>& sim, TimeSeriesSet& series) {
  std::map<std::string, std::vector<std::string>> rows;
  for (const auto& m : sim.modules()) m->take_series_rows(rows);
  for (const auto& [name, list] : rows)
    for (const auto& row : list) series[name].append(row);
}

// What the loop keeps between steps and writes into every snapshot.
template <int D>
struct RunRecord {
  SnapshotMeta meta;
  RunOrigin origin;
  Metrics metrics;
  int next_snapshot = 0;
  double wall_before = 0.0;  // wall seconds of the attempts before a resume
  nlohmann::json snapshots = nlohmann::json::array();
  const InvariantMonitor<D>* invariants = nullptr;  // its tallies go into every snapshot

  // `modules_of`: the simulation whose modules' state is saved, if not `sim` (a run over several
  // processes writes the particles gathered on rank 0, beside the run's own modules).
  void write(const Simulation<D>& sim, const TimeSeriesSet& series, const std::filesystem::path& file,
             const Measurement* m, double wall, const Simulation<D>* modules_of = nullptr) {
    meta.datasets = m ? m->datasets : std::map<std::string, std::vector<double>>{};
    meta.run_state.clear();
    meta.run_notes.clear();
    meta.module_state.clear();
    origin.save(meta.run_state);
    if (invariants) invariants->save_state(sim, meta.run_state, meta.run_notes);
    series.record_rows(meta.run_state);
    save_metrics(metrics, meta.run_state);
    meta.run_state["next_snapshot"] = next_snapshot;
    meta.run_state["wall_seconds"] = wall_before + wall;
    for (const auto& mod : (modules_of ? modules_of : &sim)->modules()) mod->save_state(meta.module_state);
    write_snapshot(file.string(), sim, meta);
  }
};

}  // namespace aprsph::verification
