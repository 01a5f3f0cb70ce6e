#include "lfo/sim/observe/recorder.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "lfo/sim/simulation.hpp"

namespace lfo::sim::observe {

Recorder::Recorder(const Params& p, std::filesystem::path snapshot_dir) : period_(p.derived.period) {
  series_ = add(std::make_unique<SeriesObserver>(p));
  floor_stress_ = add(std::make_unique<FloorStressObserver>(p));
  profiles_ = add(std::make_unique<ProfilesObserver>(p));
  moments_ = add(std::make_unique<MomentsObserver>(p));
  if (p.output.fields) fields_ = add(std::make_unique<FieldsObserver>(p));
  if (p.output.phase) phase_ = add(std::make_unique<PhaseObserver>(p));
  if (p.output.heat_flux) heat_flux_ = add(std::make_unique<HeatFluxObserver>(p));
  snapshots_ = add(std::make_unique<SnapshotObserver>(p, std::move(snapshot_dir)));
}

void Recorder::sample(const Simulation& sim) {
  const std::size_t n = sim.size();
  r_.resize(n), v_.resize(n), w_.resize(n);
  double zsum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    r_[i] = sim.position(i), v_[i] = sim.velocity(i), w_[i] = sim.angular_velocity(i);
    zsum += r_[i].z;
  }
  const double t = sim.time();
  bool strobe = false;
  if (period_ > 0) {
    const double cycles = t / period_;
    strobe = std::fabs(cycles - std::floor(cycles) - 0.25) < 1e-6;
  }
  const Statistics stats = sim.statistics();
  const SampleView view{t, sim.wall(), r_, v_, w_, zsum / static_cast<double>(n), strobe, stats};
  for (const auto& o : observers_) o->sample(view);
}

void Recorder::save(io::SectionWriter& w) const {
  for (const auto& o : observers_) o->save(w);
}

void Recorder::restore(const io::SectionReader& r, const Simulation& sim) {
  // The series first: the others are checked against its sample count.
  series_->restore(r, {});
  if (static_cast<std::int64_t>(series_->samples()) != sim.samples_taken())
    throw std::runtime_error("checkpoint state is inconsistent: the series holds " + std::to_string(series_->samples()) +
                             " samples, the engine's counter " + std::to_string(sim.samples_taken()));
  const RestoreContext c{series_->samples(), series_->stroboscopic().size(), &series_->time(), sim.size(), sim.speed_limit()};
  for (const auto& o : observers_)
    if (o.get() != series_) o->restore(r, c);
}

void Recorder::write(const io::H5Group& file) const {
  for (const auto& o : observers_) o->write(file);
}

}  // namespace lfo::sim::observe
